// Leaves ([P17] §7.0.3: "leaves as points rendered as textured quad surfaces"):
// one quad per leaf in the blade's plane, green → brown as it dries, black as its
// mass burns away, shrinking with its area; flaming leaves glow.

@group(1) @binding(0) var lut: texture_2d<f32>;
@group(1) @binding(1) var lut_sampler: sampler;

struct LeafIn {
    // xyz: centre (m); w: half size (m), already shrunk with the burnt area.
    @location(0) position_size: vec4<f32>,
    // xyz: blade normal; w: per-leaf random in [0, 1).
    @location(1) normal_seed: vec4<f32>,
    // x: dryness (0 fresh … 1 dry), y: burnt fraction, z: flaming fraction, w: temperature (°C).
    @location(2) state: vec4<f32>,
};

struct LeafOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) uv: vec2<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) state: vec4<f32>,
    @location(3) seed: f32,
};

@vertex
fn vs_leaf(@builtin(vertex_index) vi: u32, leaf: LeafIn) -> LeafOut {
    var corners = array<vec2<f32>, 6>(
        vec2<f32>(-1.0, -1.0), vec2<f32>(1.0, -1.0), vec2<f32>(1.0, 1.0),
        vec2<f32>(-1.0, -1.0), vec2<f32>(1.0, 1.0), vec2<f32>(-1.0, 1.0),
    );
    let c = corners[vi];
    let n = normalize(leaf.normal_seed.xyz + vec3<f32>(0.0, 1e-4, 0.0));
    var helper = vec3<f32>(0.0, 1.0, 0.0);
    if (abs(n.y) > 0.9) {
        helper = vec3<f32>(1.0, 0.0, 0.0);
    }
    // Rotate the blade in its plane by the leaf's random so that quads do not align.
    let a = leaf.normal_seed.w * 6.2831853;
    let t0 = normalize(cross(helper, n));
    let b0 = cross(n, t0);
    let t = t0 * cos(a) + b0 * sin(a);
    let b = cross(n, t);
    let h = leaf.position_size.w;
    // Elongated blade: length 1.6 × width.
    let world = leaf.position_size.xyz + t * c.x * h * 1.6 + b * c.y * h;
    var o: LeafOut;
    o.clip = globals.view_proj * vec4<f32>(world, 1.0);
    o.uv = c;
    o.normal = n;
    o.state = leaf.state;
    o.seed = leaf.normal_seed.w;
    return o;
}

@fragment
fn fs_leaf(in: LeafOut) -> @location(0) vec4<f32> {
    // Lens-shaped blade: |y| < 1 − x².
    if (abs(in.uv.y) > 1.0 - in.uv.x * in.uv.x) {
        discard;
    }
    let dry = clamp(in.state.x, 0.0, 1.0);
    let burnt = clamp(in.state.y, 0.0, 1.0);
    let flame = clamp(in.state.z, 0.0, 1.0);
    let green = mix(vec3<f32>(0.10, 0.20, 0.04), vec3<f32>(0.16, 0.28, 0.07), in.seed);
    let brown = vec3<f32>(0.30, 0.17, 0.06);
    let black = vec3<f32>(0.02, 0.018, 0.015);
    var albedo = mix(green, brown, smoothstep(0.2, 1.0, dry));
    albedo = mix(albedo, black, smoothstep(0.0, 0.5, burnt));
    let n = in.normal;
    let sun = globals.sun.w * abs(dot(n, globals.sun.xyz));
    let sky = globals.right.w * 0.8;
    var color = albedo * (sun + sky);
    // A flaming leaf is wrapped in its own gas flame (≈1000 °C, hotter than the blade):
    // it radiates as that flame, weighted by the flaming fraction (Kirchhoff, as the volume).
    color += blackbody(lut, lut_sampler, max(in.state.w, 1000.0)) * flame;
    return vec4<f32>(color, 1.0);
}
