//! The time-step guard from the command line: `scree check`, `scree run` and `scree bench`
//! refuse a time step above 10 steps per collision with the recommended one, and `--force` runs
//! it with the warning in what they report (a run's `summary.json` included); `scree check`
//! prints how the time step was chosen and what `"auto"` picks.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn scree() -> Command {
    Command::new(env!("CARGO_BIN_EXE_scree"))
}

fn config(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../configs")
        .join(path)
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

fn run(args: &[&str], file: &str, extra: &[&str]) -> Output {
    scree()
        .args(args)
        .arg(config(file))
        .args(extra)
        .output()
        .expect("scree starts")
}

/// The small drum's stability bound is 4.87e-5 s; its automatic step is 2.43e-5 s.
const ABOVE: &str = "time.dt=6e-5";

#[test]
fn check_refuses_above_the_bound_and_force_reports_the_warning() {
    let refused = run(
        &["check", "--no-calibration"],
        "drum/small.toml",
        &["--set", ABOVE],
    );
    let e = text(&refused.stderr);
    assert_eq!(refused.status.code(), Some(2), "{e}");
    for part in [
        "`time.dt` = 6e-5 is out of range: allowed 0 < value ≤ 4.87e-5",
        "the recommended time step is 2.43e-5 s",
        "`--force` runs above the bound",
    ] {
        assert!(e.contains(part), "`{e}` lacks `{part}`");
    }
    let forced = run(
        &["check", "--no-calibration", "--force"],
        "drum/small.toml",
        &["--set", ABOVE],
    );
    let out = text(&forced.stdout);
    assert!(forced.status.success(), "{}", text(&forced.stderr));
    for part in [
        "dt                     6e-5 s (time.dt)",
        "dt bound               4.87e-5 s",
        "auto dt                2.43e-5 s (0.5 of",
        "warning: the time step 6e-5 s is above the stability bound 4.87e-5 s",
    ] {
        assert!(out.contains(part), "`{out}` lacks `{part}`");
    }
    let auto = run(
        &["check", "--no-calibration", "--json"],
        "drum/small.toml",
        &["--set", "time.dt=auto"],
    );
    let json: serde_json::Value = serde_json::from_slice(&auto.stdout).unwrap();
    assert_eq!(json["dt_source"], "auto");
    assert_eq!(json["dt_s"], json["auto_dt_s"]);
    assert_eq!(json["warnings"].as_array().map(Vec::len), Some(0));
}

#[test]
fn a_forced_run_records_the_warning_in_its_summary() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("forced_run");
    let _ = std::fs::remove_dir_all(&dir);
    let short = [
        "--set",
        "run.settle_time=0.15",
        "--set",
        "run.spin_up_revolutions=0.25",
        "--set",
        "run.revolutions=0.25",
        "--set",
        "run.sample_revolutions=0.75",
        "--set",
        ABOVE,
        "--out",
    ];
    let mut args: Vec<&str> = short.to_vec();
    let out = dir.to_string_lossy().into_owned();
    args.push(&out);
    let refused = run(&["run", "--quiet"], "drum/small.toml", &args);
    assert_eq!(refused.status.code(), Some(2), "{}", text(&refused.stderr));
    assert!(!dir.join("summary.json").exists());

    let forced = run(&["run", "--quiet", "--force"], "drum/small.toml", &args);
    assert!(forced.status.success(), "{}", text(&forced.stderr));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    let warnings = summary["warnings"].as_array().unwrap();
    assert_eq!(warnings.len(), 1);
    assert!(
        warnings[0]
            .as_str()
            .unwrap()
            .contains("above the stability bound 4.87e-5 s"),
        "{warnings:?}"
    );
    assert_eq!(summary["time_step"]["dt_s"], 6e-5);
    assert_eq!(summary["time_step"]["dt_source"], "dt");
    assert_eq!(summary["time_step"]["warning"], warnings[0]);
    assert_eq!(summary["dt_s"], 6e-5);
}

#[test]
fn bench_refuses_above_the_bound_unless_forced() {
    // 1000 spheres of the settling box (bound 2.6e-5 s), 20 steps.
    let extra = [
        "--set",
        "scene.particles=1000",
        "--set",
        "time.dt=4e-5",
        "--steps",
        "20",
        "--json",
    ];
    let refused = run(&["bench"], "box/settling_10k.toml", &extra);
    let e = text(&refused.stderr);
    assert_eq!(refused.status.code(), Some(2), "{e}");
    assert!(e.contains("the recommended time step is"), "{e}");
    let forced = run(&["bench", "--force"], "box/settling_10k.toml", &extra);
    assert!(forced.status.success(), "{}", text(&forced.stderr));
    let report: serde_json::Value = serde_json::from_slice(&forced.stdout).unwrap();
    assert!(
        report["warnings"][0]
            .as_str()
            .unwrap()
            .contains("above the stability bound"),
        "{report}"
    );
}
