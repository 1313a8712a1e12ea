//! Running a study's cases: planned and checked up front, run several at a time, resumable.
//!
//! Every run (a case at one seed) is planned before any starts: its scene is the base file with
//! the study's `set`, the case's overrides and `seed=<n>`, checked as `scree run` checks it, and
//! its time step passes the guard (or the case is forced). Then each run's folder says where it
//! stands:
//!
//! - a `summary.json` with the engine's `time_step` record, of this run's config: finished,
//!   skipped;
//! - a `failure.json` (the run stopped with a diagnosis): failed, skipped (delete the folder to
//!   run it again);
//! - a readable `checkpoint` (or `checkpoint.prev`) of this run's config: interrupted, continued
//!   from it, to the same results as an uninterrupted run;
//! - otherwise: run from the start.
//!
//! A folder holding a run of another config (the study file changed) is an error, before
//! anything runs. The runs go to `jobs` worker threads, each run in its own rayon pool of
//! `threads / jobs` threads; SIGINT or SIGTERM stops every run in flight with a checkpoint.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Instant;

use indicatif::{ProgressBar, ProgressStyle};
use scree_checkpoint::Checkpoint;
use scree_config::SceneConfig;
use scree_core::Real;
use scree_engine::{
    CHECKPOINT_FILE, FAILURE_FILES, RunError, RunOptions, RunOutcome, SUMMARY_FILE,
    check_output_dir, read_checkpoint, run_scene, set_aside_damaged_checkpoint, time_step,
};
use scree_scene_drum::run::DrumSummary;

use crate::table::{CSV_FILE, case_rows, write_csv};
use crate::{Case, CaseRow, Study, SweepError, report};

/// How a sweep runs: where, how many runs at a time, on how many threads.
#[derive(Debug, Clone)]
pub struct SweepOptions {
    /// Output folder: `<case>/seed-<n>/` per run, `sweep.csv`, `report.md` and the plot.
    pub out_dir: PathBuf,
    /// Runs at a time, at least 1.
    pub jobs: usize,
    /// Worker threads for all runs together; each run gets `threads / jobs` (at least 1).
    pub threads: usize,
    /// Show the overall progress bar on stderr.
    pub progress: bool,
    /// Set to a signal's number (by a signal handler) to stop every run with a checkpoint.
    pub stop: Arc<AtomicUsize>,
    /// Where every run steps (`--backend`).
    pub backend: scree_config::Backend,
    /// Which part of the sweep this process does.
    pub scope: SweepScope,
}

/// Which part of a sweep one process does: all of it, one case's runs (a task of a job array),
/// or only the table and report from the runs on disk.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SweepScope {
    /// Run every case, then write the table and report.
    #[default]
    All,
    /// Run the seeds of case `k` (in [`Study::cases`] order) only; no table or report.
    Case(usize),
    /// Run nothing: every run must have ended; write the table and report.
    Gather,
}

/// How a run of a case ended.
#[derive(Debug, Clone, PartialEq)]
pub enum RunStatus {
    /// Its `summary.json` and `field.csv` are in its folder.
    Finished,
    /// It stopped with an error (in its `failure.json` where the run wrote one).
    Failed(String),
}

/// One run of a case (a seed) and how it ended.
#[derive(Debug, Clone, PartialEq)]
pub struct RunRecord {
    /// Index of the case in [`Study::cases`].
    pub case: usize,
    /// The run's seed.
    pub seed: u64,
    /// The run's folder.
    pub dir: PathBuf,
    /// How it ended.
    pub status: RunStatus,
    /// True when it had ended before this sweep started (skipped).
    pub skipped: bool,
}

/// What a sweep did and wrote.
#[derive(Debug, Clone)]
pub struct SweepOutcome {
    /// The rows of `sweep.csv`, the reference first.
    pub rows: Vec<CaseRow>,
    /// Every run.
    pub runs: Vec<RunRecord>,
    /// Wall-clock time of this sweep (runs skipped not included), s.
    pub wall_time_s: Real,
    /// Threads of each run.
    pub threads_per_run: usize,
}

/// A run of a case, planned: its scene checked, its time step past the guard.
#[derive(Debug)]
pub struct PlannedRun {
    /// Index of the case in [`Study::cases`].
    pub case: usize,
    /// The run's seed.
    pub seed: u64,
    /// The run's folder.
    pub dir: PathBuf,
    /// The run's scene: the base file with the study's and the case's overrides and the seed,
    /// with the case's run flags.
    pub config: SceneConfig,
    /// Planned particle-steps (particles × steps): the run's share of the progress bar.
    pub work: u64,
}

/// Where a planned run stands in its folder.
enum Found {
    Finished,
    Failed(String),
    Interrupted,
    Fresh,
}

