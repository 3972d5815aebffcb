//! Fuzzes the scene parser and validator (`Scene::parse`), including each
//! tree's `[tree.combustion]` overrides and the resolved-scene round trip.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    treefire_fuzz::check_scene(data);
});
