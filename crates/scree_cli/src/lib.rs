//! The command line of the scree DEM engine, as a library: [`main`] runs `scree` with every
//! plugin linked into the calling binary.
//!
//! scree's own binary is `fn main() -> ExitCode { scree_cli::main() }`. A plugin author builds a
//! full `scree` with their own contact law (or scene kind) the same way, naming their crate so
//! that its registration is linked:
//!
//! ```no_run
//! use std::process::ExitCode;
//! // use my_contact_law as _;   // the author's plugin crate
//! fn main() -> ExitCode {
//!     scree_cli::main()
//! }
//! ```
//!
//! The in-tree plugins come with this crate (it links `scree_plugins`).

// Every in-tree plugin registers through inventory; naming the crate that links them all keeps
// the linker from dropping their registrations.
use scree_plugins as _;

mod analyse;
pub mod bench;
mod check;

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::AtomicUsize;

use clap::{Args, Parser, Subcommand};
use scree_checkpoint::Checkpoint;
use scree_config::SceneConfig;
use scree_core::ConfigError;
use scree_engine::RunError;
use scree_engine::{RunOptions, RunOutcome};

/// scree: discrete element simulation of granular flow.
#[derive(Parser)]
#[command(name = "scree", version, about)]
struct Cli {
    /// Worker threads of the CPU backend (default: one per core, or RAYON_NUM_THREADS).
    #[arg(long, global = true)]
    threads: Option<usize>,
    #[command(subcommand)]
    command: Command,
}

/// The scene file and its overrides, common to every command that reads one.
#[derive(Args)]
struct SceneArgs {
    /// Scene file.
    file: PathBuf,
    /// Override a config key: `--set key.path=value` (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Run with a time step above the stability bound (10 steps per collision), with a warning
    /// in the summary instead of a refusal.
    #[arg(long)]
    force: bool,
    /// Where the step runs: the CPU, the GPU, or a hardware GPU if there is one.
    #[arg(long, value_enum, default_value_t = BackendArg::Cpu)]
    backend: BackendArg,
}

/// `--backend`: where the step runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum BackendArg {
    /// The CPU (f64), on `--threads` threads.
    Cpu,
    /// The GPU through wgpu (Vulkan, Metal, DX12); an error without one.
    Gpu,
    /// A hardware GPU if one is found, else the CPU.
    Auto,
}

impl From<BackendArg> for scree_config::Backend {
    fn from(b: BackendArg) -> Self {
        match b {
            BackendArg::Cpu => Self::Cpu,
            BackendArg::Gpu => Self::Gpu,
            BackendArg::Auto => Self::Auto,
        }
    }
}

impl SceneArgs {
    /// Loads and checks the scene, logging its warnings.
    fn load(&self) -> Result<SceneConfig, ConfigError> {
        let (config, warnings) = self.load_with_warnings()?;
        for w in warnings {
            tracing::warn!("{w}");
        }
        Ok(config)
    }

    /// Loads and checks the scene, with `--force` applied; returns its warnings.
    fn load_with_warnings(&self) -> Result<(SceneConfig, Vec<String>), ConfigError> {
        let (mut config, warnings) = scree_config::load(&self.file, &self.set)?;
        config.flags.force = self.force;
        config.flags.backend = self.backend.into();
        Ok((config, warnings))
    }
}

/// The file name of `path` without extension, naming outputs.
fn stem(path: &Path) -> String {
    path.file_stem()
        .map_or("scene".into(), |s| s.to_string_lossy().into_owned())
}

/// A scene file, or a checkpoint whose stored config is used instead.
#[derive(Args)]
struct SceneOrCheckpoint {
    /// Scene file (not with `--resume` / `--from`).
    #[arg(required_unless_present = "checkpoint")]
    file: Option<PathBuf>,
    /// A checkpoint file, or a run's output folder holding one.
    #[arg(
        long = "from",
        visible_alias = "resume",
        value_name = "CHECKPOINT",
        conflicts_with = "file"
    )]
    checkpoint: Option<PathBuf>,
    /// Override a config key: `--set key.path=value` (repeatable). With a checkpoint, only the
    /// keys the command lets change there.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Run with a time step above the stability bound (10 steps per collision), with a warning
    /// in the summary instead of a refusal (needed again to resume such a run).
    #[arg(long)]
    force: bool,
    /// Where the step runs: the CPU, the GPU, or a hardware GPU if there is one.
    #[arg(long, value_enum, default_value_t = BackendArg::Cpu)]
    backend: BackendArg,
}