impl Found {
    /// How the run ended, if it had before this sweep (then it is skipped).
    fn ended(&self) -> Option<RunStatus> {
        match self {
            Found::Finished => Some(RunStatus::Finished),
            Found::Failed(e) => Some(RunStatus::Failed(e.clone())),
            Found::Interrupted | Found::Fresh => None,
        }
    }
}

/// Runs every case of `study` (see the module documentation) and writes `sweep.csv`,
/// `report.md` and its figures to `options.out_dir`; with [`SweepScope::Case`] runs one case
/// only, with [`SweepScope::Gather`] only writes the table and report.
pub fn sweep(study: &Study, options: &SweepOptions) -> Result<SweepOutcome, SweepError> {
    if options.jobs == 0 {
        return Err(SweepError::Output(
            "`--jobs` = 0: run at least one case at a time".into(),
        ));
    }
    let cases = study.cases();
    let mut plans = plan(study, &cases, &options.out_dir)?;
    for p in &mut plans {
        p.config.flags.backend = options.backend;
    }
    check_output_dir(&options.out_dir)?;
    if let SweepScope::Case(k) = options.scope {
        if k >= cases.len() {
            return Err(SweepError::Output(format!(
                "task {k} is out of range: the study has {} cases, tasks 0 to {}",
                cases.len(),
                cases.len() - 1
            )));
        }
        plans.retain(|p| p.case == k);
    }
    let found: Vec<Found> = plans.iter().map(found).collect::<Result<_, _>>()?;
    if options.scope == SweepScope::Gather {
        let open: Vec<String> = plans
            .iter()
            .zip(&found)
            .filter(|(_, f)| f.ended().is_none())
            .map(|(p, _)| format!("{} seed {}", cases[p.case].name, p.seed))
            .collect();
        if !open.is_empty() {
            return Err(SweepError::Output(format!(
                "cannot gather {}: {} of {} runs have not ended ({}); run their tasks first",
                options.out_dir.display(),
                open.len(),
                plans.len(),
                open.join(", ")
            )));
        }
    }
    let threads_per_run = (options.threads / options.jobs).max(1);
    if options.jobs > options.threads {
        tracing::warn!(
            "{} jobs on {} threads: each run gets one thread and they share the cores",
            options.jobs,
            options.threads
        );
    }
    let workers = Workers {
        plans: &plans,
        found: &found,
        cases: &cases,
        threads_per_run,
        options,
        bar: progress_bar(&plans, &found, options.progress),
    };
    workers.announce_skipped();
    let start = Instant::now();
    let statuses = workers.run();
    let wall_time_s = start.elapsed().as_secs_f64();
    if let Some((signal, name)) = scree_engine::checkpoint::stop_signal(&options.stop) {
        return Err(SweepError::Interrupted { signal, name });
    }

    let runs: Vec<RunRecord> = plans
        .iter()
        .zip(statuses)
        .zip(&found)
        .map(|((p, status), f)| RunRecord {
            case: p.case,
            seed: p.seed,
            dir: p.dir.clone(),
            status: status.unwrap_or_else(|| RunStatus::Failed("did not run".into())),
            skipped: f.ended().is_some(),
        })
        .collect();
    if let SweepScope::Case(_) = options.scope {
        return Ok(SweepOutcome {
            rows: Vec::new(),
            runs,
            wall_time_s,
            threads_per_run,
        });
    }
    // A gather ran nothing: its runs' threads are those their summaries record, one job each.
    let (threads_per_run, jobs) = match options.scope {
        SweepScope::Gather => (
            plans
                .iter()
                .find_map(|p| read_summary(&p.dir))
                .map_or(threads_per_run, |s| s.threads),
            1,
        ),
        _ => (threads_per_run, options.jobs),
    };
    let rows = case_rows(&cases, &runs, threads_per_run, jobs)?;
    write_csv(&options.out_dir.join(CSV_FILE), study, &rows)?;
    report::write(&options.out_dir, study, &rows, &runs, wall_time_s)?;
    Ok(SweepOutcome {
        rows,
        runs,
        wall_time_s,
        threads_per_run,
    })
}

/// The overall progress bar: every run's planned particle-steps, those of the runs that ended
/// before already counted (a hidden bar unless `show`).
fn progress_bar(plans: &[PlannedRun], found: &[Found], show: bool) -> ProgressBar {
    let total: u64 = plans.iter().map(|p| p.work).sum();
    let bar = if show {
        ProgressBar::new(total.max(1))
    } else {
        ProgressBar::hidden()
    };
    bar.set_style(
        ProgressStyle::with_template("{msg:36} [{bar:30}] {percent:>3}% ETA {eta}")
            .expect("valid template")
            .progress_chars("=> "),
    );
    let ended = || plans.iter().zip(found).filter(|(_, f)| f.ended().is_some());
    bar.set_position(ended().map(|(p, _)| p.work).sum());
    // The estimate of the time left counts only what this sweep runs.
    bar.reset_eta();
    bar.set_message(runs_done(ended().count(), plans.len()));
    bar
}

