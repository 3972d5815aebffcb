//! Importers. Each format's parser turns text into a [`RawTree`], which
//! [`TreeGraph::from_parents`] validates; every error names the file and, where
//! it can, the line.

use std::path::{Path, PathBuf};

use super::graph::{GraphError, RawTree, TreeGraph};

pub(crate) mod json;
pub(crate) mod mtg;
pub(crate) mod obj;
pub(crate) mod treeqsm;

pub use obj::TIP_RADIUS as OBJ_TIP_RADIUS;

/// Largest tree file we read, bytes (guards against reading a disk image by mistake).
pub const MAX_FILE_BYTES: u64 = 1 << 30;

/// A tree loaded from a file, with the repairs that were made.
#[derive(Debug, Clone)]
pub struct LoadedTree {
    /// The valid tree, +Y up, metres.
    pub graph: TreeGraph,
    /// Repairs and notes (merged nodes, dropped pieces, assumed units, …).
    pub warnings: Vec<String>,
    /// The format it was read as.
    pub format: TreeFormat,
}

/// Supported tree file formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TreeFormat {
    /// treefire JSON graph (docs/formats.md).
    Json,
    /// Wavefront OBJ polylines (`v` and `l`).
    Obj,
    /// TreeQSM cylinder table (`cyl_data_*.txt`).
    TreeQsm,
    /// OpenAlea MTG.
    Mtg,
}

impl TreeFormat {
    /// Lower-case name as used on the command line.
    pub fn name(self) -> &'static str {
        match self {
            TreeFormat::Json => "json",
            TreeFormat::Obj => "obj",
            TreeFormat::TreeQsm => "treeqsm",
            TreeFormat::Mtg => "mtg",
        }
    }
}

/// Why a tree file could not be loaded. Displayed as one line that starts with the file.
#[derive(Debug, thiserror::Error)]
pub enum ImportError {
    /// The file could not be read.
    #[error("{}: cannot read: {source}", path.display())]
    Io { path: PathBuf, source: std::io::Error },
    /// The path is a directory, too large, or otherwise not a tree file.
    #[error("{}: {message}", path.display())]
    NotAFile { path: PathBuf, message: String },
    /// The file is not valid UTF-8 text.
    #[error("{}:{line}: not UTF-8 text (binary file?)", path.display())]
    NotText { path: PathBuf, line: usize },
    /// The format could not be recognised.
    #[error("{}: unknown tree format (expected .json, .obj, .txt TreeQSM cylinders or .mtg)", path.display())]
    UnknownFormat { path: PathBuf },
    /// A syntax or value error at a line (1-based).
    #[error("{}:{line}: {message}", path.display())]
    Parse { path: PathBuf, line: usize, message: String },
    /// The file parsed but holds no usable tree or violates the format as a whole.
    #[error("{}: {message}", path.display())]
    Invalid { path: PathBuf, message: String },
    /// The parsed graph is not a valid tree.
    #[error("{}{}: invalid tree: {source}", path.display(), line.map(|l| format!(":{l}")).unwrap_or_default())]
    Graph { path: PathBuf, line: Option<usize>, source: GraphError },
}

impl ImportError {
    /// Shorthand for a [`ImportError::Parse`].
    pub fn parse(path: &Path, line: usize, message: impl Into<String>) -> Self {
        ImportError::Parse { path: path.to_path_buf(), line, message: message.into() }
    }

    /// Shorthand for a [`ImportError::Invalid`].
    pub fn invalid(path: &Path, message: impl Into<String>) -> Self {
        ImportError::Invalid { path: path.to_path_buf(), message: message.into() }
    }
}

/// Validates a parsed tree, mapping a graph error on input node `i` to the
/// line `node_line[i]` (1-based) of the file.
pub fn finish(
    path: &Path,
    raw: RawTree,
    node_line: &[usize],
    mut warnings: Vec<String>,
    format: TreeFormat,
) -> Result<LoadedTree, ImportError> {
    match TreeGraph::from_parents(raw) {
        Ok(built) => {
            warnings.extend(built.warnings);
            Ok(LoadedTree { graph: built.graph, warnings, format })
        }
        Err(source) => {
            let line = source.node().and_then(|n| node_line.get(n).copied());
            Err(ImportError::Graph { path: path.to_path_buf(), line, source })
        }
    }
}

