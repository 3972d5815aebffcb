// Branch mesh ([P17] §7.0.3): bark, darkened in proportion to the char layer,
// and embers radiating as grey bodies at the surface or ember temperature.

@group(1) @binding(0) var lut: texture_2d<f32>;
@group(1) @binding(1) var lut_sampler: sampler;

struct VertexIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    // x: char (0 virgin … 1 fully charred), y: ember temperature (°C, crate::glow), z: surface temperature (°C),
    // w: burnt fraction.
    @location(2) state: vec4<f32>,
};

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) state: vec4<f32>,
};

@vertex
fn vs_mesh(v: VertexIn) -> VertexOut {
    var o: VertexOut;
    o.clip = globals.view_proj * vec4<f32>(v.position, 1.0);
    o.world = v.position;
    o.normal = v.normal;
    o.state = v.state;
    return o;
}

@fragment
fn fs_mesh(in: VertexOut) -> @location(0) vec4<f32> {
    var n = normalize(in.normal);
    let to_eye = normalize(globals.eye.xyz - in.world);
    if (dot(n, to_eye) < 0.0) {
        n = -n;
    }
    let char_amount = clamp(in.state.x, 0.0, 1.0);
    let t_glow = in.state.y;
    let t_s = in.state.z;
    let burnt = clamp(in.state.w, 0.0, 1.0);

    // Bark: brown with vertical furrows (noise stretched along y) and lichen-grey flecks.
    let p = in.world;
    let furrow = value_noise(vec3<f32>(p.x * 60.0, p.y * 6.0, p.z * 60.0));
    let fleck = value_noise(p * 90.0);
    var bark = mix(vec3<f32>(0.13, 0.085, 0.055), vec3<f32>(0.30, 0.21, 0.14), furrow);
    bark = mix(bark, vec3<f32>(0.33, 0.32, 0.28), smoothstep(0.8, 0.95, fleck) * 0.5);
    // Char: near-black with a faint ash-grey sheen where the wood is mostly consumed.
    let charcoal = mix(vec3<f32>(0.025, 0.022, 0.02), vec3<f32>(0.09, 0.085, 0.08), burnt * fleck);
    let albedo = mix(bark, charcoal, char_amount);

    let sun = globals.sun.w * max(dot(n, globals.sun.xyz), 0.0);
    let sky = globals.right.w * (0.6 + 0.4 * n.y);
    var color = albedo * (sun + sky);

    // Embers ([P17] §7.0.3): the surface radiates as a grey body (emissivity 0.9) at the
    // hotter of its temperature and the renderer's ember temperature (which outlasts
    // the flame, crate::glow). The cracks of the char layer are hotter than the
    // ash-covered plates between them (up to 120 °C cooler).
    let cracks = smoothstep(0.35, 0.75, value_noise(p * 40.0) * 0.7 + value_noise(p * 160.0) * 0.3);
    let t_ember = max(t_s, t_glow) - 120.0 * (1.0 - cracks) * char_amount;
    color += 0.9 * blackbody(lut, lut_sampler, t_ember);
    return vec4<f32>(color, 1.0);
}
