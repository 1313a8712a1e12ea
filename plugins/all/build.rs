//! Writes `$OUT_DIR/plugins.rs`: a `pub use <plugin>;` re-export of every dependency of this
//! crate, so that naming this one crate keeps every plugin's registration, and `PLUGINS`, the
//! list of their crate names.

use std::fmt::Write as _;

fn main() {
    println!("cargo::rerun-if-changed=Cargo.toml");
    let manifest =
        std::fs::read_to_string("Cargo.toml").expect("plugins/all/Cargo.toml is readable");
    let table: toml::Table = manifest.parse().expect("plugins/all/Cargo.toml is TOML");
    let plugins: Vec<String> = table
        .get("dependencies")
        .and_then(toml::Value::as_table)
        .map(|deps| deps.keys().map(|k| k.replace('-', "_")).collect())
        .unwrap_or_default();
    let mut code = String::from("// Written by build.rs from Cargo.toml's [dependencies].\n");
    for p in &plugins {
        writeln!(code, "pub use {p};").unwrap();
    }
    writeln!(
        code,
        "/// Crate names of the linked plugins, in the order of `plugins/all/Cargo.toml`.\npub const PLUGINS: &[&str] = &[{}];",
        plugins.iter().map(|p| format!("{p:?}")).collect::<Vec<_>>().join(", ")
    )
    .unwrap();
    let out = std::path::Path::new(&std::env::var("OUT_DIR").expect("cargo sets OUT_DIR"))
        .join("plugins.rs");
    std::fs::write(out, code).expect("OUT_DIR is writable");
}
