//! Gives the shared library (`libdensify.so`, the C ABI) the SONAME of its ABI version,
//! `libdensify.so.N`, where N is `abi-version` in Cargo.toml's
//! `[package.metadata.densify]` table. Programs linked against the library record that
//! name, so a later library with an incompatible ABI (N + 1) is never loaded by them.
//! `scripts/install` lays out the usual chain (`libdensify.so` → `libdensify.so.N` →
//! `libdensify.so.VERSION`). The link argument applies to the cdylib only; the
//! rlib, the staticlib and the binaries do not see it.

use std::path::Path;

fn main() {
    let manifest = Path::new(&std::env::var("CARGO_MANIFEST_DIR").unwrap()).join("Cargo.toml");
    println!("cargo:rerun-if-changed={}", manifest.display());
    println!("cargo:rerun-if-changed=build.rs");
    let text = std::fs::read_to_string(&manifest).expect("Cargo.toml is readable");
    let abi = abi_version(&text)
        .expect("Cargo.toml needs `abi-version = N` in [package.metadata.densify]");
    println!("cargo:rustc-env=DENSIFY_ABI_VERSION={abi}");
    let os = std::env::var("CARGO_CFG_TARGET_OS").unwrap_or_default();
    let family = std::env::var("CARGO_CFG_TARGET_FAMILY").unwrap_or_default();
    if os == "macos" || os == "ios" {
        println!("cargo:rustc-cdylib-link-arg=-Wl,-install_name,@rpath/libdensify.{abi}.dylib");
    } else if family == "unix" {
        println!("cargo:rustc-cdylib-link-arg=-Wl,-soname,libdensify.so.{abi}");
    }
}

/// The `abi-version` integer of the `[package.metadata.densify]` table.
fn abi_version(toml: &str) -> Option<u32> {
    let mut in_table = false;
    for line in toml.lines() {
        let line = line.split('#').next().unwrap_or("").trim();
        if line.starts_with('[') {
            in_table = line == "[package.metadata.densify]";
        } else if in_table {
            if let Some((key, value)) = line.split_once('=') {
                if key.trim() == "abi-version" {
                    return value.trim().parse().ok();
                }
            }
        }
    }
    None
}