/// Reads a file as UTF-8 text with the checks every importer needs.
pub fn read_text(path: &Path) -> Result<String, ImportError> {
    let meta = std::fs::metadata(path).map_err(|source| ImportError::Io { path: path.to_path_buf(), source })?;
    if meta.is_dir() {
        return Err(ImportError::NotAFile {
            path: path.to_path_buf(),
            message: "is a directory, not a tree file".into(),
        });
    }
    if meta.len() > MAX_FILE_BYTES {
        return Err(ImportError::NotAFile {
            path: path.to_path_buf(),
            message: format!("file is {} bytes, larger than the {} byte limit", meta.len(), MAX_FILE_BYTES),
        });
    }
    let bytes = std::fs::read(path).map_err(|source| ImportError::Io { path: path.to_path_buf(), source })?;
    String::from_utf8(bytes).map_err(|e| {
        let good = &e.as_bytes()[..e.utf8_error().valid_up_to()];
        let line = 1 + good.iter().filter(|&&b| b == b'\n').count();
        ImportError::NotText { path: path.to_path_buf(), line }
    })
}

/// Guesses the format from the extension, then from the content.
pub fn detect(path: &Path, text: &str) -> Option<TreeFormat> {
    let ext = path.extension().and_then(|e| e.to_str()).map(|e| e.to_ascii_lowercase());
    match ext.as_deref() {
        Some("json") => return Some(TreeFormat::Json),
        Some("obj") => return Some(TreeFormat::Obj),
        Some("mtg") => return Some(TreeFormat::Mtg),
        _ => {}
    }
    let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("");
    if name.starts_with("cyl_data") {
        return Some(TreeFormat::TreeQsm);
    }
    let head = text.trim_start();
    if head.starts_with('{') {
        return Some(TreeFormat::Json);
    }
    if head.starts_with("CODE") || head.lines().any(|l| l.trim_start().starts_with("MTG:")) {
        return Some(TreeFormat::Mtg);
    }
    let first = head.lines().find(|l| !l.trim().is_empty() && !l.trim_start().starts_with('#'))?;
    if first.starts_with("v ") || first.starts_with("o ") || first.starts_with("l ") || first.starts_with("g ") {
        return Some(TreeFormat::Obj);
    }
    if first.split(['\t', ',', ' ']).filter(|s| !s.is_empty()).count() >= 15
        && first.split_whitespace().all(|f| f.parse::<f64>().is_ok())
    {
        return Some(TreeFormat::TreeQsm);
    }
    None
}

/// Units of a tree file's lengths (coordinates) and diameters, in metres per
/// file unit, given by the user (`--units`, a scene's `units`) to override
/// what the file says or what its format assumes.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Units {
    /// Metres per coordinate unit.
    pub length: Option<f64>,
    /// Metres per diameter (or radius) unit.
    pub diameter: Option<f64>,
}

impl Units {
    /// Metres per unit of `m`, `cm` or `mm`.
    pub fn unit(name: &str) -> Option<f64> {
        match name.trim() {
            "m" => Some(1.0),
            "dm" => Some(0.1),
            "cm" => Some(0.01),
            "mm" => Some(0.001),
            _ => None,
        }
    }

    /// Parses `LENGTH` or `LENGTH,DIAMETER` (each `m`, `dm`, `cm` or `mm`), e.g. `cm,mm`.
    /// A single unit sets both.
    pub fn parse(s: &str) -> Result<Units, String> {
        let parts: Vec<&str> = s.split(',').collect();
        let bad = |u: &str| format!("unit `{}`: use m, dm, cm or mm (LENGTH or LENGTH,DIAMETER, e.g. cm,mm)", u.trim());
        match parts.as_slice() {
            [l] => {
                let l = Units::unit(l).ok_or_else(|| bad(l))?;
                Ok(Units { length: Some(l), diameter: Some(l) })
            }
            [l, d] => Ok(Units {
                length: Some(Units::unit(l).ok_or_else(|| bad(l))?),
                diameter: Some(Units::unit(d).ok_or_else(|| bad(d))?),
            }),
            _ => Err(format!("`{s}`: expected LENGTH or LENGTH,DIAMETER (e.g. cm,mm)")),
        }
    }

    /// True when nothing is overridden.
    pub fn is_empty(&self) -> bool {
        self.length.is_none() && self.diameter.is_none()
    }
}

/// How to read a tree file.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LoadOptions {
    /// Read as this format instead of detecting it.
    pub format: Option<TreeFormat>,
    /// Units that override the file's own (MTG, JSON, OBJ; TreeQSM is always metres
    /// unless overridden).
    pub units: Units,
}

/// Loads a tree file of any supported format.
pub fn load(path: &Path) -> Result<LoadedTree, ImportError> {
    load_with(path, &LoadOptions::default())
}

