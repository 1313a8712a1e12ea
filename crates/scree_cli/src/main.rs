//! `scree`: the command line of the scree DEM engine.

// Contact-law plugins register themselves through inventory; naming each crate keeps the linker
// from dropping a registration that no code references.
use scree_law_linear_spring_dashpot as _;
use scree_law_zhou_hertz_mindlin as _;

mod bench;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use scree_config::SceneConfig;
use scree_core::ConfigError;

/// scree: discrete element simulation of granular flow.
#[derive(Parser)]
#[command(name = "scree", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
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

fn run(cli: Cli) -> Result<(), ConfigError> {
    match cli.command {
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
            let report = bench::run(&config, steps)?;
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
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}
