//! Checkpoints of a [`Simulation`], and the control of a long run: when it writes them, and
//! whether it was asked to stop.
//!
//! A checkpoint holds the resolved config and every state part the scene's schedule registered
//! (see [`scree_core::state`]); a simulation resumed from it is built from that config, so its
//! schedule, kernels and derived settings are the ones that made the state, and continues
//! bitwise as the uninterrupted run would. No random numbers are drawn after a scene's initial
//! placement, so no generator state needs storing: the seed in the stored config suffices.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use scree_checkpoint::{Checkpoint, CheckpointError};
use scree_config::SceneConfig;
use scree_core::{ConfigError, ConfigResult, Real, capture_state, restore_state};

use crate::{RunError, Simulation};

/// File name of a run's checkpoint in its output folder.
pub const CHECKPOINT_FILE: &str = "checkpoint";

impl Simulation {
    /// The checkpoint of the current state (made from `config`), with `progress` describing the
    /// run's progress in words. Writing a checkpoint never changes a run: it only reads the
    /// state (on the GPU backend, after copying it into the CPU's form).
    pub fn checkpoint(
        &mut self,
        config: &SceneConfig,
        progress: String,
    ) -> Result<Checkpoint, RunError> {
        // On the GPU backend the parts are first filled from the GPU, in the CPU's form.
        scree_gpu::prepare_checkpoint(&mut self.world).map_err(|d| self.diverged(d))?;
        let clock = self.clock();
        let config = toml::to_string(config)
            .map_err(|e| RunError::Output(format!("the config does not serialise: {e}")))?;
        Ok(Checkpoint {
            scree_version: env!("CARGO_PKG_VERSION").into(),
            config,
            step: clock.step,
            time: clock.time,
            progress,
            parts: capture_state(&self.world).map_err(|e| RunError::Output(e.to_string()))?,
        })
    }

    /// Builds the simulation of `config` (which must be the checkpoint's config, see
    /// [`checkpoint_config`]) and replaces its state by the checkpoint's.
    pub fn from_checkpoint(
        config: &SceneConfig,
        checkpoint: &Checkpoint,
    ) -> Result<Self, RunError> {
        let mut sim = Simulation::new(config)?;
        restore_state(&mut sim.world, &checkpoint.parts).map_err(|e| {
            RunError::Output(format!("the checkpoint does not fit its own config: {e}"))
        })?;
        scree_gpu::restore_checkpoint(&mut sim.world).map_err(RunError::Output)?;
        Ok(sim)
    }
}

