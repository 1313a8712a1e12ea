//! `scree sweep` end to end, as a user drives it: a tiny study (two axes of two values on the
//! small drum with short phases, a reference of three seeds) stopped by SIGTERM in its second
//! run and swept again skips the finished run, resumes the interrupted one from its checkpoint
//! and writes the same table as a sweep that ran straight through; `sweep.csv` has its columns
//! and the reference differs from itself by zero; a study that changed under a finished sweep,
//! and a case above the time-step guard that is not forced, are refused before anything runs.
//! The same study emitted as a Slurm job array, its tasks run one by one with
//! `SLURM_ARRAY_TASK_ID` set and then gathered, writes the same table as the local sweep.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;
use std::time::Duration;

use common::stop_with_sigterm_when;

fn scree() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_scree"));
    c.env("RUST_LOG", "info");
    c
}

fn fresh_dir(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The study: the small drum with the short phases of the resume tests (about 7 s a run on
/// one core), its time step doubled on one axis and its rolling friction off on the other.
fn study_text(coarse_dt: &str) -> String {
    let drum = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/drum/small.toml");
    format!(
        r#"[study]
scene = "{}"
seeds = [1]
reference_seeds = [1, 2, 3]
set = ["run.settle_time=0.15", "run.spin_up_revolutions=0.25", "run.revolutions=0.25", "run.sample_revolutions=0.75"]

[[axis]]
name = "dt"
[[axis.value]]
name = "file"
[[axis.value]]
name = "coarse"
set = ["time.dt={coarse_dt}"]

[[axis]]
name = "rolling"
[[axis.value]]
name = "on"
[[axis.value]]
name = "off"
set = ["contact.rolling_friction=0.0"]
"#,
        drum.display()
    )
}

/// Writes the study into `dir` and returns its path.
fn write_study(dir: &Path, text: &str) -> PathBuf {
    let path = dir.join("tiny.toml");
    std::fs::write(&path, text).unwrap();
    path
}

/// `scree sweep STUDY --out OUT --jobs 1 --threads 1 --quiet`.
fn sweep(study: &Path, out: &Path) -> Command {
    let mut c = scree();
    c.args(["--threads", "1", "sweep"])
        .arg(study)
        .arg("--out")
        .arg(out)
        .args(["--jobs", "1", "--quiet"]);
    c
}

/// The rows of a `sweep.csv` as (header, rows of fields); no field of this study holds a comma.
fn table(out: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
    let mut lines = text
        .lines()
        .map(|l| l.split(',').map(String::from).collect());
    (lines.next().unwrap(), lines.collect())
}

/// The columns docs/studies.md documents for `sweep.csv` (the first cells of its table, in
/// order), `axis_<name>` standing for one column per axis of `axes`.
fn documented_columns(axes: &[&str]) -> Vec<String> {
    let doc = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/studies.md");
    let text = std::fs::read_to_string(doc).unwrap();
    let section = text
        .split("## `sweep.csv`")
        .nth(1)
        .expect("a sweep.csv section");
    let mut columns = Vec::new();
    for line in section.lines().skip_while(|l| !l.starts_with("| `")) {
        let Some(first) = line.strip_prefix("| ").and_then(|l| l.split(" | ").next()) else {
            break;
        };
        for name in first.split(", ") {
            let name = name.trim_matches('`');
            if name == "axis_<name>" {
                columns.extend(axes.iter().map(|a| format!("axis_{a}")));
            } else {
                columns.push(name.to_string());
            }
        }
    }
    columns
}

/// Columns that measure the machine rather than the physics.
const TIMING: [&str; 4] = [
    "wall_time_s",
    "wall_s_per_simulated_s",
    "particle_steps_per_s",
    "speedup",
];

/// The tiny study swept straight through, once for the tests that compare against it.
fn straight() -> &'static PathBuf {
    static OUT: OnceLock<PathBuf> = OnceLock::new();
    OUT.get_or_init(|| {
        let dir = fresh_dir("sweep_straight");
        let study = write_study(&dir, &study_text("3e-5"));
        let out = dir.join("out");
        let done = sweep(&study, &out).output().expect("scree starts");
        assert!(done.status.success(), "{}", stderr(&done));
        out
    })
}

/// Asserts that two `sweep.csv` tables agree in every column but the timings.
fn assert_same_tables(out: &Path, other: &Path) {
    let (header, rows) = table(out);
    let (other_header, other_rows) = table(other);
    assert_eq!(header, other_header);
    assert_eq!(rows.len(), other_rows.len());
    for (row, other_row) in rows.iter().zip(&other_rows) {
        for (k, name) in header.iter().enumerate() {
            if !TIMING.contains(&name.as_str()) {
                assert_eq!(row[k], other_row[k], "{}: `{name}` differs", row[0]);
            }
        }
    }
}

#[test]
fn a_tiny_sweep_interrupted_mid_case_resumes_to_the_same_table() {
    let dir = fresh_dir("sweep");
    let study = write_study(&dir, &study_text("3e-5"));
    let straight = std::thread::spawn(|| straight().clone());

    // Stopped in the sampling window of the second run (the reference's second seed).
    let out = dir.join("interrupted");
    let (status, log) = stop_with_sigterm_when(
        sweep(&study, &out),
        |line| {
            line.contains("reference/seed-2/checkpoint") && line.contains("(sampling, step 0 of")
        },
        Duration::from_millis(500),
    );
    assert_eq!(status.code(), Some(128 + 15), "{log}");
    assert!(
        log.contains("stopped by SIGTERM") && log.contains("run the same `scree sweep` again"),
        "{log}"
    );
    let first = out.join("reference/seed-1/summary.json");
    let finished_at = std::fs::metadata(&first).unwrap().modified().unwrap();
    assert!(!out.join("reference/seed-2/summary.json").exists());
    assert!(out.join("reference/seed-2/checkpoint").exists());
    assert!(!out.join("sweep.csv").exists());

    let resumed = sweep(&study, &out).output().unwrap();
    let log = stderr(&resumed);
    assert!(resumed.status.success(), "{log}");
    assert!(
        log.contains("reference seed 1: finished before, skipped")
            && log.contains("reference seed 2: resuming from its checkpoint"),
        "{log}"
    );
    assert_eq!(
        std::fs::metadata(&first).unwrap().modified().unwrap(),
        finished_at,
        "the finished run was run again"
    );

    let straight_out = straight.join().unwrap();
    assert_same_tables(&out, &straight_out);
    let (header, rows) = table(&out);
    // Every column is documented in docs/studies.md, and every documented column is written.
    assert_eq!(header, documented_columns(&["dt", "rolling"]));
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let cases: Vec<&str> = rows.iter().map(|r| r[0].as_str()).collect();
    assert_eq!(cases, ["reference", "dt-coarse", "rolling-off"]);
    for row in &rows {
        assert_eq!(row[col("status")], "ok");
        assert_eq!((&*row[col("threads")], &*row[col("jobs")]), ("1", "1"));
    }

    // The reference against itself: zero, beside a noise floor that is not.
    let reference = &rows[0];
    assert_eq!(reference[col("seeds")], "1 2 3");
    for d in [
        "d_angle_deg",
        "d_thickness_d",
        "d_surface_velocity_pct",
        "field_l2_pct",
        "d_thickness_r",
        "profile_rms_wr",
    ] {
        assert_eq!(reference[col(d)].parse::<f64>().unwrap(), 0.0, "{d}");
    }
    assert_eq!(
        reference[col("field_correlation")].parse::<f64>().unwrap(),
        1.0
    );
    for n in [
        "noise_angle_deg",
        "noise_thickness_d",
        "noise_surface_velocity_pct",
        "noise_field_l2_pct",
        "noise_thickness_r",
        "noise_profile_rms_wr",
        "angle_se_deg",
    ] {
        assert!(reference[col(n)].parse::<f64>().unwrap() > 0.0, "{n}");
    }
    assert_eq!(reference[col("speedup")].parse::<f64>().unwrap(), 1.0);
    // The other cases differ, and the coarse step costs fewer steps.
    for row in &rows[1..] {
        assert!(row[col("field_l2_pct")].parse::<f64>().unwrap() > 0.0);
        assert_eq!(row[col("angle_sd_deg")], "", "one seed has no spread");
    }
    let steps = |r: &Vec<String>| r[col("steps")].parse::<u64>().unwrap();
    assert!(steps(&rows[1]) < steps(reference));
    assert_eq!(rows[2][col("overrides")], "contact.rolling_friction=0.0");

    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(report.contains("| dt-coarse |") && report.contains("error_vs_cost.png"));
    assert!(report.contains("## Sensitivity") && report.contains("| 1 | "));
    for png in [
        "error_vs_cost.png",
        "sensitivity.png",
        "profiles_dt.png",
        "fields_rolling.png",
    ] {
        let bytes = std::fs::read(out.join(png)).unwrap();
        assert_eq!(&bytes[1..4], b"PNG", "{png}");
    }

    // Swept a third time, nothing runs.
    let again = sweep(&study, &out).output().unwrap();
    let text = String::from_utf8_lossy(&again.stdout);
    assert!(
        again.status.success() && text.contains("5 runs (5 skipped, 0 failed)"),
        "{text}{}",
        stderr(&again)
    );

    // A study that changed under the finished sweep is refused before anything runs.
    write_study(&dir, &study_text("2.5e-5"));
    let changed = sweep(&study, &out).output().unwrap();
    let e = stderr(&changed);
    assert_eq!(changed.status.code(), Some(2), "{e}");
    assert!(
        e.contains("dt-coarse/seed-1") && e.contains("another config"),
        "{e}"
    );
}

#[test]
fn a_case_above_the_time_step_guard_must_be_forced() {
    let dir = fresh_dir("sweep_guard");
    let study = write_study(&dir, &study_text("6e-5"));
    let out = dir.join("out");
    let refused = sweep(&study, &out).output().unwrap();
    let e = stderr(&refused);
    assert_eq!(refused.status.code(), Some(2), "{e}");
    for part in [
        "case `dt-coarse` (seed 1)",
        "`time.dt` = 6e-5 is out of range",
        "the recommended time step is 2.43e-5 s",
        "`force = true` on the axis value",
    ] {
        assert!(e.contains(part), "`{e}` lacks `{part}`");
    }
    assert!(!out.exists(), "the sweep wrote before refusing");
    // Three seeds at least for the reference.
    let text =
        study_text("3e-5").replace("reference_seeds = [1, 2, 3]", "reference_seeds = [1, 2]");
    let refused = sweep(&write_study(&dir, &text), &out).output().unwrap();
    let e = stderr(&refused);
    assert!(
        e.contains("study.reference_seeds") && e.contains("at least 3"),
        "{e}"
    );
}

#[test]
fn a_sweep_emitted_as_a_slurm_array_and_gathered_writes_the_local_table() {
    let dir = fresh_dir("sweep_slurm");
    let study = write_study(&dir, &study_text("3e-5"));
    let out = dir.join("cluster");
    let emitted = scree()
        .args(["--threads", "1", "sweep"])
        .arg(&study)
        .arg("--emit")
        .arg("slurm")
        .arg(&out)
        .output()
        .unwrap();
    assert!(emitted.status.success(), "{}", stderr(&emitted));
    let scripts = out.join("slurm");
    let array = std::fs::read_to_string(scripts.join("sweep.sbatch")).unwrap();
    for part in [
        "#SBATCH --array=0-2",
        "#SBATCH --requeue",
        "#SBATCH --signal=B:TERM@300",
        "scontrol requeue",
    ] {
        assert!(array.contains(part), "{part} in\n{array}");
    }
    let submit = std::fs::read_to_string(scripts.join("submit.sh")).unwrap();
    assert!(submit.contains("--dependency=afterany:"), "{submit}");
    // Each task as Slurm would start it, with this build's scree.
    for task in 0..3 {
        let run = Command::new("bash")
            .arg(scripts.join("sweep.sbatch"))
            .env("SLURM_ARRAY_TASK_ID", task.to_string())
            .env("SCREE", env!("CARGO_BIN_EXE_scree"))
            .output()
            .unwrap();
        assert!(run.status.success(), "task {task}: {}", stderr(&run));
        assert!(!out.join("sweep.csv").exists(), "a task wrote the table");
    }
    let gather = Command::new("bash")
        .arg(scripts.join("gather.sbatch"))
        .env("SCREE", env!("CARGO_BIN_EXE_scree"))
        .output()
        .unwrap();
    assert!(gather.status.success(), "{}", stderr(&gather));
    assert_same_tables(&out, straight());
    // A gather before every run has ended says which have not.
    let early = dir.join("early");
    let task = sweep(&study, &early)
        .args(["--task", "1"])
        .output()
        .unwrap();
    assert!(task.status.success(), "{}", stderr(&task));
    let refused = scree()
        .arg("sweep")
        .arg(&study)
        .arg("--gather")
        .arg(&early)
        .output()
        .unwrap();
    let e = stderr(&refused);
    assert_eq!(refused.status.code(), Some(2), "{e}");
    assert!(
        e.contains("reference seed 1") && e.contains("have not ended"),
        "{e}"
    );
}
