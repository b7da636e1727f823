// Screen-space fluid rendering (van der Laan, Green & Sainz 2009; Truong & Yuksel 2018), after
// splat.wgsl, whose impostors it reuses: the nearest sphere's eye depth, thickness from additive
// chords, a depth filter that keeps silhouettes, normals from the filtered depth, and shading
// with refraction of what lies behind, Beer–Lambert absorption, Fresnel and a highlight. The
// depth is found at full size, for sharp silhouettes; filtered, turned into normals and
// thickness at half size, for speed (a software rasteriser pays per pixel); and composited at
// full size again.

struct FluidParams {
    // x: the filter's σ in pixels at 1 m of depth; y: its depth range (m); z: the largest σ
    // in pixels; w: a particle's radius in pixels at 1 m of depth.
    smoothing: vec4<f32>,
    // rgb: absorption per metre (linear); w: thickness per metre of summed chords.
    water: vec4<f32>,
    // x: refraction (view-plane shift per metre of thickness); y: output (0 water, 1 normals,
    // 2 thickness); z, w: image width and height in pixels.
    look: vec4<f32>,
    // rgb: the sky reflected (linear), the frame's background colour.
    sky: vec4<f32>,
    // xy: the half-size images' width and height in pixels.
    half: vec4<f32>,
};

// Each pass binds the uniform and some of the rest.
@group(1) @binding(0) var<uniform> fluid: FluidParams;
@group(1) @binding(1) var depth_in: texture_2d<f32>;
@group(1) @binding(2) var thickness_in: texture_2d<f32>;
@group(1) @binding(3) var behind: texture_2d<f32>;
@group(1) @binding(4) var linear_clamp: sampler;
// The half-size surface: the normal's view-space x and y, the eye depth, the thickness.
@group(1) @binding(5) var surface_in: texture_2d<f32>;
@group(1) @binding(6) var raw_depth: texture_2d<f32>;

struct FluidDepth {
    @location(0) depth: f32,
    @builtin(frag_depth) clip_depth: f32,
};

// The nearest sphere's eye depth (m, positive), with its true depth for the depth test.
@fragment
fn fs_fluid_depth(in: Splat) -> FluidDepth {
    let hit = ray_sphere(in);
    if (hit.w < 0.0) {
        discard;
    }
    var out: FluidDepth;
    out.depth = -hit.z;
    out.clip_depth = sphere_depth(hit.xyz, in.clip.z);
    return out;
}

// Blobs are drawn this many times their radius, their chords weighted by its inverse cube so
// that each still adds its volume: overlapping their neighbours, they sum to a thickness
// without the beads of a lattice of touching spheres.
const BLOB_SPREAD: f32 = 1.3;

// A blob of the water for its thickness: `radius` metres about `position` (its weight in the
// albedo's first channel).
@vertex
fn vs_blob(
    @builtin(vertex_index) corner: u32,
    @location(0) position: vec3<f32>,
    @location(1) radius: f32,
) -> Splat {
    var out = impostor(corner, position, radius * BLOB_SPREAD);
    out.albedo = vec3<f32>(1.0 / (BLOB_SPREAD * BLOB_SPREAD * BLOB_SPREAD), 0.0, 0.0);
    return out;
}

// The weighted chord of the eye ray through this blob (m), summed over every blob by blending.
@fragment
fn fs_thickness(in: Splat) -> @location(0) f32 {
    let hit = ray_sphere(in);
    if (hit.w < 0.0) {
        discard;
    }
    return hit.w * in.albedo.x;
}

// One triangle that covers the screen.
@vertex
fn vs_screen(@builtin(vertex_index) i: u32) -> @builtin(position) vec4<f32> {
    let corner = vec2<f32>(f32((i << 1u) & 2u), f32(i & 2u));
    return vec4<f32>(corner * 2.0 - 1.0, 0.0, 1.0);
}

// Taps on each side of the centre: a wide filter samples sparsely rather than slowly, but no
// sparser than a third of a particle radius (sparser ones alias the spheres' bumps).
const TAPS: i32 = 12;

// The half-size depth: the nearest of the four full-size pixels it covers that show fluid.
@fragment
fn fs_downsample(@builtin(position) at: vec4<f32>) -> @location(0) f32 {
    let base = vec2<i32>(at.xy) * 2;
    let last = vec2<i32>(textureDimensions(depth_in)) - vec2<i32>(1);
    var nearest = 0.0;
    for (var k = 0; k < 4; k++) {
        let d = textureLoad(depth_in, min(base + vec2<i32>(k & 1, k >> 1u), last), 0).x;
        if (d > 0.0 && (nearest == 0.0 || d < nearest)) {
            nearest = d;
        }
    }
    return nearest;
}

