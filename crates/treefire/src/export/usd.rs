//! USD text (`.usda`) of the whole burn: one file, written atomically when
//! the run ends, with every output step as a time sample.
//!
//! Stage: `upAxis = "Y"`, `metersPerUnit = 1`, `timeCodesPerSecond` =
//! `framesPerSecond` = output steps per simulated second, so time code k is
//! output step k and playback runs in real (simulated) time; `startTimeCode`
//! and `endTimeCode` span the samples. Prims:
//! - `/treefire` (Xform, the default prim), one `/treefire/tree_<i>` Xform per tree;
//! - `…/branches` (Mesh): constant triangle topology (`faceVertexCounts`,
//!   `faceVertexIndices`), time-sampled `points` (m) and `extent`, and
//!   per-vertex (`interpolation = "vertex"`) time-sampled primvars
//!   `temperature` (surface temperature, °C) and `char` (char thickness H_c, m),
//!   each the mean over the vertex's triangles;
//! - `…/leaves` (Points, where the tree has leaves): time-sampled `points`,
//!   `widths` (diameter of a disc of the leaf's current area, m; 0 once burnt)
//!   and primvar `temperature` (°C).
//!
//! Samples are formatted as they arrive and kept in memory (about 30 bytes
//! per point per step), so the final write is one pass.

use std::fmt::Write as _;
use std::path::Path;

use glam::Vec3;

use super::atomic::{write_atomic_with, WriteError};

/// What one tree looks like at one time code.
#[derive(Debug, Clone, Copy)]
pub struct TreeSample<'a> {
    /// Mesh vertex positions, m.
    pub points: &'a [Vec3],
    /// Per-vertex surface temperature, °C.
    pub temperature: &'a [f32],
    /// Per-vertex char thickness, m.
    pub char_m: &'a [f32],
    /// Leaf centres, m.
    pub leaf_points: &'a [Vec3],
    /// Leaf widths, m.
    pub leaf_widths: &'a [f32],
    /// Leaf temperatures, °C.
    pub leaf_temperature: &'a [f32],
}

/// The time-sample text of one tree's attributes.
#[derive(Debug, Default)]
struct Tracks {
    triangles: Vec<[u32; 3]>,
    leaves: usize,
    points: String,
    extent: String,
    temperature: String,
    char_m: String,
    leaf_points: String,
    leaf_extent: String,
    leaf_widths: String,
    leaf_temperature: String,
}

/// The animation being recorded.
#[derive(Debug)]
pub struct UsdAnimation {
    time_codes_per_second: f64,
    start: Option<f64>,
    end: f64,
    trees: Vec<Tracks>,
}

/// `v` with at most `decimals` decimals, trailing zeros dropped ("0", "12.5").
fn num(out: &mut String, v: f32, decimals: usize) {
    let v = if v.is_finite() { v } else { 0.0 };
    let at = out.len();
    let _ = write!(out, "{v:.decimals$}");
    if out[at..].contains('.') {
        while out.ends_with('0') {
            out.pop();
        }
        if out.ends_with('.') {
            out.pop();
        }
    }
    if &out[at..] == "-0" {
        out.truncate(at);
        out.push('0');
    }
}

/// Appends `tc: [(x, y, z), …],` to a track (positions to 10 µm).
fn push_points(track: &mut String, tc: f64, p: &[Vec3]) {
    let _ = write!(track, "            {tc}: [");
    for (i, v) in p.iter().enumerate() {
        track.push_str(if i == 0 { "(" } else { ", (" });
        num(track, v.x, 5);
        track.push_str(", ");
        num(track, v.y, 5);
        track.push_str(", ");
        num(track, v.z, 5);
        track.push(')');
    }
    track.push_str("],\n");
}

/// Appends `tc: [a, b, …],` to a track.
fn push_floats(track: &mut String, tc: f64, v: &[f32], decimals: usize) {
    let _ = write!(track, "            {tc}: [");
    for (i, &x) in v.iter().enumerate() {
        if i > 0 {
            track.push_str(", ");
        }
        num(track, x, decimals);
    }
    track.push_str("],\n");
}

