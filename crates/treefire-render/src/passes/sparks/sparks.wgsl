// Sparks ([P17] §7.0.1): camera-facing point sprites, additive, colour by the
// spark's cooling temperature through the blackbody LUT.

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

@vertex
fn vs_spark(@builtin(vertex_index) vi: u32, s: SparkIn) -> SparkOut {
    var corners = array<vec2<f32>, 6>(
        vec2<f32>(-1.0, -1.0), vec2<f32>(1.0, -1.0), vec2<f32>(1.0, 1.0),
        vec2<f32>(-1.0, -1.0), vec2<f32>(1.0, 1.0), vec2<f32>(-1.0, 1.0),
    );
    let c = corners[vi];
    let r = s.position_size.w;
    let world = s.position_size.xyz + (globals.right.xyz * c.x + globals.up.xyz * c.y) * r;
    var o: SparkOut;
    o.clip = globals.view_proj * vec4<f32>(world, 1.0);
    o.uv = c;
    o.heat = s.heat;
    return o;
}

@fragment
fn fs_spark(in: SparkOut) -> @location(0) vec4<f32> {
    let d2 = dot(in.uv, in.uv);
    if (d2 > 1.0) {
        discard;
    }
    let falloff = exp(-d2 * 5.0);
    let c = blackbody(lut, lut_sampler, in.heat.x) * in.heat.y * falloff;
    return vec4<f32>(c, 0.0);
}
