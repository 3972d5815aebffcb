//! USD text (`.usda`) of the whole burn: one file, written atomically when
//! the run ends, with every output step as a time sample, ready for usdview,
//! Blender and Houdini.
//!
//! Stage: `metersPerUnit = 1`, `timeCodesPerSecond` = `framesPerSecond` =
//! the output rate (1/interval), so time code k is output step k (at
//! t = k·interval) and playback runs in simulated time; `startTimeCode` and
//! `endTimeCode` are the first and last step. `upAxis = "Y"` (as simulated),
//! or `"Z"` with the root rotated +90° about x (`[output] up_axis`, `--up z`).
//! Prims:
//! - `/treefire` (Xform, the default prim), one `/treefire/tree_<i>` Xform per tree;
//! - `…/branches` (Mesh): constant triangle topology, time-sampled `points`
//!   (m, to 0.1 mm), `extent` and `normals` (per vertex, `interpolation =
//!   "vertex"`: the area-weighted mean of the vertex's triangle normals,
//!   from the current points), constant `primvars:st` (u = azimuth of the
//!   vertex's rest normal about +y, 0…1; v = its rest height, m, so a bark
//!   texture repeats every metre up the tree), per-vertex time-sampled
//!   primvars `temperature` (surface temperature, °C), `char` (char thickness
//!   H_c, m), and `displayColor` (bark brown darkening to black as the char
//!   grows to [`CHAR_BLACK_M`]); bound to `/treefire/materials/bark`;
//! - `…/leaves` (Points, where the tree has leaves): time-sampled `points`,
//!   `widths` (diameter of a disc of the leaf's current area, m; 0 once burnt)
//!   and primvar `temperature` (°C);
//! - `/treefire/materials/bark` (Material): a `UsdPreviewSurface` whose
//!   `diffuseColor` is a `UsdPrimvarReader_float3` of `displayColor`;
//! - `/treefire/fire` (Volume, with the `vdb` export): `OpenVDBAsset` fields
//!   `density`, `temperature`, `heat`, `vel`, each with `fieldName` its grid
//!   and `filePath` time-sampled `./vdb/fire_NNNN.vdb` at time code NNNN; a
//!   constant `extent`, the fire domain.
//!
//! An attribute whose value never changes is written once, without time
//! samples, and a run of equal samples keeps only its first and last, so a
//! reader's interpolation gives the same values. Samples are formatted as
//! they arrive and kept in memory, so the final write is one pass.

use std::fmt::Write as _;
use std::path::Path;

use glam::Vec3;

use super::atomic::{write_atomic_with, WriteError};
use crate::scene::UpAxis;

/// Char thickness at which the display colour is black, m.
pub const CHAR_BLACK_M: f32 = 0.003;
/// Display colour of uncharred bark (linear RGB).
pub const BARK_COLOR: [f32; 3] = [0.30, 0.20, 0.12];
/// Display colour of char.
pub const CHAR_COLOR: [f32; 3] = [0.025, 0.022, 0.02];
/// The grids of a fire VDB the volume's fields name, with their data types.
pub const VOLUME_FIELDS: [(&str, &str); 4] =
    [("density", "float"), ("temperature", "float"), ("heat", "float"), ("vel", "float3")];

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

/// What stays constant of one tree.
#[derive(Debug, Clone, Default)]
pub struct TreeTopology {
    /// Branch mesh triangles.
    pub triangles: Vec<[u32; 3]>,
    /// Number of leaves.
    pub leaves: usize,
    /// Per-vertex texture coordinates (module docs).
    pub st: Vec<[f32; 2]>,
}

impl TreeTopology {
    /// The topology of a mesh with these triangles and rest positions and
    /// normals, with `leaves` leaves; `st` as in the module docs.
    pub fn new(triangles: Vec<[u32; 3]>, rest_position: &[Vec3], rest_normal: &[Vec3], leaves: usize) -> Self {
        let st = rest_position
            .iter()
            .zip(rest_normal)
            .map(|(p, n)| [n.z.atan2(n.x) / std::f32::consts::TAU + 0.5, p.y])
            .collect();
        TreeTopology { triangles, leaves, st }
    }
}

