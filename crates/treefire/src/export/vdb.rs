//! OpenVDB (`.vdb`) writer for float grids: file format version 224
//! (OpenVDB 7–12 read it), uncompressed, one or more grids per file, each a
//! standard `Tree_float_5_4_3` (root → 32³ internal → 16³ internal → 8³ leaf).
//!
//! Layout, as OpenVDB's `io/Archive.cc`, `tree/RootNode.h`,
//! `tree/InternalNode.h`, `tree/LeafNode.h`, `io/Compression.h` and
//! `math/Maps.h` read it (all integers little endian):
//! - header: magic `0x56444220` (i64), file version (u32), library major and
//!   minor (u32), "has grid offsets" (u8 = 1), the UUID as 36 ASCII characters;
//! - file metadata (a MetaMap), grid count (i32);
//! - per grid: name, type and instance-parent strings (u32 length + bytes),
//!   the grid, block and end offsets (3 × i64, absolute), then at the grid
//!   offset: compression flags (u32 = 0: none), the grid's MetaMap, the
//!   transform (`UniformScaleTranslateMap`: translation, scale, voxel size,
//!   1/scale, 1/scale², 1/(2·scale), each 3 × f64), the topology and, at the
//!   block offset, the leaf buffers;
//! - topology: buffer count (i32 = 1), root background (f32), tile count and
//!   child count (u32), then per root child its origin (3 × i32) and the
//!   32³ node: child mask, value mask (bit words, u64), a per-node-values
//!   flag (u8 = 6: all values follow) and its 32768 tile values, then its
//!   16³ children likewise (4096 values), each followed by its leaves' value
//!   masks; buffers: per leaf, in the same order, value mask, flag 6 and 512 values.
//!
//! Within a node the child or voxel offset is x-major: `(x << 2L) | (y << L) | z`
//! for a node of 2^L children a side, so z varies fastest. Voxel (i, j, k) of
//! the dense input becomes VDB index (i, j, k); its centre lies at
//! `first_centre + (i, j, k)·voxel_size` (OpenVDB puts integer index
//! coordinates at voxel centres). Voxels within `tolerance` of the background
//! are inactive and read back as the background; a leaf is written only if it
//! has an active voxel.

use std::collections::BTreeMap;
use std::path::Path;

use super::npy::ExportError;

/// File format version written (OPENVDB_FILE_VERSION of OpenVDB 7–10).
pub const FILE_VERSION: u32 = 224;
/// Library version recorded in the header (the layout is OpenVDB 10's).
const LIBRARY_VERSION: [u32; 2] = [10, 0];
/// `OPENVDB_MAGIC`.
const MAGIC: i64 = 0x5644_4220;
/// `NO_MASK_AND_ALL_VALS`: every value of the node follows, no selection mask.
const ALL_VALUES: u8 = 6;
/// Grid type of a standard float grid.
pub const FLOAT_GRID_TYPE: &str = "Tree_float_5_4_3";

/// Log2 of the leaf side (8 voxels), the lower internal node side in leaves
/// (16) and the upper one in lower nodes (32).
const LEAF_LOG2: u32 = 3;
const LOWER_LOG2: u32 = 4;
const UPPER_LOG2: u32 = 5;
/// Voxels a side of a lower (16³ leaves = 128 voxels) and upper (4096 voxels) node.
const LOWER_VOXELS_LOG2: u32 = LEAF_LOG2 + LOWER_LOG2;
const UPPER_VOXELS_LOG2: u32 = LOWER_VOXELS_LOG2 + UPPER_LOG2;

/// A metadata value (the OpenVDB types we need).
#[derive(Debug, Clone, PartialEq)]
pub enum Meta {
    /// `string`.
    Str(String),
    /// `float`.
    Float(f32),
    /// `double`.
    Double(f64),
    /// `bool`.
    Bool(bool),
    /// `int64`.
    Int64(i64),
    /// `vec3i`.
    Vec3i([i32; 3]),
}

