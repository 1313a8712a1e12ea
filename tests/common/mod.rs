//! Helpers shared by scree's workspace tests.

// Contact-law plugins register through inventory: name every one so none is dropped.
use scree_law_linear_spring_dashpot as _;
use scree_law_zhou_hertz_mindlin as _;

use scree_config::SceneConfig;
use scree_scenes::ImpactReport;

/// Parses a scene from TOML text with overrides; panics with the config error.
pub fn scene(text: &str, overrides: &[&str]) -> SceneConfig {
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    SceneConfig::from_toml(text, &overrides)
        .unwrap_or_else(|e| panic!("config error: {e}"))
        .0
}

/// Runs `scree impact` on a scene given as TOML text with overrides.
pub fn impact(text: &str, overrides: &[&str]) -> ImpactReport {
    scree_scenes::run_impact(&scene(text, overrides))
        .unwrap_or_else(|e| panic!("impact failed: {e}"))
}

/// Relative difference |a − b|/|b|.
pub fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

/// Reads a file of `configs/` (relative to the workspace root).
pub fn config_file(path: &str) -> String {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join("configs")
        .join(path);
    std::fs::read_to_string(&root).unwrap_or_else(|e| panic!("{}: {e}", root.display()))
}
