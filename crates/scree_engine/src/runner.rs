//! How a scene kind runs: the [`SceneRunner`] trait that `scree run`, `scree check` and
//! `scree bench` drive every scene kind through, whatever its type.
//!
//! A scene kind is a plugin crate: its `[scene]` struct implements
//! [`Scene`](scree_config::Scene) (what the scene *is*: validation, initial state, samplers) and
//! [`SceneRunner`] (what running it *does*: its phases, its outputs, the state a benchmark times),
//! both registered under the same `type` name. [`scene_runner`] reads the `[scene]` table of a
//! config a second time, as the runner of its kind, so that no command needs to know which kinds
//! exist or to downcast the scene.

use std::fmt;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::AtomicUsize;

use scree_checkpoint::Checkpoint;
use scree_config::SceneConfig;
use scree_core::{ConfigError, Real};

use crate::{RunError, Simulation};

/// Options of a run that are not physics.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// Directory of the output files and the checkpoint (created if missing).
    pub out_dir: PathBuf,
    /// Show a progress bar on stderr.
    pub progress: bool,
    /// Set to a signal's number (by a signal handler) to stop the run with a checkpoint.
    pub stop: Arc<AtomicUsize>,
    /// Stop after the phase of this name, with a checkpoint (one of
    /// [`SceneRunner::stop_phases`]).
    pub stop_after: Option<String>,
}

/// How a run ended without an error.
#[derive(Debug, Clone, PartialEq)]
pub enum RunOutcome {
    /// Every phase ran; the outputs (at least `summary.json`) are in the output folder.
    Finished {
        /// The scene's summary, as written to `summary.json`.
        summary: serde_json::Value,
        /// The result in a few lines for a person, ending in a newline.
        headline: String,
    },
    /// The run stopped after the named phase, as asked, with a checkpoint.
    Stopped {
        /// The phase's name.
        phase: String,
    },
}

/// A derived quantity of a scene that `scree check` prints (e.g. a drum's Froude number).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SceneQuantity {
    /// Machine name, snake_case with its unit, e.g. `rotation_rad_s`.
    pub key: &'static str,
    /// Words for a person, e.g. `rotation`.
    pub label: &'static str,
    /// The value, in `unit`.
    pub value: Real,
    /// SI unit, empty for a dimensionless number.
    pub unit: &'static str,
}

/// What running a scene kind does. Implement it on the kind's `[scene]` struct with
/// `#[typetag::serde(name = "<type>")]`, the same name as its
/// [`Scene`](scree_config::Scene) implementation.
#[typetag::serde(tag = "type")]
pub trait SceneRunner: fmt::Debug + Send + Sync {
    /// Runs the scene from its initial state, or from `checkpoint` (a state of an earlier run of
    /// the same config), into `options.out_dir`, writing whatever files the kind writes besides
    /// its summary, and returns the summary: [`run_scene`] completes it and writes it as
    /// `summary.json`, once, after every other output. An output folder that cannot be written
    /// is an error before anything is simulated.
    fn run(
        &self,
        config: &SceneConfig,
        checkpoint: Option<&Checkpoint>,
        options: &RunOptions,
    ) -> Result<RunOutcome, RunError>;

    /// Names of the phases a run may stop after (`scree run --stop-after`), in order; none for a
    /// kind without phases (the default).
    fn stop_phases(&self) -> &'static [&'static str] {
        &[]
    }

    /// The state `scree bench` times when it is given no checkpoint: by default the initial
    /// state.
    fn bench_state(&self, config: &SceneConfig) -> Result<Simulation, RunError> {
        Ok(Simulation::new(config)?)
    }

    /// The kind's own derived quantities for `scree check`; none by default.
    fn check_quantities(&self, _config: &SceneConfig) -> Vec<SceneQuantity> {
        Vec::new()
    }
}

/// The runner of the config's scene kind: its `[scene]` table read as a [`SceneRunner`].
pub fn scene_runner(config: &SceneConfig) -> Result<Box<dyn SceneRunner>, RunError> {
    config.scene_table()?.try_into().map_err(|e: toml::de::Error| {
        RunError::Config(ConfigError::Invalid {
            key: "scene.type".into(),
            message: format!(
                "the scene kind `{}` has no runner ({}); its plugin must implement `SceneRunner`",
                config.scene_type(),
                e.message().trim()
            ),
        })
    })
}

/// File name of a run's summary in its output folder.
pub const SUMMARY_FILE: &str = "summary.json";