/// The progress bar's message.
fn runs_done(done: usize, of: usize) -> String {
    format!("sweep: {done} of {of} runs done")
}

/// The runs of a sweep and what the worker threads share.
struct Workers<'a> {
    plans: &'a [PlannedRun],
    found: &'a [Found],
    cases: &'a [Case],
    threads_per_run: usize,
    options: &'a SweepOptions,
    bar: ProgressBar,
}

impl Workers<'_> {
    /// Logs the runs that ended before this sweep.
    fn announce_skipped(&self) {
        for (p, f) in self.plans.iter().zip(self.found) {
            let name = &self.cases[p.case].name;
            match f {
                Found::Finished => self
                    .bar
                    .suspend(|| tracing::info!("{name} seed {}: finished before, skipped", p.seed)),
                Found::Failed(e) => self.bar.suspend(|| {
                    tracing::warn!(
                        "{name} seed {}: failed before ({e}), skipped; delete {} to run it again",
                        p.seed,
                        p.dir.display()
                    )
                }),
                Found::Interrupted | Found::Fresh => {}
            }
        }
    }

    /// Runs every run that has not ended on `options.jobs` threads, until all have or a signal
    /// stops them; returns how each run ended (`None`: stopped, or never started).
    fn run(&self) -> Vec<Option<RunStatus>> {
        let pending: Vec<usize> = (0..self.plans.len())
            .filter(|&i| self.found[i].ended().is_none())
            .collect();
        let statuses = Mutex::new(self.found.iter().map(Found::ended).collect::<Vec<_>>());
        let next = AtomicUsize::new(0);
        let done = AtomicUsize::new(self.plans.len() - pending.len());
        std::thread::scope(|scope| {
            for _ in 0..self.options.jobs.min(pending.len()) {
                scope.spawn(|| {
                    while self.options.stop.load(Ordering::Relaxed) == 0 {
                        let Some(&i) = pending.get(next.fetch_add(1, Ordering::Relaxed)) else {
                            break;
                        };
                        let Some(status) = self.run_logged(i) else {
                            continue;
                        };
                        statuses.lock().expect("no worker panicked")[i] = Some(status);
                        self.bar.inc(self.plans[i].work);
                        let done = done.fetch_add(1, Ordering::Relaxed) + 1;
                        self.bar.set_message(runs_done(done, self.plans.len()));
                    }
                });
            }
        });
        self.bar.finish_and_clear();
        statuses.into_inner().expect("no worker panicked")
    }

    /// Runs run `i`, logging its start and end; `None` when a signal stopped it.
    fn run_logged(&self, i: usize) -> Option<RunStatus> {
        let plan = &self.plans[i];
        let name = &self.cases[plan.case].name;
        let resume = matches!(self.found[i], Found::Interrupted);
        self.bar.suspend(|| {
            tracing::info!(
                "{name} seed {}: {} in {} on {} thread(s)",
                plan.seed,
                if resume {
                    "resuming from its checkpoint"
                } else {
                    "running"
                },
                plan.dir.display(),
                self.threads_per_run
            )
        });
        let status = run_one(plan, resume, self.threads_per_run, self.options)?;
        self.bar.suspend(|| match &status {
            RunStatus::Finished => tracing::info!("{name} seed {}: finished", plan.seed),
            RunStatus::Failed(e) => tracing::warn!("{name} seed {}: failed: {e}", plan.seed),
        });
        Some(status)
    }
}

/// The folder of the run of `case` at `seed`.
fn run_dir(out_dir: &Path, case: &Case, seed: u64) -> PathBuf {
    out_dir.join(&case.name).join(format!("seed-{seed}"))
}

