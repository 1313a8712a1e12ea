//! The health checks that stop a run that blows up: each cause (a value that is not finite, a
//! speed above the limit, an overlap above five Hertz overlaps at the impact speed, with a sphere
//! or a wall, a jump in kinetic energy) is found in a state made to show it, and named with the
//! particle and the step; the Hertz overlap they are measured against is Hertz theory's.

use scree_core::{Real, Vec3};
use scree_engine::{HealthLimits, RunError, Simulation, hertz_overlap};
use scree_tests::{configs_dir, scene};

/// The impact scene `file` of `configs/impact/` (base material, 3 mm spheres, 1 m/s).
fn impact_sim(file: &str) -> (scree_config::SceneConfig, Simulation) {
    let text = std::fs::read_to_string(configs_dir().join("impact").join(file)).unwrap();
    let config = scene(&text, &[]);
    let sim = Simulation::new(&config).unwrap();
    (config, sim)
}

/// The diagnosis of a diverged check, or a panic naming what came instead.
fn diagnosis(result: Result<(), RunError>) -> (u64, String) {
    match result {
        Err(RunError::Diverged {
            step, diagnosis, ..
        }) => (step, diagnosis),
        other => panic!("expected a divergence, got {other:?}"),
    }
}

/// Moves particle `id` to `x` (m) with velocity `v` (m/s).
fn place(sim: &mut Simulation, id: u32, x: Vec3, v: Vec3) {
    let mut p = sim.particles_mut();
    let s = p.id.iter().position(|&i| i == id).unwrap();
    let r = p.position[s].w;
    p.position[s] = x.extend(r);
    let inv_mass = p.velocity[s].w;
    p.velocity[s] = v.extend(inv_mass);
}

#[test]
fn hertz_overlap_is_the_sphere_wall_one_of_hertz_theory() {
    // Reference table (pw-same, base material, 1 m/s): delta_max = 110.49 um; a sphere on a wall
    // of its own material overlaps more than two spheres do (96.188 um).
    let (config, _) = impact_sim("base_pair.toml");
    let delta = hertz_overlap(&config, 1.0);
    assert!(
        (delta / 110.49e-6 - 1.0).abs() < 1e-3,
        "Hertz overlap {delta} m, theory 110.49e-6 m"
    );
}

#[test]
fn a_healthy_state_passes_and_is_recorded() {
    let (config, mut sim) = impact_sim("base_pair.toml");
    let limits = HealthLimits::new(&config, sim.particles(), 10.0);
    sim.run(10);
    sim.check_health(&limits).unwrap();
    let report = sim.health_report(&limits);
    assert_eq!(report.checks, 1);
    assert!((report.overlap_limit_m / report.hertz_overlap_m - 5.0).abs() < 1e-12);
}

#[test]
fn a_nan_is_named_with_its_particle_and_step() {
    let (config, mut sim) = impact_sim("base_pair.toml");
    let limits = HealthLimits::new(&config, sim.particles(), 10.0);
    sim.run(3);
    place(&mut sim, 1, Vec3::new(Real::NAN, 0.0, 0.0), Vec3::ZERO);
    let (step, text) = diagnosis(sim.check_health(&limits));
    assert_eq!(step, 3);
    assert!(text.contains("particle 1 is not finite"), "{text}");
    assert!(text.contains("lower `time.dt`"), "{text}");
}

#[test]
fn a_speed_above_the_limit_is_named() {
    let (config, mut sim) = impact_sim("base_pair.toml");
    let limits = HealthLimits::new(&config, sim.particles(), 5.0);
    place(
        &mut sim,
        0,
        Vec3::new(-0.01, 0.0, 0.0),
        Vec3::new(-6.0, 0.0, 0.0),
    );
    let (_, text) = diagnosis(sim.check_health(&limits));
    assert!(
        text.contains("particle 0") && text.contains("moves at 6 m/s"),
        "{text}"
    );
    assert!(text.contains("limit of 5 m/s"), "{text}");
}

#[test]
fn an_overlap_above_five_hertz_overlaps_is_named_with_the_pair() {
    let (config, mut sim) = impact_sim("base_pair.toml");
    let limits = HealthLimits::new(&config, sim.particles(), 10.0);
    let d = config.particles.max_diameter();
    let delta = limits.hertz_overlap_m;
    // At rest, overlapping by 4.9 and then 5.2 Hertz overlaps: one step later (dt = t_c/2000) the
    // overlap has barely changed. The list is rebuilt because the spheres moved.
    for (factor, fails) in [(4.9, false), (5.2, true)] {
        place(&mut sim, 0, Vec3::ZERO, Vec3::ZERO);
        place(
            &mut sim,
            1,
            Vec3::new(d - factor * delta, 0.0, 0.0),
            Vec3::ZERO,
        );
        sim.run(1);
        let result = sim.check_health(&limits);
        if fails {
            let (_, text) = diagnosis(result);
            assert!(text.contains("particle 0 overlaps particle 1 by"), "{text}");
            assert!(text.contains("5.2 times the Hertz overlap"), "{text}");
        } else {
            result.unwrap();
        }
    }
}

#[test]
fn an_overlap_with_a_wall_is_named_with_the_wall() {
    let (config, mut sim) = impact_sim("base_wall.toml");
    let limits = HealthLimits::new(&config, sim.particles(), 10.0);
    let r = 0.5 * config.particles.max_diameter();
    let name = sim.walls().walls[0].name.clone();
    // The wall is the plane y = 0; the sphere's centre 5.5 Hertz overlaps nearer than its radius.
    place(
        &mut sim,
        0,
        Vec3::new(0.0, r - 5.5 * limits.hertz_overlap_m, 0.0),
        Vec3::ZERO,
    );
    let (_, text) = diagnosis(sim.check_health(&limits));
    assert!(
        text.contains(&format!("particle 0 overlaps wall {name} by")),
        "{text}"
    );
}

#[test]
fn a_jump_in_kinetic_energy_is_named_with_the_fastest_particle() {
    let (config, mut sim) = impact_sim("base_pair.toml");
    let limits = HealthLimits::new(&config, sim.particles(), 100.0);
    sim.check_health(&limits).unwrap();
    // Ten times the velocities is a hundred times the energy: above ten times it plus the floor
    // (both spheres at the 1 m/s impact speed, four times the starting energy).
    let fastest = {
        let mut p = sim.particles_mut();
        for v in p.velocity.iter_mut() {
            let scaled = 10.0 * v.truncate();
            *v = scaled.extend(v.w);
        }
        let faster = 1.01 * p.velocity[0].truncate();
        p.velocity[0] = faster.extend(p.velocity[0].w);
        p.id[0]
    };
    let (_, text) = diagnosis(sim.check_health(&limits));
    assert!(text.contains("the kinetic energy jumped from"), "{text}");
    assert!(
        text.contains(&format!("the fastest is particle {fastest}")),
        "{text}"
    );
}