/// Loads a tree file as the given format.
pub fn load_as(path: &Path, format: TreeFormat) -> Result<LoadedTree, ImportError> {
    load_with(path, &LoadOptions { format: Some(format), ..Default::default() })
}

/// Loads a tree file with options (format, units).
pub fn load_with(path: &Path, opts: &LoadOptions) -> Result<LoadedTree, ImportError> {
    let text = read_text(path)?;
    let format = match opts.format {
        Some(f) => f,
        None => detect(path, &text).ok_or_else(|| ImportError::UnknownFormat { path: path.to_path_buf() })?,
    };
    parse_with(path, &text, format, &opts.units)
}

/// Parses text already read from `path` as `format`.
pub fn parse_as(path: &Path, text: &str, format: TreeFormat) -> Result<LoadedTree, ImportError> {
    parse_with(path, text, format, &Units::default())
}

/// Parses text already read from `path` as `format`, with unit overrides.
pub fn parse_with(path: &Path, text: &str, format: TreeFormat, units: &Units) -> Result<LoadedTree, ImportError> {
    let mut loaded = match format {
        TreeFormat::Mtg => mtg::parse_with(path, text, units)?,
        _ => {
            let mut l = match format {
                TreeFormat::Json => json::parse(path, text)?,
                TreeFormat::Obj => obj::parse(path, text)?,
                _ => treeqsm::parse(path, text)?,
            };
            if !units.is_empty() {
                if format == TreeFormat::Json {
                    return Err(ImportError::invalid(
                        path,
                        "a treefire JSON file carries its own \"units\"; a units override applies to MTG, OBJ and TreeQSM files",
                    ));
                }
                l.graph = rescaled(&l.graph, units, format, &mut l.warnings);
            }
            l
        }
    };
    // Conditioning and checks on the tree in metres, after any unit override.
    let before = loaded.graph.wood_volume();
    let (graph, merged) = loaded.graph.merged_short_edges();
    if merged > 0 {
        loaded.warnings.push(format!(
            "merged {merged} node(s) whose edge was shorter than its branch radius (at least {} mm): \
             wood volume {:.3} -> {:.3} L",
            crate::tree::graph::MIN_SEGMENT_LENGTH * 1e3,
            before * 1e3,
            graph.wood_volume() * 1e3
        ));
    }
    loaded.graph = graph;
    loaded.warnings.extend(plausibility_warnings(&loaded.graph));
    Ok(loaded)
}

/// Applies a unit override to a format that has one unit for everything
/// (JSON and OBJ: their own unit; TreeQSM: metres): coordinates scale by the
/// length factor, radii by the diameter factor.
fn rescaled(g: &TreeGraph, units: &Units, format: TreeFormat, warnings: &mut Vec<String>) -> TreeGraph {
    let (l, d) = (units.length.unwrap_or(1.0), units.diameter.or(units.length).unwrap_or(1.0));
    warnings.push(format!("units overridden: coordinates x{l}, radii x{d} of the {} file's values", format.name()));
    let mut raw = RawTree::from(g.clone());
    for n in &mut raw.nodes {
        n.position *= l as f32;
        n.radius *= d as f32;
    }
    for lf in &mut raw.leaves {
        lf.position *= l as f32;
        lf.area *= (l * l) as f32;
    }
    TreeGraph::from_parents(raw).map(|b| b.graph).unwrap_or_else(|_| g.clone())
}

/// Slenderest real trunks: height over base diameter, below which a warning says
/// the diameters are probably in a unit 10× too large (baobabs reach ≈ 2.5–4; the
/// stoutest conifers and broadleaves ≈ 10).
pub const MIN_SLENDERNESS: f32 = 3.0;

/// Largest plausible form factor V / (π r0² H): the wood of a whole tree against
/// the cylinder of its base radius and height (stems alone 0.4–0.6; with a big
/// crown up to ≈ 1).
pub const MAX_FORM_FACTOR: f64 = 2.0;

