//! Fuzz target: the OBJ parser must return a mesh or an error for any input, and a
//! parsed mesh must survive validation and adjacency building. Run with
//! `cargo +nightly fuzz run obj` from the repository root.
#![no_main]

use densify::mesh::io::{self, Format};
use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    if let Ok(mesh) = io::parse(data, Format::Obj, Path::new("fuzz.obj")) {
        let _ = densify::mesh::validate(&mesh);
        let _ = densify::mesh::Topology::build(&mesh);
    }
});