impl SceneOrCheckpoint {
    /// The config, and the checkpoint when one is given; `allowed` are the keys `--set` may
    /// change in a checkpoint's config, `purpose` names the command in the refusal.
    fn load(
        &self,
        allowed: &[&str],
        purpose: &str,
    ) -> Result<(SceneConfig, Option<(Checkpoint, PathBuf)>), RunError> {
        match (&self.file, &self.checkpoint) {
            (_, Some(path)) => {
                let (checkpoint, file) = scree_engine::read_checkpoint(path)?;
                let mut config =
                    scree_engine::checkpoint_config(&checkpoint, &self.set, allowed, purpose)?;
                config.flags.force = self.force;
                config.flags.backend = self.backend.into();
                tracing::info!(
                    "{} holds step {} (t = {:.6} s; {})",
                    file.display(),
                    checkpoint.step,
                    checkpoint.time,
                    checkpoint.progress
                );
                Ok((config, Some((checkpoint, file))))
            }
            (Some(file), None) => Ok((
                SceneArgs {
                    file: file.clone(),
                    set: self.set.clone(),
                    force: self.force,
                    backend: self.backend,
                }
                .load()?,
                None,
            )),
            (None, None) => Err(RunError::Output("give a scene file or a checkpoint".into())),
        }
    }
}