/// Warnings about a tree whose size is implausible for a real tree: a trunk too
/// thick for its height (H / D < [`MIN_SLENDERNESS`]), or more wood than
/// [`MAX_FORM_FACTOR`] times its base cylinder. Each says what it measured and the
/// usual cause (diameters in mm read as cm).
pub fn plausibility_warnings(g: &TreeGraph) -> Vec<String> {
    let mut w = Vec::new();
    let h = g.height();
    let d = 2.0 * g.node(0).radius;
    if h > 0.0 && h < MIN_SLENDERNESS * d {
        w.push(format!(
            "implausible size: the trunk base is {:.3} m thick for a {:.3} m tall tree (height/diameter {:.2}, real \
             trees > {MIN_SLENDERNESS}); are the diameters in a smaller unit than the coordinates (MTG: \
             `# diameter_units: mm`, a .drf with DiameterUnit, or --units cm,mm)?",
            d,
            h,
            h / d
        ));
    }
    let v = g.wood_volume();
    let cyl = std::f64::consts::PI * (g.node(0).radius as f64).powi(2) * h as f64;
    if cyl > 0.0 && v > MAX_FORM_FACTOR * cyl {
        w.push(format!(
            "implausible size: {:.4} m³ of wood ({:.0} kg at 600 kg/m³) is {:.1}x the cylinder of the trunk base \
             radius and tree height (real trees < {MAX_FORM_FACTOR}); are branch radii too large, or the root not at \
             the trunk base?",
            v,
            v * 600.0,
            v / cyl
        ));
    }
    w
}

/// Converts a Z-up point or direction to treefire's Y-up frame:
/// (x, y, z) → (x, z, −y), a rotation of −90° about X (right-handed kept).
pub fn z_up_to_y_up(p: [f64; 3]) -> [f64; 3] {
    [p[0], p[2], -p[1]]
}

/// Maps byte offsets of a text to 1-based line numbers in O(log n).
#[derive(Debug, Clone)]
pub struct LineIndex {
    newlines: Vec<usize>,
}

impl LineIndex {
    /// Indexes the line breaks of `text`.
    pub fn new(text: &str) -> Self {
        LineIndex { newlines: text.bytes().enumerate().filter(|&(_, b)| b == b'\n').map(|(i, _)| i).collect() }
    }

    /// 1-based line of byte `offset`.
    pub fn line(&self, offset: usize) -> usize {
        1 + self.newlines.partition_point(|&nl| nl < offset)
    }
}

/// Pipe-model radii from the tips (Shinozaki et al. 1964; da Vinci's rule with
/// exponent 2), for files that give no radius: a tip without a given radius gets `tip_radius`, an inner
/// node without one gets r = √(Σ r_child²). Nodes with `given[i] = Some(r)`
/// keep r, and that r is what their parent sees. `parents` must be acyclic;
/// runs in O(n) without recursion. Returns one radius per node.
pub fn pipe_model_radii(parents: &[Option<usize>], given: &[Option<f64>], tip_radius: f64) -> Vec<f64> {
    let n = parents.len();
    // Post-order by peeling tips: count children, then process nodes whose
    // children are all done.
    let mut pending = vec![0u32; n];
    for p in parents.iter().flatten() {
        pending[*p] += 1;
    }
    let mut sum_sq = vec![0.0f64; n];
    let mut radius = vec![0.0f64; n];
    let mut stack: Vec<usize> = (0..n).filter(|&i| pending[i] == 0).collect();
    while let Some(i) = stack.pop() {
        let r = match given.get(i).copied().flatten() {
            Some(r) => r,
            None if sum_sq[i] > 0.0 => sum_sq[i].sqrt(),
            None => tip_radius,
        };
        radius[i] = r;
        if let Some(p) = parents[i] {
            sum_sq[p] += r * r;
            pending[p] -= 1;
            if pending[p] == 0 {
                stack.push(p);
            }
        }
    }
    radius
}

#[cfg(test)]
mod helper_tests {
    use super::*;

    #[test]
    fn line_index_counts_lines() {
        let idx = LineIndex::new("a\nbc\n\nd");
        assert_eq!(idx.line(0), 1);
        assert_eq!(idx.line(1), 1);
        assert_eq!(idx.line(2), 2);
        assert_eq!(idx.line(5), 3);
        assert_eq!(idx.line(6), 4);
    }

    #[test]
    fn pipe_model_sums_squares_from_tips() {
        // 0 ← 1 ← {2, 3}; 3 has a given radius.
        let parents = [None, Some(0), Some(1), Some(1)];
        let r = pipe_model_radii(&parents, &[None, None, None, Some(0.004)], 0.003);
        assert!((r[2] - 0.003).abs() < 1e-12);
        assert!((r[3] - 0.004).abs() < 1e-12);
        assert!((r[1] - 0.005).abs() < 1e-12);
        assert!((r[0] - 0.005).abs() < 1e-12);
        assert_eq!(z_up_to_y_up([1.0, 2.0, 3.0]), [1.0, 3.0, -2.0]);
    }
}