/// The config stored in `checkpoint`, with `overrides` applied; an override of a key outside
/// `allowed` (prefixes such as `"output."` or exact keys such as `"time.dt"`) is refused, naming
/// `purpose` (what keeps the stored config, e.g. "a resumed run").
pub fn checkpoint_config(
    checkpoint: &Checkpoint,
    overrides: &[String],
    allowed: &[&str],
    purpose: &str,
) -> ConfigResult<SceneConfig> {
    for o in overrides {
        let key = o.split_once('=').map_or(o.as_str(), |(k, _)| k).trim();
        let permitted = allowed.iter().any(|a| {
            if a.ends_with('.') {
                key.starts_with(a)
            } else {
                key == *a
            }
        });
        if !permitted {
            return Err(ConfigError::Invalid {
                key: key.to_string(),
                message: format!(
                    "{purpose} keeps the config stored in its checkpoint; `--set` may change only {}",
                    allowed
                        .iter()
                        .map(|a| if a.ends_with('.') {
                            format!("{a}*")
                        } else {
                            a.to_string()
                        })
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            });
        }
    }
    SceneConfig::from_toml(&checkpoint.config, overrides)
        .map(|(config, _)| config)
        .map_err(|e| match e {
            ConfigError::Parse(m) => ConfigError::Parse(format!("the checkpoint's config: {m}")),
            other => other,
        })
}

/// Reads a checkpoint given as a file, or as a run's output folder holding [`CHECKPOINT_FILE`].
/// Returns the checkpoint and its file.
pub fn read_checkpoint(path: &Path) -> Result<(Checkpoint, PathBuf), RunError> {
    let file = if path.is_dir() {
        path.join(CHECKPOINT_FILE)
    } else {
        path.to_path_buf()
    };
    match Checkpoint::read(&file) {
        Ok(c) => Ok((c, file)),
        Err(e) => {
            let prev = scree_checkpoint::previous_path(&file);
            let hint = if !matches!(e, CheckpointError::Io { .. }) && prev.is_file() {
                format!(
                    "; the checkpoint before it is {} (give that file to resume from it)",
                    prev.display()
                )
            } else {
                String::new()
            };
            Err(RunError::Output(format!("cannot resume: {e}{hint}")))
        }
    }
}

/// When a run resumes from another file (such as `checkpoint.prev`) into a folder whose own
/// checkpoint cannot be read, moves that one to `checkpoint.damaged`: otherwise the run's first
/// checkpoint would keep it as `checkpoint.prev`, in place of the good one resumed from.
pub fn set_aside_damaged_checkpoint(source: &Path, out_dir: &Path) -> Result<(), RunError> {
    let own = out_dir.join(CHECKPOINT_FILE);
    if source == own || !own.exists() || Checkpoint::read(&own).is_ok() {
        return Ok(());
    }
    let aside = own.with_file_name("checkpoint.damaged");
    std::fs::rename(&own, &aside)
        .map_err(|e| RunError::Output(format!("cannot move {} aside: {e}", own.display())))?;
    tracing::warn!(
        "{} cannot be read; moved it to {}",
        own.display(),
        aside.display()
    );
    Ok(())
}

/// Signal numbers a run stops on (SIGINT, SIGTERM), as they are on every Unix.
pub const STOP_SIGNALS: [(usize, &str); 2] = [(2, "SIGINT"), (15, "SIGTERM")];

/// The signal whose number a handler stored in `stop` (0: none), with its name.
pub fn stop_signal(stop: &AtomicUsize) -> Option<(usize, &'static str)> {
    match stop.load(Ordering::Relaxed) {
        0 => None,
        n => Some((
            n,
            STOP_SIGNALS
                .iter()
                .find(|s| s.0 == n)
                .map_or("signal", |s| s.1),
        )),
    }
}

/// When a long run writes checkpoints, and whether it has been asked to stop.
#[derive(Debug)]
pub struct RunControl {
    /// Where checkpoints go (`None`: nowhere).
    path: Option<PathBuf>,
    /// Wall-clock interval between periodic checkpoints (`None`: only at phase ends and stops).
    interval: Option<Duration>,
    /// When the last checkpoint was written, or the run started.
    last: Instant,
    /// The number of the signal that asked the run to stop (0: none); set by a signal handler.
    stop: Arc<AtomicUsize>,
}

impl RunControl {
    /// Checkpoints to `path` every `interval_s` seconds of wall time (0: only at phase ends and
    /// stops), stopping when `stop` holds a signal number.
    pub fn new(path: Option<PathBuf>, interval_s: Real, stop: Arc<AtomicUsize>) -> Self {
        Self {
            path,
            // An interval beyond what a Duration holds (about 6e11 years) never comes due.
            interval: (interval_s > 0.0)
                .then(|| Duration::try_from_secs_f64(interval_s).ok())
                .flatten(),
            last: Instant::now(),
            stop,
        }
    }

    /// No checkpoints, no stop requests.
    pub fn none() -> Self {
        Self::new(None, 0.0, Arc::default())
    }

    /// The signal that asked the run to stop, if one did: its number and name.
    pub fn stop_requested(&self) -> Option<(usize, &'static str)> {
        stop_signal(&self.stop)
    }

    /// True when a periodic checkpoint is due.
    pub fn periodic_due(&self) -> bool {
        self.path.is_some() && self.interval.is_some_and(|i| self.last.elapsed() >= i)
    }

    /// The checkpoint file, if checkpoints are written.
    pub fn path(&self) -> Option<&Path> {
        self.path.as_deref()
    }

    /// The end of a run stopped by signal `signal` (`name`): writes `checkpoint` (when
    /// checkpoints are written) and returns the error that says where the run stopped and how to
    /// resume it (or the write's error).
    pub fn stop(&mut self, checkpoint: &Checkpoint, signal: usize, name: &'static str) -> RunError {
        if let Err(e) = self.write(checkpoint) {
            return e;
        }
        RunError::Interrupted {
            signal,
            name,
            step: checkpoint.step,
            time: checkpoint.time,
            checkpoint: self.path().map(Path::to_path_buf),
        }
    }

    /// Writes `checkpoint` (when checkpoints are written) and restarts the interval.
    pub fn write(&mut self, checkpoint: &Checkpoint) -> Result<(), RunError> {
        let Some(path) = &self.path else {
            return Ok(());
        };
        let start = Instant::now();
        let bytes = checkpoint
            .write(path)
            .map_err(|e| RunError::Output(format!("cannot write the checkpoint: {e}")))?;
        tracing::info!(
            "checkpoint {} at step {} ({}): {:.1} MB in {:.2} s",
            path.display(),
            checkpoint.step,
            checkpoint.progress,
            bytes as f64 / 1e6,
            start.elapsed().as_secs_f64()
        );
        self.last = Instant::now();
        Ok(())
    }
}