#[derive(Subcommand)]
enum Command {
    /// Run a scene of any kind through all its phases and write its results (`summary.json` and
    /// what the kind adds), with checkpoints in the output folder; `--resume DIR` continues a run
    /// from its checkpoint.
    Run {
        #[command(flatten)]
        scene: SceneOrCheckpoint,
        /// Output directory (default: out/<config name>/, or the checkpoint's folder).
        #[arg(long)]
        out: Option<PathBuf>,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
        /// Print the summary as JSON on stdout.
        #[arg(long)]
        json: bool,
        /// Stop after this phase with a checkpoint (a drum's: settle, spin-up, approach).
        #[arg(long, value_name = "PHASE")]
        stop_after: Option<String>,
    },
    /// Validate a scene without running it and print its derived quantities.
    Check {
        #[command(flatten)]
        scene: SceneArgs,
        /// Print JSON.
        #[arg(long)]
        json: bool,
        /// Skip the short calibration run that estimates the wall time.
        #[arg(long)]
        no_calibration: bool,
    },
    /// Time N steps of a scene, or of a checkpoint's state (`--from`), and report
    /// particle-steps per second and the time per set.
    Bench {
        #[command(flatten)]
        scene: SceneOrCheckpoint,
        /// Steps to time.
        #[arg(long, default_value_t = 1000)]
        steps: u64,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
    /// List the registered contact laws and scene kinds; `--describe NAME` prints a law's
    /// equations, its keys with units and ranges, and an example table.
    Laws {
        /// A contact law to describe.
        #[arg(long, value_name = "NAME")]
        describe: Option<String>,
    },
    /// Print the systems a scene's schedule runs, per set.
    Schedule {
        #[command(flatten)]
        scene: SceneArgs,
    },
    /// Run a study: every case of a study file (a base scene and axes of overrides), each in
    /// DIR/<case>/seed-<n>/, several at a time and resumably; write DIR/sweep.csv (cost,
    /// metrics, differences from the reference next to its seed-to-seed spread) and
    /// DIR/report.md with a plot of error against cost.
    /// Analyse a drum from saved particle snapshots (scree's `.vtp` series or LAMMPS/LIGGGHTS
    /// dumps): the same summary.json metrics, field.csv, profile.csv and plots as `scree run`.
    Analyse {
        /// Scene file of the drum: its geometry, speed, particles and `[sampling]` choices.
        #[arg(long)]
        scene: PathBuf,
        /// Override a config key of the scene: `--set key.path=value` (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Format of the snapshots.
        #[arg(long, value_enum, default_value_t = analyse::FormatArg::Vtp)]
        format: analyse::FormatArg,
        /// The drum's axis in the snapshots' frame (the drum centred on the origin).
        #[arg(long, value_enum, default_value_t = analyse::AxisArg::Z)]
        axis: analyse::AxisArg,
        /// The axis opposite to gravity in the snapshots' frame.
        #[arg(long, value_enum, default_value_t = analyse::AxisArg::Y)]
        up: analyse::AxisArg,
        /// Seconds per step of the snapshots' step numbers (default: the scene's time step;
        /// needed for dumps).
        #[arg(long, value_name = "SECONDS")]
        dt: Option<f64>,
        /// The frames to average, after START up to END, in seconds (default: all).
        #[arg(long, value_name = "START:END")]
        window: Option<String>,
        /// Output directory.
        #[arg(long)]
        out: PathBuf,
        /// Print the summary as JSON on stdout.
        #[arg(long)]
        json: bool,
        /// Snapshot files in time order (a folder of `.vtp` files stands for all of them).
        #[arg(required = true)]
        snapshots: Vec<PathBuf>,
    },
    Sweep {
        /// Study file (with a top-level `[study]` table); with `--gather DIR`, the one
        /// `--emit slurm DIR` recorded when absent.
        #[arg(required_unless_present = "gather")]
        study: Option<PathBuf>,
        /// Output directory (default: out/<study name>/).
        #[arg(long, conflicts_with_all = ["gather", "emit"])]
        out: Option<PathBuf>,
        /// Runs at a time; each gets the threads / jobs worker threads.
        #[arg(long, default_value_t = 1)]
        jobs: usize,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
        /// Where every run steps: the CPU, the GPU, or a hardware GPU if there is one.
        #[arg(long, value_enum, default_value_t = BackendArg::Cpu)]
        backend: BackendArg,
        /// Run only the seeds of case K (0-based, in the report's order): one task of a job
        /// array; no table or report.
        #[arg(long, value_name = "K", conflicts_with_all = ["gather", "emit"])]
        task: Option<usize>,
        /// Run nothing: write sweep.csv, the report and its figures from the runs in DIR (every
        /// run must have ended).
        #[arg(long, value_name = "DIR", conflicts_with = "emit")]
        gather: Option<PathBuf>,
        /// Write job scripts instead of running: `--emit slurm DIR` writes DIR/slurm/ with a job
        /// array of one task per case, into DIR's case folders, and a gather job after it.
        #[arg(long, num_args = 2, value_names = ["SCHEDULER", "DIR"])]
        emit: Option<Vec<String>>,
    },
}

/// A command-line argument out of range: the error names it (`key`) and says why.
fn invalid(key: &str, message: String) -> RunError {
    ConfigError::Invalid {
        key: key.into(),
        message,
    }
    .into()
}

/// Prints a report as pretty JSON or as text.
fn print_report<R: serde::Serialize + std::fmt::Debug>(
    report: &R,
    json: bool,
    text: impl FnOnce(&R) -> String,
) {
    if json {
        println!(
            "{}",
            serde_json::to_string_pretty(report).expect("reports serialise")
        );
    } else {
        print!("{}", text(report));
    }
}

/// A flag that SIGINT and SIGTERM set to their signal number, so that a run stops at the end of
/// its step with a checkpoint instead of dying mid-step.
fn stop_on_signals() -> Result<Arc<AtomicUsize>, RunError> {
    let stop = Arc::new(AtomicUsize::new(0));
    for (signal, name) in scree_engine::checkpoint::STOP_SIGNALS {
        signal_hook::flag::register_usize(signal as i32, stop.clone(), signal)
            .map_err(|e| RunError::Output(format!("cannot handle {name}: {e}")))?;
    }
    Ok(stop)
}

/// What stops a command: a run's error (a refused config among them) or a sweep's.
#[derive(Debug, thiserror::Error)]
enum CliError {
    #[error(transparent)]
    Run(#[from] RunError),
    #[error(transparent)]
    Sweep(#[from] scree_sweep::SweepError),
}

impl From<ConfigError> for CliError {
    fn from(e: ConfigError) -> Self {
        CliError::Run(e.into())
    }
}

impl CliError {
    /// The number of the signal that stopped the command, if one did.
    fn signal(&self) -> Option<usize> {
        match self {
            CliError::Run(RunError::Interrupted { signal, .. })
            | CliError::Sweep(scree_sweep::SweepError::Interrupted { signal, .. }) => Some(*signal),
            _ => None,
        }
    }
}

/// Says, beside the "resume with" line of a run stopped by a signal, that the phase it was to
/// stop after is not part of the state: the resumed run needs `--stop-after` too.
fn warn_of_the_stop_phase(error: &RunError, stop_after: Option<&str>) {
    if let (
        RunError::Interrupted {
            checkpoint: Some(_),
            ..
        },
        Some(phase),
    ) = (error, stop_after)
    {
        tracing::warn!(
            "this run was to stop after the {phase} phase: resume it with `--stop-after {phase}` \
             as well, or it runs on past that phase"
        );
    }
}

fn run(cli: Cli) -> Result<(), CliError> {
    let threads = cli.threads;
    match cli.command {
        Command::Run {
            scene,
            out,
            quiet,
            json,
            stop_after,
        } => {
            let (config, checkpoint) = scene.load(&["output."], "a resumed run")?;
            let runner = scree_engine::scene_runner(&config)?;
            if let Some(phase) = &stop_after {
                let phases = runner.stop_phases();
                if !phases.contains(&phase.as_str()) {
                    return Err(CliError::Run(RunError::Output(if phases.is_empty() {
                        format!(
                            "`{}` scenes have no phases to stop after",
                            config.scene_type()
                        )
                    } else {
                        format!(
                            "`{phase}` is not a phase to stop after; `{}` scenes have: {}",
                            config.scene_type(),
                            phases.join(", ")
                        )
                    })));
                }
            }
            let out_dir = match (out, &checkpoint, &scene.file) {
                (Some(dir), _, _) => dir,
                (None, Some((_, file)), _) => {
                    file.parent().map_or(PathBuf::from("."), Path::to_path_buf)
                }
                (None, None, Some(file)) => PathBuf::from("out").join(stem(file)),
                (None, None, None) => PathBuf::from("out").join("scene"),
            };
            let options = RunOptions {
                out_dir: out_dir.clone(),
                progress: !quiet && !json,
                stop: stop_on_signals()?,
                stop_after,
            };
            if let Some((_, file)) = &checkpoint {
                scree_engine::set_aside_damaged_checkpoint(file, &out_dir)?;
                tracing::info!("resuming {} into {}", file.display(), out_dir.display());
            } else {
                tracing::info!(
                    "running the {} scene into {}",
                    config.scene_type(),
                    out_dir.display()
                );
            }
            let outcome =
                scree_engine::run_scene(&config, checkpoint.as_ref().map(|c| &c.0), &options)
                    .inspect_err(|e| warn_of_the_stop_phase(e, options.stop_after.as_deref()))?;
            match outcome {
                RunOutcome::Finished { summary, .. } if json => {
                    print_report(&summary, true, |_| String::new())
                }
                RunOutcome::Finished { headline, .. } if !quiet => {
                    print!("{headline}");
                    println!("results in {}", out_dir.display());
                }
                RunOutcome::Finished { .. } => {}
                RunOutcome::Stopped { phase } => println!(
                    "stopped after the {phase} phase; the state is in {}: resume with `scree run --resume {}`, or time it with `scree bench --from {}`",
                    out_dir.join(scree_engine::CHECKPOINT_FILE).display(),
                    out_dir.display(),
                    out_dir.join(scree_engine::CHECKPOINT_FILE).display()
                ),
            }
        }
        Command::Check {
            scene,
            json,
            no_calibration,
        } => {
            let (config, warnings) = scene.load_with_warnings()?;
            let report = check::check(&config, warnings, !no_calibration)?;
            print_report(&report, json, |r| r.to_string());
        }
        Command::Bench { scene, steps, json } => {
            let (config, checkpoint) =
                scene.load(&["time.dt", "broadphase."], "a benchmark from a state")?;
            let report = bench::run(&config, checkpoint.as_ref().map(|c| &c.0), steps)?;
            print_report(&report, json, |r| r.to_string());
        }
        Command::Laws {
            describe: Some(name),
        } => {
            let laws = scree_contact::registered_laws();
            let names: Vec<&str> = laws.iter().map(|l| l.name).collect();
            let law = laws
                .iter()
                .find(|l| l.name == name)
                .ok_or_else(|| ConfigError::unknown_name("contact model", &name, &names))?;
            print!("{}", scree_contact::describe(law));
        }
        Command::Laws { describe: None } => {
            println!("contact laws ([contact] model = ...):");
            for law in scree_contact::registered_laws() {
                println!("  {:<24} {}", law.name, law.summary);
            }
            println!("scene kinds ([scene] type = ...):");
            for scene in scree_config::registered_scenes() {
                println!("  {:<24} {}", scene.name, scene.summary);
            }
        }
        Command::Analyse {
            scene,
            set,
            format,
            axis,
            up,
            dt,
            window,
            out,
            json,
            snapshots,
        } => {
            let args = SceneArgs {
                file: scene,
                set,
                force: false,
                backend: BackendArg::Cpu,
            };
            let config = args.load()?;
            let summary = analyse::run(
                &config,
                analyse::AnalyseArgs {
                    format,
                    axis,
                    up,
                    dt,
                    window: window.as_deref(),
                    out: &out,
                    snapshots: &snapshots,
                },
            )?;
            let flow = &summary.flow;
            print_report(&summary, json, |_| {
                format!(
                    "{} frames ({} averaged), turning {:?}: angle of repose {:.2}° ± {:.2}, flowing layer {:.2} d, surface velocity {:.2} ωR, steady {}; results in {}",
                    summary.frames,
                    flow.snapshots,
                    summary.rotation_sense,
                    flow.dynamic_angle_of_repose_deg,
                    flow.standard_errors.angle_deg.unwrap_or(f64::NAN),
                    flow.flowing_layer_thickness_over_d,
                    flow.surface_velocity_over_wall_speed,
                    flow.steady_state.steady,
                    out.display()
                )
            });
        }
        Command::Schedule { scene } => {
            let sim = scree_engine::Simulation::new(&scene.load()?)?;
            print!("{}", sim.manifest());
        }
        Command::Sweep {
            study,
            out,
            jobs,
            quiet,
            backend,
            task,
            gather,
            emit,
        } => {
            let study_file = match (&study, &gather) {
                (Some(s), _) => s.clone(),
                (None, Some(dir)) => scree_sweep::slurm::study_of(dir)?,
                (None, None) => unreachable!("clap requires the study without --gather"),
            };
            let study = scree_sweep::Study::load(&study_file)?;
            let threads = threads.unwrap_or_else(rayon::current_num_threads);
            if let Some(emit) = emit {
                let (scheduler, dir) = (&emit[0], PathBuf::from(&emit[1]));
                if scheduler != "slurm" {
                    return Err(invalid(
                        "--emit",
                        format!(
                            "`{scheduler}` is not a scheduler scree writes scripts for: `slurm`"
                        ),
                    )
                    .into());
                }
                let exe = std::env::current_exe().map_err(|e| RunError::Output(e.to_string()))?;
                let files = scree_sweep::slurm::emit(&study, &dir, &exe, threads)?;
                for f in files {
                    println!("{}", f.display());
                }
                return Ok(());
            }
            let scope = match (task, &gather) {
                (Some(k), _) => scree_sweep::SweepScope::Case(k),
                (None, Some(_)) => scree_sweep::SweepScope::Gather,
                (None, None) => scree_sweep::SweepScope::All,
            };
            let out_dir = gather
                .clone()
                .or(out)
                .unwrap_or_else(|| PathBuf::from("out").join(&study.name));
            let options = scree_sweep::SweepOptions {
                out_dir,
                jobs,
                threads,
                progress: !quiet,
                stop: stop_on_signals()?,
                backend: backend.into(),
                scope,
            };
            let outcome = scree_sweep::sweep(&study, &options)?;
            let failed = outcome
                .runs
                .iter()
                .filter(|r| matches!(r.status, scree_sweep::RunStatus::Failed(_)))
                .count();
            let what = match scope {
                scree_sweep::SweepScope::Case(k) => format!("task {k}"),
                scree_sweep::SweepScope::Gather => "gathered".into(),
                scree_sweep::SweepScope::All => format!("{} cases", outcome.rows.len()),
            };
            println!(
                "{what}, {} runs ({} skipped, {failed} failed) in {:.1} s on {} job(s) of {} thread(s); results in {}",
                outcome.runs.len(),
                outcome.runs.iter().filter(|r| r.skipped).count(),
                outcome.wall_time_s,
                jobs,
                outcome.threads_per_run,
                options.out_dir.display()
            );
        }
    }
    Ok(())
}

/// Runs the `scree` command line on the process's arguments and returns its exit status: 0, 2 for
/// an error (printed), 128 + the signal's number for a run stopped by SIGINT or SIGTERM.
pub fn main() -> ExitCode {
    tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env().unwrap_or_else(|_| "info".into()),
        )
        .with_writer(std::io::stderr)
        .without_time()
        .init();
    let cli = Cli::parse();
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(n) = cli.threads {
        pool = pool.num_threads(n);
    }
    let pool = match pool.build() {
        Ok(p) => p,
        Err(e) => {
            eprintln!("error: cannot start the worker threads: {e}");
            return ExitCode::from(2);
        }
    };
    // The whole command runs on a worker of the pool, so that the many small parallel loops of a
    // step are entered from inside it instead of waking a worker from outside each time.
    match pool.install(|| run(cli)) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => match e.signal() {
            Some(signal) => {
                eprintln!("{e}");
                ExitCode::from(128u8.saturating_add(signal as u8))
            }
            None => {
                eprintln!("error: {e}");
                ExitCode::from(2)
            }
        },
    }
}
