// Sphere impostors: one camera-facing quad per particle, ray-cast in the fragment shader,
// which writes the sphere's true depth so that splats intersect correctly.

struct Splat {
    @builtin(position) clip: vec4<f32>,
    // The fragment's point on the quad, view space.
    @location(0) on_quad: vec3<f32>,
    @location(1) @interpolate(flat) centre: vec3<f32>,
    @location(2) @interpolate(flat) albedo: vec3<f32>,
    // The sphere's radius in metres.
    @location(3) @interpolate(flat) radius: f32,
};

// Slopes (lateral / depth) of the two lines through the eye tangent to a circle of radius r at
// lateral offset a and depth b > r: the roots of m²(b² − r²) − 2abm + a² − r² = 0.
fn tangent_slopes(a: f32, b: f32, r: f32) -> vec2<f32> {
    let k = b * b - r * r;
    let s = r * sqrt(a * a + k);
    return vec2<f32>((a * b - s) / k, (a * b + s) / k);
}

@vertex
fn vs_main(
    @builtin(vertex_index) corner: u32,
    @location(0) position: vec3<f32>,
    @location(1) colour: vec4<f32>,
) -> Splat {
    var out = impostor(corner, position, globals.params.x);
    out.albedo = srgb_to_linear(colour.rgb);
    return out;
}

// Corner `corner` of the quad of a sphere of radius `r` (m) about `position` (world space).
fn impostor(corner: u32, position: vec3<f32>, r: f32) -> Splat {
    let c = (globals.view * vec4<f32>(position, 1.0)).xyz;
    let depth = -c.z;
    var out: Splat;
    out.centre = c;
    out.radius = r;
    out.albedo = vec3<f32>(0.0);
    // The quad lies in the plane of the sphere's nearest depth, so every point of the sphere is
    // at or behind it: the depth written is never less than the rasterised one, which keeps the
    // early depth test valid. Its sides are where the planes through the eye tangent to the
    // sphere cut that plane: the exact bounds of the perspective silhouette.
    // A sphere that reaches past the near plane keeps its quad just beyond it (the slopes do
    // not depend on the depth of the quad) and is cut by it; one around the eye is not drawn.
    let front = max(depth - r, globals.params.y);
    if (depth <= r) {
        out.clip = vec4<f32>(2.0, 2.0, 2.0, 1.0);
        out.on_quad = c;
        return out;
    }
    let sx = tangent_slopes(c.x, depth, r);
    let sy = tangent_slopes(c.y, depth, r);
    let pick = vec2<f32>(f32(corner & 1u), f32(corner >> 1u));
    let slope = vec2<f32>(mix(sx.x, sx.y, pick.x), mix(sy.x, sy.y, pick.y));
    let p = vec3<f32>(slope * front, -front);
    out.on_quad = p;
    out.clip = globals.proj * vec4<f32>(p, 1.0);
    return out;
}

struct Shaded {
    @location(0) colour: vec4<f32>,
    @builtin(frag_depth) depth: f32,
};

// Where the eye ray through this fragment first meets the sphere (view space, xyz) and the
// length of its chord through it (w); w < 0 where the ray misses.
fn ray_sphere(in: Splat) -> vec4<f32> {
    let r = in.radius;
    let ray = normalize(in.on_quad);
    let b = dot(ray, in.centre);
    // r² − |c − (ray·c) ray|² rather than b² − |c|² + r², which cancels badly near the rim.
    let off_axis = in.centre - ray * b;
    let disc = r * r - dot(off_axis, off_axis);
    if (disc < 0.0) {
        return vec4<f32>(0.0, 0.0, 0.0, -1.0);
    }
    let half_chord = sqrt(disc);
    return vec4<f32>(ray * (b - half_chord), 2.0 * half_chord);
}

// The depth buffer's value of a view-space point on a sphere, never nearer than the quad: the
// early depth test stays valid despite rounding, and a sphere cut by the near plane shows its
// cut there.
fn sphere_depth(hit: vec3<f32>, quad_depth: f32) -> f32 {
    // Only the projection's depth row and w are needed (w = −z for a perspective projection).
    let clip_z = dot(vec4<f32>(globals.proj[0].z, globals.proj[1].z, globals.proj[2].z, globals.proj[3].z), vec4<f32>(hit, 1.0));
    return max(clip_z / -hit.z, quad_depth);
}

@fragment
fn fs_main(in: Splat) -> Shaded {
    let hit = ray_sphere(in);
    if (hit.w < 0.0) {
        discard;
    }
    let n = (hit.xyz - in.centre) / in.radius;
    var out: Shaded;
    out.colour = vec4<f32>(shade(in.albedo, n, -normalize(in.on_quad)), 1.0);
    out.depth = sphere_depth(hit.xyz, in.clip.z);
    return out;
}