/// One attribute's samples: equal runs kept at their ends, formatted text.
#[derive(Debug, Default)]
struct Track {
    text: String,
    last: String,
    scratch: String,
    /// Time code of the latest sample equal to `last` and not yet written.
    held: Option<u64>,
    written: usize,
}

impl Track {
    /// Adds the value `format` writes as the sample at `tc`.
    fn push(&mut self, tc: u64, format: impl FnOnce(&mut String)) {
        self.scratch.clear();
        format(&mut self.scratch);
        if self.written > 0 && self.scratch == self.last {
            self.held = Some(tc);
            return;
        }
        if let Some(h) = self.held.take() {
            let _ = writeln!(self.text, "                {h}: {},", self.last);
            self.written += 1;
        }
        let _ = writeln!(self.text, "                {tc}: {},", self.scratch);
        self.written += 1;
        std::mem::swap(&mut self.last, &mut self.scratch);
    }

    /// Writes `decl` (`float[] name`) as a constant or time-sampled value.
    fn write(&self, w: &mut impl std::io::Write, decl: &str) -> std::io::Result<()> {
        if self.written <= 1 {
            writeln!(w, "            {decl} = {}", self.last)
        } else {
            writeln!(w, "            {decl}.timeSamples = {{\n{}            }}", self.text)
        }
    }
}

/// The tracks of one tree.
#[derive(Debug, Default)]
struct Tracks {
    topo: TreeTopology,
    normals: Vec<Vec3>,
    colors: Vec<[f32; 3]>,
    points: Track,
    extent: Track,
    normal: Track,
    temperature: Track,
    char_m: Track,
    color: Track,
    leaf_points: Track,
    leaf_extent: Track,
    leaf_widths: Track,
    leaf_temperature: Track,
}

/// The animation being recorded.
#[derive(Debug)]
pub struct UsdAnimation {
    fps: f64,
    up: UpAxis,
    /// Fire domain (min, max) when the VDB sequence is written.
    volume: Option<[Vec3; 2]>,
    start: Option<u64>,
    end: u64,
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

/// `[(x, y, z), …]` with `decimals` decimals.
fn vec3s(out: &mut String, p: impl IntoIterator<Item = [f32; 3]>, decimals: usize) {
    out.push('[');
    for (i, v) in p.into_iter().enumerate() {
        out.push_str(if i == 0 { "(" } else { ", (" });
        for (c, x) in v.iter().enumerate() {
            if c > 0 {
                out.push_str(", ");
            }
            num(out, *x, decimals);
        }
        out.push(')');
    }
    out.push(']');
}

/// `[a, b, …]`.
fn floats(out: &mut String, v: &[f32], decimals: usize) {
    out.push('[');
    for (i, &x) in v.iter().enumerate() {
        if i > 0 {
            out.push_str(", ");
        }
        num(out, x, decimals);
    }
    out.push(']');
}

/// Positions to 0.1 mm.
const POINT_DECIMALS: usize = 4;

/// The bounding box of `p`, padded by `pad` (half the widest width).
fn extent(out: &mut String, p: &[Vec3], pad: f32) {
    let (lo, hi) = p
        .iter()
        .fold((Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)), |(lo, hi), &v| (lo.min(v), hi.max(v)));
    let (lo, hi) = if p.is_empty() { (Vec3::ZERO, Vec3::ZERO) } else { (lo - pad, hi + pad) };
    vec3s(out, [lo.to_array(), hi.to_array()], POINT_DECIMALS);
}

/// Area-weighted vertex normals of `triangles` over `p`, into `out`.
fn vertex_normals(triangles: &[[u32; 3]], p: &[Vec3], out: &mut Vec<Vec3>) {
    out.clear();
    out.resize(p.len(), Vec3::ZERO);
    for t in triangles {
        let [a, b, c] = t.map(|i| i as usize);
        let n = (p[b] - p[a]).cross(p[c] - p[a]);
        for v in [a, b, c] {
            out[v] += n;
        }
    }
    for n in out.iter_mut() {
        *n = n.try_normalize().unwrap_or(Vec3::Y);
    }
}

