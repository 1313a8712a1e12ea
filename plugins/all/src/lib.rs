//! Every in-tree plugin of scree, linked.
//!
//! Contact laws and scene kinds register themselves through `inventory`; a plugin crate that no
//! code names is dropped by the linker and its registration silently vanishes. This crate names
//! them all: its build script writes a `pub use <plugin>;` re-export of each dependency listed
//! in its `Cargo.toml`, so a binary or test names this one crate (`use scree_plugins as _;`)
//! and gets every plugin. Adding an in-tree plugin is one line in that `Cargo.toml`.

include!(concat!(env!("OUT_DIR"), "/plugins.rs"));

#[cfg(test)]
mod tests {
    /// Every plugin folder under `plugins/` is linked here, and nothing else is.
    #[test]
    fn every_plugin_folder_is_linked() {
        let plugins = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        let mut folders: Vec<String> = std::fs::read_dir(&plugins)
            .unwrap()
            .filter_map(|e| {
                let manifest = std::fs::read_to_string(e.ok()?.path().join("Cargo.toml")).ok()?;
                let table: toml::Table = manifest.parse().ok()?;
                let name = table.get("package")?.get("name")?.as_str()?.to_owned();
                (name != env!("CARGO_PKG_NAME")).then_some(name)
            })
            .collect();
        folders.sort();
        let mut linked: Vec<String> = super::PLUGINS.iter().map(|s| s.to_string()).collect();
        linked.sort();
        assert_eq!(
            linked, folders,
            "list each plugin folder in plugins/all/Cargo.toml's [dependencies]"
        );
    }
}
