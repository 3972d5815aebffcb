//! docs/formats.md holds the parameter reference generated from the
//! declarations in `params` (`params::reference::markdown`), unchanged.
//! `TREEFIRE_BLESS=1 cargo test -p treefire --test params_reference` rewrites it.

use std::path::PathBuf;

use treefire::params::reference::{markdown, BEGIN, END};

#[test]
fn formats_md_holds_the_generated_parameter_reference() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../docs/formats.md");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let (Some(b), Some(e)) = (text.find(BEGIN), text.find(END)) else {
        panic!("{}: no `{BEGIN}` … `{END}` section", path.display());
    };
    assert!(b < e, "{}: the markers are out of order", path.display());
    let inside = &text[b + BEGIN.len()..e];
    let want = markdown();
    if inside == want {
        return;
    }
    if std::env::var_os("TREEFIRE_BLESS").is_some() {
        let new = format!("{}{BEGIN}{want}{}", &text[..b], &text[e..]);
        std::fs::write(&path, new).unwrap();
        return;
    }
    panic!(
        "{}: the parameter reference differs from the declarations in crates/treefire/src/params; \
         run `TREEFIRE_BLESS=1 cargo test -p treefire --test params_reference` to regenerate it",
        path.display()
    );
}