/// Bark colour darkened by char thickness `h_c` (m).
pub fn char_color(h_c: f32) -> [f32; 3] {
    let s = (h_c / CHAR_BLACK_M).clamp(0.0, 1.0);
    std::array::from_fn(|i| BARK_COLOR[i] + s * (CHAR_COLOR[i] - BARK_COLOR[i]))
}

impl UsdAnimation {
    /// A recording of trees of this topology at `fps` output steps per
    /// simulated second, `up` the stage's up axis; `volume` the fire domain
    /// when the `vdb` export writes the grids the volume prim points to.
    pub fn new(trees: Vec<TreeTopology>, fps: f64, up: UpAxis, volume: Option<[Vec3; 2]>) -> Self {
        let trees = trees.into_iter().map(|topo| Tracks { topo, ..Default::default() }).collect();
        UsdAnimation { fps, up, volume, start: None, end: 0, trees }
    }

    /// Starts time code `tc` (output step `tc`; call once per step, in increasing order).
    pub fn begin(&mut self, tc: u64) {
        self.start.get_or_insert(tc);
        self.end = self.end.max(tc);
    }

    /// Records tree `tree` at time code `tc` (after [`UsdAnimation::begin`]).
    pub fn add_sample(&mut self, tc: u64, tree: usize, s: &TreeSample) {
        self.begin(tc);
        let t = &mut self.trees[tree];
        t.points.push(tc, |o| vec3s(o, s.points.iter().map(|v| v.to_array()), POINT_DECIMALS));
        t.extent.push(tc, |o| extent(o, s.points, 0.0));
        vertex_normals(&t.topo.triangles, s.points, &mut t.normals);
        t.normal.push(tc, |o| vec3s(o, t.normals.iter().map(|v| v.to_array()), 2));
        t.temperature.push(tc, |o| floats(o, s.temperature, 1));
        t.char_m.push(tc, |o| floats(o, s.char_m, 6));
        t.colors.clear();
        t.colors.extend(s.char_m.iter().map(|&h| char_color(h)));
        t.color.push(tc, |o| vec3s(o, t.colors.iter().copied(), 3));
        if t.topo.leaves > 0 {
            t.leaf_points.push(tc, |o| vec3s(o, s.leaf_points.iter().map(|v| v.to_array()), POINT_DECIMALS));
            let pad = 0.5 * s.leaf_widths.iter().copied().fold(0.0, f32::max);
            t.leaf_extent.push(tc, |o| extent(o, s.leaf_points, pad));
            t.leaf_widths.push(tc, |o| floats(o, s.leaf_widths, 4));
            t.leaf_temperature.push(tc, |o| floats(o, s.leaf_temperature, 1));
        }
    }

