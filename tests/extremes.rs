//! Stability at the extremes of the paper's Table 1 (Qi et al. 2015), reduced for CI: every
//! extreme runs at the paper's time step, 4e-7 s, for a short window from a saved state of a
//! turning drum, passes every health check (no value that is not finite, no speed above the
//! drum's limit, no jump in kinetic energy), keeps its peak overlap below three Hertz overlaps at
//! the impact speed and its spheres in the drum, and ends with less kinetic energy than every
//! sphere moving at the impact speed would have.
//!
//! What is reduced (the full runs, each turning for more than half a second, are
//! `configs/studies/extremes.toml`, and the small drum's material extremes over a second are
//! `configs/studies/extremes-small.toml`):
//! - the material extremes (Y, σ, μ, μr, η_n) run on the small drum (546 spheres of 4 mm in an
//!   80 mm drum with end plates), from one state settled and spun up at 1.5e-5 s with the base
//!   material, for 0.03 s (75,000 steps): a change of material at the start of the window is a
//!   harder test than a bed settled in it;
//! - d = 1 mm runs in a periodic slice three spheres thick of a 40 mm drum (about 1,600 spheres),
//!   d = 7 mm in the paper's 150 mm drum (543 spheres), and D = 100 and 210 mm with 3 mm spheres
//!   in periodic slices 2.5 spheres thick (about 950 and 4,200), each settled and spun up at a
//!   coarser step first, at the base case's Froude number and fill, for 0.01 to 0.02 s.

use std::sync::OnceLock;

use scree_checkpoint::Checkpoint;
use scree_config::SceneConfig;
use scree_core::{Real, SimClock};
use scree_engine::{HealthLimits, HealthRecord, Simulation};
use scree_scene_drum::DrumScene;
use scree_scene_drum::run::rotating_state;
use scree_tests::{configs_dir, scene};

/// The paper's time step, s.
const PAPER_DT: &str = "time={dt=4e-7}";

/// A drum and the state it is saved in before its extremes run.
#[derive(Debug, Clone, Copy)]
enum Family {
    /// The small drum, base material.
    Small,
    /// 1 mm spheres in a periodic slice of a 40 mm drum.
    Fine,
    /// The paper's 7 mm case.
    Coarse,
    /// A periodic slice of the 100 mm drum.
    Drum100,
    /// A periodic slice of the 210 mm drum.
    Drum210,
}

impl Family {
    /// The scene file and its overrides, the time step of the saved state excepted.
    fn scene(self) -> (&'static str, &'static [&'static str]) {
        const SLICE_PHASES: [&str; 2] = ["run.settle_time=0.15", "run.spin_up_revolutions=0.1"];
        match self {
            Family::Small => ("drum/small.toml", &[]),
            Family::Fine => (
                "drum/small.toml",
                &[
                    "scene.diameter=0.040",
                    "scene.length=0.003",
                    "scene.axial=\"periodic\"",
                    "particles.diameter=0.001",
                    "run.settle_time=0.1",
                    "run.spin_up_revolutions=0.1",
                ],
            ),
            Family::Coarse => ("paper/d7mm.toml", &["run.settle_time=0.3"]),
            Family::Drum100 => (
                "paper/drum100mm.toml",
                &[
                    "scene.length=0.0075",
                    "scene.axial=\"periodic\"",
                    SLICE_PHASES[0],
                    SLICE_PHASES[1],
                ],
            ),
            Family::Drum210 => (
                "paper/drum210mm.toml",
                &[
                    "scene.length=0.0075",
                    "scene.axial=\"periodic\"",
                    SLICE_PHASES[0],
                    SLICE_PHASES[1],
                ],
            ),
        }
    }

    /// Time step of the saved state's settling and spin-up, s (6 to 11 % of the Rayleigh time).
    fn coarse_dt(self) -> &'static str {
        match self {
            Family::Fine => "time={dt=5e-6}",
            Family::Coarse => "time={dt=2e-5}",
            Family::Small | Family::Drum100 | Family::Drum210 => "time={dt=1.5e-5}",
        }
    }

    /// The config of this family with `dt` and `extra` overrides.
    fn config(self, dt: &str, extra: &[&str]) -> SceneConfig {
        let (file, overrides) = self.scene();
        let text = std::fs::read_to_string(configs_dir().join(file)).unwrap();
        let all: Vec<&str> = overrides
            .iter()
            .copied()
            .chain([dt])
            .chain(extra.iter().copied())
            .collect();
        scene(&text, &all)
    }

