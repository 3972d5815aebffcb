use super::*;

/// The corner rule per corner, as a plain loop: the reference of
/// [`weights`] (whose interior fast path must give the same bits).
fn weights_reference(d: Dims, h: f32, p: Vec3) -> Option<Corners> {
    if !inside(d, h, p) {
        return None;
    }
    let g = p / h - Vec3::splat(0.5);
    let ((bx, tx), (by, ty), (bz, tz)) = (split(g.x), split(g.y), split(g.z));
    let n = [d.nx as isize, d.ny as isize, d.nz as isize];
    let mut out = Corners { idx: [0; 8], w: [0.0; 8], valid: 0 };
    let mut sum = 0.0;
    for c in 0..8 {
        let (dx, dy, dz) = ((c & 1) as isize, ((c >> 1) & 1) as isize, (c >> 2) as isize);
        let (i, j, k) = (bx + dx, by + dy, bz + dz);
        let wx = if dx == 1 { tx } else { 1.0 - tx };
        let wy = if dy == 1 { ty } else { 1.0 - ty };
        let wz = if dz == 1 { tz } else { 1.0 - tz };
        if i >= 0 && j >= 0 && k >= 0 && i < n[0] && j < n[1] && k < n[2] {
            out.idx[c] = d.idx(i as usize, j as usize, k as usize);
            out.w[c] = wx * wy * wz;
            out.valid |= 1 << c;
            sum += wx * wy * wz;
        }
    }
    (sum > 0.0).then(|| {
        out.w = div8(out.w, 1.0, sum);
        out
    })
}

#[test]
fn splat_weights_match_the_per_corner_rule() {
    // Points everywhere in a small box, most within a cell of a wall or
    // corner (partial corner sets), and some exactly on cell centres.
    let (d, h) = (Dims::new(5, 4, 6), 0.1f32);
    let mut seed = 0x243f_6a88u32;
    let mut rnd = || {
        seed ^= seed << 13;
        seed ^= seed >> 17;
        seed ^= seed << 5;
        seed as f32 / u32::MAX as f32
    };
    let size = Vec3::new(0.5, 0.4, 0.6);
    for n in 0..20_000 {
        let mut p = Vec3::new(rnd(), rnd(), rnd()) * size * 1.1 - Vec3::splat(0.02);
        if n % 7 == 0 {
            p = (Vec3::new((rnd() * 5.0).floor(), (rnd() * 4.0).floor(), (rnd() * 6.0).floor()) + 0.5) * h;
        }
        let (a, b) = (weights(d, h, p), weights_reference(d, h, p));
        assert_eq!(a.is_some(), b.is_some(), "{p}");
        if let (Some(a), Some(b)) = (a, b) {
            assert_eq!(a.valid, b.valid, "{p}");
            for c in (0..8).filter(|c| a.valid & (1 << c) != 0) {
                assert_eq!((a.idx[c], a.w[c].to_bits()), (b.idx[c], b.w[c].to_bits()), "{p}, corner {c}");
            }
        }
        // The interior path: only for points with all eight corners,
        // the same cells and weights, and the same additions into runs
        // that hold all, some or none of the corners.
        // (Hot points passed `inside` first, as here.)
        match (inside(d, h, p).then(|| interior_weights(d, h, p)).flatten(), b) {
            (Some(w), Some(b)) => {
                assert_eq!(b.valid, u8::MAX, "{p}");
                let off = interior_offsets(d);
                let wb = [w.w[0].to_array(), w.w[1].to_array()].concat();
                for c in 0..8 {
                    assert_eq!((w.base + off[c], wb[c].to_bits()), (b.idx[c], b.w[c].to_bits()), "{p}, corner {c}");
                }
                let val = [1.0f32, -2.5, 3.25, 1e-3, 7.0, -0.125, 2.0, 9.5];
                let v = (Vec4::from_slice(&val[..4]), Vec4::from_slice(&val[4..]));
                let (lo, len) =
                    [(0, d.len()), (b.idx[3], 9), (b.idx[0] + 1, d.slab()), (b.idx[7], 1), (0, b.idx[0])][n % 5];
                let start: Vec<f32> = (0..len).map(|q| q as f32 * 0.37 - 4.0).collect();
                let (mut x, mut y) = (start.clone(), start);
                scatter_interior(&mut x, lo, &w, v, d);
                scatter(&mut y, lo, &b, &val);
                assert_eq!(
                    x.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                    y.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                    "{p}, run {lo}+{len}"
                );
            }
            (Some(_), None) => panic!("{p}: interior weights for a point outside"),
            (None, Some(b)) => assert!(b.valid != u8::MAX, "{p}: an interior point missed"),
            (None, None) => {}
        }
    }
}

#[test]
#[cfg(target_arch = "x86_64")]
fn sse2_helpers_match_the_scalar_references_bit_for_bit() {
    // Coordinates from −1 (the lowest a point inside the box reaches) up,
    // integers, just below and above them, and ragged grid sizes.
    let gs = [-1.0f32, -0.5, -1e-7, 0.0, 1e-7, 0.999_999_9, 1.0, 2.5, 7.75, 63.999_996, 1e5];
    for (n, &x) in gs.iter().enumerate() {
        for &y in &gs {
            let g = Vec3::new(x, y, gs[(n * 7) % gs.len()]);
            let (a, b) = (sse2::split3(g), split3_scalar(g));
            let bits = |s: ((isize, f32), (isize, f32), (isize, f32))| {
                [(s.0 .0, s.0 .1.to_bits()), (s.1 .0, s.1 .1.to_bits()), (s.2 .0, s.2 .1.to_bits())]
            };
            assert_eq!(bits(a), bits(b), "{g}");
        }
    }
    for d in [Dims::new(2, 2, 2), Dims::new(3, 5, 2), Dims::new(7, 3, 4)] {
        let off = interior_offsets(d);
        let val = (Vec4::new(1.0, -2.5, 3.25, 1e-3), Vec4::new(7.0, -0.125, f32::MIN_POSITIVE, -0.0));
        let start: Vec<f32> = (0..=off[7]).map(|q| q as f32 * 0.37 - 4.0).collect();
        let (mut x, mut y) = (start.clone(), start);
        // SAFETY: `x` holds cells 0..=off[7]; `off` are `interior_offsets`.
        unsafe { sse2::add_corners(&mut x, &off, val) };
        add_corners_scalar(&mut y, &off, val);
        assert_eq!(
            x.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
            y.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
        );
    }
}
