//! Per-surface-element state as NumPy arrays, one folder per output step
//! (`state` export): `state/NNNN/<name>.npy`, all trees concatenated in scene
//! order (`tree.npy` says which tree a row belongs to), plus `meta.json`
//! (time, counts, units). Arrays ([P17 §6.1–6.2] symbols):
//!
//! | file | shape | type | units |
//! |---|---|---|---|
//! | position | (n, 3) | f32 | m (current element centre) |
//! | tree, particle | (n,) | u32 | index (particle: nearest rod particle of the tree) |
//! | A0, H0 | (n,) | f32 | m², m |
//! | M, M0 | (n,) | f32 | kg |
//! | T_s | (n,) | f32 | °C |
//! | W | (n,) | f32 | moisture fraction |
//! | H, H_c | (n,) | f32 | m (pyrolysing-front height, char thickness) |

use std::path::Path;

use super::npy::{write_atomic, write_npy, write_npy_u32, ExportError};
use crate::world::BurningTree;

/// Reads one per-element array of a tree.
type Field = dyn Fn(&BurningTree) -> &[f32];

/// Units of each array, for `meta.json`.
const UNITS: [(&str, &str); 11] = [
    ("position", "m"),
    ("tree", "index"),
    ("particle", "index"),
    ("A0", "m^2"),
    ("H0", "m"),
    ("M", "kg"),
    ("M0", "kg"),
    ("T_s", "degC"),
    ("W", "1 (moisture fraction)"),
    ("H", "m"),
    ("H_c", "m"),
];

/// Writes the state of every surface element of `trees` into `dir` (created if missing).
pub fn write_state(dir: &Path, trees: &[BurningTree], time_s: f64) -> Result<(), ExportError> {
    std::fs::create_dir_all(dir).map_err(|source| ExportError::Io { path: dir.to_path_buf(), source })?;
    let cat = |f: &Field| trees.iter().flat_map(|t| f(t).iter().copied()).collect::<Vec<_>>();
    let n: usize = trees.iter().map(|t| t.surface.len()).sum();
    let position: Vec<f32> = trees.iter().flat_map(|t| t.element_centres.iter().flat_map(|p| p.to_array())).collect();
    write_npy(&dir.join("position.npy"), &position, &[n, 3])?;
    let tree: Vec<u32> =
        trees.iter().enumerate().flat_map(|(i, t)| std::iter::repeat_n(i as u32, t.surface.len())).collect();
    write_npy_u32(&dir.join("tree.npy"), &tree, &[n])?;
    let particle: Vec<u32> = trees.iter().flat_map(|t| t.model.mesh.elements.particle.iter().copied()).collect();
    write_npy_u32(&dir.join("particle.npy"), &particle, &[n])?;
    let fields: [(&str, &Field); 8] = [
        ("A0", &|t| &t.surface.a0),
        ("H0", &|t| &t.surface.h0),
        ("M", &|t| &t.surface.m),
        ("M0", &|t| &t.surface.m0),
        ("T_s", &|t| &t.surface.t_s),
        ("W", &|t| &t.surface.w),
        ("H", &|t| &t.surface.h),
        ("H_c", &|t| &t.surface.h_c),
    ];
    for (name, f) in fields {
        write_npy(&dir.join(format!("{name}.npy")), &cat(f), &[n])?;
    }
    let units: serde_json::Map<String, serde_json::Value> =
        UNITS.iter().map(|(k, u)| (k.to_string(), (*u).into())).collect();
    let meta = serde_json::json!({
        "time_s": time_s,
        "elements": n,
        "elements_per_tree": trees.iter().map(|t| t.surface.len()).collect::<Vec<_>>(),
        "units": units,
        "layout": "one row per surface element (branch-mesh triangle), trees concatenated in scene order",
    });
    write_atomic(&dir.join("meta.json"), &serde_json::to_vec_pretty(&meta).unwrap_or_default())
}