    /// The drum settled and turning at full speed, made once per test run.
    fn saved_state(self) -> &'static Checkpoint {
        static STATES: [OnceLock<Checkpoint>; 5] = [const { OnceLock::new() }; 5];
        STATES[self as usize].get_or_init(|| {
            let config = self.config(self.coarse_dt(), &[]);
            let drum: DrumScene = config.scene_as("drum").unwrap();
            let mut sim = rotating_state(&drum, &config).unwrap();
            sim.checkpoint(&config, "settled and turning".into())
                .unwrap()
        })
    }
}

/// Runs `family`'s saved state with `overrides` at the paper's time step for `seconds`, checking
/// its health 20 times; panics with the diagnosis of the first failure.
fn extreme(family: Family, overrides: &[&str], seconds: Real) {
    let state = family.saved_state();
    let config = family.config(PAPER_DT, overrides);
    let drum: DrumScene = config.scene_as("drum").unwrap();
    let mut sim = Simulation::from_checkpoint(&config, state).unwrap();
    sim.world.resource_mut::<SimClock>().set_dt(4e-7);
    // The window's own record, not the settling's.
    sim.world.insert_resource(HealthRecord::default());
    let limits = HealthLimits::new(&config, sim.particles(), drum.speed_limit());
    let steps = (seconds / 4e-7).round() as u64;
    for _ in 0..20 {
        sim.run(steps / 20);
        if let Err(e) = sim.check_health(&limits) {
            panic!("{overrides:?}: {e}");
        }
        let out = drum.sphere_outside(sim.particles(), config.particles.max_diameter());
        assert!(out.is_none(), "{overrides:?}: a sphere left the drum");
    }
    let report = sim.health_report(&limits);
    let energy = sim.particles().kinetic_energy();
    eprintln!(
        "{family:?} {overrides:?}: {} steps at 4e-7 s; peak overlap {:.3e} m = {:.2} Hertz overlaps at {:.3} m/s; kinetic energy {:.3e} J, {:.3} of every sphere at that speed",
        steps,
        report.peak_overlap_m,
        report.peak_overlap_over_hertz,
        config.scene.impact_speed(&config),
        energy,
        energy / limits.kinetic_energy_floor_j
    );
    assert!(
        energy < limits.kinetic_energy_floor_j,
        "{overrides:?}: {energy} J"
    );
    assert!(
        report.peak_overlap_over_hertz < 3.0,
        "{overrides:?}: peak overlap {} Hertz overlaps",
        report.peak_overlap_over_hertz
    );
}

/// The material extremes' window on the small drum, s.
const MATERIAL_WINDOW: Real = 0.03;

#[test]
fn young_modulus_1e6_and_1e8() {
    extreme(
        Family::Small,
        &["contact.young_modulus=1e6"],
        MATERIAL_WINDOW,
    );
    extreme(
        Family::Small,
        &["contact.young_modulus=1e8"],
        MATERIAL_WINDOW,
    );
}

#[test]
fn poisson_ratio_0_1_and_0_9() {
    extreme(
        Family::Small,
        &["contact.poisson_ratio=0.1"],
        MATERIAL_WINDOW,
    );
    extreme(
        Family::Small,
        &["contact.poisson_ratio=0.9"],
        MATERIAL_WINDOW,
    );
}

#[test]
fn sliding_friction_0_1_and_1() {
    extreme(
        Family::Small,
        &["contact.sliding_friction=0.1"],
        MATERIAL_WINDOW,
    );
    extreme(
        Family::Small,
        &["contact.sliding_friction=1.0"],
        MATERIAL_WINDOW,
    );
}

#[test]
fn rolling_friction_0_001_and_0_01() {
    extreme(
        Family::Small,
        &["contact.rolling_friction=0.001"],
        MATERIAL_WINDOW,
    );
    extreme(
        Family::Small,
        &["contact.rolling_friction=0.01"],
        MATERIAL_WINDOW,
    );
}

#[test]
fn normal_damping_1e_7_and_1e_5() {
    extreme(
        Family::Small,
        &["contact.normal_damping=1e-7"],
        MATERIAL_WINDOW,
    );
    extreme(
        Family::Small,
        &["contact.normal_damping=1e-5"],
        MATERIAL_WINDOW,
    );
}

#[test]
fn particles_of_1_mm() {
    extreme(Family::Fine, &[], 0.02);
}

#[test]
fn particles_of_7_mm() {
    extreme(Family::Coarse, &[], 0.03);
}

#[test]
fn drums_of_100_and_210_mm() {
    extreme(Family::Drum100, &[], 0.02);
    extreme(Family::Drum210, &[], 0.01);
}
