//! The \[P17\] figure scenes of `scenes/` (see `scenes/README.md`): each runs
//! at reduced size and duration (overrides by key path, as `treefire sweep
//! --set`) and checks the paper's observation on the metrics. The full-size
//! scenes run with `treefire run scenes/figNN.toml`.
//!
//! Flame visible = heat release of the wood and leaves themselves ≥ 5 W
//! (`metrics::DEFAULT_FLAME_THRESHOLD_W`), per tree where the check is per tree.

use std::path::PathBuf;

use treefire::fluid::Emitter;
use treefire::metrics::DEFAULT_FLAME_THRESHOLD_W as FLAME_W;
use treefire::scene::Scene;
use treefire::scene_override::{load_with_overrides, Override};
use treefire::world::World;

fn scene(name: &str, over: &[(&str, &str)]) -> Scene {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenes").join(format!("{name}.toml"));
    let o: Vec<Override> = over.iter().map(|(k, v)| Override::new(k, v).unwrap()).collect();
    load_with_overrides(&path, &o).unwrap_or_else(|e| panic!("{e}"))
}

/// Samples every `every` frames: time, per-tree heat release (W) and mass (kg), burning fraction.
#[derive(Default, Debug)]
struct Trace {
    t: Vec<f64>,
    tree_hrr: Vec<Vec<f64>>,
    tree_mass: Vec<Vec<f64>>,
    burning: Vec<f64>,
    /// Height of the highest burning (k > 0) bark element of tree 0, m (0 if none).
    burn_top: Vec<f64>,
    /// Hottest bark element, °C.
    t_max: Vec<f64>,
}

impl Trace {
    fn hrr(&self) -> Vec<f64> {
        self.tree_hrr.iter().map(|h| h.iter().sum()).collect()
    }
    fn mass(&self) -> Vec<f64> {
        self.tree_mass.iter().map(|m| m.iter().sum()).collect()
    }
    /// First sample time at which tree `i` shows a flame.
    fn ignition(&self, i: usize) -> Option<f64> {
        self.tree_hrr.iter().position(|h| h[i] >= FLAME_W).map(|k| self.t[k])
    }
    /// Mean total heat release over [t0, t1), W.
    fn mean_hrr(&self, t0: f64, t1: f64) -> f64 {
        let h = self.hrr();
        let v: Vec<f64> = (0..self.t.len()).filter(|&k| self.t[k] >= t0 && self.t[k] < t1).map(|k| h[k]).collect();
        v.iter().sum::<f64>() / v.len().max(1) as f64
    }
}

fn tree_mass(w: &World, i: usize) -> f64 {
    let t = &w.trees[i];
    t.surface.m.iter().map(|&m| m as f64).sum::<f64>() + t.leaves.m.iter().map(|&m| m as f64).sum::<f64>()
}

fn run(s: &Scene, every: u64) -> Trace {
    let mut w = World::from_scene(s).unwrap().world;
    let frames = (s.simulation.duration / s.simulation.dt).round() as u64;
    let mut tr = Trace::default();
    for f in 1..=frames {
        w.step(s.simulation.dt);
        if f % every == 0 {
            tr.t.push(w.time);
            tr.tree_hrr.push(w.trees.iter().map(|t| t.heat_release_rate()).collect());
            tr.tree_mass.push((0..w.trees.len()).map(|i| tree_mass(&w, i)).collect());
            let row = w.metrics();
            tr.burning.push(row.burning_fraction);
            tr.t_max.push(row.max_surface_temp_c);
            let t0 = &w.trees[0];
            let top = (0..t0.surface.len()).filter(|&i| t0.surface.k[i] > 0.0).map(|i| t0.element_centres[i].y);
            tr.burn_top.push(top.fold(0.0f32, f32::max) as f64);
        }
    }
    tr
}

fn show(name: &str, tr: &Trace) {
    let h = tr.hrr();
    let line: Vec<String> =
        (0..tr.t.len()).step_by(3).map(|k| format!("{:.1}s:{:.0}W/{:.3}", tr.t[k], h[k], tr.burning[k])).collect();
    eprintln!("{name}: {}", line.join(" "));
}

#[test]
fn fig01_tree_burnt_from_the_base() {
    let s = scene(
        "fig01",
        &[("fire.velocity_resolution", "16"), ("tree[0].particles", "600"), ("simulation.duration", "12")],
    );
    let tr = run(&s, 10);
    show("fig01", &tr);
    let m = tr.mass();
    let ign = tr.ignition(0).expect("the tree ignites");
    eprintln!(
        "fig01: ignition {ign:.1} s, mass {:.4} -> {:.4} kg, burning fraction max {:.3}",
        m[0],
        m[m.len() - 1],
        tr.burning.iter().cloned().fold(0.0, f64::max)
    );
    assert!(ign < 8.0, "ignites within the ground fire's first seconds: {ign}");
    assert!(m[m.len() - 1] < m[0], "mass is lost");
    let k0 = tr.t.iter().position(|&t| t >= ign).unwrap();
    let (top0, top1) = (tr.burn_top[k0], tr.burn_top[tr.t.len() - 1]);
    eprintln!("fig01: highest burning bark at ignition {top0:.2} m, at the end {top1:.2} m");
    assert!(top1 > top0 + 1.0, "the fire climbs from the base into the crown: {top0} -> {top1} m");
}