impl Meta {
    fn type_name(&self) -> &'static str {
        match self {
            Meta::Str(_) => "string",
            Meta::Float(_) => "float",
            Meta::Double(_) => "double",
            Meta::Bool(_) => "bool",
            Meta::Int64(_) => "int64",
            Meta::Vec3i(_) => "vec3i",
        }
    }

    fn value_bytes(&self) -> Vec<u8> {
        match self {
            Meta::Str(s) => s.as_bytes().to_vec(),
            Meta::Float(v) => v.to_le_bytes().to_vec(),
            Meta::Double(v) => v.to_le_bytes().to_vec(),
            Meta::Bool(b) => vec![*b as u8],
            Meta::Int64(v) => v.to_le_bytes().to_vec(),
            Meta::Vec3i(v) => v.iter().flat_map(|c| c.to_le_bytes()).collect(),
        }
    }
}

/// A dense float field to write as one VDB grid.
#[derive(Debug, Clone)]
pub struct FloatGrid<'a> {
    /// Grid name (e.g. "density", "temperature").
    pub name: &'a str,
    /// Values, x fastest (`i + nx·(j + ny·k)`), as the fire solver stores them.
    pub data: &'a [f32],
    /// Cells along x, y, z.
    pub dims: [usize; 3],
    /// Voxel size, m.
    pub voxel_size: f64,
    /// World position of the centre of voxel (0, 0, 0), m.
    pub first_centre: [f64; 3],
    /// Background (the value outside the grid and of inactive voxels).
    pub background: f32,
    /// Voxels with |value − background| ≤ tolerance are inactive (≥ 0).
    pub tolerance: f32,
    /// Grid class: "fog volume", "level set" or "unknown".
    pub class: &'a str,
    /// Extra grid metadata (units, ambient temperature, …).
    pub meta: Vec<(String, Meta)>,
}

/// One 8³ leaf: origin (voxel index of its minimum corner), active mask, values.
struct Leaf {
    mask: [u64; 8],
    values: Vec<f32>,
}

/// The sparse tree: upper-node origin → upper child offset → lower child offset → leaf.
type Tree = BTreeMap<[i32; 3], BTreeMap<usize, BTreeMap<usize, Leaf>>>;

/// Inclusive index bounds (min, max) of the active voxels.
type IndexBox = ([i32; 3], [i32; 3]);

/// Offset of the child holding voxel `c` within a node of 2^`log2` children a
/// side whose children span 2^`child_log2` voxels (x-major, z fastest).
fn child_offset(c: [i32; 3], log2: u32, child_log2: u32) -> usize {
    let side = (1i32 << (log2 + child_log2)) - 1;
    let [x, y, z] = c.map(|v| ((v & side) >> child_log2) as usize);
    (x << (2 * log2)) | (y << log2) | z
}

/// Builds the sparse tree of the active voxels; returns it with the active
/// voxel count and bounding box.
fn build_tree(g: &FloatGrid) -> (Tree, u64, Option<IndexBox>) {
    let [nx, ny, nz] = g.dims;
    let n_leaf = |n: usize| n.div_ceil(8);
    let mut tree = Tree::new();
    let mut count = 0u64;
    let mut bbox: Option<IndexBox> = None;
    for lx in 0..n_leaf(nx) {
        for ly in 0..n_leaf(ny) {
            for lz in 0..n_leaf(nz) {
                let origin = [8 * lx as i32, 8 * ly as i32, 8 * lz as i32];
                let mut leaf = Leaf { mask: [0; 8], values: vec![g.background; 512] };
                let mut any = false;
                for x in 0..8 {
                    for y in 0..8 {
                        for z in 0..8 {
                            let (i, j, k) = (8 * lx + x, 8 * ly + y, 8 * lz + z);
                            if i >= nx || j >= ny || k >= nz {
                                continue;
                            }
                            let v = g.data[i + nx * (j + ny * k)];
                            if !v.is_finite() || (v - g.background).abs() <= g.tolerance {
                                continue;
                            }
                            let at = (x << 6) | (y << 3) | z;
                            leaf.values[at] = v;
                            leaf.mask[at >> 6] |= 1 << (at & 63);
                            any = true;
                            count += 1;
                            let c = [i as i32, j as i32, k as i32];
                            bbox = Some(match bbox {
                                None => (c, c),
                                Some((lo, hi)) => {
                                    ([0, 1, 2].map(|a| lo[a].min(c[a])), [0, 1, 2].map(|a| hi[a].max(c[a])))
                                }
                            });
                        }
                    }
                }
                if any {
                    let upper = origin.map(|v| v & !((1 << UPPER_VOXELS_LOG2) - 1));
                    let u = child_offset(origin, UPPER_LOG2, LOWER_VOXELS_LOG2);
                    let l = child_offset(origin, LOWER_LOG2, LEAF_LOG2);
                    tree.entry(upper).or_default().entry(u).or_default().insert(l, leaf);
                }
            }
        }
    }
    (tree, count, bbox)
}