// A smoothing of the eye depth along `step` whose σ is a fixed number of particle radii at
// each pixel's depth. Samples are taken in pairs, one on each side, and a pair counts only if both
// lie in the image, on fluid, and within the range of the centre's depth: a surface in front
// or behind (another slab, a drop) does not bleed into this one, silhouettes stay sharp, and
// a plane stays a plane up to its edges (a one-sided average would bend it there). Pixels
// without fluid stay without.
fn filter_depth(pixel: vec2<i32>, step: vec2<i32>) -> f32 {
    let centre = textureLoad(depth_in, pixel, 0).x;
    if (centre <= 0.0) {
        return 0.0;
    }
    let sigma = min(fluid.smoothing.x / centre, fluid.smoothing.z);
    if (sigma < 0.25) {
        return centre;
    }
    let reach = sigma / 0.378;
    let stride = max(reach / f32(TAPS), 1.0);
    let inv = 1.0 / (reach * reach);
    let size = vec2<i32>(textureDimensions(depth_in));
    var sum = centre;
    var weight = 1.0;
    for (var k = 1; k <= TAPS; k++) {
        let offset = i32(round(f32(k) * stride));
        let ahead = pixel + step * offset;
        let back = pixel - step * offset;
        if (any(ahead >= size) || any(back < vec2<i32>(0))) {
            break;
        }
        let a = textureLoad(depth_in, ahead, 0).x;
        let b = textureLoad(depth_in, back, 0).x;
        let near = fluid.smoothing.y;
        if (a > 0.0 && b > 0.0 && abs(a - centre) < near && abs(b - centre) < near) {
            // The biweight (1 − x²/a²)², whose standard deviation is 0.378 a, rather than a
            // Gaussian: no exp per tap.
            let t = max(1.0 - f32(offset * offset) * inv, 0.0);
            let w = t * t;
            sum += w * (a + b);
            weight += 2.0 * w;
        }
    }
    return sum / weight;
}

@fragment
fn fs_filter_x(@builtin(position) at: vec4<f32>) -> @location(0) f32 {
    return filter_depth(vec2<i32>(at.xy), vec2<i32>(1, 0));
}

@fragment
fn fs_filter_y(@builtin(position) at: vec4<f32>) -> @location(0) f32 {
    return filter_depth(vec2<i32>(at.xy), vec2<i32>(0, 1));
}

// The view-space point of the filtered half-size depth at `pixel`; w is 0 where there is no
// fluid.
fn view_point(pixel: vec2<i32>) -> vec4<f32> {
    let last = vec2<i32>(fluid.half.xy) - vec2<i32>(1);
    if (any(pixel < vec2<i32>(0)) || any(pixel > last)) {
        return vec4<f32>(0.0);
    }
    let d = textureLoad(depth_in, pixel, 0).x;
    let ndc = (vec2<f32>(pixel) + 0.5) / fluid.half.xy * vec2<f32>(2.0, -2.0) + vec2<f32>(-1.0, 1.0);
    let xy = ndc * d / vec2<f32>(globals.proj[0].x, globals.proj[1].y);
    return vec4<f32>(xy, -d, select(0.0, 1.0, d > 0.0));
}

// The surface's step to the next pixel along `step`: the smaller of the forward and backward
// differences, so that a normal at a silhouette or crease is not bent by the other side.
fn surface_step(pixel: vec2<i32>, step: vec2<i32>, centre: vec3<f32>) -> vec3<f32> {
    let ahead = view_point(pixel + step);
    let back = view_point(pixel - step);
    let forward = ahead.xyz - centre;
    let backward = centre - back.xyz;
    if (ahead.w == 0.0) {
        return select(vec3<f32>(0.0), backward, back.w > 0.0);
    }
    if (back.w == 0.0 || abs(forward.z) < abs(backward.z)) {
        return forward;
    }
    return backward;
}

// The thickness (m) about `uv` at eye depth `depth`: a (1 2 1)² kernel over taps two particle
// radii apart, which cancels the beads of chords of blobs two spacings apart (and blurs less
// regular ones), over the half-size image's bilinear samples.
fn smoothed_thickness(uv: vec2<f32>, depth: f32) -> f32 {
    let reach = 2.0 * fluid.smoothing.w / depth / fluid.look.zw;
    var sum = 0.0;
    for (var j = -1; j <= 1; j++) {
        for (var i = -1; i <= 1; i++) {
            let w = f32((2 - abs(i)) * (2 - abs(j)));
            let at = uv + vec2<f32>(f32(i), f32(j)) * reach;
            sum += w * textureSampleLevel(thickness_in, linear_clamp, at, 0.0).x;
        }
    }
    return sum / 16.0 * fluid.water.w;
}

// Power by squaring: a software rasteriser's pow is a log and an exp per pixel.
fn pow256(c: f32) -> f32 {
    var x = c;
    for (var i = 0; i < 8; i++) {
        x = x * x;
    }
    return x;
}

// The surface at this half-size pixel: the view-space normal of the filtered depth (x and y;
// z is toward the eye), the depth, and the smoothed thickness; zero where there is no fluid.
@fragment
fn fs_surface(@builtin(position) at: vec4<f32>) -> @location(0) vec4<f32> {
    let pixel = vec2<i32>(at.xy);
    let centre = view_point(pixel);
    if (centre.w == 0.0) {
        return vec4<f32>(0.0);
    }
    let across = surface_step(pixel, vec2<i32>(1, 0), centre.xyz);
    let down = surface_step(pixel, vec2<i32>(0, 1), centre.xyz);
    var n = cross(down, across);
    if (dot(n, n) < 1e-30) {
        n = vec3<f32>(0.0, 0.0, 1.0);
    }
    n = normalize(n);
    if (dot(n, -centre.xyz) < 0.0) {
        n = -n;
    }
    let thickness = smoothed_thickness(at.xy / fluid.half.xy, -centre.z);
    return vec4<f32>(n.xy, -centre.z, thickness);
}

