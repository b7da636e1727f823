// Shared by the splat and mesh shaders: the per-frame uniforms and one light.

struct Globals {
    view: mat4x4<f32>,
    proj: mat4x4<f32>,
    // Unit direction toward the light, in view space (w unused).
    light: vec4<f32>,
    // x: splat radius in metres; y: near clip distance in metres (slightly beyond it).
    params: vec4<f32>,
};

@group(0) @binding(0) var<uniform> globals: Globals;

// Lambert with a wrap-around ambient term and a Blinn-Phong highlight; all in view space,
// `to_eye` pointing from the surface toward the camera.
fn shade(albedo: vec3<f32>, n: vec3<f32>, to_eye: vec3<f32>) -> vec3<f32> {
    let l = globals.light.xyz;
    let diffuse = max(dot(n, l), 0.0);
    let ambient = 0.3 + 0.15 * n.y;
    // Safe where the view ray points straight at the light and l + to_eye vanishes.
    let sum = l + to_eye;
    let half_way = sum * inverseSqrt(max(dot(sum, sum), 1e-12));
    // x⁴⁸ by squaring: a software rasteriser's pow is a log and an exp per pixel.
    let c = max(dot(n, half_way), 0.0);
    let c4 = (c * c) * (c * c);
    let c16 = (c4 * c4) * (c4 * c4);
    let specular = c16 * c16 * c16 * 0.35;
    return albedo * (ambient + 0.7 * diffuse) + vec3<f32>(specular);
}

// sRGB-encoded colour (as vertex data stores it) to linear, for lighting.
fn srgb_to_linear(c: vec3<f32>) -> vec3<f32> {
    let lo = c / 12.92;
    let hi = pow((c + vec3<f32>(0.055)) / 1.055, vec3<f32>(2.4));
    return select(hi, lo, c <= vec3<f32>(0.04045));
}