/// Little-endian byte sink.
struct Out(Vec<u8>);

impl Out {
    fn u8(&mut self, v: u8) {
        self.0.push(v);
    }
    fn u32(&mut self, v: u32) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn i32(&mut self, v: i32) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn i64(&mut self, v: i64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn f32s(&mut self, v: &[f32]) {
        for x in v {
            self.0.extend_from_slice(&x.to_le_bytes());
        }
    }
    fn f64s(&mut self, v: &[f64]) {
        for x in v {
            self.0.extend_from_slice(&x.to_le_bytes());
        }
    }
    fn words(&mut self, w: &[u64]) {
        for x in w {
            self.0.extend_from_slice(&x.to_le_bytes());
        }
    }
    fn string(&mut self, s: &str) {
        self.u32(s.len() as u32);
        self.0.extend_from_slice(s.as_bytes());
    }
    fn meta_map(&mut self, meta: &BTreeMap<String, Meta>) {
        self.u32(meta.len() as u32);
        for (k, v) in meta {
            self.string(k);
            self.string(v.type_name());
            let b = v.value_bytes();
            self.u32(b.len() as u32);
            self.0.extend_from_slice(&b);
        }
    }
    fn pos(&self) -> i64 {
        self.0.len() as i64
    }
}

/// Writes an internal node's masks and tile values: children at `children`
/// (sorted offsets), tiles inactive at the background (0 under a child).
fn internal_node(out: &mut Out, log2: u32, children: impl Iterator<Item = usize> + Clone, background: f32) {
    let n = 1usize << (3 * log2);
    let mut child_mask = vec![0u64; n / 64];
    for c in children.clone() {
        child_mask[c >> 6] |= 1 << (c & 63);
    }
    out.words(&child_mask);
    out.words(&vec![0u64; n / 64]);
    out.u8(ALL_VALUES);
    let mut values = vec![background; n];
    for c in children {
        values[c] = 0.0;
    }
    out.f32s(&values);
}

/// Appends one grid (descriptor, metadata, transform, topology, buffers).
fn write_grid(out: &mut Out, g: &FloatGrid) {
    let (tree, count, bbox) = build_tree(g);
    out.string(g.name);
    out.string(FLOAT_GRID_TYPE);
    out.string(""); // not an instance
    let offsets_at = out.0.len();
    out.i64(0);
    out.i64(0);
    out.i64(0);
    let grid_pos = out.pos();
    out.u32(0); // compression: none

    let mut meta: BTreeMap<String, Meta> = g.meta.iter().cloned().collect();
    meta.insert("name".into(), Meta::Str(g.name.into()));
    meta.insert("class".into(), Meta::Str(g.class.into()));
    meta.insert("file_compression".into(), Meta::Str("none".into()));
    meta.insert("is_saved_as_half_float".into(), Meta::Bool(false));
    meta.insert("file_voxel_count".into(), Meta::Int64(count as i64));
    let leaves: usize = tree.values().flat_map(|u| u.values()).map(|l| l.len()).sum();
    meta.insert("file_mem_bytes".into(), Meta::Int64((leaves * (512 * 4 + 64)) as i64));
    if let Some((lo, hi)) = bbox {
        meta.insert("file_bbox_min".into(), Meta::Vec3i(lo));
        meta.insert("file_bbox_max".into(), Meta::Vec3i(hi));
    }
    out.meta_map(&meta);

    let s = g.voxel_size;
    out.string("UniformScaleTranslateMap");
    out.f64s(&g.first_centre);
    out.f64s(&[s; 3]);
    out.f64s(&[s.abs(); 3]);
    out.f64s(&[1.0 / s; 3]);
    out.f64s(&[1.0 / (s * s); 3]);
    out.f64s(&[0.5 / s; 3]);

    out.i32(1); // buffer count
    out.f32s(&[g.background]);
    out.u32(0); // tiles
    out.u32(tree.len() as u32);
    for (origin, uppers) in &tree {
        for c in origin {
            out.i32(*c);
        }
        internal_node(out, UPPER_LOG2, uppers.keys().copied(), g.background);
        for lowers in uppers.values() {
            internal_node(out, LOWER_LOG2, lowers.keys().copied(), g.background);
            for leaf in lowers.values() {
                out.words(&leaf.mask);
            }
        }
    }
    let block_pos = out.pos();
    for leaf in tree.values().flat_map(|u| u.values()).flat_map(|l| l.values()) {
        out.words(&leaf.mask);
        out.u8(ALL_VALUES);
        out.f32s(&leaf.values);
    }
    let end_pos = out.pos();
    for (n, v) in [grid_pos, block_pos, end_pos].iter().enumerate() {
        out.0[offsets_at + 8 * n..offsets_at + 8 * n + 8].copy_from_slice(&v.to_le_bytes());
    }
}

/// A UUID (8-4-4-4-12 hex) derived from the contents, so equal inputs give
/// byte-identical files.
fn content_uuid(grids: &[FloatGrid]) -> String {
    let mut h = [0xcbf2_9ce4_8422_2325u64, 0x6c62_272e_07bb_0142u64];
    let mut eat = |b: u8| {
        for (n, x) in h.iter_mut().enumerate() {
            *x = (*x ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3 + 2 * n as u64);
        }
    };
    for g in grids {
        g.name.bytes().for_each(&mut eat);
        g.data.iter().flat_map(|v| v.to_le_bytes()).for_each(&mut eat);
    }
    let hex = format!("{:016x}{:016x}", h[0], h[1]);
    format!("{}-{}-{}-{}-{}", &hex[0..8], &hex[8..12], &hex[12..16], &hex[16..20], &hex[20..32])
}

/// The bytes of a `.vdb` file holding `grids`, with file metadata `file_meta`.
pub fn vdb_bytes(grids: &[FloatGrid], file_meta: &[(String, Meta)]) -> Vec<u8> {
    let mut out = Out(Vec::new());
    out.i64(MAGIC);
    out.u32(FILE_VERSION);
    out.u32(LIBRARY_VERSION[0]);
    out.u32(LIBRARY_VERSION[1]);
    out.u8(1); // has grid offsets
    out.0.extend_from_slice(content_uuid(grids).as_bytes());
    out.meta_map(&file_meta.iter().cloned().collect());
    out.i32(grids.len() as i32);
    for g in grids {
        write_grid(&mut out, g);
    }
    out.0
}

/// Writes `grids` to `path` atomically. Errors if a grid's data does not fill
/// its dims or its voxel size is not finite and positive.
pub fn write_vdb(path: &Path, grids: &[FloatGrid], file_meta: &[(String, Meta)]) -> Result<(), ExportError> {
    for g in grids {
        let ok_size = g.voxel_size.is_finite() && g.voxel_size > 0.0;
        if g.dims.iter().product::<usize>() != g.data.len() || !ok_size {
            return Err(ExportError::Shape { path: path.to_path_buf(), len: g.data.len(), shape: g.dims.to_vec() });
        }
    }
    super::npy::write_atomic(path, &vdb_bytes(grids, file_meta))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(data: &[f32], dims: [usize; 3]) -> FloatGrid<'_> {
        FloatGrid {
            name: "density",
            data,
            dims,
            voxel_size: 0.1,
            first_centre: [0.05, 0.05, 0.05],
            background: 0.0,
            tolerance: 0.0,
            class: "fog volume",
            meta: vec![],
        }
    }

