// Lit triangle meshes: colliders (opaque, inner walls of a tank, or glass) and the fluid surface.

struct Object {
    model: mat4x4<f32>,
    // Linear RGB and opacity.
    colour: vec4<f32>,
    // x: 1 for glass (opacity rises toward grazing angles), else 0.
    style: vec4<f32>,
};

@group(1) @binding(0) var<uniform> object: Object;

struct Fragment {
    // Invariant: the depth-only pass must land on exactly the depth the shaded pass wrote.
    @builtin(position) @invariant clip: vec4<f32>,
    @location(0) view_pos: vec3<f32>,
    @location(1) normal: vec3<f32>,
};

@vertex
fn vs_main(@location(0) position: vec3<f32>, @location(1) normal: vec3<f32>) -> Fragment {
    let model_view = globals.view * object.model;
    let p = model_view * vec4<f32>(position, 1.0);
    var out: Fragment;
    out.view_pos = p.xyz;
    // Rigid motions only: the rotation part transforms normals.
    out.normal = (model_view * vec4<f32>(normal, 0.0)).xyz;
    out.clip = globals.proj * p;
    return out;
}

@fragment
fn fs_main(in: Fragment, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    let to_eye = normalize(-in.view_pos);
    var n = normalize(in.normal);
    if (!front) {
        n = -n;
    }
    let lit = shade(object.colour.rgb, n, to_eye);
    var alpha = object.colour.a;
    if (object.style.x > 0.5) {
        let facing = abs(dot(n, to_eye));
        alpha = mix(alpha, 0.9, pow(1.0 - facing, 3.0));
    }
    return vec4<f32>(lit, alpha);
}

// The depth-only pipelines write no colour (their write mask is empty).
@fragment
fn fs_depth() -> @location(0) vec4<f32> {
    return vec4<f32>(0.0);
}