/// Runs the scene of `config` through its kind's [`SceneRunner`] (see [`SceneRunner::run`]) and
/// writes its summary as `summary.json`, atomically and last, with what the engine decided for
/// the run: `time_step` (the [`TimeStep`](crate::TimeStep): dt, how it was chosen, the bound it
/// was checked against) and `warnings` (a forced time step above the bound). The path
/// `scree run` and `scree sweep` take.
pub fn run_scene(
    config: &SceneConfig,
    checkpoint: Option<&Checkpoint>,
    options: &RunOptions,
) -> Result<RunOutcome, RunError> {
    let runner = scene_runner(config)?;
    let step = crate::time_step(config)?;
    if let Some(w) = &step.warning {
        tracing::warn!("{w}");
    }
    match runner.run(config, checkpoint, options)? {
        RunOutcome::Finished {
            mut summary,
            headline,
        } => {
            let map = summary.as_object_mut().ok_or_else(|| {
                RunError::Output(format!(
                    "the `{}` scene's summary is not a JSON object",
                    config.scene_type()
                ))
            })?;
            let warnings: Vec<String> = step.warning.iter().cloned().collect();
            map.insert(
                "time_step".into(),
                serde_json::to_value(&step).map_err(|e| RunError::Output(e.to_string()))?,
            );
            map.insert("warnings".into(), warnings.into());
            write_json(&options.out_dir.join(SUMMARY_FILE), &summary)?;
            Ok(RunOutcome::Finished { summary, headline })
        }
        stopped => Ok(stopped),
    }
}

/// The error of a failed write of `path`, naming it.
pub fn io_error(path: &Path) -> impl Fn(std::io::Error) -> RunError + '_ {
    move |e| RunError::Output(format!("cannot write {}: {e}", path.display()))
}

/// Names of the files a failed run leaves in its output folder (see [`write_failure`]): the
/// diagnosis, the state that failed, and the state at the last passed health check (a
/// checkpoint, and a scene's ParaView view of it).
pub const FAILURE_FILES: [&str; 4] = [
    "failure.json",
    "failure.vtp",
    "last-good.checkpoint",
    "last-good.vtp",
];

/// Fails unless files can be created in `dir` (created if missing): checked before a run starts,
/// so that no simulation time is lost to an output folder that cannot be written. Removes the
/// diagnosis of an earlier failed run there ([`FAILURE_FILES`]), which no longer applies.
pub fn check_output_dir(dir: &Path) -> Result<(), RunError> {
    let refuse = |e: std::io::Error| {
        RunError::Output(format!(
            "the output folder {} cannot be written: {e}",
            dir.display()
        ))
    };
    std::fs::create_dir_all(dir).map_err(refuse)?;
    let probe = dir.join(".scree-write-check");
    scree_core::write_atomic(&probe, b"").map_err(refuse)?;
    std::fs::remove_file(&probe).map_err(refuse)?;
    for stale in FAILURE_FILES {
        match std::fs::remove_file(dir.join(stale)) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(refuse(e)),
            _ => {}
        }
    }
    Ok(())
}

/// Writes `value` as pretty JSON to `path`, atomically.
pub fn write_json(path: &Path, value: &impl serde::Serialize) -> Result<(), RunError> {
    let text = serde_json::to_string_pretty(value).map_err(|e| RunError::Output(e.to_string()))?;
    scree_core::write_atomic(path, text.as_bytes()).map_err(io_error(path))
}

/// What a failed run leaves behind in `dir`: `failure.json` with the error, the step and time it
/// stopped at, the health checks' record and the scene's own (`record`, e.g. a drum's
/// flow-state series), so that nothing measured so far is lost; and `last_good`, the state at
/// the last passed health check, as `last-good.checkpoint` (for `scree bench --from`, or to
/// look at it), named in `failure.json`.
pub fn write_failure(
    dir: &Path,
    error: &RunError,
    sim: &Simulation,
    last_good: Option<&Checkpoint>,
    record: serde_json::Value,
) -> Result<(), RunError> {
    std::fs::create_dir_all(dir).map_err(io_error(dir))?;
    let clock = sim.clock();
    let last_good = match last_good {
        Some(good) => {
            let path = dir.join(FAILURE_FILES[2]);
            good.write(&path)
                .map_err(|e| RunError::Output(format!("cannot write the last good state: {e}")))?;
            serde_json::json!({
                "file": FAILURE_FILES[2],
                "step": good.step,
                "simulated_time_s": good.time,
                "progress": good.progress,
            })
        }
        None => serde_json::Value::Null,
    };
    let report = serde_json::json!({
        "error": error.to_string(),
        "step": clock.step,
        "simulated_time_s": clock.time,
        "last_good": last_good,
        "health": sim.world.resource::<crate::HealthRecord>(),
        "record": record,
    });
    write_json(&dir.join(FAILURE_FILES[0]), &report)
}