    /// Writes the stage to `w`.
    pub fn write_to(&self, w: &mut impl std::io::Write) -> std::io::Result<()> {
        let fps = self.fps;
        let z_up = self.up == UpAxis::Z;
        writeln!(w, "#usda 1.0\n(")?;
        writeln!(w, "    defaultPrim = \"treefire\"")?;
        writeln!(w, "    doc = \"treefire burn: branch meshes, leaves and fire volume; time code k = output step k\"")?;
        writeln!(w, "    endTimeCode = {}", self.end)?;
        writeln!(w, "    framesPerSecond = {fps}")?;
        writeln!(w, "    metersPerUnit = 1")?;
        writeln!(w, "    startTimeCode = {}", self.start.unwrap_or(0))?;
        writeln!(w, "    timeCodesPerSecond = {fps}")?;
        writeln!(w, "    upAxis = \"{}\"\n)\n", if z_up { "Z" } else { "Y" })?;
        writeln!(w, "def Xform \"treefire\" (\n    kind = \"assembly\"\n)\n{{")?;
        if z_up {
            writeln!(w, "    float xformOp:rotateX = 90")?;
            writeln!(w, "    uniform token[] xformOpOrder = [\"xformOp:rotateX\"]\n")?;
        }
        for (i, t) in self.trees.iter().enumerate() {
            writeln!(w, "    def Xform \"tree_{i}\"\n    {{")?;
            writeln!(w, "        def Mesh \"branches\" (\n            prepend apiSchemas = [\"MaterialBindingAPI\"]\n        )\n        {{")?;
            t.extent.write(w, "float3[] extent")?;
            let mut counts = String::with_capacity(3 * t.topo.triangles.len());
            let mut indices = String::with_capacity(12 * t.topo.triangles.len());
            for (n, tri) in t.topo.triangles.iter().enumerate() {
                let sep = if n == 0 { "" } else { ", " };
                let _ = write!(counts, "{sep}3");
                let _ = write!(indices, "{sep}{}, {}, {}", tri[0], tri[1], tri[2]);
            }
            writeln!(w, "            int[] faceVertexCounts = [{counts}]")?;
            writeln!(w, "            int[] faceVertexIndices = [{indices}]")?;
            writeln!(w, "            rel material:binding = </treefire/materials/bark>")?;
            t.normal.write(w, "normal3f[] normals")?;
            writeln!(w, "            uniform token normals:interpolation = \"vertex\"")?;
            writeln!(w, "            uniform token orientation = \"rightHanded\"")?;
            t.points.write(w, "point3f[] points")?;
            primvar(w, "color3f[]", "displayColor", "bark darkened by char", &t.color)?;
            let mut st = String::with_capacity(16 * t.topo.st.len());
            st.push('[');
            for (n, [u, v]) in t.topo.st.iter().enumerate() {
                st.push_str(if n == 0 { "(" } else { ", (" });
                num(&mut st, *u, 4);
                st.push_str(", ");
                num(&mut st, *v, 4);
                st.push(')');
            }
            st.push(']');
            writeln!(w, "            texCoord2f[] primvars:st = {st} (\n                doc = \"u: azimuth of the rest normal about +y; v: rest height, m\"\n                interpolation = \"vertex\"\n            )")?;
            primvar(w, "float[]", "temperature", "surface temperature, degC", &t.temperature)?;
            primvar(w, "float[]", "char", "char thickness H_c, m", &t.char_m)?;
            writeln!(w, "            uniform token subdivisionScheme = \"none\"")?;
            writeln!(w, "        }}")?;
            if t.topo.leaves > 0 {
                writeln!(w, "        def Points \"leaves\"\n        {{")?;
                t.leaf_extent.write(w, "float3[] extent")?;
                t.leaf_points.write(w, "point3f[] points")?;
                primvar(w, "float[]", "temperature", "leaf temperature, degC", &t.leaf_temperature)?;
                writeln!(w, "            float[] widths (\n                interpolation = \"vertex\"\n            )")?;
                t.leaf_widths.write(w, "float[] widths")?;
                writeln!(w, "        }}")?;
            }
            writeln!(w, "    }}")?;
        }
        self.write_material(w)?;
        if let Some([lo, hi]) = self.volume {
            self.write_volume(w, lo, hi)?;
        }
        writeln!(w, "}}")
    }

    /// `/treefire/materials/bark`.
    fn write_material(&self, w: &mut impl std::io::Write) -> std::io::Result<()> {
        let mut fallback = String::new();
        vec3s(&mut fallback, [BARK_COLOR], 3);
        let fallback = fallback.trim_start_matches('[').trim_end_matches(']');
        let m = "/treefire/materials/bark";
        write!(
            w,
            r#"    def Scope "materials"
    {{
        def Material "bark"
        {{
            token outputs:surface.connect = <{m}/surface.outputs:surface>

            def Shader "surface"
            {{
                uniform token info:id = "UsdPreviewSurface"
                color3f inputs:diffuseColor.connect = <{m}/color.outputs:result>
                float inputs:metallic = 0
                float inputs:roughness = 0.9
                token outputs:surface
            }}

            def Shader "color"
            {{
                uniform token info:id = "UsdPrimvarReader_float3"
                float3 inputs:fallback = {fallback}
                string inputs:varname = "displayColor"
                float3 outputs:result
            }}
        }}
    }}
"#
        )
    }