/// Every run of every case of `study` (its [`Study::cases`]) into `out_dir`, each config checked
/// as `scree run` checks it and its time step past the guard (or forced): what a sweep runs,
/// refused before anything runs.
pub fn plan(study: &Study, cases: &[Case], out_dir: &Path) -> Result<Vec<PlannedRun>, SweepError> {
    let mut plans = Vec::new();
    for (k, case) in cases.iter().enumerate() {
        for &seed in &case.seeds {
            let refuse = |error| SweepError::Case {
                case: case.name.clone(),
                seed,
                error: Box::new(error),
            };
            let overrides: Vec<String> = study
                .set
                .iter()
                .chain(&case.overrides)
                .cloned()
                .chain([format!("seed={seed}")])
                .collect();
            let (mut config, _warnings) =
                SceneConfig::from_toml(&study.scene_text, &overrides).map_err(refuse)?;
            config.flags = case.flags;
            if config.scene_type() != "drum" {
                return Err(SweepError::Study {
                    path: study.path.clone(),
                    message: format!(
                        "`study.scene` is a `{}` scene; a sweep measures drums (angle of repose, flowing layer, surface velocity)",
                        config.scene_type()
                    ),
                });
            }
            let step = time_step(&config).map_err(refuse)?;
            let steps = config
                .scene
                .planned_duration(&config)
                .map_or(0.0, |t| (t / step.dt_s).round());
            let particles = config.scene.particle_count(&config).particles as Real;
            plans.push(PlannedRun {
                case: k,
                seed,
                dir: run_dir(out_dir, case, seed),
                config,
                work: (steps * particles) as u64,
            });
        }
    }
    Ok(plans)
}

/// The error for a run folder that holds another config's run.
fn stale(dir: &Path, what: &str) -> SweepError {
    SweepError::Output(format!(
        "{} holds {what} of another config than this study's (did the study file change?); move the folder away or sweep into another --out",
        dir.display()
    ))
}

/// A readable checkpoint of the run's folder: `checkpoint`, or else `checkpoint.prev`.
fn saved_checkpoint(dir: &Path) -> Option<(Checkpoint, PathBuf)> {
    let own = dir.join(CHECKPOINT_FILE);
    read_checkpoint(&own)
        .or_else(|_| read_checkpoint(&scree_checkpoint::previous_path(&own)))
        .ok()
}

/// A run's summary, when it is complete: it reads as a drum's and holds the engine's
/// `time_step` record (written last); `None` when the run has none, or an incomplete one.
pub(crate) fn read_summary(dir: &Path) -> Option<DrumSummary> {
    let text = std::fs::read_to_string(dir.join(SUMMARY_FILE)).ok()?;
    let value = serde_json::from_str::<serde_json::Value>(&text).ok()?;
    value.get("time_step")?;
    serde_json::from_value(value).ok()
}

/// Where a planned run stands (see the module documentation).
fn found(plan: &PlannedRun) -> Result<Found, SweepError> {
    if let Some(summary) = read_summary(&plan.dir) {
        let expected =
            serde_json::to_value(&plan.config).map_err(|e| SweepError::Output(e.to_string()))?;
        if summary.config != expected {
            return Err(stale(&plan.dir, "a finished run"));
        }
        return Ok(Found::Finished);
    }
    if let Ok(text) = std::fs::read_to_string(plan.dir.join(FAILURE_FILES[0])) {
        let error = serde_json::from_str::<serde_json::Value>(&text)
            .ok()
            .and_then(|v| v.get("error").and_then(|e| e.as_str()).map(String::from))
            .unwrap_or_else(|| "see its failure.json".into());
        return Ok(Found::Failed(error));
    }
    match saved_checkpoint(&plan.dir) {
        Some((checkpoint, _)) => {
            if checkpoint.config != plan.config.to_toml() {
                return Err(stale(&plan.dir, "a checkpoint"));
            }
            Ok(Found::Interrupted)
        }
        None => Ok(Found::Fresh),
    }
}

/// Runs one planned run (from its checkpoint when `resume`) in a rayon pool of its own with
/// `threads` threads; `None` when a signal stopped it.
fn run_one(
    plan: &PlannedRun,
    resume: bool,
    threads: usize,
    options: &SweepOptions,
) -> Option<RunStatus> {
    let pool = match rayon::ThreadPoolBuilder::new().num_threads(threads).build() {
        Ok(pool) => pool,
        Err(e) => return Some(RunStatus::Failed(format!("cannot start its threads: {e}"))),
    };
    let run_options = RunOptions {
        out_dir: plan.dir.clone(),
        progress: false,
        stop: options.stop.clone(),
        stop_after: None,
    };
    let checkpoint = resume.then(|| saved_checkpoint(&plan.dir)).flatten();
    let result = pool.install(|| {
        if let Some((_, file)) = &checkpoint {
            set_aside_damaged_checkpoint(file, &plan.dir)?;
        }
        run_scene(
            &plan.config,
            checkpoint.as_ref().map(|c| &c.0),
            &run_options,
        )
    });
    match result {
        Ok(RunOutcome::Finished { .. }) => Some(RunStatus::Finished),
        Ok(RunOutcome::Stopped { phase }) => Some(RunStatus::Failed(format!(
            "stopped after the {phase} phase"
        ))),
        Err(RunError::Interrupted { .. }) => None,
        Err(e) => Some(RunStatus::Failed(e.to_string())),
    }
}
