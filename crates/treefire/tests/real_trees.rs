//! Real and scan-like trees end to end: they stand at rest, burn without a
//! blow-up, and `tree info`'s mass is the run's initial mass.
//!
//! Real trees come from `../shared/data/trees/` beside the repository (see its
//! README: a TreeQSM coffee tree and a digitised walnut branch in MTG); the
//! tests that need them print a message and pass when the folder is absent.
//! The scan-like trees are TreeQSM cylinder tables written here: thousands of
//! 1–5 cm cylinders, children that start on their parent's surface, radii
//! clamped at 2.5 mm (TreeQSM's twig floor), zero-length and micrometre
//! cylinders, and site coordinates 250 m above the origin.
//!
//! Each case prints one line of results (`cargo test --test real_trees -- --nocapture`);
//! docs/validation.md records them.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use treefire::scene::Scene;
use treefire::tree::{LoadOptions, Units};
use treefire::world::World;

/// `../shared/data/trees` beside the repository, if present.
fn shared_trees() -> Option<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data/trees");
    if dir.is_dir() {
        Some(dir)
    } else {
        eprintln!("skipped: {} is absent (the shared real-tree files)", dir.display());
        None
    }
}

/// A small deterministic generator (SplitMix64).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.next()
    }
}

type V = [f64; 3];
fn add(a: V, b: V) -> V {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
fn scale(a: V, s: f64) -> V {
    [a[0] * s, a[1] * s, a[2] * s]
}
fn cross(a: V, b: V) -> V {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}
fn unit(a: V) -> V {
    let l = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
    scale(a, 1.0 / l)
}
/// A unit vector at `angle` from `d`, turned by `azimuth` about it.
fn tilt(d: V, angle: f64, azimuth: f64) -> V {
    let helper = if d[2].abs() < 0.9 { [0.0, 0.0, 1.0] } else { [1.0, 0.0, 0.0] };
    let u = unit(cross(d, helper));
    let w = cross(d, u);
    let side = add(scale(u, azimuth.cos()), scale(w, azimuth.sin()));
    unit(add(scale(d, angle.cos()), scale(side, angle.sin())))
}

/// How a scan-like tree is drawn.
struct ScanSpec {
    seed: u64,
    height: f64,
    base_radius: f64,
    /// Cylinder lengths of the trunk, m (branches: 1–5 cm).
    trunk_step: (f64, f64),
    max_order: u32,
    /// Every this many cylinders, a zero-length one and a 5 µm one (0 = none).
    degenerate_every: usize,
    /// Added to every coordinate (site coordinates), m.
    offset: V,
}

/// Writes `spec` as a TreeQSM `cyl_data` table (Z up); returns the text and the row count.
fn scan_like(spec: &ScanSpec) -> (String, usize) {
    let mut rng = Rng(spec.seed);
    let mut rows: Vec<String> = Vec::new();
    // (start, dir, length, base radius, order, parent row (1-based, 0 none))
    let mut queue = vec![([0.0, 0.0, 0.0], [0.0, 0.0, 1.0], spec.height, spec.base_radius, 0u32, 0usize)];
    let mut branch = 0;
    while let Some((start, dir0, length, r0, order, parent)) = queue.pop() {
        branch += 1;
        let (mut p, mut d, mut s, mut prev) = (start, dir0, 0.0, parent);
        let mut k = 0usize;
        while s < length && rows.len() < 20_000 {
            let step = if order == 0 { rng.range(spec.trunk_step.0, spec.trunk_step.1) } else { rng.range(0.01, 0.05) };
            let step = step.min(length - s).max(1e-3);
            // Linear taper to TreeQSM's 2.5 mm floor (clamped radii).
            let r = (r0 * (1.0 - 0.9 * s / length)).max(0.0025);
            let row = |r: f64, l: f64, p: V, d: V, parent: usize, k: usize| {
                let q = add(p, spec.offset);
                format!(
                    "{r:.6}\t{l:.6}\t{:.6}\t{:.6}\t{:.6}\t{:.6}\t{:.6}\t{:.6}\t{parent}\t0\t{branch}\t{order}\t{k}\t0\t{r:.6}",
                    q[0], q[1], q[2], d[0], d[1], d[2]
                )
            };
            rows.push(row(r, step, p, d, prev, k));
            prev = rows.len();
            k += 1;
            if spec.degenerate_every > 0 && rows.len().is_multiple_of(spec.degenerate_every) {
                let end = add(p, scale(d, step));
                rows.push(row(r, 0.0, end, d, prev, k));
                prev = rows.len();
                rows.push(row(r, 5e-6, end, d, prev, k + 1));
                prev = rows.len();
                p = add(end, scale(d, 5e-6));
                k += 2;
            } else {
                p = add(p, scale(d, step));
            }
            s += step;
            // Children: start on the parent's surface, 40–70° off its axis.
            let every = if order == 0 { 0.25 } else { 0.12 };
            if order < spec.max_order && s > 0.15 * length && rng.next() < step / every {
                let az = rng.range(0.0, std::f64::consts::TAU);
                let cd = tilt(d, rng.range(40f64, 70.0).to_radians(), az);
                let out = unit(add(cd, scale(d, -cd[0] * d[0] - cd[1] * d[1] - cd[2] * d[2])));
                let surface = add(add(p, scale(d, -0.5 * step)), scale(out, r));
                let cl = (length - s) * rng.range(0.35, 0.6) + 0.1;
                queue.push((surface, cd, cl, (r * rng.range(0.4, 0.7)).max(0.0025), order + 1, prev));
            }
            // Kinks between neighbouring cylinders, and a little gravitropism.
            d = tilt(d, rng.range(0.0, 6f64).to_radians(), rng.range(0.0, std::f64::consts::TAU));
            if order > 0 {
                d = unit(add(d, [0.0, 0.0, 0.03]));
            }
        }
    }
    let n = rows.len();
    (rows.join("\n") + "\n", n)
}

/// One case: a tree file and how to read it.
struct Case {
    name: String,
    file: PathBuf,
    units: Option<&'static str>,
}

fn scene_text(case: &Case, emitter: Option<(f32, f32)>, duration: f32, resolution: u32) -> String {
    let mut s = format!(
        "[simulation]\nduration = {duration}\n[fire]\nvelocity_resolution = {resolution}\n[[tree]]\nfile = {:?}\n",
        case.file.display().to_string()
    );
    if let Some(u) = case.units {
        writeln!(s, "units = {u:?}").unwrap();
    }
    if let Some((radius, end)) = emitter {
        write!(
            s,
            "[[emitter]]\ntype = \"fire\"\nposition = [0.0, 0.3, 0.0]\nradius = {radius}\ntemperature = 1100.0\n\
             speed = 2.0\nstart = 0.0\nend = {end}\n"
        )
        .unwrap();
    }
    s
}

fn world(case: &Case, emitter: Option<(f32, f32)>, duration: f32, resolution: u32) -> (Scene, World) {
    let text = scene_text(case, emitter, duration, resolution);
    let scene = Scene::parse(&text, Path::new("real_trees.toml")).expect("scene parses");
    let w = World::from_scene(&scene).unwrap_or_else(|e| panic!("{}: {e}", case.name)).world;
    (scene, w)
}

/// 60 s at rest, no fire: (broken joints, largest displacement of any particle
/// from rest over the run in m, height m).
fn stand(case: &Case) -> (usize, f32, f32) {
    let (scene, mut w) = world(case, None, 60.0, 16);
    let frames = (scene.simulation.duration / scene.simulation.dt).round() as usize;
    let mut max_disp = 0.0f32;
    for _ in 0..frames {
        w.step(scene.simulation.dt);
        w.check_state().unwrap_or_else(|b| panic!("{}: {b}", case.name));
        let r = &w.trees[0].rods;
        let d = r.x.iter().zip(&r.rest_x).map(|(x, x0)| x.distance(*x0)).fold(0.0f32, f32::max);
        max_disp = max_disp.max(d);
    }
    // Unburnt wood at ambient temperature has no char and no pyrolysis depth: exactly 0.
    let m = w.metrics();
    assert_eq!(m.charred_fraction, 0.0, "{}: charred fraction {}", case.name, m.charred_fraction);
    assert_eq!(m.mean_pyrolysis_depth_m, 0.0, "{}: pyrolysis depth {}", case.name, m.mean_pyrolysis_depth_m);
    assert_eq!(m.mean_char_thickness_m, 0.0, "{}: char {}", case.name, m.mean_char_thickness_m);
    (w.trees[0].rods.broken.len(), max_disp, w.trees[0].model.graph.height())
}

/// Lit at the base for 10 s, 40 s in all: (ignition time s, burning fraction at
/// 30 s, final mass fraction, broken joints).
fn burn(case: &Case) -> (Option<f64>, f64, f64, usize) {
    let (scene, mut w) = world(case, Some((0.35, 10.0)), 40.0, 32);
    let dt = scene.simulation.dt;
    let frames = (scene.simulation.duration / dt).round() as u64;
    let every = (0.5 / dt).round() as u64;
    let mut rows = vec![w.metrics()];
    for f in 1..=frames {
        w.step(dt);
        let full = f.is_multiple_of(every) || f == frames;
        let health = if full { w.check_state_full() } else { w.check_state() };
        health.unwrap_or_else(|b| panic!("{}: {b}", case.name));
        if full {
            let row = w.metrics();
            let csv = row.to_csv();
            assert!(!csv.contains("NaN") && !csv.contains("inf"), "{}: non-finite metrics {csv}", case.name);
            rows.push(row);
        }
    }
    let s =
        treefire::metrics::summarize(&rows, treefire::metrics::DEFAULT_FLAME_THRESHOLD_W, w.initial_mass(), w.counts());
    let at30 = rows.iter().min_by(|a, b| (a.time_s - 30.0).abs().total_cmp(&(b.time_s - 30.0).abs())).unwrap();
    (s.ignition_time_s, at30.burning_fraction, s.final_mass_fraction, w.trees[0].rods.broken.len())
}

fn check_case(case: &Case) {
    // `tree info`'s mass is the run's initial wood mass.
    let units = case.units.map(|u| Units::parse(u).unwrap()).unwrap_or_default();
    let loaded = treefire::tree::load_with(&case.file, &LoadOptions { format: None, units }).unwrap();
    let p = treefire::params::Params::default();
    // Placed as `treefire tree info` places it (a scene's defaults: root at the origin).
    let graph = treefire::world_builder::place(&loaded.graph, &treefire::scene::TreeSpec::default());
    let model = treefire::model::TreeModel::build(graph, &p.mesh, p.combustion.rho).unwrap();
    let info_mass = model.stats(loaded.warnings).wood_mass_kg;
    let (_, w) = world(case, None, 1.0, 16);
    let run_mass = w.metrics().wood_mass_kg;
    // The same Σ M0; only the order of the f64 sums differs (the metrics sum in parallel).
    assert!((info_mass / run_mass - 1.0).abs() < 1e-12, "{}: tree info {info_mass} kg vs run {run_mass} kg", case.name);
    let rod_mass: f64 = w.trees[0].rods.mass.iter().map(|&m| m as f64).sum();
    assert!((rod_mass / run_mass - 1.0).abs() < 1e-4, "{}: rods carry {rod_mass} kg of {run_mass}", case.name);

    let (broken, disp, height) = stand(case);
    let (ign, burning30, final_frac, broken_burn) = burn(case);
    eprintln!(
        "{}: mass {info_mass:.3} kg, height {height:.2} m; at rest 60 s: {broken} broken, max displacement {:.3} mm \
         ({:.4} % of height); lit 10 s: ignition {}, burning fraction at 30 s {burning30:.3}, final mass fraction \
         {final_frac:.4}, {broken_burn} broken",
        case.name,
        disp * 1e3,
        100.0 * disp / height,
        ign.map_or("never".into(), |t| format!("{t:.2} s"))
    );
    assert_eq!(broken, 0, "{}: {broken} joints broke at rest", case.name);
    assert!(disp < 0.01 * height, "{}: moved {disp} m at rest ({height} m tall)", case.name);
    assert!(ign.is_some(), "{}: never ignited under a 10 s base fire", case.name);
    assert!(final_frac < 1.0 && final_frac > 0.0, "{}: final mass fraction {final_frac}", case.name);
}

#[test]
fn shared_real_trees_stand_and_burn() {
    let Some(dir) = shared_trees() else { return };
    for (file, units) in [("cyl_data_coffeetree.txt", None), ("walnut_branch_boutdenoylum2.mtg", Some("cm,mm"))] {
        check_case(&Case { name: file.into(), file: dir.join(file), units });
    }
}

fn scan_specs() -> [ScanSpec; 3] {
    [
        ScanSpec {
            seed: 1,
            height: 4.0,
            base_radius: 0.05,
            trunk_step: (0.01, 0.05),
            max_order: 3,
            degenerate_every: 0,
            offset: [0.0; 3],
        },
        ScanSpec {
            seed: 2,
            height: 7.0,
            base_radius: 0.09,
            trunk_step: (0.01, 0.05),
            max_order: 3,
            degenerate_every: 37,
            offset: [512.3, -233.9, 251.7],
        },
        ScanSpec {
            seed: 3,
            height: 18.0,
            base_radius: 0.3,
            trunk_step: (0.05, 0.3),
            max_order: 2,
            degenerate_every: 101,
            offset: [0.0, 0.0, 254.0],
        },
    ]
}

/// `TREEFIRE_KEEP_SCAN_TREES=DIR cargo test --test real_trees -- --ignored` writes
/// the scan-like trees to DIR for a closer look (`treefire tree info`, a scene).
#[test]
#[ignore]
fn write_scan_like_trees() {
    let Some(dir) = std::env::var_os("TREEFIRE_KEEP_SCAN_TREES").map(PathBuf::from) else { return };
    for (i, spec) in scan_specs().iter().enumerate() {
        std::fs::write(dir.join(format!("cyl_data_scan{i}.txt")), scan_like(spec).0).unwrap();
    }
}

#[test]
fn scan_like_trees_stand_and_burn() {
    let dir = tempfile::tempdir().unwrap();
    for (i, spec) in scan_specs().iter().enumerate() {
        let (text, n) = scan_like(spec);
        assert!(n >= 1000, "scan-like tree {i} has only {n} cylinders");
        let file = dir.path().join(format!("cyl_data_scan{i}.txt"));
        std::fs::write(&file, text).unwrap();
        check_case(&Case { name: format!("scan-like {i} ({n} cylinders, {} m)", spec.height), file, units: None });
    }
}

#[test]
fn walnut_units_from_drf_and_override() {
    let Some(dir) = shared_trees() else { return };
    let src = dir.join("walnut_branch_boutdenoylum2.mtg");
    let tmp = tempfile::tempdir().unwrap();
    let mtg = tmp.path().join("walnut.mtg");
    std::fs::copy(&src, &mtg).unwrap();
    // Without any unit information: centimetres for both, and the trunk is implausible.
    let plain = treefire::tree::load(&mtg).unwrap();
    assert!(plain.warnings.iter().any(|w| w.contains("implausible size")), "{:?}", plain.warnings);
    let thick = 2.0 * plain.graph.node(0).radius;
    // A dressing file beside it (OpenAlea's convention: DiameterUnit = 10).
    std::fs::write(tmp.path().join("walnut.drf"), "# dressing data\nLengthUnit = 1\nDiameterUnit = 10\n").unwrap();
    let drf = treefire::tree::load(&mtg).unwrap();
    assert!(drf.warnings.iter().any(|w| w.contains("DiameterUnit = 10")), "{:?}", drf.warnings);
    assert!(!drf.warnings.iter().any(|w| w.contains("implausible")), "{:?}", drf.warnings);
    let thin = 2.0 * drf.graph.node(0).radius;
    assert!((thick / thin - 10.0).abs() < 1e-3, "drf diameters {thin} vs {thick}");
    // The same numbers from an explicit override, which wins over the .drf.
    let units = Units::parse("cm,mm").unwrap();
    let over = treefire::tree::load_with(&mtg, &LoadOptions { format: None, units }).unwrap();
    assert_eq!(over.graph.node(0).radius, drf.graph.node(0).radius);
    let units = Units::parse("cm").unwrap();
    let both_cm = treefire::tree::load_with(&mtg, &LoadOptions { format: None, units }).unwrap();
    assert_eq!(both_cm.graph.node(0).radius, plain.graph.node(0).radius);
    // Header comments in the file.
    let text = std::fs::read_to_string(&src).unwrap();
    let noted = tmp.path().join("noted").with_extension("mtg");
    std::fs::create_dir_all(tmp.path().join("sub")).unwrap();
    let noted = tmp.path().join("sub").join(noted.file_name().unwrap());
    std::fs::write(&noted, format!("# length_units: cm\n# diameter_units: mm\n{text}")).unwrap();
    let h = treefire::tree::load(&noted).unwrap();
    assert_eq!(h.graph.node(0).radius, drf.graph.node(0).radius);
    // A bad DiameterUnit names the .drf and its line.
    std::fs::write(tmp.path().join("walnut.drf"), "LengthUnit = 1\nDiameterUnit = ten\n").unwrap();
    let e = treefire::tree::load(&mtg).unwrap_err().to_string();
    assert!(e.contains("walnut.drf:2:") && e.contains("DiameterUnit"), "{e}");
}

/// A steady 10 m/s wind along +X for 4 s on the rods of a built tree (drag as in
/// `coupling::drag`): (mean and largest downwind shift m, joints broken).
fn sway(case: &Case) -> (f32, f32, usize) {
    let (scene, mut w) = world(case, None, 4.0, 16);
    let tree = &mut w.trees[0];
    let p = tree.rod_params.clone();
    let dt = scene.simulation.dt;
    let gravity = treefire::glam::Vec3::new(0.0, -scene.simulation.gravity, 0.0);
    let mut drag = vec![treefire::glam::Vec3::ZERO; tree.rods.element_count()];
    for _ in 0..(4.0 / dt) as usize {
        treefire::coupling::apply_drag_with(
            &mut tree.rods,
            |_| treefire::glam::Vec3::new(10.0, 0.0, 0.0),
            p.air_density,
            p.drag_coefficient,
            &mut drag,
        );
        tree.rods.step(dt, gravity);
        let mut strain = vec![0.0; tree.rods.element_count()];
        tree.rods.joint_strains(p.strain_unit, &mut strain);
        tree.rods.break_overstrained_from(tree.params.breaking_coefficient, &strain, None);
    }
    let r = &tree.rods;
    let n = r.particle_count() as f32;
    let mean = (0..r.particle_count()).map(|i| r.x[i].x - r.rest_x[i].x).sum::<f32>() / n;
    let max = (0..r.particle_count()).map(|i| r.x[i].x - r.rest_x[i].x).fold(f32::MIN, f32::max);
    (mean, max, r.broken.len())
}

#[test]
fn real_trees_sway_downwind_like_generated_ones() {
    // The generated reference: `rod_tree::wind_bends_a_tree_downwind` (1,000-particle
    // deciduous, 10 m/s: mean shift 5.7 mm, max 11 mm).
    let mut cases = Vec::new();
    if let Some(dir) = shared_trees() {
        cases.push(Case { name: "coffee tree".into(), file: dir.join("cyl_data_coffeetree.txt"), units: None });
        cases.push(Case {
            name: "walnut".into(),
            file: dir.join("walnut_branch_boutdenoylum2.mtg"),
            units: Some("cm,mm"),
        });
    }
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("cyl_data_scan0.txt");
    std::fs::write(&file, scan_like(&scan_specs()[0]).0).unwrap();
    cases.push(Case { name: "scan-like 0".into(), file, units: None });
    for case in &cases {
        let (mean, max, broken) = sway(case);
        eprintln!(
            "{}: 10 m/s wind for 4 s: mean downwind shift {:.2} mm, max {:.2} mm, {broken} broken",
            case.name,
            mean * 1e3,
            max * 1e3
        );
        assert!(mean > 0.0 && max > 1e-3, "{}: does not sway downwind (mean {mean} m, max {max} m)", case.name);
        assert!(max < 1.0, "{}: moved {max} m in a 10 m/s wind", case.name);
        assert_eq!(broken, 0, "{}: a 10 m/s wind broke {broken} joints", case.name);
    }
}
