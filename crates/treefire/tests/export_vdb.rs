//! A VDB written by `export::vdb` and read back by OpenVDB itself (Debian's
//! `python3-openvdb`): grid names, class, background, transform (voxel size
//! and the world position of voxel centres), active voxel count and the value
//! of every voxel must match the dense input. Skipped (with a message) where
//! `pyopenvdb` is not installed; `.ci/run` installs it.

mod common;

use treefire::export::vdb::{write_vdb, FloatGrid, Meta};

const CHECK: &str = r#"
import sys, json
import pyopenvdb as vdb
path, expect_path = sys.argv[1], sys.argv[2]
exp = json.load(open(expect_path))
grids, meta = vdb.readAll(path)
print("openvdb", vdb.LIBRARY_VERSION, "file format", vdb.FILE_FORMAT_VERSION)
assert meta.get("creator") == "treefire test", meta
by = {g.name: g for g in grids}
assert sorted(by) == sorted(exp["grids"]), sorted(by)
for name, e in exp["grids"].items():
    g = by[name]
    assert g.gridClass == "fog volume", g.gridClass
    assert g.background == e["background"], g.background
    vs = g.transform.voxelSize()
    assert all(abs(v - e["dx"]) < 1e-12 for v in vs), vs
    for ijk, xyz in e["centres"]:
        w = g.transform.indexToWorld(tuple(ijk))
        assert all(abs(a - b) < 1e-9 for a, b in zip(w, xyz)), (ijk, w, xyz)
    assert g.activeVoxelCount() == e["active"], (g.activeVoxelCount(), e["active"])
    acc = g.getConstAccessor()
    for ijk, v in e["values"]:
        got = acc.getValue(tuple(ijk))
        assert got == v, (name, ijk, got, v)
    nx, ny, nz = e["dims"]
    try:
        import numpy as np
        a = np.zeros((nx, ny, nz), dtype=np.float32)
        g.copyToArray(a, ijk=(0, 0, 0))
        dense = np.array(e["dense"], dtype=np.float32).reshape((nz, ny, nx)).transpose(2, 1, 0)
        assert np.array_equal(a, dense), float(abs(a - dense).max())
        print(name, "all", a.size, "voxels match")
    except ImportError:
        print("numpy missing: checked sampled voxels only")
    assert g.metadata.get("units") == e["units"], g.metadata
print("ok")
"#;

fn field(dims: [usize; 3], f: impl Fn(usize, usize, usize) -> f32) -> Vec<f32> {
    let mut d = Vec::with_capacity(dims.iter().product());
    for k in 0..dims[2] {
        for j in 0..dims[1] {
            for i in 0..dims[0] {
                d.push(f(i, j, k));
            }
        }
    }
    d
}

#[test]
fn vdb_reads_back_in_openvdb() {
    let Some(py) = common::python_with(&["pyopenvdb"]) else {
        println!("skipped: no python with pyopenvdb (apt-get install python3-openvdb)");
        return;
    };
    // Larger than one 128³ lower node along x so two lower nodes and many
    // leaves are written; hot blob with an exactly-zero region around it.
    let dims = [150usize, 21, 13];
    let temp = field(dims, |i, j, k| {
        let r2 = (i as f32 - 120.0).powi(2) + (j as f32 - 10.0).powi(2) + (k as f32 - 6.0).powi(2);
        if r2 < 200.0 {
            800.0 * (-r2 / 50.0).exp() + 0.5
        } else {
            0.0
        }
    });
    let smoke = field(dims, |i, j, k| if (i + j + k) % 7 == 0 { (i * j) as f32 * 1e-3 } else { 0.0 });
    let dx = 0.0375f64;
    let origin = [-1.3f64, 0.0, 2.25];
    let first = origin.map(|o| o + 0.5 * dx);
    let grid = |name, data| FloatGrid {
        name,
        data,
        dims,
        voxel_size: dx,
        first_centre: first,
        background: 0.0,
        tolerance: 0.0,
        class: "fog volume",
        meta: vec![("units".into(), Meta::Str(format!("{name} units")))],
    };
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("fire.vdb");
    write_vdb(
        &path,
        &[grid("temperature", &temp), grid("density", &smoke)],
        &[("creator".into(), Meta::Str("treefire test".into()))],
    )
    .unwrap();

    let mut expect = serde_json::Map::new();
    for (name, data) in [("temperature", &temp), ("density", &smoke)] {
        let at = |i: usize, j: usize, k: usize| data[i + dims[0] * (j + dims[1] * k)];
        let probes = [[0, 0, 0], [120, 10, 6], [121, 9, 5], [149, 20, 12], [7, 0, 0], [100, 3, 11]];
        let values: Vec<_> = probes.iter().map(|&[i, j, k]| serde_json::json!([[i, j, k], at(i, j, k)])).collect();
        let centres: Vec<_> = probes
            .iter()
            .map(|&[i, j, k]| {
                let c = [i, j, k];
                let w = [0, 1, 2].map(|a| origin[a] + (c[a] as f64 + 0.5) * dx);
                serde_json::json!([c, w])
            })
            .collect();
        expect.insert(
            name.into(),
            serde_json::json!({
                "background": 0.0, "dx": dx, "dims": dims, "units": format!("{name} units"),
                "active": data.iter().filter(|&&v| v != 0.0).count(),
                "values": values, "centres": centres, "dense": data,
            }),
        );
    }
    let expect_path = dir.path().join("expect.json");
    std::fs::write(&expect_path, serde_json::to_vec(&serde_json::json!({ "grids": expect })).unwrap()).unwrap();
    let out = common::run_check(py, CHECK, &[&path, &expect_path]);
    println!("{out}");
}