#[test]
fn fig08_moist_sparse_tree_does_not_catch_fire() {
    let s = scene(
        "fig08",
        &[
            ("fire.velocity_resolution", "16"),
            ("tree[0].particles", "500"),
            ("tree[0].leaves", "250"),
            ("simulation.duration", "26"),
        ],
    );
    let tr = run(&s, 10);
    show("fig08", &tr);
    let h = tr.hrr();
    let m = tr.mass();
    let last_fire = 19.0;
    let after: f64 = (0..tr.t.len()).filter(|&k| tr.t[k] > last_fire + 2.0).map(|k| h[k]).fold(0.0, f64::max);
    let lost = 1.0 - m[m.len() - 1] / tree_mass0(&s);
    eprintln!(
        "fig08: max heat release {:.1} W, after the fires {after:.2} W, mass lost {:.4} %",
        h.iter().cloned().fold(0.0, f64::max),
        lost * 100.0
    );
    let hottest = tr.t_max.iter().cloned().fold(0.0, f64::max);
    eprintln!("fig08: hottest bark {hottest:.0} °C");
    assert!(hottest > 60.0, "the fires reach the tree: hottest bark {hottest} °C");
    assert!(after < FLAME_W, "no flame survives the third fire: {after} W");
    assert!(lost < 0.005, "the tree does not burn: {:.3} % of its mass lost", lost * 100.0);
}

fn tree_mass0(s: &Scene) -> f64 {
    let w = World::from_scene(s).unwrap().world;
    (0..w.trees.len()).map(|i| tree_mass(&w, i)).sum()
}

#[test]
fn fig10_fir_lit_at_the_bottom_burns_faster_than_at_the_top() {
    let over = [("fire.velocity_resolution", "16"), ("tree[0].particles", "400"), ("simulation.duration", "14")];
    let (top, bottom) = (run(&scene("fig10_top", &over), 10), run(&scene("fig10_bottom", &over), 10));
    show("fig10_top", &top);
    show("fig10_bottom", &bottom);
    let m0 = tree_mass0(&scene("fig10_top", &over));
    let lost = |tr: &Trace| m0 - tr.mass()[tr.t.len() - 1];
    let burning_max = |tr: &Trace| tr.burning.iter().cloned().fold(0.0, f64::max);
    eprintln!(
        "fig10: mass lost top {:.4} kg, bottom {:.4} kg; max burning fraction top {:.3}, bottom {:.3}",
        lost(&top),
        lost(&bottom),
        burning_max(&top),
        burning_max(&bottom)
    );
    assert!(lost(&bottom) > 1.5 * lost(&top), "lit at the bottom loses more mass");
    assert!(burning_max(&bottom) > 1.5 * burning_max(&top), "lit at the bottom is covered by fire faster");
}

#[test]
fn fig11_bush_ignites_the_tree_through_the_air() {
    let over = [
        ("fire.velocity_resolution", "16"),
        ("tree[0].particles", "400"),
        ("tree[1].particles", "400"),
        ("simulation.duration", "30"),
    ];
    let s = scene("fig11_bush", &over);
    // No emitter reaches the fir.
    let w = World::from_scene(&s).unwrap().world;
    for e in &s.emitters {
        let Emitter::Fire(f) = e else { continue };
        let d = w.trees[1].element_centres.iter().map(|c| c.distance(f.position)).fold(f32::INFINITY, f32::min);
        eprintln!("fig11_bush: nearest fir bark to the fire emitter {d:.2} m (emitter radius {:.2} m)", f.radius);
        assert!(d > f.radius + 0.05, "the emitter touches the fir: {d} m");
    }
    let tr = run(&s, 10);
    show("fig11_bush", &tr);
    let (bush, fir) = (tr.ignition(0), tr.ignition(1));
    let m = tr.mass();
    eprintln!(
        "fig11_bush: bush ignites {bush:?} s, fir ignites {fir:?} s; fir mass {:.4} -> {:.4} kg",
        tr.tree_mass[0][1],
        tr.tree_mass[m.len() - 1][1]
    );
    let (bush, fir) = (bush.expect("the bush ignites"), fir.expect("the fir ignites"));
    let peak = tr.tree_hrr.iter().map(|h| h[0]).fold(0.0, f64::max);
    let at_fir = tr.tree_hrr[tr.t.iter().position(|&t| t >= fir).unwrap()][0];
    eprintln!("fig11_bush: bush peak {:.0} kW, {:.0} kW when the fir ignites", peak / 1e3, at_fir / 1e3);
    assert!(fir > bush + 5.0, "the fir catches fire only after the bush has burnt a while: {bush} s, {fir} s");
    assert!(peak > 200e3, "the bush burns like a shrub (several hundred kW): {peak} W");
    assert!(at_fir > 100e3, "the bush is burning hard when the fir ignites: {at_fir} W");
    // Control: the same scene with a soaking-wet bush that cannot burn.
    let mut wet = over.to_vec();
    wet.push(("tree[0].combustion.moisture", "1.0"));
    let control = run(&scene("fig11_bush", &wet), 10);
    eprintln!(
        "fig11_bush: with a wet bush, bush ignites {:?} s, fir ignites {:?} s",
        control.ignition(0),
        control.ignition(1)
    );
    assert!(control.ignition(0).is_none(), "the wet bush must not burn");
    assert!(
        control.ignition(1).is_none_or(|t| t > fir + 2.0),
        "the burning bush, not the burner alone, lights the fir"
    );
}

