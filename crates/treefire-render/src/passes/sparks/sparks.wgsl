// Sparks ([P17] §7.0.1): camera-facing point sprites, additive, radiance of the
// spark's cooling temperature through the blackbody LUT. A spark smaller than
// MIN_PX pixels is drawn MIN_PX wide with its radiance scaled by the area ratio,
// so its radiant power on the image stays that of the real particle (a camera's
// blur spreads a sub-pixel source the same way) instead of flickering in and out
// of the pixel grid.

@group(1) @binding(0) var lut: texture_2d<f32>;
@group(1) @binding(1) var lut_sampler: sampler;

struct SparkIn {
    // xyz: position (m); w: radius (m).
    @location(0) position_size: vec4<f32>,
    // x: temperature (°C); y: brightness; zw: unused.
    @location(1) heat: vec4<f32>,
};

struct SparkOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) uv: vec2<f32>,
    @location(1) heat: vec4<f32>,
};

const MIN_PX: f32 = 1.5;

@vertex
fn vs_spark(@builtin(vertex_index) vi: u32, s: SparkIn) -> SparkOut {
    var corners = array<vec2<f32>, 6>(
        vec2<f32>(-1.0, -1.0), vec2<f32>(1.0, -1.0), vec2<f32>(1.0, 1.0),
        vec2<f32>(-1.0, -1.0), vec2<f32>(1.0, 1.0), vec2<f32>(-1.0, 1.0),
    );
    let c = corners[vi];
    let r = s.position_size.w;
    let centre = globals.view_proj * vec4<f32>(s.position_size.xyz, 1.0);
    // Radius in pixels: the projected height of the world radius.
    let edge = globals.view_proj * vec4<f32>(s.position_size.xyz + globals.up.xyz * r, 1.0);
    let r_px = abs(edge.y / edge.w - centre.y / centre.w) * 0.5 * globals.viewport.y;
    let grow = max(MIN_PX / max(r_px, 1e-4), 1.0);
    let world = s.position_size.xyz + (globals.right.xyz * c.x + globals.up.xyz * c.y) * r * grow;
    var o: SparkOut;
    o.clip = globals.view_proj * vec4<f32>(world, 1.0);
    o.uv = c;
    o.heat = vec4<f32>(s.heat.x, s.heat.y / (grow * grow), s.heat.zw);
    return o;
}

@fragment
fn fs_spark(in: SparkOut) -> @location(0) vec4<f32> {
    let d2 = dot(in.uv, in.uv);
    if (d2 > 1.0) {
        discard;
    }
    // Gaussian profile, normalised so its mean over the disc is 1 (∫ e^{-5r²} over the unit disc = π(1 − e^{-5})/5).
    let falloff = exp(-d2 * 5.0) * 5.0 / (1.0 - exp(-5.0));
    let c = blackbody(lut, lut_sampler, in.heat.x) * in.heat.y * falloff;
    return vec4<f32>(c, 0.0);
}