/// Appends the bounding box of `p`, padded by `pad` (half the widest width), as an extent sample.
fn push_extent(track: &mut String, tc: f64, p: &[Vec3], pad: f32) {
    let (lo, hi) = p
        .iter()
        .fold((Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)), |(lo, hi), &v| (lo.min(v), hi.max(v)));
    let (lo, hi) = if p.is_empty() { (Vec3::ZERO, Vec3::ZERO) } else { (lo - pad, hi + pad) };
    push_points(track, tc, &[lo, hi]);
}

impl UsdAnimation {
    /// A recording of trees with these triangle lists and leaf counts;
    /// `time_codes_per_second` = output steps per simulated second.
    pub fn new(trees: Vec<(Vec<[u32; 3]>, usize)>, time_codes_per_second: f64) -> Self {
        let trees =
            trees.into_iter().map(|(triangles, leaves)| Tracks { triangles, leaves, ..Default::default() }).collect();
        UsdAnimation { time_codes_per_second, start: None, end: 0.0, trees }
    }

    /// Records tree `tree` at time code `tc` (call for every tree at each time code, in increasing order).
    pub fn add_sample(&mut self, tc: f64, tree: usize, s: &TreeSample) {
        self.start.get_or_insert(tc);
        self.end = self.end.max(tc);
        let t = &mut self.trees[tree];
        push_points(&mut t.points, tc, s.points);
        push_extent(&mut t.extent, tc, s.points, 0.0);
        push_floats(&mut t.temperature, tc, s.temperature, 2);
        push_floats(&mut t.char_m, tc, s.char_m, 7);
        if t.leaves > 0 {
            push_points(&mut t.leaf_points, tc, s.leaf_points);
            let pad = 0.5 * s.leaf_widths.iter().copied().fold(0.0, f32::max);
            push_extent(&mut t.leaf_extent, tc, s.leaf_points, pad);
            push_floats(&mut t.leaf_widths, tc, s.leaf_widths, 5);
            push_floats(&mut t.leaf_temperature, tc, s.leaf_temperature, 2);
        }
    }

    /// Writes the stage to `w`.
    pub fn write_to(&self, w: &mut impl std::io::Write) -> std::io::Result<()> {
        let tcps = self.time_codes_per_second;
        writeln!(w, "#usda 1.0\n(")?;
        writeln!(w, "    defaultPrim = \"treefire\"")?;
        writeln!(w, "    doc = \"treefire burn: branch meshes and leaves, one time code per output step\"")?;
        writeln!(w, "    endTimeCode = {}", self.end)?;
        writeln!(w, "    framesPerSecond = {tcps}")?;
        writeln!(w, "    metersPerUnit = 1")?;
        writeln!(w, "    startTimeCode = {}", self.start.unwrap_or(0.0))?;
        writeln!(w, "    timeCodesPerSecond = {tcps}")?;
        writeln!(w, "    upAxis = \"Y\"\n)\n")?;
        writeln!(w, "def Xform \"treefire\"\n{{")?;
        for (i, t) in self.trees.iter().enumerate() {
            writeln!(w, "    def Xform \"tree_{i}\"\n    {{")?;
            writeln!(w, "        def Mesh \"branches\"\n        {{")?;
            writeln!(w, "            float3[] extent.timeSamples = {{\n{}            }}", indent(&t.extent))?;
            let mut counts = String::with_capacity(3 * t.triangles.len());
            let mut indices = String::with_capacity(12 * t.triangles.len());
            for (n, tri) in t.triangles.iter().enumerate() {
                let sep = if n == 0 { "" } else { ", " };
                let _ = write!(counts, "{sep}3");
                let _ = write!(indices, "{sep}{}, {}, {}", tri[0], tri[1], tri[2]);
            }
            writeln!(w, "            int[] faceVertexCounts = [{counts}]")?;
            writeln!(w, "            int[] faceVertexIndices = [{indices}]")?;
            writeln!(w, "            uniform token orientation = \"rightHanded\"")?;
            writeln!(w, "            point3f[] points.timeSamples = {{\n{}            }}", indent(&t.points))?;
            primvar(w, "temperature", "surface temperature, degC", &t.temperature)?;
            primvar(w, "char", "char thickness H_c, m", &t.char_m)?;
            writeln!(w, "            uniform token subdivisionScheme = \"none\"")?;
            writeln!(w, "        }}")?;
            if t.leaves > 0 {
                writeln!(w, "        def Points \"leaves\"\n        {{")?;
                writeln!(w, "            float3[] extent.timeSamples = {{\n{}            }}", indent(&t.leaf_extent))?;
                writeln!(w, "            point3f[] points.timeSamples = {{\n{}            }}", indent(&t.leaf_points))?;
                primvar(w, "temperature", "leaf temperature, degC", &t.leaf_temperature)?;
                writeln!(w, "            float[] widths (\n                interpolation = \"vertex\"\n            )")?;
                writeln!(w, "            float[] widths.timeSamples = {{\n{}            }}", indent(&t.leaf_widths))?;
                writeln!(w, "        }}")?;
            }
            writeln!(w, "    }}")?;
        }
        writeln!(w, "}}")
    }

