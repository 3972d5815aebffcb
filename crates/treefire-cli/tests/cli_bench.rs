//! `treefire bench`: the Table 1 bench in a reduced mode prints the documented
//! JSON shape; `bench rods` still works beside it; bad options fail with one line.

use std::process::{Command, Output};

fn treefire(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_treefire")).args(args).output().expect("run treefire")
}

#[test]
fn table1_bench_json_has_the_documented_shape() {
    let o = treefire(&[
        "bench",
        "--json",
        "--threads",
        "1",
        "--scale",
        "0.02",
        "--frames",
        "2",
        "--warmup",
        "1",
        "--figures",
        "10,14",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("one JSON object");
    assert_eq!(v["machine"]["threads"], 1);
    assert!(v["machine"]["stream_gbs"].as_f64().unwrap() > 0.0);
    let rows = v["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 2);
    assert_eq!(rows[0]["figure"], "10");
    assert_eq!(rows[1]["figure"], "14");
    assert_eq!(rows[1]["paper"]["tt_ms"], 50.0);
    for r in rows {
        for k in ["np", "nv", "nl"] {
            assert!(r[k].as_u64().unwrap() > 0, "{k} in {r}");
        }
        for k in ["tf_ms", "tt_ms", "tc_ms"] {
            let ms = r[k].as_f64().unwrap();
            assert!(ms.is_finite() && ms >= 0.0, "{k} in {r}");
            assert!(r["paper"][k].as_f64().unwrap() > 0.0);
        }
        let kernels = r["kernels"].as_array().unwrap();
        assert!(kernels.iter().any(|k| k["name"] == "rod solve" && k["gbs"].as_f64().unwrap() > 0.0));
    }
    // Fig. 14 is five trees: more particles than Fig. 10 at the same scale.
    assert!(rows[1]["np"].as_u64() > rows[0]["np"].as_u64());
}

#[test]
fn bench_subcommands_still_work_and_bad_figures_fail_in_one_line() {
    let o = treefire(&["bench", "rods", "--json", "--particles", "200", "--threads", "1", "--frames", "2"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["threads"], 1);
    let o = treefire(&["bench", "--figures", "7"]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("Fig. `7`"), "{err}");
}
