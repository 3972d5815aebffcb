//! TreeQSM cylinder tables `cyl_data_*.txt` (`docs/formats.md`, "TreeQSM cylinders").
//!
//! One cylinder per row, 15 columns, no header: radius, length, start x y z,
//! axis x y z, parent, extension, branch, branch order, position in branch,
//! added, unmodified radius. Metres, Z-up; ids are 1-based row numbers, parent
//! 0 = none. Each cylinder becomes an edge ending at start + axis·length. A
//! child starting partway along its parent (a branch on the parent's surface)
//! hangs from a split node inserted at the nearest point of the parent's axis.

use std::path::Path;

use glam::Vec3;

use super::{finish, z_up_to_y_up, ImportError, LoadedTree, TreeFormat};
use crate::tree::graph::{RawTree, TreeNode};

/// Number of columns of a TreeQSM cylinder row.
pub const COLUMNS: usize = 15;

/// A child whose attachment point lies within this fraction of the parent's
/// length from one of its ends connects to that end node instead of a split
/// node (1 %: TreeQSM continuations start exactly at the parent's end, branches
/// rarely within 1 % of it).
pub const END_SNAP_FRACTION: f64 = 0.01;

struct Cylinder {
    radius: f64,
    length: f64,
    start: [f64; 3],
    /// Unit axis.
    axis: [f64; 3],
    /// 0-based parent row, if any.
    parent: Option<usize>,
    line: usize,
}

