//! A run that blows up, from the command line: the small drum forced to four times its stability
//! bound stops with a diagnosis that names the step, the particle and the cause, and leaves the
//! state that failed, the last state that passed every check (a checkpoint and its ParaView
//! view) and `failure.json` naming both steps; the last good state loads and steps again.

use std::path::Path;
use std::process::Command;

fn scree() -> Command {
    Command::new(env!("CARGO_BIN_EXE_scree"))
}

#[test]
fn a_blow_up_is_diagnosed_and_keeps_the_last_good_state() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("blow_up");
    let _ = std::fs::remove_dir_all(&dir);
    let small = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/drum/small.toml");
    // The bound is 4.87e-5 s (10 steps per collision): 2e-4 s resolves a collision in 2.4 steps.
    let out = scree()
        .args(["run", "--force", "--set", "time.dt=2e-4", "--out"])
        .arg(&dir)
        .arg(&small)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    let line = stderr
        .lines()
        .find(|l| l.starts_with("error: the run diverged at step "))
        .unwrap_or_else(|| panic!("no diagnosis in {stderr}"));
    assert!(line.contains("particle "), "{line}");
    assert!(line.contains("lower `time.dt`"), "{line}");
    let failed_at: u64 = line["error: the run diverged at step ".len()..]
        .split(' ')
        .next()
        .unwrap()
        .parse()
        .unwrap();

    let failure: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("failure.json")).unwrap()).unwrap();
    assert_eq!(failure["step"], failed_at);
    let good_step = failure["last_good"]["step"].as_u64().unwrap();
    assert!(good_step < failed_at, "{failure}");
    assert_eq!(failure["last_good"]["file"], "last-good.checkpoint");
    assert!(
        failure["health"]["checks"].as_u64().unwrap() > 0,
        "{failure}"
    );
    for file in ["failure.vtp", "last-good.vtp", "last-good.checkpoint"] {
        assert!(dir.join(file).is_file(), "{file} missing");
    }
    assert!(!dir.join("summary.json").exists());

    // The last good state steps on at a resolved time step.
    let bench = scree()
        .args([
            "bench",
            "--steps",
            "20",
            "--json",
            "--set",
            "time.dt=1e-5",
            "--from",
        ])
        .arg(dir.join("last-good.checkpoint"))
        .output()
        .unwrap();
    assert!(
        bench.status.success(),
        "{}",
        String::from_utf8_lossy(&bench.stderr)
    );
    let report: serde_json::Value = serde_json::from_slice(&bench.stdout).unwrap();
    assert_eq!(report["steps"], 20, "{report}");

    // A new run in the folder clears the old diagnosis.
    let rerun = scree()
        .args([
            "run",
            "--stop-after",
            "settle",
            "--set",
            "run.settle_time=0.01",
            "--out",
        ])
        .arg(&dir)
        .arg(&small)
        .output()
        .unwrap();
    assert!(
        rerun.status.success(),
        "{}",
        String::from_utf8_lossy(&rerun.stderr)
    );
    for file in [
        "failure.json",
        "failure.vtp",
        "last-good.vtp",
        "last-good.checkpoint",
    ] {
        assert!(!dir.join(file).exists(), "{file} left from the failed run");
    }
}
