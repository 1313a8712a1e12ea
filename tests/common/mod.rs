//! Helpers shared by scree's workspace tests: scene text builders, particle state by id, a
//! separation loop for two-body runs, and small numeric utilities.
//!
//! Nothing here computes a reference value: the numbers the tests compare against come from
//! `scree_testkit` (independent closed forms and ODE solutions) or are stated in the test.

// Plugins register through inventory: naming the crate that links them all keeps every one.
use scree_plugins as _;

use scree_config::SceneConfig;
use scree_core::{Particles, Real};
use scree_engine::Simulation;
use scree_scene_impact::ImpactReport;
use scree_testkit::chung_ooi::Material;

pub use scree_conformance::{
    ImpactSpec, State, Target, against_hertz, by_id, geometry, loads_of, rel,
};

/// Base material of Qi et al. (2015), Table 1: Y = 1e7 Pa, σ = 0.5, ρ = 2500 kg/m³.
pub const BASE: Material = Material {
    young: 1.0e7,
    poisson: 0.5,
    density: 2500.0,
};
/// Sphere radius of the base case, m (3 mm spheres).
pub const BASE_RADIUS: Real = 1.5e-3;

/// Overrides of `configs/box/settling_10k.toml` that make its 10 000 spheres fall onto each
/// other within a few hundred steps: periodic in x and z (pairs across the boundary lie far
/// apart in slot order), gravity 1000 m/s², dt = 4 µs (within the scene's stability bound).
pub const FALLING_PERIODIC_BOX: &[&str] = &[
    "scene.particles=10000",
    "scene.periodic=[\"x\", \"z\"]",
    "scene.gravity=[0.0, -1000.0, 0.0]",
    "time.dt=4e-6",
];

/// Parses a scene from TOML text with overrides; panics with the config error.
pub fn scene(text: &str, overrides: &[&str]) -> SceneConfig {
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    SceneConfig::from_toml(text, &overrides)
        .unwrap_or_else(|e| panic!("config error: {e}\n{text}"))
        .0
}

/// Simulates the impact scene given as TOML text with overrides.
pub fn impact(text: &str, overrides: &[&str]) -> ImpactReport {
    scree_conformance::run_impact(&scene(text, overrides))
}

/// Number of the list's candidate pairs whose spheres overlap.
pub fn touching_pairs(particles: &Particles, list: &scree_broadphase::NeighborList) -> usize {
    (0..list.len())
        .filter(|&k| {
            let (a, b) = (
                particles.position[list.i[k] as usize],
                particles.position[list.j[k] as usize],
            );
            (a.truncate() - b.truncate()).length() < a.w + b.w
        })
        .count()
}

/// Path of the workspace's `configs/` directory.
pub fn configs_dir() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join("configs")
}

/// Every `*.toml` under `configs/`, recursively, sorted: scene files and study files.
fn config_tomls() -> Vec<std::path::PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![configs_dir()];
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display())) {
            let path = entry.expect("directory entry").path();
            if path.is_dir() {
                stack.push(path);
            } else if path.extension().is_some_and(|x| x == "toml") {
                out.push(path);
            }
        }
    }
    out.sort();
    out
}

/// Whether the file at `path` is a study file (a top-level `[study]` table) rather than a scene.
fn is_study(path: &std::path::Path) -> bool {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    scree_sweep::is_study_file(&text)
}

/// Every scene file under `configs/`, recursively, sorted (study files left out).
pub fn scene_files() -> Vec<std::path::PathBuf> {
    config_tomls()
        .into_iter()
        .filter(|p| !is_study(p))
        .collect()
}

/// Every study file under `configs/` (those with a top-level `[study]` table), sorted.
pub fn study_files() -> Vec<std::path::PathBuf> {
    config_tomls().into_iter().filter(|p| is_study(p)).collect()
}

/// Reads a file of `configs/` (relative to the workspace root).
pub fn config_file(path: &str) -> String {
    let root = configs_dir().join(path);
    std::fs::read_to_string(&root).unwrap_or_else(|e| panic!("{}: {e}", root.display()))
}

/// The `[contact]` table of a `zhou_hertz_mindlin` law of material `m`, with sliding friction
/// `mu`, rolling friction `mu_r` (dimensionless) and normal damping `eta_n` (s).
pub fn zhou_contact(m: Material, mu: Real, mu_r: Real, eta_n: Real) -> String {
    format!(
        "model = \"zhou_hertz_mindlin\"\nyoung_modulus = {:e}\npoisson_ratio = {:e}\n\
         sliding_friction = {:e}\nrolling_friction = {:e}\nnormal_damping = {:e}\n",
        m.young, m.poisson, mu, mu_r, eta_n
    )
}

/// Normal overlap of the two-body contact of an impact scene: sphere 0 with the plane y = 0
/// (one particle), or spheres 0 and 1 (two particles); negative while apart.
pub fn overlap(p: &Particles) -> Real {
    let s = by_id(p);
    match s.len() {
        1 => s[0].radius - s[0].position.y,
        _ => s[0].radius + s[1].radius - (s[0].position - s[1].position).length(),
    }
}

/// Steps `sim` until its two bodies have touched and separated again (see [`overlap`]),
/// calling `each` after every step. Returns the steps taken; panics after `max_steps`.
pub fn run_through_contact(
    sim: &mut Simulation,
    max_steps: u64,
    mut each: impl FnMut(&Simulation),
) -> u64 {
    let mut touched = false;
    for step in 1..=max_steps {
        sim.step();
        each(sim);
        let d = overlap(sim.particles());
        if d > 0.0 {
            touched = true;
        } else if touched {
            return step;
        }
    }
    panic!("bodies did not touch and separate within {max_steps} steps (touched: {touched})");
}

/// The root of `f` in [lo, hi] by bisection, to a relative width of 1e-12 (f(lo), f(hi) of
/// opposite signs).
pub fn bisect(mut lo: Real, mut hi: Real, mut f: impl FnMut(Real) -> Real) -> Real {
    let flo = f(lo);
    assert!(flo * f(hi) <= 0.0, "bisect: no sign change in [{lo}, {hi}]");
    while (hi - lo) > 1e-12 * hi.abs().max(lo.abs()) {
        let mid = 0.5 * (lo + hi);
        if (f(mid) > 0.0) == (flo > 0.0) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Simulates the impact scene of `config` (on the backend its flags choose).
pub fn impact_of(config: &SceneConfig) -> ImpactReport {
    scree_conformance::run_impact(config)
}