#[test]
fn fig11_gust_extinguishes_the_burning_tree() {
    let over = [("fire.velocity_resolution", "16"), ("tree[0].particles", "400")];
    let gust = run(&scene("fig11_gust", &over), 10);
    let mut calm_over = over.to_vec();
    // The same run without the gust: the wind emitter starts after the end.
    // (speed = 0 would hold the air still inside its box instead.)
    calm_over.push(("emitter[1].end", "101"));
    calm_over.push(("emitter[1].start", "100"));
    let calm = run(&scene("fig11_gust", &calm_over), 10);
    show("fig11_gust", &gust);
    show("fig11_calm", &calm);
    let before = gust.mean_hrr(8.0, 10.0);
    // The gust blows from 10 s to 24 s; the tree is judged 2–8 s after it.
    let (g, c) = (gust.mean_hrr(26.0, 32.0), calm.mean_hrr(26.0, 32.0));
    let during = gust.mean_hrr(12.0, 24.0);
    let last = gust.hrr()[gust.t.len() - 1];
    eprintln!(
        "fig11_gust: heat release before the gust {before:.0} W, during it {during:.0} W; after it (26–32 s) \
         {g:.0} W with the gust, {c:.0} W without; at 32 s {last:.0} W"
    );
    assert!(before > 10.0 * FLAME_W, "the tree burns before the gust");
    assert!(c > 0.5 * before, "without the gust the tree keeps burning");
    assert!(g < 0.5 * c, "the gust cuts the fire");
    assert!(g < 0.02 * before && last < 0.02 * before, "the tree is out after the gust: {g} W, {last} W");
    let burning = gust.burning[gust.t.len() - 1];
    assert!(burning < 0.01, "nothing still burns after the gust: burning fraction {burning}");
}

#[test]
fn fig12_skewed_stick_burns_slower_than_vertical() {
    let over = [("simulation.duration", "60")];
    let (v, k) = (run(&scene("fig12_vertical", &over), 10), run(&scene("fig12_skewed", &over), 10));
    let m0 = tree_mass0(&scene("fig12_vertical", &over));
    let half = |tr: &Trace| tr.mass().iter().position(|&m| m < 0.5 * m0).map(|i| tr.t[i]);
    let left = |tr: &Trace| tr.mass()[tr.t.len() - 1] / m0;
    eprintln!(
        "fig12: half the wood gone at vertical {:?} s, skewed {:?} s; left at 60 s: vertical {:.3}, skewed {:.3}",
        half(&v),
        half(&k),
        left(&v),
        left(&k)
    );
    assert!(left(&v) < left(&k), "the vertical stick burns faster");
}

#[test]
fn fig14_fire_spreads_from_tree_to_tree() {
    let mut over = vec![("fire.velocity_resolution", "16"), ("simulation.duration", "12")];
    let keys: Vec<String> = (0..5).map(|i| format!("tree[{i}].particles")).collect();
    for k in &keys {
        over.push((k, "300"));
    }
    let tr = run(&scene("fig14", &over), 10);
    show("fig14", &tr);
    let ign: Vec<Option<f64>> = (0..5).map(|i| tr.ignition(i)).collect();
    eprintln!("fig14: ignition times {ign:?}");
    let lit: Vec<f64> = ign.iter().map_while(|t| *t).collect();
    assert!(lit.len() >= 3, "the fire reaches at least the third tree: {ign:?}");
    assert!(lit.windows(2).all(|w| w[1] > w[0]), "the trees ignite in sequence: {ign:?}");
}
