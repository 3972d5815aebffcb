// Volumetric fire and smoke ([P17] §7.0.1): ray marching the temperature and
// smoke grids. Absorption by soot: the flame's own soot (air between
// misc.y and misc.z °C becomes soot-laden flame gas) and the smoke S. Emission
// by Kirchhoff's law, j = σ_a · B(T), with B the blackbody radiance of the LUT
// (Planck's law, Nguyen et al. 2002): hot soot glows, cool smoke only absorbs
// and scatters the sky light. Output: (radiance, transmittance), blended as
// dst = src.rgb + dst · src.a.

struct VolumeParams {
    // xyz: grid origin (m); w: ambient temperature (°C).
    origin: vec4<f32>,
    // xyz: grid size (m); w: march step (m).
    size: vec4<f32>,
    // x: emission gain (1 = Kirchhoff); y: flame soot absorption (m⁻¹); z: smoke extinction per unit density (m⁻¹);
    // w: smoke single-scattering albedo.
    fire: vec4<f32>,
    // x: most steps; y, z: temperature band (°C) over which air becomes flame; w: 1 when a grid is uploaded.
    misc: vec4<f32>,
};

@group(1) @binding(0) var<uniform> vol: VolumeParams;
@group(1) @binding(1) var grid: texture_3d<f32>;
@group(1) @binding(2) var grid_sampler: sampler;
@group(1) @binding(3) var lut: texture_2d<f32>;
// The scene depth buffer (Depth32Float bound as unfilterable float: see gpu::depth_entry).
@group(1) @binding(4) var depth: texture_2d<f32>;

@fragment
fn fs_volume(in: FullscreenOut) -> @location(0) vec4<f32> {
    if (vol.misc.w < 0.5) {
        return vec4<f32>(0.0, 0.0, 0.0, 1.0);
    }
    let eye = globals.eye.xyz;
    let d = view_ray(in.clip.xy);
    // Distance to the opaque scene behind this pixel.
    let z = textureLoad(depth, vec2<i32>(in.clip.xy), 0).r;
    var t_scene = 1e9;
    if (z < 1.0) {
        let ndc = vec2<f32>(in.clip.x * globals.viewport.z * 2.0 - 1.0, 1.0 - in.clip.y * globals.viewport.w * 2.0);
        let h = globals.inv_view_proj * vec4<f32>(ndc, z, 1.0);
        t_scene = length(h.xyz / h.w - eye);
    }
    // Ray–box slabs.
    let lo = vol.origin.xyz;
    let hi = lo + vol.size.xyz;
    let inv = 1.0 / select(d, vec3<f32>(1e-6), abs(d) < vec3<f32>(1e-6));
    let ta = (lo - eye) * inv;
    let tb = (hi - eye) * inv;
    let t0 = max(max(max(min(ta.x, tb.x), min(ta.y, tb.y)), min(ta.z, tb.z)), 0.0);
    let t1 = min(min(min(max(ta.x, tb.x), max(ta.y, tb.y)), max(ta.z, tb.z)), t_scene);
    if (t1 <= t0) {
        return vec4<f32>(0.0, 0.0, 0.0, 1.0);
    }
    let ds = vol.size.w;
    let steps = min(i32(ceil((t1 - t0) / ds)), i32(vol.misc.x));
    // Per-pixel jitter of the first sample (fixed pattern: the image stays deterministic).
    var t = t0 + ds * hash31(vec3<f32>(in.clip.xy, 7.0));
    var radiance = vec3<f32>(0.0);
    var trans = 1.0;
    let ambient = globals.right.w * vec3<f32>(0.55, 0.6, 0.7);
    for (var i = 0; i < steps; i++) {
        if (t >= t1 || trans < 0.01) {
            break;
        }
        let p = eye + d * t;
        let uvw = (p - lo) / vol.size.xyz;
        let s = textureSampleLevel(grid, grid_sampler, uvw, 0.0);
        let temp = vol.origin.w + s.x;
        let smoke = max(s.y, 0.0);
        let flame = smoothstep(vol.misc.y, vol.misc.z, temp);
        let sigma_ext_s = vol.fire.z * smoke;
        // Absorption: flame soot plus the absorbing part of the smoke; scattering: the rest of the smoke.
        let sigma_a = vol.fire.y * flame + sigma_ext_s * (1.0 - vol.fire.w);
        let sigma_sc = sigma_ext_s * vol.fire.w;
        let sigma_t = sigma_a + sigma_sc + 1e-6;
        let emit = sigma_a * blackbody(lut, grid_sampler, temp) * vol.fire.x;
        let scatter = sigma_sc * ambient;
        let a = exp(-sigma_t * ds);
        // Exact integral over the step of a constant source: (1 − e^{−σΔs}) / σ.
        radiance += trans * (emit + scatter) * ((1.0 - a) / sigma_t);
        trans *= a;
        t += ds;
    }
    return vec4<f32>(radiance, trans);
}
