//! Fuzz target: the glTF and GLB parser must return a mesh or an error for any input, and a
//! parsed mesh must survive validation and adjacency building. Run with
//! `cargo +nightly fuzz run gltf` from the repository root.
#![no_main]

use densify::mesh::io::{self, Format};
use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    if let Ok(mesh) = io::parse(data, Format::Gltf, Path::new("fuzz.gltf")) {
        let _ = densify::mesh::validate(&mesh);
        let _ = densify::mesh::Topology::build(&mesh);
    }
});
