//! `scree`: the command line of the scree DEM engine.

// Contact-law plugins register themselves through inventory; naming each crate keeps the linker
// from dropping a registration that no code references.
use scree_law_linear_spring_dashpot as _;
use scree_law_zhou_hertz_mindlin as _;

mod bench;
mod check;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand};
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

/// The scene file and its overrides, common to every command that reads one.
#[derive(Args)]
struct SceneArgs {
    /// Scene file.
    file: PathBuf,
    /// Override a config key: `--set key.path=value` (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
}

impl SceneArgs {
    /// Loads and checks the scene, logging its warnings.
    fn load(&self) -> Result<SceneConfig, ConfigError> {
        let (config, warnings) = scree_config::load(&self.file, &self.set)?;
        for w in warnings {
            tracing::warn!("{w}");
        }
        Ok(config)
    }

    /// The file name without extension, naming outputs.
    fn stem(&self) -> String {
        self.file
            .file_stem()
            .map_or("scene".into(), |s| s.to_string_lossy().into_owned())
    }

    /// Where `scree bench` caches the scene's settled state: `out/.bench-state/<stem>.state`.
    fn state_file(&self) -> PathBuf {
        PathBuf::from("out")
            .join(".bench-state")
            .join(format!("{}.state", self.stem()))
    }
}

#[derive(Subcommand)]
enum Command {
    /// Run a scene (the rotating drum) through all its phases and write its results.
    Run {
        #[command(flatten)]
        scene: SceneArgs,
        /// Output directory (default: out/<config name>/).
        #[arg(long)]
        out: Option<PathBuf>,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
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
    /// Simulate one binary impact (`[scene] type = "impact"`) and print what it measured.
    Impact {
        #[command(flatten)]
        scene: SceneArgs,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
    /// Time N steps of a scene and report particle-steps per second and the time per set.
    Bench {
        #[command(flatten)]
        scene: SceneArgs,
        /// Steps to time.
        #[arg(long, default_value_t = 1000)]
        steps: u64,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
    /// List the registered contact laws and scene kinds.
    Laws,
    /// Print the systems a scene's schedule runs, per set.
    Schedule {
        #[command(flatten)]
        scene: SceneArgs,
    },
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

fn run(cli: Cli) -> Result<(), RunError> {
    match cli.command {
        Command::Run { scene, out, quiet } => {
            let config = scene.load()?;
            let out_dir = out.unwrap_or_else(|| PathBuf::from("out").join(scene.stem()));
            tracing::info!(
                "running {} ({} scene) into {}",
                scene.file.display(),
                config.scene_type(),
                out_dir.display()
            );
            let options = RunOptions {
                out_dir: out_dir.clone(),
                progress: !quiet,
            };
            let summary = scree_scenes::run_drum(&config, &options)?;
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
            scene,
            json,
            no_calibration,
        } => {
            let (config, warnings) = scree_config::load(&scene.file, &scene.set)?;
            let report = check::check(&config, warnings, !no_calibration, &scene.state_file())?;
            print_report(&report, json, |r| r.to_string());
        }
        Command::Impact { scene, json } => {
            let report = scree_scenes::run_impact(&scene.load()?)?;
            print_report(&report, json, |r| format!("{r:#?}\n"));
        }
        Command::Bench { scene, steps, json } => {
            let config = scene.load()?;
            let report = bench::run(&config, steps, &scene.state_file())?;
            print_report(&report, json, |r| r.to_string());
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
        Command::Schedule { scene } => {
            let sim = scree_engine::Simulation::new(&scene.load()?)?;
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
