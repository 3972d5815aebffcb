// Glow around flames ([P17] §7.0.1: "a two pass Gaussian filter to approximate
// light scattering around the flames"): bright pass at half resolution, then a
// horizontal and a vertical Gaussian blur.

struct BloomParams {
    // xy: one texel step along the blur direction (uv); z: sigma (texels); w: bright threshold.
    dir: vec4<f32>,
};

@group(1) @binding(0) var src: texture_2d<f32>;
@group(1) @binding(1) var src_sampler: sampler;
@group(1) @binding(2) var<uniform> bloom: BloomParams;

@fragment
fn fs_bright(in: FullscreenOut) -> @location(0) vec4<f32> {
    let c = textureSampleLevel(src, src_sampler, in.uv, 0.0).rgb;
    let peak = max(max(c.r, c.g), c.b);
    let keep = max(peak - bloom.dir.w, 0.0) / max(peak, 1e-4);
    return vec4<f32>(c * keep, 1.0);
}

const RADIUS: i32 = 12;

@fragment
fn fs_blur(in: FullscreenOut) -> @location(0) vec4<f32> {
    let sigma = max(bloom.dir.z, 0.5);
    var acc = vec3<f32>(0.0);
    var wsum = 0.0;
    for (var i = -RADIUS; i <= RADIUS; i++) {
        let x = f32(i);
        let w = exp(-0.5 * x * x / (sigma * sigma));
        acc += w * textureSampleLevel(src, src_sampler, in.uv + bloom.dir.xy * x, 0.0).rgb;
        wsum += w;
    }
    return vec4<f32>(acc / wsum, 1.0);
}