    /// Writes the stage to `path` atomically.
    pub fn write(&self, path: &Path) -> Result<(), WriteError> {
        write_atomic_with(path, |w| self.write_to(w))
    }
}

/// Samples are recorded at 12 spaces; inside a prim they sit at 16.
fn indent(track: &str) -> String {
    let mut s = String::with_capacity(track.len() + track.len() / 8);
    for line in track.lines() {
        let _ = writeln!(s, "    {line}");
    }
    s
}

/// A per-vertex float primvar with time samples.
fn primvar(w: &mut impl std::io::Write, name: &str, doc: &str, track: &str) -> std::io::Result<()> {
    writeln!(w, "            float[] primvars:{name} (\n                doc = \"{doc}\"\n                interpolation = \"vertex\"\n            )")?;
    writeln!(w, "            float[] primvars:{name}.timeSamples = {{\n{}            }}", indent(track))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_short() {
        let mut s = String::new();
        for (v, d) in [(0.0, 5), (1.5, 5), (-0.000001, 5), (20.0, 2), (f32::NAN, 2), (0.1234567, 5)] {
            num(&mut s, v, d);
            s.push(' ');
        }
        assert_eq!(s, "0 1.5 0 20 0 0.12346 ");
    }

    #[test]
    fn stage_has_prims_and_samples() {
        let mut a = UsdAnimation::new(vec![(vec![[0, 1, 2]], 1)], 2.0);
        let p = [Vec3::ZERO, Vec3::X, Vec3::Y];
        for tc in [0.0, 1.0] {
            let s = TreeSample {
                points: &p,
                temperature: &[20.0; 3],
                char_m: &[0.0; 3],
                leaf_points: &[Vec3::ONE],
                leaf_widths: &[0.05],
                leaf_temperature: &[20.0],
            };
            a.add_sample(tc, 0, &s);
        }
        let mut b = Vec::new();
        a.write_to(&mut b).unwrap();
        let text = String::from_utf8(b).unwrap();
        assert!(text.starts_with("#usda 1.0\n"));
        for needle in [
            "timeCodesPerSecond = 2",
            "startTimeCode = 0",
            "endTimeCode = 1",
            "def Mesh \"branches\"",
            "def Points \"leaves\"",
            "int[] faceVertexIndices = [0, 1, 2]",
            "1: [(0, 0, 0), (1, 0, 0), (0, 1, 0)],",
            "float[] primvars:char.timeSamples",
        ] {
            assert!(text.contains(needle), "{needle} missing:\n{text}");
        }
        assert_eq!(text.matches('{').count(), text.matches('}').count());
    }
}
