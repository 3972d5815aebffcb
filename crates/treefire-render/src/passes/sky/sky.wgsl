// Sky gradient and ground plane (y = 0), from the view ray of each pixel.
// The ground writes its depth so that the mesh, the fire and the sparks meet it.

struct SkyOut {
    @location(0) color: vec4<f32>,
    @builtin(frag_depth) depth: f32,
};

fn sky_color(d: vec3<f32>) -> vec3<f32> {
    // Dusk: pale, warm horizon to a deep blue zenith (the fire reads against it).
    let h = clamp(d.y, 0.0, 1.0);
    let horizon = vec3<f32>(0.30, 0.28, 0.30);
    let zenith = vec3<f32>(0.03, 0.06, 0.15);
    var c = mix(horizon, zenith, pow(h, 0.55));
    let sun = max(dot(d, globals.sun.xyz), 0.0);
    c += vec3<f32>(0.5, 0.35, 0.2) * pow(sun, 64.0) * globals.sun.w;
    return c;
}

@fragment
fn fs_sky(in: FullscreenOut) -> SkyOut {
    let d = view_ray(in.clip.xy);
    let eye = globals.eye.xyz;
    var o: SkyOut;
    o.depth = 1.0;
    o.color = vec4<f32>(sky_color(d), 1.0);
    if (d.y < -1e-4 && eye.y > 0.0) {
        let t = -eye.y / d.y;
        let p = eye + d * t;
        // Soil with leaf litter: two octaves of value noise.
        let n = value_noise(p * 3.0) * 0.6 + value_noise(p * 17.0) * 0.4;
        let albedo = mix(vec3<f32>(0.05, 0.04, 0.03), vec3<f32>(0.13, 0.11, 0.07), n);
        let lit = albedo * (globals.sun.w * max(globals.sun.y, 0.0) + globals.right.w);
        // Fade into the horizon colour with distance (aerial perspective).
        let fog = 1.0 - exp(-t * 0.015);
        o.color = vec4<f32>(mix(lit, sky_color(vec3<f32>(d.x, 0.0, d.z)), fog), 1.0);
        let clip = globals.view_proj * vec4<f32>(p, 1.0);
        o.depth = clamp(clip.z / clip.w, 0.0, 1.0);
    }
    return o;
}
