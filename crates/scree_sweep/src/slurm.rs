//! `scree sweep STUDY --emit slurm DIR`: the study as a Slurm job array, one task per case, and
//! a dependent job that gathers the table and report.
//!
//! Written to `DIR/slurm/`:
//!
//! - `sweep.sbatch`: the array (`--array=0-<cases − 1>`); task k runs case k's seeds into the
//!   same `DIR/<case>/seed-<n>/` folders a local sweep uses (`scree sweep STUDY --out DIR
//!   --task k`). Slurm sends SIGTERM five minutes before the time limit (`--signal=B:TERM@300`);
//!   the script passes it on, scree saves a checkpoint of every run in flight and exits with 143,
//!   and the script requeues the task (`--requeue`, `scontrol requeue`), which resumes from the
//!   checkpoints;
//! - `gather.sbatch`: `scree sweep --gather DIR`, the table, report and figures from the runs on
//!   disk;
//! - `submit.sh`: submits the array, then the gather with `--dependency=afterany` on it;
//! - `study`: the study file's absolute path, which `scree sweep --gather DIR` reads.

use std::path::{Path, PathBuf};

use crate::{Study, SweepError};

/// Seconds before the time limit at which Slurm asks a task to stop (it saves checkpoints).
pub const STOP_BEFORE_LIMIT_S: u32 = 300;

/// The folder of the scripts in a sweep's output folder.
pub fn slurm_dir(out_dir: &Path) -> PathBuf {
    out_dir.join("slurm")
}

/// The file in `slurm_dir` naming the study.
pub const STUDY_FILE: &str = "study";

/// The study file a sweep folder's scripts were written for (`DIR/slurm/study`).
pub fn study_of(out_dir: &Path) -> Result<PathBuf, SweepError> {
    let path = slurm_dir(out_dir).join(STUDY_FILE);
    std::fs::read_to_string(&path)
        .map(|s| PathBuf::from(s.trim()))
        .map_err(|e| {
            SweepError::Output(format!(
                "{}: {e}; give the study file (`scree sweep STUDY --gather DIR`) or emit the scripts first (`--emit slurm DIR`)",
                path.display()
            ))
        })
}

/// A path as a double-quoted shell word.
fn quoted(path: &Path) -> String {
    format!(
        "\"{}\"",
        path.display()
            .to_string()
            .replace('\\', "\\\\")
            .replace('"', "\\\"")
            .replace('$', "\\$")
            .replace('`', "\\`")
    )
}

fn absolute(path: &Path) -> Result<PathBuf, SweepError> {
    std::path::absolute(path).map_err(|e| SweepError::Output(format!("{}: {e}", path.display())))
}

/// Writes the scripts of `study` for the sweep folder `out_dir`, each task on `threads` worker
/// threads, running the scree executable `scree`; returns the paths written.
pub fn emit(
    study: &Study,
    out_dir: &Path,
    scree: &Path,
    threads: usize,
) -> Result<Vec<PathBuf>, SweepError> {
    let cases = study.cases();
    // The plan checks every run's scene now, as a local sweep would before its first run.
    crate::plan(study, &cases, out_dir)?;
    let (out, study_path, scree) = (absolute(out_dir)?, absolute(&study.path)?, absolute(scree)?);
    let dir = slurm_dir(&out);
    std::fs::create_dir_all(&dir)
        .map_err(|e| SweepError::Output(format!("cannot create {}: {e}", dir.display())))?;
    let name = &study.name;
    let last = cases.len() - 1;
    let threads = threads.max(1);
    let header = |job: &str, extra: &str| {
        format!(
            "#!/bin/bash\n\
             # Written by `scree sweep {study} --emit slurm {out}`.\n\
             #SBATCH --job-name=scree-{name}-{job}\n\
             #SBATCH --cpus-per-task={threads}\n\
             #SBATCH --time=24:00:00\n\
             #SBATCH --output={log}/{job}-%A_%a.out\n\
             {extra}\
             set -uo pipefail\n\
             SCREE=\"${{SCREE:-{scree}}}\"\n",
            study = study_path.display(),
            out = out.display(),
            log = dir.display(),
            scree = scree.display().to_string().replace('"', "\\\""),
        )
    };
    let sweep = format!(
        "{}\
         # One task per case (0 to {last}: {cases}).\n\
         # SIGTERM {STOP_BEFORE_LIMIT_S} s before the time limit: scree saves a checkpoint of every run in\n\
         # flight and exits with 143; the task is requeued and resumes from them.\n\
         \"$SCREE\" --threads {threads} sweep {study} --out {out} --task \"$SLURM_ARRAY_TASK_ID\" --quiet &\n\
         pid=$!\n\
         trap 'kill -TERM \"$pid\"' TERM\n\
         wait \"$pid\"; status=$?\n\
         # A trapped signal ends the first wait early: wait again for scree's own exit status.\n\
         if kill -0 \"$pid\" 2>/dev/null; then wait \"$pid\"; status=$?; fi\n\
         if [ \"$status\" -eq 143 ] && [ -n \"${{SLURM_ARRAY_JOB_ID:-}}\" ]; then\n\
         \x20   scontrol requeue \"${{SLURM_ARRAY_JOB_ID}}_${{SLURM_ARRAY_TASK_ID}}\"\n\
         fi\n\
         exit \"$status\"\n",
        header(
            "runs",
            &format!(
                "#SBATCH --array=0-{last}\n#SBATCH --requeue\n#SBATCH --signal=B:TERM@{STOP_BEFORE_LIMIT_S}\n"
            )
        ),
        cases = cases
            .iter()
            .map(|c| c.name.as_str())
            .collect::<Vec<_>>()
            .join(", "),
        study = quoted(&study_path),
        out = quoted(&out),
    );
    let gather = format!(
        "{}\"$SCREE\" sweep --gather {out}\n",
        header("gather", ""),
        out = quoted(&out),
    );
    let submit = format!(
        "#!/bin/bash\n\
         # Submits the runs of study `{name}` as a job array and the gather after them.\n\
         set -euo pipefail\n\
         cd {dir}\n\
         runs=$(sbatch --parsable sweep.sbatch)\n\
         sbatch --dependency=afterany:\"${{runs%%;*}}\" gather.sbatch\n",
        dir = quoted(&dir),
    );
    let files = [
        ("sweep.sbatch", sweep),
        ("gather.sbatch", gather),
        ("submit.sh", submit),
        (STUDY_FILE, format!("{}\n", study_path.display())),
    ];
    let mut written = Vec::new();
    for (file, text) in files {
        let path = dir.join(file);
        scree_core::write_atomic(&path, text.as_bytes())
            .map_err(|e| SweepError::Output(format!("cannot write {}: {e}", path.display())))?;
        written.push(path);
    }
    Ok(written)
}
