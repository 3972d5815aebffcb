// HDR scene + glow → exposure → filmic tonemap (ACES fit, Narkowicz 2015) →
// display encoding (sRGB curve unless the target format applies it).

struct CompositeParams {
    // x: exposure; y: glow strength; z: 1 = encode sRGB in the shader; w: unused.
    p: vec4<f32>,
};

@group(1) @binding(0) var hdr: texture_2d<f32>;
@group(1) @binding(1) var glow: texture_2d<f32>;
@group(1) @binding(2) var lin: sampler;
@group(1) @binding(3) var<uniform> params: CompositeParams;

fn aces(x: vec3<f32>) -> vec3<f32> {
    let a = 2.51;
    let b = 0.03;
    let c = 2.43;
    let d = 0.59;
    let e = 0.14;
    return clamp((x * (a * x + b)) / (x * (c * x + d) + e), vec3<f32>(0.0), vec3<f32>(1.0));
}

fn srgb_encode(c: vec3<f32>) -> vec3<f32> {
    let lo = c * 12.92;
    let hi = 1.055 * pow(c, vec3<f32>(1.0 / 2.4)) - 0.055;
    return select(hi, lo, c <= vec3<f32>(0.0031308));
}

@fragment
fn fs_composite(in: FullscreenOut) -> @location(0) vec4<f32> {
    let scene = textureLoad(hdr, vec2<i32>(in.clip.xy), 0).rgb;
    let g = textureSampleLevel(glow, lin, in.uv, 0.0).rgb;
    var c = aces((scene + g * params.p.y) * params.p.x);
    if (params.p.z > 0.5) {
        c = srgb_encode(c);
    }
    return vec4<f32>(c, 1.0);
}
