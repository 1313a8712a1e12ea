//! `scree`: the command line of the scree DEM engine.

// Contact-law plugins register themselves through inventory; naming each crate keeps the linker
// from dropping a registration that no code references.
use scree_law_linear_spring_dashpot as _;
use scree_law_zhou_hertz_mindlin as _;

mod bench;
mod check;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use scree_config::SceneConfig;
use scree_core::ConfigError;
use scree_engine::RunError;
use scree_scenes::RunOptions;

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

#[derive(Subcommand)]
enum Command {
    /// Run a scene (the rotating drum) through all its phases and write its results.
    Run {
        /// Scene file.
        file: PathBuf,
        /// Output directory (default: out/<config name>/).
        #[arg(long)]
        out: Option<PathBuf>,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
        /// Override a config key: `--set key.path=value` (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
    },
    /// Validate a scene without running it and print its derived quantities.
    Check {
        /// Scene file.
        file: PathBuf,
        /// Print JSON.
        #[arg(long)]
        json: bool,
        /// Skip the short calibration run that estimates the wall time.
        #[arg(long)]
        no_calibration: bool,
        /// Override a config key: `--set key.path=value` (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
    },
    /// Simulate one binary impact (`[scene] type = "impact"`) and print what it measured.
    Impact {
        /// Scene file.
        file: PathBuf,
        /// Print JSON.
        #[arg(long)]
        json: bool,
        /// Override a config key: `--set key.path=value` (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
    },
    /// Time N steps of a scene and report particle-steps per second and the time per set.
    Bench {
        /// Scene file.
        file: PathBuf,
        /// Steps to time.
        #[arg(long, default_value_t = 1000)]
        steps: u64,
        /// Print JSON.
        #[arg(long)]
        json: bool,
        /// Override a config key: `--set key.path=value` (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
    },
    /// List the registered contact laws and scene kinds.
    Laws,
    /// Print the systems a scene's schedule runs, per set.
    Schedule {
        /// Scene file.
        file: PathBuf,
        /// Override a config key: `--set key.path=value` (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
    },
}

fn load(file: &PathBuf, set: &[String]) -> Result<SceneConfig, ConfigError> {
    let (config, warnings) = scree_config::load(file, set)?;
    for w in warnings {
        tracing::warn!("{w}");
    }
    Ok(config)
}

fn run(cli: Cli) -> Result<(), RunError> {
    match cli.command {
        Command::Run {
            file,
            out,
            quiet,
            set,
        } => {
            let config = load(&file, &set)?;
            let name = file
                .file_stem()
                .map_or("run".into(), |s| s.to_string_lossy().into_owned());
            let out_dir = out.unwrap_or_else(|| PathBuf::from("out").join(name));
            tracing::info!(
                "running {} ({} scene) into {}",
                file.display(),
                config.scene_type(),
                out_dir.display()
            );
            let summary = scree_scenes::run_drum(
                &config,
                &RunOptions {
                    out_dir: out_dir.clone(),
                    progress: !quiet,
                },
            )?;
            if !quiet {
                println!(
                    "angle of repose {:.2} deg, flowing layer {:.2} d, surface velocity {:.3} wR, steady: {}; {} particles, {} steps in {:.1} s ({:.3e} particle-steps/s)",
                    summary.dynamic_angle_of_repose_deg,
                    summary.flowing_layer_thickness_over_d,
                    summary.surface_velocity_over_wall_speed,
                    summary.steady_state.steady,
                    summary.particles,
                    summary.steps,
                    summary.wall_time_s,
                    summary.particle_steps_per_s
                );
                println!("results in {}", out_dir.display());
            }
        }
        Command::Check {
            file,
            json,
            no_calibration,
            set,
        } => {
            let (config, warnings) = scree_config::load(&file, &set)?;
            let report = check::check(&config, warnings, !no_calibration)?;
            if json {
                println!(
                    "{}",
                    serde_json::to_string_pretty(&report).expect("report serialises")
                );
            } else {
                print!("{report}");
            }
        }
        Command::Impact { file, json, set } => {
            let config = load(&file, &set)?;
            let report = scree_scenes::run_impact(&config)?;
            if json {
                println!(
                    "{}",
                    serde_json::to_string_pretty(&report).expect("report serialises")
                );
            } else {
                println!("{report:#?}");
            }
        }
        Command::Bench {
            file,
            steps,
            json,
            set,
        } => {
            let config = load(&file, &set)?;
            let stem = file
                .file_stem()
                .map_or("scene".into(), |s| s.to_string_lossy().into_owned());
            let state_file = PathBuf::from("out")
                .join(".bench-state")
                .join(format!("{stem}.state"));
            let report = bench::run(&config, steps, &state_file)?;
            if json {
                println!(
                    "{}",
                    serde_json::to_string_pretty(&report).expect("report serialises")
                );
            } else {
                print!("{report}");
            }
        }
        Command::Laws => {
            println!("contact laws ([contact] model = ...):");
            for law in scree_contact::registered_laws() {
                println!("  {:<24} {}", law.name, law.summary);
            }
            println!("scene kinds ([scene] type = ...):");
            for scene in scree_config::registered_scenes() {
                println!("  {:<24} {}", scene.name, scene.summary);
            }
        }
        Command::Schedule { file, set } => {
            let config = load(&file, &set)?;
            let sim = scree_engine::Simulation::new(&config)?;
            print!("{}", sim.manifest());
        }
    }
    Ok(())
}

fn main() -> ExitCode {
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
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}