    /// `/treefire/fire`: the VDB sequence as a volume.
    fn write_volume(&self, w: &mut impl std::io::Write, lo: Vec3, hi: Vec3) -> std::io::Result<()> {
        let mut ext = String::new();
        vec3s(&mut ext, [lo.to_array(), hi.to_array()], POINT_DECIMALS);
        writeln!(w, "    def Volume \"fire\"\n    {{")?;
        writeln!(w, "        float3[] extent = {ext}")?;
        for (name, _) in VOLUME_FIELDS {
            writeln!(w, "        rel field:{name} = </treefire/fire/{name}>")?;
        }
        let start = self.start.unwrap_or(0);
        for (name, kind) in VOLUME_FIELDS {
            writeln!(w, "\n        def OpenVDBAsset \"{name}\"\n        {{")?;
            writeln!(w, "            token fieldDataType = \"{kind}\"")?;
            writeln!(w, "            token fieldName = \"{name}\"")?;
            writeln!(w, "            asset filePath.timeSamples = {{")?;
            for k in start..=self.end {
                writeln!(w, "                {k}: @./vdb/fire_{k:04}.vdb@,")?;
            }
            writeln!(w, "            }}\n        }}")?;
        }
        writeln!(w, "    }}")
    }

    /// Writes the stage to `path` atomically.
    pub fn write(&self, path: &Path) -> Result<(), WriteError> {
        write_atomic_with(path, |w| self.write_to(w))
    }
}

/// A per-vertex primvar, constant or time-sampled.
fn primvar(w: &mut impl std::io::Write, ty: &str, name: &str, doc: &str, track: &Track) -> std::io::Result<()> {
    writeln!(w, "            {ty} primvars:{name} (\n                doc = \"{doc}\"\n                interpolation = \"vertex\"\n            )")?;
    track.write(w, &format!("{ty} primvars:{name}"))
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
    fn equal_samples_keep_the_ends_of_their_run() {
        let mut t = Track::default();
        for (tc, v) in [(0, "1"), (1, "1"), (2, "1"), (3, "2"), (4, "2")] {
            t.push(tc, |o| o.push_str(v));
        }
        assert_eq!(t.text, "                0: 1,\n                2: 1,\n                3: 2,\n");
        let mut c = Track::default();
        for tc in 0..4 {
            c.push(tc, |o| o.push('7'));
        }
        let mut b = Vec::new();
        c.write(&mut b, "float x").unwrap();
        assert_eq!(String::from_utf8(b).unwrap(), "            float x = 7\n");
    }

    #[test]
    fn stage_has_prims_and_samples() {
        let topo = TreeTopology::new(vec![[0, 1, 2]], &[Vec3::ZERO, Vec3::X, Vec3::Y], &[Vec3::Z; 3], 1);
        let mut a = UsdAnimation::new(vec![topo], 2.0, UpAxis::Z, Some([Vec3::ZERO, Vec3::ONE]));
        for tc in [0, 1] {
            let p = [Vec3::ZERO, Vec3::X, Vec3::Y * (1.0 + tc as f32)];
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
            "upAxis = \"Z\"",
            "float xformOp:rotateX = 90",
            "def Mesh \"branches\"",
            "def Points \"leaves\"",
            "int[] faceVertexIndices = [0, 1, 2]",
            "1: [(0, 0, 0), (1, 0, 0), (0, 2, 0)],",
            "float[] primvars:char = [0, 0, 0]",
            "normal3f[] normals = [(0, 0, 1), (0, 0, 1), (0, 0, 1)]",
            "texCoord2f[] primvars:st = [(0.75, 0), (0.75, 0), (0.75, 1)]",
            "rel material:binding = </treefire/materials/bark>",
            "def Volume \"fire\"",
            "1: @./vdb/fire_0001.vdb@,",
        ] {
            assert!(text.contains(needle), "{needle} missing:\n{text}");
        }
        assert_eq!(text.matches('{').count(), text.matches('}').count());
    }

    #[test]
    fn char_darkens_the_bark() {
        assert_eq!(char_color(0.0), BARK_COLOR);
        assert!(char_color(1.0).iter().zip(CHAR_COLOR).all(|(a, b)| (a - b).abs() < 1e-6));
        assert!(char_color(0.001)[0] < BARK_COLOR[0]);
    }
}
