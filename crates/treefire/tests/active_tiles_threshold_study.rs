//! Threshold study of the active tiles on the Fig. 1 tree scene (the scene
//! of `treefire bench fire --scene tree`): the sparse solver with several
//! quiet thresholds (ε_T, ε_S) against the dense one (ε = 0) after the same
//! number of world steps. Prints one table row per threshold (docs/benchmarks.md
//! "Active tiles"). Slow (≈ 1 min per run in release): ignored by
//! default, run with
//!
//!     cargo test --release -p treefire --test active_tiles_threshold_study -- --ignored --nocapture
//!
//! `TREEFIRE_STUDY_STEPS` (default 150) sets the number of steps and
//! `TREEFIRE_STUDY_EPS` ("T:S,T:S,…") the thresholds.

use treefire::scene::Scene;
use treefire::world::World;

/// What a run leaves: the fields and the world quantities compared.
struct Outcome {
    temp: Vec<f32>,
    smoke: Vec<f32>,
    /// Heat release rate (W) of the last step and its mean over the run.
    hrr: (f64, f64),
    /// Peak air temperature, °C.
    max_air: f64,
    /// Active scalar tiles: mean over the run, in the last step.
    active: (f64, f64),
    cell_volume: f64,
    /// Non-quiet tiles (8³) of the final fields under the run's thresholds.
    loud: f64,
}

/// Fraction of 8³ tiles of the fields (dims `d`) with some |T| > eps_t or S > eps_s.
fn loud_fraction(t: &[f32], s: &[f32], d: treefire::fluid::Dims, (et, es): (f32, f32)) -> f64 {
    let tile = |n: usize| n.div_ceil(8);
    let (tx, ty, tz) = (tile(d.nx), tile(d.ny), tile(d.nz));
    let mut loud = vec![false; tx * ty * tz];
    for k in 0..d.nz {
        for j in 0..d.ny {
            for i in 0..d.nx {
                let q = d.idx(i, j, k);
                if t[q].abs() > et || s[q].abs() > es {
                    loud[i / 8 + tx * (j / 8 + ty * (k / 8))] = true;
                }
            }
        }
    }
    loud.iter().filter(|&&l| l).count() as f64 / loud.len() as f64
}

fn run(eps: Option<(f32, f32)>, steps: usize) -> Outcome {
    let mut sc =
        Scene::parse(treefire::table1::FIRE_TREE_SCENE, std::path::Path::new("<study tree scene>")).expect("scene");
    sc.fire.sparse = eps.is_some();
    if let Some((t, s)) = eps {
        sc.fire.sparse_temperature = t;
        sc.fire.sparse_smoke = s;
    }
    let mut w: World = World::from_scene(&sc).expect("world").world;
    let (mut hrr_sum, mut active, mut last) = (0.0, 0.0, 0.0);
    let dt = sc.simulation.dt;
    for _ in 0..steps {
        w.step(dt);
        hrr_sum += w.metrics().heat_release_rate_w;
        let (a, n) = w.fluid.active_tiles();
        last = a as f64 / n as f64;
        active += last;
    }
    let h = w.fluid.domain().scalar_dx() as f64;
    Outcome {
        temp: w.fluid.temperature_excess().to_vec(),
        smoke: w.fluid.smoke().to_vec(),
        hrr: (w.metrics().heat_release_rate_w, hrr_sum / steps as f64),
        max_air: w.max_air_temperature(),
        active: (active / steps as f64, last),
        cell_volume: h * h * h,
        loud: loud_fraction(
            w.fluid.temperature_excess(),
            w.fluid.smoke(),
            w.fluid.domain().scalar_dims(),
            eps.unwrap_or((0.0, 0.0)),
        ),
    }
}

fn rel_l2(a: &[f32], b: &[f32]) -> f64 {
    let n = a.iter().map(|&v| (v as f64).powi(2)).sum::<f64>().sqrt();
    let d = a.iter().zip(b).map(|(&x, &y)| ((x - y) as f64).powi(2)).sum::<f64>().sqrt();
    d / n
}

fn sum(a: &[f32]) -> f64 {
    a.iter().map(|&v| v as f64).sum()
}

fn max_abs_diff(a: &[f32], b: &[f32]) -> f32 {
    a.iter().zip(b).fold(0.0f32, |m, (x, y)| m.max((x - y).abs()))
}

#[test]
#[ignore = "slow study (minutes); run explicitly, see the module doc"]
fn threshold_study_on_the_fig1_tree_scene() {
    let steps = std::env::var("TREEFIRE_STUDY_STEPS").ok().and_then(|v| v.parse().ok()).unwrap_or(150);
    let list = std::env::var("TREEFIRE_STUDY_EPS").unwrap_or_else(|_| "0.01:1e-4,0.1:1e-3,1:1e-3,1:1e-2".into());
    let eps: Vec<(f32, f32)> = list
        .split(',')
        .map(|p| {
            let (t, s) = p.split_once(':').expect("T:S");
            (t.trim().parse().expect("eps T"), s.trim().parse().expect("eps S"))
        })
        .collect();
    let dense = run(None, steps);
    let row = |name: &str, o: &Outcome| {
        let v = o.cell_volume;
        let (tmax, smax) =
            (o.temp.iter().fold(0.0f32, |m, &x| m.max(x)), o.smoke.iter().fold(0.0f32, |m, &x| m.max(x)));
        println!(
            "| {name} | {:.1} / {:.1} | {:.1} | {:.1} / {:.1} | {:.2} | {:.4} | {:.4e} | {:.1} | {:.4} | {:.3e} | {:.3e} | {:.3e} | {:.3} | {:.3e} |",
            100.0 * o.active.0,
            100.0 * o.active.1,
            100.0 * o.loud,
            o.hrr.0,
            o.hrr.1,
            sum(&o.temp) * v,
            sum(&o.smoke) * v,
            sum(&o.temp) / o.temp.len() as f64,
            tmax,
            smax,
            rel_l2(&dense.temp, &o.temp),
            rel_l2(&dense.smoke, &o.smoke),
            max_abs_diff(&dense.temp, &o.temp),
            o.max_air,
            max_abs_diff(&dense.smoke, &o.smoke),
        );
    };
    println!("after {steps} steps (dt 0.03 s):");
    println!(
        "| ε_T K : ε_S | active % mean / last | non-quiet % last | HRR W last / mean | ∑ΔT·V K m³ | ∑S·V m³ | mean ΔT K | max ΔT K | max S \
         | rel L2 T | rel L2 S | max|dT| K | max air °C | max|dS| |"
    );
    row("dense (0 : 0)", &dense);
    for &(t, s) in &eps {
        let o = run(Some((t, s)), steps);
        row(&format!("{t} : {s}"), &o);
    }
}