    #[test]
    fn child_offsets_are_x_major() {
        assert_eq!(child_offset([0, 0, 1], LEAF_LOG2, 0), 1);
        assert_eq!(child_offset([0, 1, 0], LEAF_LOG2, 0), 8);
        assert_eq!(child_offset([1, 0, 0], LEAF_LOG2, 0), 64);
        assert_eq!(child_offset([8, 0, 0], LOWER_LOG2, LEAF_LOG2), 256);
        assert_eq!(child_offset([128, 0, 8], UPPER_LOG2, LOWER_VOXELS_LOG2), 1024);
        assert_eq!(child_offset([4096 + 8, 0, 0], LOWER_LOG2, LEAF_LOG2), 256);
    }

    #[test]
    fn empty_and_sparse_trees() {
        let zeros = vec![0.0; 20 * 20 * 20];
        let (t, n, b) = build_tree(&grid(&zeros, [20, 20, 20]));
        assert!(t.is_empty() && n == 0 && b.is_none());
        let mut d = zeros.clone();
        d[3 + 20 * (17 + 20 * 9)] = 2.0; // (3, 17, 9)
        d[19 + 20 * 20 * 19] = 1.0; // (19, 0, 19)
        let (t, n, b) = build_tree(&grid(&d, [20, 20, 20]));
        assert_eq!(n, 2);
        assert_eq!(b, Some(([3, 0, 9], [19, 17, 19])));
        let leaves: Vec<&Leaf> = t.values().flat_map(|u| u.values()).flat_map(|l| l.values()).collect();
        assert_eq!(leaves.len(), 2);
        let at = (3 << 6) | (1 << 3) | 1; // (3, 17, 9) in the leaf at (0, 16, 8)
        assert!(leaves.iter().any(|l| l.values[at] == 2.0 && l.mask[at >> 6] & (1 << (at & 63)) != 0));
    }

