//! `scree run` as a user drives it: a run stopped by SIGTERM in its sampling window and resumed
//! writes the same metrics as an uninterrupted run; one told to stop after a phase says how to
//! resume it so that it still does; a process killed while writing a checkpoint
//! leaves the previous one readable; damaged checkpoints, physics overrides on a resumed run and
//! an output folder that cannot be written are refused with a clear error before any step;
//! `scree bench --from` times a saved state at another time step.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::Duration;

use common::stop_with_sigterm_when;

use scree_checkpoint::Checkpoint;

/// The small drum of `configs/drum/small.toml` with short phases (about 7 s on one core).
const SHORT_PHASES: [&str; 4] = [
    "run.settle_time=0.15",
    "run.spin_up_revolutions=0.25",
    "run.revolutions=0.25",
    "run.sample_revolutions=0.75",
];

fn small_drum() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/drum/small.toml")
}

fn scree() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_scree"));
    c.env("RUST_LOG", "info")
        .env_remove("SCREE_CHECKPOINT_ABORT_AFTER_BYTES");
    c
}

fn fresh_dir(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// `scree run` of the short small drum into `dir`, with `extra` arguments.
fn run_args(dir: &Path, extra: &[&str]) -> Command {
    let mut c = scree();
    c.arg("run")
        .arg(small_drum())
        .arg("--quiet")
        .arg("--out")
        .arg(dir);
    for s in SHORT_PHASES {
        c.args(["--set", s]);
    }
    c.args(extra);
    c
}

fn output(mut c: Command) -> Output {
    c.output().expect("scree starts")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The metrics of a `summary.json` (everything but wall-clock figures and output keys).
fn metrics(dir: &Path) -> serde_json::Map<String, serde_json::Value> {
    let text = std::fs::read_to_string(dir.join("summary.json")).expect("summary.json");
    let mut m: serde_json::Map<String, serde_json::Value> = serde_json::from_str(&text).unwrap();
    for timing in ["wall_time_s", "particle_steps_per_s"] {
        assert!(m.remove(timing).is_some(), "{timing} missing");
    }
    // The output keys may differ between the runs compared; the physics may not.
    let config = m
        .get_mut("config")
        .and_then(|c| c.as_object_mut())
        .expect("config");
    assert!(config.remove("output").is_some());
    m
}

#[test]
fn a_run_stopped_by_sigterm_while_sampling_resumes_to_the_same_metrics() {
    // The reference writes a checkpoint every 0.5 s of wall time besides those at phase ends:
    // writing them must not change the run either.
    let straight_dir = fresh_dir("straight");
    let reference = std::thread::spawn({
        let dir = straight_dir.clone();
        move || {
            output(run_args(
                &dir,
                &["--set", "output.checkpoint_wall_interval=0.5"],
            ))
        }
    });

    let dir = fresh_dir("interrupted");
    // A checkpoint at the opening of the window: the run is now sampling.
    let (status, log) = stop_with_sigterm_when(
        run_args(&dir, &[]),
        |line| line.contains("(sampling, step 0 of"),
        Duration::from_millis(800),
    );
    assert_eq!(status.code(), Some(128 + 15), "{log}");
    assert!(
        log.contains("stopped by SIGTERM") && log.contains("resume with `scree run --resume"),
        "{log}"
    );
    let saved = Checkpoint::read(&dir.join("checkpoint")).unwrap();
    assert!(
        saved.progress.starts_with("sampling, step "),
        "{}",
        saved.progress
    );
    assert!(
        !saved.progress.starts_with("sampling, step 0 "),
        "{}",
        saved.progress
    );
    assert!(!dir.join("summary.json").exists());

    let mut resume = scree();
    resume.arg("run").arg("--resume").arg(&dir).arg("--quiet");
    let resumed = output(resume);
    assert!(resumed.status.success(), "{}", stderr(&resumed));

    let reference = reference.join().unwrap();
    assert!(reference.status.success(), "{}", stderr(&reference));
    let periodic = stderr(&reference)
        .lines()
        .filter(|l| {
            l.contains("checkpoint ")
                && !l.contains(", step 0 of")
                && !l.contains("every phase done")
        })
        .count();
    assert!(
        periodic >= 3,
        "few periodic checkpoints: {}",
        stderr(&reference)
    );
    let (a, b) = (metrics(&straight_dir), metrics(&dir));
    for (key, value) in &a {
        assert_eq!(Some(value), b.get(key), "`{key}` differs after the restart");
    }
    assert_eq!(a.len(), b.len());
}

/// A run told to stop after a phase and stopped by SIGTERM before it says that the resumed run
/// needs `--stop-after` too (the phase is not part of the state); resumed with it, it stops
/// there.
#[test]
fn a_stopped_run_that_was_to_stop_after_a_phase_says_how_to_resume_it() {
    let dir = fresh_dir("stop-after");
    let (status, log) = stop_with_sigterm_when(
        run_args(&dir, &["--stop-after", "approach"]),
        |line| line.contains("(spin-up, step 0 of"),
        Duration::ZERO,
    );
    assert_eq!(status.code(), Some(128 + 15), "{log}");
    assert!(
        log.contains("stopped by SIGTERM") && log.contains("`--stop-after approach` as well"),
        "{log}"
    );
    let mut resume = scree();
    resume
        .arg("run")
        .arg("--resume")
        .arg(&dir)
        .args(["--quiet", "--stop-after", "approach"]);
    let resumed = output(resume);
    assert!(resumed.status.success(), "{}", stderr(&resumed));
    let said = String::from_utf8_lossy(&resumed.stdout);
    assert!(said.contains("stopped after the approach phase"), "{said}");
    assert!(!dir.join("summary.json").exists());
}

#[test]
fn a_process_killed_while_writing_a_checkpoint_leaves_the_previous_one() {
    let dir = fresh_dir("killed_writer");
    let settled = output(run_args(&dir, &["--stop-after", "settle"]));
    assert!(settled.status.success(), "{}", stderr(&settled));
    let file = dir.join("checkpoint");
    let before = Checkpoint::read(&file).unwrap();
    let size = std::fs::metadata(&file).unwrap().len();
    for abort_after in [0, 20, size / 2, size - 1] {
        let mut c = scree();
        c.args(["run", "--quiet", "--stop-after", "spin-up", "--resume"])
            .arg(&dir)
            .env(
                "SCREE_CHECKPOINT_ABORT_AFTER_BYTES",
                abort_after.to_string(),
            );
        let killed = output(c);
        assert_eq!(
            killed.status.code(),
            None,
            "aborted after {abort_after} bytes"
        );
        assert_eq!(
            Checkpoint::read(&file).unwrap(),
            before,
            "after {abort_after} bytes"
        );
        let prev = Checkpoint::read(&dir.join("checkpoint.prev")).unwrap();
        assert_eq!(
            prev, before,
            "the previous checkpoint, after {abort_after} bytes"
        );
    }
    // The torn temporary file left behind does not stand in the way of the next checkpoint.
    assert!(dir.join("checkpoint.tmp").exists());
    let mut c = scree();
    c.args(["run", "--quiet", "--stop-after", "spin-up", "--resume"])
        .arg(&dir)
        .args(["--set", "output.checkpoint_wall_interval=0"]);
    let done = output(c);
    assert!(done.status.success(), "{}", stderr(&done));
    let after = Checkpoint::read(&file).unwrap();
    assert!(after.step > before.step && after.progress.starts_with("approach, step 0 "));
    assert_eq!(
        Checkpoint::read(&dir.join("checkpoint.prev")).unwrap(),
        before
    );

    // A benchmark from the saved state, at a smaller time step; only dt may change there.
    let mut bench = scree();
    bench
        .args([
            "bench",
            "--steps",
            "40",
            "--json",
            "--set",
            "time.dt=5e-6",
            "--from",
        ])
        .arg(&file);
    let timed = output(bench);
    assert!(timed.status.success(), "{}", stderr(&timed));
    let report: serde_json::Value = serde_json::from_slice(&timed.stdout).unwrap();
    assert_eq!(report["steps"], 40);
    assert!(
        report["particles"].as_u64().is_some_and(|n| n > 100),
        "{report}"
    );
    assert!(
        report["particle_steps_per_s"]
            .as_f64()
            .is_some_and(|r| r > 0.0),
        "{report}"
    );
    let mut refused = scree();
    refused
        .args([
            "bench",
            "--steps",
            "5",
            "--set",
            "contact.young_modulus=1e8",
            "--from",
        ])
        .arg(&file);
    let refused = output(refused);
    assert_eq!(refused.status.code(), Some(2));
    assert!(
        stderr(&refused).contains("contact.young_modulus") && stderr(&refused).contains("time.dt")
    );
}

#[test]
fn damaged_checkpoints_and_physics_overrides_are_refused() {
    let dir = fresh_dir("damaged");
    let settled = output(run_args(&dir, &["--stop-after", "settle"]));
    assert!(settled.status.success(), "{}", stderr(&settled));
    let good = std::fs::read(dir.join("checkpoint")).unwrap();
    let mut flipped = good.clone();
    flipped[good.len() / 2] ^= 1;
    let mut other_version = good.clone();
    other_version[8] = 7;
    for (name, bytes, problem) in [
        (
            "truncated",
            good[..good.len() - 100].to_vec(),
            "is truncated",
        ),
        ("flipped", flipped, "is corrupted: checksum"),
        ("version", other_version, "format version 7"),
        (
            "foreign",
            b"field,x,y\n1,2,3\n".to_vec(),
            "is not a scree checkpoint",
        ),
    ] {
        let file = dir.join(name);
        std::fs::write(&file, bytes).unwrap();
        let mut c = scree();
        c.args(["run", "--quiet", "--out"])
            .arg(dir.join("unused"))
            .arg("--resume")
            .arg(&file);
        let o = output(c);
        assert_eq!(o.status.code(), Some(2), "{name}");
        let e = stderr(&o);
        assert!(
            e.contains(&file.display().to_string()) && e.contains(problem),
            "{name}: {e}"
        );
        assert!(!e.contains("panicked"), "{e}");
    }
    let mut c = scree();
    c.args(["run", "--quiet", "--set", "time.dt=1e-6", "--resume"])
        .arg(&dir);
    let o = output(c);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(e.contains("time.dt") && e.contains("output.*"), "{e}");
}

#[test]
fn an_output_folder_that_cannot_be_written_stops_the_run_before_it_starts() {
    let dir = fresh_dir("blocked");
    std::fs::create_dir_all(&dir).unwrap();
    let file_in_the_way = dir.join("results");
    std::fs::write(&file_in_the_way, b"not a folder").unwrap();
    for out in [file_in_the_way.clone(), file_in_the_way.join("inside")] {
        let start = std::time::Instant::now();
        let o = output(run_args(&out, &[]));
        assert_eq!(o.status.code(), Some(2));
        let e = stderr(&o);
        assert!(
            e.contains("cannot be written") && e.contains(&out.display().to_string()),
            "{e}"
        );
        assert!(!e.contains("checkpoint /"), "stepped before refusing: {e}");
        assert!(start.elapsed().as_secs() < 5);
    }
}

/// `scree run` of a settling box of 1000 spheres for `duration` seconds into `dir`.
fn box_args(dir: &Path, extra: &[&str]) -> Command {
    let mut c = scree();
    c.arg("run")
        .arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/box/settling_10k.toml"))
        .args(["--quiet", "--out"])
        .arg(dir)
        .args([
            "--set",
            "scene.particles=1000",
            "--set",
            "scene.duration=0.02",
        ]);
    c.args(extra);
    c
}

#[test]
fn a_box_and_an_impact_run_through_scree_run_and_a_stopped_box_resumes_to_the_same_summary() {
    let dir = fresh_dir("impact_run");
    let mut c = scree();
    c.arg("run")
        .arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/impact/base_wall.toml"))
        .args(["--json", "--out"])
        .arg(&dir);
    let impact = output(c);
    assert!(impact.status.success(), "{}", stderr(&impact));
    let printed: serde_json::Value = serde_json::from_slice(&impact.stdout).unwrap();
    let written: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(printed, written);
    // The base material's wall impact is nearly elastic (its restitution is checked against the
    // viscoelastic law's theory in the workspace tests).
    let e = written["restitution_normal"].as_f64().unwrap();
    assert!((0.9..1.0).contains(&e), "{e}");

    let straight_dir = fresh_dir("box_straight");
    let straight = output(box_args(&straight_dir, &[]));
    assert!(straight.status.success(), "{}", stderr(&straight));

    let dir = fresh_dir("box_interrupted");
    let (status, log) = stop_with_sigterm_when(
        box_args(&dir, &["--set", "output.checkpoint_wall_interval=0.2"]),
        |line| line.contains("checkpoint ") && line.contains("(step "),
        Duration::ZERO,
    );
    assert_eq!(status.code(), Some(128 + 15), "{log}");
    assert!(!dir.join("summary.json").exists());
    let mut resume = scree();
    resume.arg("run").arg("--resume").arg(&dir).arg("--quiet");
    let resumed = output(resume);
    assert!(resumed.status.success(), "{}", stderr(&resumed));
    let (a, b) = (metrics(&straight_dir), metrics(&dir));
    assert_eq!(a, b, "the resumed box differs from the straight run");
    // The spheres fell: they gained kinetic energy from rest and none left the box.
    let ke = a["kinetic_energy_j"].as_f64().unwrap();
    assert!(
        ke > 0.0 && a["bed_top_m"].as_f64().unwrap() <= 0.120,
        "{a:?}"
    );
}
