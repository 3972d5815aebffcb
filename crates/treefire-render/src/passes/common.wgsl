// Shared by every pass: the per-frame globals (group 0) and a full-screen triangle.

struct Globals {
    view_proj: mat4x4<f32>,
    inv_view_proj: mat4x4<f32>,
    // xyz: eye position (m); w: simulated time (s).
    eye: vec4<f32>,
    // xyz: unit vector towards the sun; w: sun intensity.
    sun: vec4<f32>,
    // width, height, 1/width, 1/height of the render target (px).
    viewport: vec4<f32>,
    // xyz: camera right (world); w: ambient intensity.
    right: vec4<f32>,
    // xyz: camera up (world); w: unused.
    up: vec4<f32>,
};

@group(0) @binding(0) var<uniform> globals: Globals;

struct FullscreenOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) uv: vec2<f32>,
};

// One triangle covering the screen; uv (0,0) top left.
@vertex
fn vs_fullscreen(@builtin(vertex_index) i: u32) -> FullscreenOut {
    let x = f32((i << 1u) & 2u);
    let y = f32(i & 2u);
    var o: FullscreenOut;
    o.clip = vec4<f32>(x * 2.0 - 1.0, 1.0 - y * 2.0, 0.0, 1.0);
    o.uv = vec2<f32>(x, y);
    return o;
}

// World-space point on the far plane behind pixel `frag` (px) → view ray direction.
fn view_ray(frag: vec2<f32>) -> vec3<f32> {
    let ndc = vec2<f32>(frag.x * globals.viewport.z * 2.0 - 1.0, 1.0 - frag.y * globals.viewport.w * 2.0);
    let far = globals.inv_view_proj * vec4<f32>(ndc, 1.0, 1.0);
    let near = globals.inv_view_proj * vec4<f32>(ndc, 0.0, 1.0);
    return normalize(far.xyz / far.w - near.xyz / near.w);
}

fn hash31(p: vec3<f32>) -> f32 {
    var q = fract(p * 0.1031);
    q += dot(q, q.zyx + 31.32);
    return fract((q.x + q.y) * q.z);
}

// Trilinear value noise in [0, 1].
fn value_noise(p: vec3<f32>) -> f32 {
    let i = floor(p);
    let f = fract(p);
    let u = f * f * (3.0 - 2.0 * f);
    let a = mix(hash31(i), hash31(i + vec3<f32>(1.0, 0.0, 0.0)), u.x);
    let b = mix(hash31(i + vec3<f32>(0.0, 1.0, 0.0)), hash31(i + vec3<f32>(1.0, 1.0, 0.0)), u.x);
    let c = mix(hash31(i + vec3<f32>(0.0, 0.0, 1.0)), hash31(i + vec3<f32>(1.0, 0.0, 1.0)), u.x);
    let d = mix(hash31(i + vec3<f32>(0.0, 1.0, 1.0)), hash31(i + vec3<f32>(1.0, 1.0, 1.0)), u.x);
    return mix(mix(a, b, u.y), mix(c, d, u.y), u.z);
}

// Blackbody colour (linear sRGB, 1 at the white point) of `t_c` °C from the 256×1 LUT.
const LUT_MAX_C: f32 = 2000.0;
fn blackbody(lut: texture_2d<f32>, s: sampler, t_c: f32) -> vec3<f32> {
    let u = clamp(t_c / LUT_MAX_C, 0.0, 1.0) * (255.0 / 256.0) + 0.5 / 256.0;
    return textureSampleLevel(lut, s, vec2<f32>(u, 0.5), 0.0).rgb;
}
