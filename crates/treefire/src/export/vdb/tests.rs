//! Unit tests of the VDB writer.
use super::*;

const RAW: WriteOptions = WriteOptions { compress: false, half: false };

fn grid(data: &[f32], dims: [usize; 3]) -> Grid<'_> {
    Grid {
        name: "density",
        values: Values::Float(data),
        active: None,
        dims,
        voxel_size: 0.1,
        first_centre: [0.05, 0.05, 0.05],
        background: [0.0; 3],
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
fn explicit_mask_and_vectors() {
    let v = vec![[0.0f32, 1.0, 0.0]; 4 * 4 * 4];
    let mut active = vec![false; v.len()];
    active[5] = true;
    let g = Grid { values: Values::Vec3(&v), active: Some(&active), ..grid(&[], [4, 4, 4]) };
    let (t, n, _) = build_tree(&g);
    assert_eq!(n, 1);
    let leaf = t.values().flat_map(|u| u.values()).flat_map(|l| l.values()).next().unwrap();
    assert_eq!(leaf.values.len(), 3 * 512);
    let at = (1 << 6) | (1 << 3); // voxel 5 = (1, 1, 0)
    assert_eq!(&leaf.values[3 * at..3 * at + 3], &[0.0, 1.0, 0.0]);
    assert_eq!(&leaf.values[..3], &[0.0; 3], "inactive voxels hold the background");
}

/// Offset of the grid, block and end offsets of the first grid, named `name`.
fn offsets(b: &[u8], name: &str, ty: &str) -> [i64; 3] {
    let offs = 65 + 4 + name.len() + 4 + ty.len() + 4;
    let rd = |at: usize| i64::from_le_bytes(b[at..at + 8].try_into().unwrap());
    [rd(offs), rd(offs + 8), rd(offs + 16)]
}

#[test]
fn header_offsets_and_sizes() {
    let mut d = vec![0.0; 10 * 10 * 10];
    d[0] = 1.0;
    let b = vdb_bytes(&[grid(&d, [10, 10, 10])], &[], RAW);
    assert_eq!(&b[..8], &MAGIC.to_le_bytes());
    assert_eq!(u32::from_le_bytes(b[8..12].try_into().unwrap()), FILE_VERSION);
    assert_eq!(b[20], 1);
    let uuid = std::str::from_utf8(&b[21..57]).unwrap();
    assert_eq!(uuid.matches('-').count(), 4, "{uuid}");
    // file meta count 0, grid count 1, then the descriptor.
    assert_eq!(&b[57..61], &0u32.to_le_bytes());
    assert_eq!(&b[61..65], &1i32.to_le_bytes());
    let [grid_at, block_at, end_at] = offsets(&b, "density", FLOAT_GRID_TYPE);
    let offs = 65 + 4 + 7 + 4 + FLOAT_GRID_TYPE.len() + 4;
    assert_eq!(grid_at as usize, offs + 24, "grid data follows the offsets");
    assert_eq!(&b[grid_at as usize..grid_at as usize + 4], &0u32.to_le_bytes(), "no compression");
    assert_eq!(end_at as usize, b.len(), "end offset is the end of the file");
    // One leaf buffer: mask (64) + flag (1) + 512 values.
    assert_eq!(b.len() as i64 - block_at, 64 + 1 + 2048);
    assert_eq!(vdb_bytes(&[grid(&d, [10, 10, 10])], &[], RAW), b, "deterministic");
}

#[test]
fn compressed_and_half_buffers() {
    let mut d = vec![0.0; 10 * 10 * 10];
    d[0] = 1.0;
    let opt = WriteOptions { compress: true, half: false };
    let b = vdb_bytes(&[grid(&d, [10, 10, 10])], &[], opt);
    let [grid_at, block_at, end_at] = offsets(&b, "density", FLOAT_GRID_TYPE);
    assert_eq!(&b[grid_at as usize..grid_at as usize + 4], &3u32.to_le_bytes(), "zip + active mask");
    // One leaf: mask, flag 0, chunk size −4 (zlib would not shrink 4 bytes), the value.
    let leaf = &b[block_at as usize..end_at as usize];
    assert_eq!(leaf.len(), 64 + 1 + 8 + 4);
    assert_eq!(leaf[64], NO_MASK_OR_INACTIVE_VALS);
    assert_eq!(&leaf[65..73], &(-4i64).to_le_bytes());
    assert_eq!(&leaf[73..], &1.0f32.to_le_bytes());
    // A full leaf of equal values shrinks.
    let full = vec![2.5f32; 8 * 8 * 8];
    let b = vdb_bytes(&[grid(&full, [8, 8, 8])], &[], opt);
    let [_, block_at, end_at] = offsets(&b, "density", FLOAT_GRID_TYPE);
    let n = i64::from_le_bytes(b[block_at as usize + 65..block_at as usize + 73].try_into().unwrap());
    assert!(n > 0 && (n as usize) < 2048 && end_at - block_at == 73 + n, "{n}");
    // Half floats: two bytes a value, uncompressed.
    let half = WriteOptions { compress: false, half: true };
    let b = vdb_bytes(&[grid(&d, [10, 10, 10])], &[], half);
    let [_, block_at, end_at] = offsets(&b, "density", "Tree_float_5_4_3_HalfFloat");
    assert_eq!(end_at - block_at, 64 + 1 + 1024);
    assert_eq!(&b[block_at as usize + 65..block_at as usize + 67], &0x3c00u16.to_le_bytes(), "1.0 as binary16");
    assert_eq!(stored(293.15, half), 293.25);
}

#[test]
fn bad_shape_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("a.vdb");
    assert!(write_vdb(&p, &[grid(&[1.0; 7], [2, 2, 2])], &[], RAW).is_err());
    let mask = [true; 3];
    let g = Grid { active: Some(&mask), ..grid(&[1.0; 8], [2, 2, 2]) };
    assert!(write_vdb(&p, &[g], &[], RAW).is_err());
    assert!(!p.exists());
}
