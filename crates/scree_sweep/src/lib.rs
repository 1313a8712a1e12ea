//! Studies: `scree sweep STUDY.toml --out DIR [--jobs N]`.
//!
//! A study file ([`Study`]) names a base scene file and axes; each value of an axis is a set of
//! `--set` overrides and run flags (`force`). The axes combine one at a time or as a grid into
//! [`Case`]s, one of them the reference. [`sweep`] runs every case, once per seed, in
//! `DIR/<case>/seed-<n>/` through the scene's [`SceneRunner`](scree_engine::SceneRunner) (with
//! its checkpoints and `summary.json`), several at a time (`--jobs`, each run in its own rayon
//! pool of cores / jobs threads), and resumably: a run with a complete summary is skipped, an
//! interrupted one continues from its checkpoint. It then writes, atomically:
//!
//! - `DIR/sweep.csv` ([`table`]): one row per case: its values and overrides, its cost, its
//!   metrics (angle of repose, flowing-layer thickness, surface velocity) with their
//!   seed-to-seed spread, and its differences from the reference, each next to the reference's
//!   own seed-to-seed spread (the noise floor), the velocity field's included ([`field`]);
//! - `DIR/report.md` and `DIR/error_vs_cost.png` ([`report`]): the same as a table, and the
//!   error against the cost; the similarity of each case's flow to the reference's and the
//!   sensitivity ranking of the axes, with `sensitivity.png`, `profiles_<axis>.png` and
//!   `fields_<axis>.png` ([`similarity`]).
//!
//! The measured metrics are a drum's: a study's base scene is a drum.

pub mod execute;
pub mod field;
pub mod profile;
pub mod report;
pub mod similarity;
pub mod slurm;
pub mod study;
pub mod table;

use std::path::PathBuf;

use scree_core::ConfigError;
use scree_engine::RunError;

pub use execute::{
    PlannedRun, RunRecord, RunStatus, SweepOptions, SweepOutcome, SweepScope, plan, sweep,
};
pub use field::Field;
pub use profile::Profile;
pub use study::{
    Axis, AxisValue, Case, MIN_REFERENCE_SEEDS, Mode, REFERENCE, Study, is_study_file,
};
pub use table::{CSV_FILE, CaseRow, case_rows};

/// Why a sweep could not run, or stopped.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// The study file is wrong; the message names the key and what to change.
    #[error("{}: {message}", path.display())]
    Study {
        /// The study file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// One case's scene is refused (an override out of range, a time step above the guard).
    #[error("case `{case}` (seed {seed}): {error}{}", force_hint(error))]
    Case {
        /// The case's name.
        case: String,
        /// The seed of the refused run.
        seed: u64,
        /// The refusal.
        #[source]
        error: Box<ConfigError>,
    },
    /// The output folder, or a run in it, is not what this study would write.
    #[error("{0}")]
    Output(String),
    /// A run could not start.
    #[error(transparent)]
    Run(#[from] RunError),
    /// A signal stopped the sweep; the runs in flight saved checkpoints.
    #[error(
        "stopped by {name}; finished runs are kept and interrupted ones saved checkpoints: run the same `scree sweep` again to go on"
    )]
    Interrupted {
        /// The signal's number (the process exits with 128 + it).
        signal: usize,
        /// The signal's name.
        name: &'static str,
    },
}

/// In a study, `force = true` on an axis value is what `--force` is on the command line.
fn force_hint(error: &ConfigError) -> &'static str {
    if matches!(error, ConfigError::Advised { .. }) {
        " (in a study, `force = true` on the axis value runs above the bound)"
    } else {
        ""
    }
}
