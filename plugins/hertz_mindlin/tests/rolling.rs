//! Rolling friction of `hertz_mindlin` (constant directional torque on the relative spin): a
//! sphere rolling without slip on a plane decelerates at a = (5/7)·μr·g (R* = R against a wall:
//! I·α = −F_t·R − μr·R·m·g and m·a = F_t with a = α·R give a = μr·m·g·R²/(I + m·R²)), then stops
//! and stays at rest without its spin chattering.
//!
//! Sphere: R = 1.5 mm, ρ = 2500 kg/m³, Y = 1e7 Pa, σ = 0.3, e = 0.5, μ = 0.5, μr = 0.1, on the
//! plane y = 0 under g = 9.81 m/s², dt = 1 µs; it starts at rest on the plane (0.2 s to settle),
//! then is set rolling at 0.07 m/s.

use scree_config::SceneSetup;
use scree_conformance::{ImpactSpec, Target, by_id, with_floor};
use scree_core::{ParticleInit, Real, Vec3};
use scree_engine::Simulation;
use scree_testkit::chung_ooi::Material;
// The law under test: naming its crate links its registration.
use scree_law_hertz_mindlin as _;

const R: Real = 1.5e-3;
const G: Real = 9.81;
const MU_R: Real = 0.1;

fn floor_setup() -> SceneSetup {
    let mut setup = with_floor(ParticleInit {
        position: Vec3::new(0.0, R, 0.0),
        velocity: Vec3::ZERO,
        angular_velocity: Vec3::ZERO,
        radius: R,
        density: 2500.0,
    });
    setup.gravity = Vec3::new(0.0, -G, 0.0);
    setup
}

#[test]
fn a_rolling_sphere_decelerates_at_five_sevenths_mu_r_g_and_stops_without_chatter() {
    let material = Material {
        young: 1.0e7,
        poisson: 0.3,
        density: 2500.0,
    };
    let contact = format!(
        "model = \"hertz_mindlin\"\nyoung_modulus = 1e7\npoisson_ratio = 0.3\nrestitution = 0.5\n\
         sliding_friction = 0.5\nrolling_friction = {MU_R}\n"
    );
    let mut spec = ImpactSpec::normal(Target::Wall, material, R, 0.1, contact);
    spec.dt = Some(1e-6);
    let mut sim = Simulation::from_setup(&spec.config(), floor_setup()).unwrap();
    sim.run(200_000);
    let v0 = 0.07;
    {
        let mut p = sim.particles_mut();
        p.velocity[0] = Vec3::new(v0, 0.0, 0.0).extend(p.velocity[0].w);
        p.angular_velocity[0] = Vec3::new(0.0, 0.0, -v0 / R).extend(p.angular_velocity[0].w);
    }
    // Speed at the start and after 50 ms of rolling.
    let speed = |sim: &Simulation| by_id(sim.particles())[0].velocity.x;
    sim.run(10_000);
    let (t1, v1) = (sim.clock().time, speed(&sim));
    sim.run(50_000);
    let (t2, v2) = (sim.clock().time, speed(&sim));
    let decel = (v1 - v2) / (t2 - t1);
    let theory = 5.0 / 7.0 * MU_R * G;
    assert!(
        ((decel - theory) / theory).abs() < 1e-3,
        "deceleration {decel} m/s² vs (5/7) μr g = {theory}"
    );
    // It stops (v0/a ≈ 0.1 s) and stays at rest: no spin reversal, step after step.
    sim.run(100_000);
    let mut worst: Real = 0.0;
    for _ in 0..20_000 {
        sim.step();
        let s = by_id(sim.particles())[0];
        worst = worst.max(s.spin.length() * R).max(s.velocity.x.abs());
    }
    assert!(worst < 1e-6, "residual motion {worst} m/s after stopping");
    println!("deceleration {decel:.5} m/s² (theory {theory:.5}), residual {worst:.2e} m/s");
}