/// Parses a TreeQSM cylinder table. Errors name the file and the line of the row.
pub fn parse(path: &Path, text: &str) -> Result<LoadedTree, ImportError> {
    let mut warnings = Vec::new();
    let mut rows: Vec<(usize, Vec<f64>)> = Vec::new();
    for (k, line) in text.lines().enumerate() {
        let ln = k + 1;
        let body = line.trim();
        if body.is_empty() || body.starts_with('#') {
            continue;
        }
        let fields: Vec<&str> = body.split(['\t', ' ', ',', ';']).filter(|s| !s.is_empty()).collect();
        if rows.is_empty() && fields.len() == COLUMNS && fields.iter().all(|f| f.parse::<f64>().is_err()) {
            warnings.push(format!("line {ln}: skipped a header line"));
            continue;
        }
        if fields.len() != COLUMNS {
            return Err(ImportError::parse(
                path,
                ln,
                format!(
                    "expected {COLUMNS} columns (radius, length, start xyz, axis xyz, parent, …), got {}",
                    fields.len()
                ),
            ));
        }
        let mut vals = Vec::with_capacity(COLUMNS);
        for (c, f) in fields.iter().enumerate() {
            match f.parse::<f64>() {
                Ok(v) if v.is_finite() => vals.push(v),
                _ => {
                    return Err(ImportError::parse(
                        path,
                        ln,
                        format!("column {} ({}): `{}` is not a finite number", c + 1, column_name(c), short(f)),
                    ))
                }
            }
        }
        rows.push((ln, vals));
    }
    if rows.is_empty() {
        return Err(ImportError::invalid(path, "no cylinder rows"));
    }
    let n = rows.len();
    let mut cyls = Vec::with_capacity(n);
    for (i, (ln, v)) in rows.iter().enumerate() {
        let ln = *ln;
        let (radius, length) = (v[0], v[1]);
        if radius <= 0.0 {
            return Err(ImportError::parse(path, ln, format!("cylinder {}: radius must be > 0, got {radius}", i + 1)));
        }
        // Zero-length cylinders occur in TreeQSM output; their end node coincides
        // with the start and is merged (reported as a repair).
        if length < 0.0 {
            return Err(ImportError::parse(path, ln, format!("cylinder {}: length must be >= 0, got {length}", i + 1)));
        }
        let a = [v[5], v[6], v[7]];
        let norm = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
        if !(norm > 1e-12 && norm.is_finite()) {
            return Err(ImportError::parse(path, ln, format!("cylinder {}: axis is zero", i + 1)));
        }
        let p = v[8];
        if p.fract() != 0.0 || p < 0.0 || p > n as f64 {
            return Err(ImportError::parse(
                path,
                ln,
                format!("cylinder {}: parent {p} is not a row number in 0..={n}", i + 1),
            ));
        }
        let parent = (p as usize).checked_sub(1);
        if parent == Some(i) {
            return Err(ImportError::parse(path, ln, format!("cylinder {} is its own parent", i + 1)));
        }
        cyls.push(Cylinder {
            radius,
            length,
            start: z_up_to_y_up([v[2], v[3], v[4]]),
            axis: z_up_to_y_up([a[0] / norm, a[1] / norm, a[2] / norm]),
            parent,
            line: ln,
        });
    }
    let parents: Vec<Option<usize>> = cyls.iter().map(|c| c.parent).collect();
    if let Some(i) = super::json::find_cycle(&parents) {
        return Err(ImportError::parse(path, cyls[i].line, format!("cylinder {}: parent links form a cycle", i + 1)));
    }

    // Pieces: each parent-0 cylinder roots one; keep the one with most wood.
    let piece = piece_roots(&parents);
    let mut volume = vec![0.0f64; n];
    for (i, c) in cyls.iter().enumerate() {
        volume[piece[i]] += std::f64::consts::PI * c.radius * c.radius * c.length;
    }
    let roots: Vec<usize> = (0..n).filter(|&i| parents[i].is_none()).collect();
    let keep = *roots
        .iter()
        .max_by(|&&a, &&b| volume[a].total_cmp(&volume[b]).then(b.cmp(&a)))
        .ok_or_else(|| ImportError::invalid(path, "no cylinder without a parent (parent 0)"))?;
    if roots.len() > 1 {
        let total: f64 = roots.iter().map(|&r| volume[r]).sum();
        warnings.push(format!(
            "{} disconnected pieces (parent 0); kept the one starting at line {} with {:.4} of {:.4} m³ of wood",
            roots.len(),
            cyls[keep].line,
            volume[keep],
            total
        ));
    }

    // Attachment of each kept child on its parent's axis: fraction t in [0, 1].
    let mut attach: Vec<(usize, f64, usize)> = Vec::new(); // (parent, t, child)
    for (i, c) in cyls.iter().enumerate() {
        if piece[i] != keep {
            continue;
        }
        if let Some(p) = c.parent {
            let q = &cyls[p];
            let d = [c.start[0] - q.start[0], c.start[1] - q.start[1], c.start[2] - q.start[2]];
            let along = d[0] * q.axis[0] + d[1] * q.axis[1] + d[2] * q.axis[2];
            let t = if q.length > 0.0 { (along / q.length).clamp(0.0, 1.0) } else { 1.0 };
            attach.push((p, t, i));
        }
    }
    attach.sort_by(|a, b| a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)));

    // Nodes: end node of every kept cylinder at its row index slot, then the
    // root's start node, then split nodes.
    // Relative to the base of the kept piece, in f64: site coordinates (z ≈ 250 m)
    // would keep only ~30 µm of resolution in f32 (the graph is recentred anyway).
    let point = |c: &Cylinder, t: f64| -> Vec3 {
        let s = t * c.length;
        Vec3::new(
            (c.start[0] + c.axis[0] * s) as f32,
            (c.start[1] + c.axis[1] * s) as f32,
            (c.start[2] + c.axis[2] * s) as f32,
        )
    };
    let mut nodes: Vec<TreeNode> = Vec::with_capacity(n + 1);
    let mut node_line: Vec<usize> = Vec::with_capacity(n + 1);
    let mut end_node = vec![usize::MAX; n];
    for (i, c) in cyls.iter().enumerate() {
        if piece[i] == keep {
            end_node[i] = nodes.len();
            nodes.push(TreeNode { position: point(c, 1.0), radius: c.radius as f32 });
            node_line.push(c.line);
        }
    }
    let mut parents_out: Vec<Option<usize>> = vec![None; nodes.len()];
    let root_start = nodes.len();
    nodes.push(TreeNode { position: point(&cyls[keep], 0.0), radius: cyls[keep].radius as f32 });
    node_line.push(cyls[keep].line);
    parents_out.push(None);

    // Each kept cylinder p is the chain start(p) → split_1 … split_m → end(p).
    // `first_on_edge[p]` is the node right after start(p); `start_node[c]` is
    // where child c leaves from (NONE: p's own start, resolved below).
    const NONE: usize = usize::MAX;
    let mut first_on_edge: Vec<usize> = end_node.clone();
    let mut start_node = vec![NONE; n];
    start_node[keep] = root_start;
    let mut k = 0;
    while k < attach.len() {
        let p = attach[k].0;
        let mut j = k;
        while j < attach.len() && attach[j].0 == p {
            j += 1;
        }
        let mut last_split: Option<(f64, usize)> = None;
        for &(_, t, child) in &attach[k..j] {
            start_node[child] = if t >= 1.0 - END_SNAP_FRACTION {
                end_node[p]
            } else if t <= END_SNAP_FRACTION {
                NONE
            } else {
                match last_split {
                    Some((ts, ns)) if (t - ts) * cyls[p].length < 1e-6 => ns,
                    _ => {
                        let ns = nodes.len();
                        nodes.push(TreeNode { position: point(&cyls[p], t), radius: cyls[p].radius as f32 });
                        node_line.push(cyls[p].line);
                        match last_split {
                            Some((_, prev)) => parents_out.push(Some(prev)),
                            None => {
                                parents_out.push(None); // start(p), set below
                                first_on_edge[p] = ns;
                            }
                        }
                        last_split = Some((t, ns));
                        ns
                    }
                }
            };
        }
        if let Some((_, last)) = last_split {
            parents_out[end_node[p]] = Some(last);
        }
        k = j;
    }
    // A child snapped to its parent's start leaves from the parent's start
    // node, which may itself be such a snap: resolve iteratively.
    let mut chain = Vec::new();
    for i in 0..n {
        if piece[i] != keep || start_node[i] != NONE {
            continue;
        }
        let mut c = i;
        while start_node[c] == NONE {
            chain.push(c);
            match cyls[c].parent {
                Some(p) => c = p,
                None => break,
            }
        }
        let s = start_node[c];
        for &x in &chain {
            start_node[x] = s;
        }
        chain.clear();
    }
    for i in 0..n {
        if piece[i] == keep {
            parents_out[first_on_edge[i]] = Some(start_node[i]);
        }
    }
    finish(path, RawTree { nodes, parents: parents_out, leaves: Vec::new() }, &node_line, warnings, TreeFormat::TreeQsm)
}

/// For each cylinder, the root cylinder of its piece. Parents must be acyclic.
fn piece_roots(parents: &[Option<usize>]) -> Vec<usize> {
    let n = parents.len();
    let mut root = vec![usize::MAX; n];
    let mut chain = Vec::new();
    for i in 0..n {
        let mut c = i;
        while root[c] == usize::MAX {
            chain.push(c);
            match parents[c] {
                Some(p) => c = p,
                None => {
                    root[c] = c;
                    break;
                }
            }
        }
        let r = root[c];
        for &x in &chain {
            root[x] = r;
        }
        chain.clear();
    }
    root
}

fn column_name(c: usize) -> &'static str {
    const NAMES: [&str; COLUMNS] = [
        "radius",
        "length",
        "start x",
        "start y",
        "start z",
        "axis x",
        "axis y",
        "axis z",
        "parent",
        "extension",
        "branch",
        "branch order",
        "position in branch",
        "added",
        "unmodified radius",
    ];
    NAMES[c]
}

fn short(s: &str) -> String {
    s.chars().take(24).collect()
}
