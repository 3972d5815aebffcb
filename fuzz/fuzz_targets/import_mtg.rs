//! Fuzzes the mtg importer and, for small trees it accepts, the branch mesh
//! that `treefire tree info` builds from them. Any panic, hang or runaway
//! allocation is a finding.
#![no_main]

use libfuzzer_sys::fuzz_target;
use treefire::tree::TreeFormat;

fuzz_target!(|data: &[u8]| {
    treefire_fuzz::check_tree(data, TreeFormat::Mtg);
});