    #[test]
    fn header_offsets_and_sizes() {
        let mut d = vec![0.0; 10 * 10 * 10];
        d[0] = 1.0;
        let b = vdb_bytes(&[grid(&d, [10, 10, 10])], &[]);
        assert_eq!(&b[..8], &MAGIC.to_le_bytes());
        assert_eq!(u32::from_le_bytes(b[8..12].try_into().unwrap()), FILE_VERSION);
        assert_eq!(b[20], 1);
        let uuid = std::str::from_utf8(&b[21..57]).unwrap();
        assert_eq!(uuid.matches('-').count(), 4, "{uuid}");
        // file meta count 0, grid count 1, then the descriptor.
        assert_eq!(&b[57..61], &0u32.to_le_bytes());
        assert_eq!(&b[61..65], &1i32.to_le_bytes());
        let name_end = 65 + 4 + 7;
        let type_end = name_end + 4 + FLOAT_GRID_TYPE.len();
        let offs = type_end + 4;
        let rd = |at: usize| i64::from_le_bytes(b[at..at + 8].try_into().unwrap());
        assert_eq!(rd(offs) as usize, offs + 24, "grid data follows the offsets");
        assert_eq!(rd(offs + 16) as usize, b.len(), "end offset is the end of the file");
        // One leaf buffer: mask (64) + flag (1) + 512 values.
        assert_eq!(b.len() as i64 - rd(offs + 8), 64 + 1 + 2048);
        assert_eq!(vdb_bytes(&[grid(&d, [10, 10, 10])], &[]), b, "deterministic");
    }

    #[test]
    fn bad_shape_is_an_error() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.vdb");
        assert!(write_vdb(&p, &[grid(&[1.0; 7], [2, 2, 2])], &[]).is_err());
        assert!(!p.exists());
    }
}
