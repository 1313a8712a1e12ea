//! The out-of-tree plugin path: `examples/own_law.rs` builds a full `scree` from
//! `scree_cli::main()` and a law of its own, with no edit of scree's crates. Its `scree laws`
//! lists the built-in laws and its own, describes it from its key table, and runs an impact
//! with it.

use std::path::PathBuf;
use std::process::Command;

/// The example's binary, which `cargo test` builds next to this test's directory.
fn own_scree() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    let profile = exe.parent().unwrap().parent().unwrap();
    let path = profile
        .join("examples")
        .join(format!("own_law{}", std::env::consts::EXE_SUFFIX));
    assert!(
        path.exists(),
        "{} not built (cargo test builds examples)",
        path.display()
    );
    path
}

#[test]
fn a_plugin_authors_scree_lists_and_runs_their_law() {
    let laws = Command::new(own_scree()).arg("laws").output().unwrap();
    assert!(laws.status.success());
    let text = String::from_utf8_lossy(&laws.stdout);
    for law in [
        "example_spring",
        "linear_spring_dashpot",
        "zhou_hertz_mindlin",
    ] {
        assert!(text.contains(law), "{law} missing:\n{text}");
    }
    let described = Command::new(own_scree())
        .args(["laws", "--describe", "example_spring"])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&described.stdout);
    assert!(
        described.status.success()
            && text.contains("F_n = k·δn")
            && text.contains("stiffness")
            && text.contains("N/m")
            && text.contains("value > 0"),
        "{text}"
    );
    let pair = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../configs/impact/base_pair.toml");
    let impact = Command::new(own_scree())
        .args(["run", "--json", "--out"])
        .arg(std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("own_law_impact"))
        .args([
            "--set",
            "contact={ model = \"example_spring\", stiffness = 1.0e4 }",
        ])
        .arg(&pair)
        .output()
        .unwrap();
    assert!(
        impact.status.success(),
        "{}",
        String::from_utf8_lossy(&impact.stderr)
    );
    let report: serde_json::Value = serde_json::from_slice(&impact.stdout).unwrap();
    // The law that ran is the example's: F = k·δ at the deepest overlap, and without damping
    // the impact is elastic (restitution 1 to the integrator's accuracy, here ~1e-9).
    let value = |key: &str| report[key].as_f64().unwrap_or(f64::NAN);
    let k = value("max_normal_force_n") / value("max_overlap_m");
    assert!((k / 1.0e4 - 1.0).abs() < 1e-9, "{report}");
    assert!((value("restitution_normal") - 1.0).abs() < 1e-6, "{report}");
}
