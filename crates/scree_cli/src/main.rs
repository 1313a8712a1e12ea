//! `scree`: the command line of the scree DEM engine (see the `scree_cli` library).

fn main() -> std::process::ExitCode {
    scree_cli::main()
}