// The half-size depth and normal at full-size pixel `pixel`, interpolated between the four
// nearest half-size pixels that show the same surface: fluid within the filter's range of
// this pixel's own depth (a bilinear blend with empty ones would pull a silhouette toward the
// eye, and one with a drop in front would tilt the surface behind it). Where none does (a
// drop smaller than a half-size pixel), those that show any fluid.
struct Surface {
    depth: f32,
    normal: vec3<f32>,
    thickness: f32,
};

fn surface_at(pixel: vec2<i32>, uv: vec2<f32>) -> Surface {
    let own = textureLoad(raw_depth, pixel, 0).x;
    let near = blend_surface(uv, own, fluid.smoothing.y);
    if (near.depth > 0.0) {
        return near;
    }
    return blend_surface(uv, own, 1e30);
}

fn blend_surface(uv: vec2<f32>, own: f32, range: f32) -> Surface {
    let texel = uv * fluid.half.xy - 0.5;
    let base = vec2<i32>(floor(texel));
    let f = texel - floor(texel);
    let last = vec2<i32>(fluid.half.xy) - vec2<i32>(1);
    var sum = vec4<f32>(0.0);
    var weight = 0.0;
    for (var k = 0; k < 4; k++) {
        let corner = vec2<i32>(k & 1, k >> 1u);
        let s = textureLoad(surface_in, clamp(base + corner, vec2<i32>(0), last), 0);
        if (s.z > 0.0 && abs(s.z - own) < range) {
            let w = max(mix(1.0 - f.x, f.x, f32(corner.x)) * mix(1.0 - f.y, f.y, f32(corner.y)), 1e-6);
            sum += w * s;
            weight += w;
        }
    }
    if (weight == 0.0) {
        return Surface(0.0, vec3<f32>(0.0, 0.0, 1.0), 0.0);
    }
    let s = sum / weight;
    let n = vec3<f32>(s.xy, sqrt(max(1.0 - dot(s.xy, s.xy), 0.0)));
    return Surface(s.z, normalize(n), s.w);
}

@fragment
fn fs_composite(@builtin(position) at: vec4<f32>) -> @location(0) vec4<f32> {
    let uv = at.xy / fluid.look.zw;
    let surface = surface_at(vec2<i32>(at.xy), uv);
    let n = surface.normal;
    let ndc = uv * vec2<f32>(2.0, -2.0) + vec2<f32>(-1.0, 1.0);
    let p = vec3<f32>(ndc * surface.depth / vec2<f32>(globals.proj[0].x, globals.proj[1].y), -surface.depth);
    let to_eye = normalize(-p);
    // The view's rotation is orthonormal: its transpose turns view space back to world space.
    let to_world = transpose(mat3x3<f32>(globals.view[0].xyz, globals.view[1].xyz, globals.view[2].xyz));
    let thickness = surface.thickness;
    let mode = i32(fluid.look.y);
    if (mode == 1) {
        return vec4<f32>(to_world * n * 0.5 + 0.5, 1.0);
    }
    if (mode == 2) {
        return vec4<f32>(vec3<f32>(min(thickness * 10.0, 1.0)), 1.0);
    }
    // What lies behind, seen through the water: shifted along the normal by the thickness
    // (projected to the screen at this depth), dimmed by Beer–Lambert absorption.
    let shift = n.xy * fluid.look.x * thickness;
    let ndc_shift = shift * vec2<f32>(globals.proj[0].x, globals.proj[1].y) / -p.z;
    let seen_at = clamp(uv + ndc_shift * vec2<f32>(0.5, -0.5), vec2<f32>(0.0), vec2<f32>(1.0));
    let seen = textureSampleLevel(behind, linear_clamp, seen_at, 0.0).rgb;
    let transmitted = seen * exp(-fluid.water.rgb * thickness);
    // Schlick's Fresnel for water (F₀ = 0.02) between it and a sky brighter toward the zenith.
    let cos_eye = clamp(dot(n, to_eye), 0.0, 1.0);
    let grazing = 1.0 - cos_eye;
    let fresnel = 0.02 + 0.98 * (grazing * grazing) * (grazing * grazing) * grazing;
    let up = (to_world * reflect(-to_eye, n)).y;
    let sky = mix(fluid.sky.rgb, vec3<f32>(1.0), 0.5 + 0.5 * clamp(up, 0.0, 1.0));
    let l = globals.light.xyz;
    let sum = l + to_eye;
    let half_way = sum * inverseSqrt(max(dot(sum, sum), 1e-12));
    let highlight = pow256(max(dot(n, half_way), 0.0)) * 1.5;
    return vec4<f32>(mix(transmitted, sky, fresnel) + vec3<f32>(highlight), 1.0);
}
