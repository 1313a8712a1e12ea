//! Kinematic spheres glued to walls, the mechanism of rough shells: a glued sphere is a body of
//! infinite mass, so a free sphere's impact on it is the Hertz impact of the pair's R* = R/2
//! with m* = m, and it does not move; a glued sphere on a turning wall follows the wall's rigid
//! rotation exactly, with the leap-frog half-step velocity of that motion.

use scree_config::{SceneConfig, SceneSetup};
use scree_core::{ParticleInit, Particles, Real, Vec3};
use scree_engine::Simulation;
use scree_testkit::hertz::HertzImpact;
use scree_tests::{
    BASE, BASE_RADIUS, by_id, overlap, rel, run_through_contact, scene, zhou_contact,
};
use scree_walls::{GluedParticles, NOT_GLUED, Wall, WallMotion, WallShape};

/// A scene file for hand-built set-ups: the base material, no damping, time step `dt` (s).
fn config(dt: Real) -> SceneConfig {
    scene(
        &format!(
            "[scene]\ntype = \"impact\"\ntarget = \"sphere\"\nspeed = 1.0\n\
             [particles]\ndiameter = {:e}\ndensity = {:e}\n[contact]\n{}[time]\ndt = {dt:e}\n",
            2.0 * BASE_RADIUS,
            BASE.density,
            zhou_contact(BASE, 0.5, 0.0, 0.0)
        ),
        &[],
    )
}

/// A sphere of the base material at `position` moving at `velocity`.
fn sphere(position: Vec3, velocity: Vec3) -> ParticleInit {
    ParticleInit {
        position,
        velocity,
        angular_velocity: Vec3::ZERO,
        radius: BASE_RADIUS,
        density: BASE.density,
    }
}

/// `free` spheres, then `glued` kinematic ones glued to the one wall `wall`.
fn setup(free: &[ParticleInit], glued: &[ParticleInit], wall: Wall) -> SceneSetup {
    let mut particles = Particles::default();
    for p in free {
        particles.push(*p);
    }
    for p in glued {
        particles.push_kinematic(*p);
    }
    let mut wall_of_id = vec![NOT_GLUED; free.len()];
    wall_of_id.resize(free.len() + glued.len(), 0);
    SceneSetup {
        particles,
        walls: vec![wall],
        gravity: Vec3::ZERO,
        periodic: Default::default(),
        glued: GluedParticles { wall_of_id },
    }
}

/// A fixed plane far below, which no sphere touches.
fn far_floor() -> Wall {
    Wall::fixed(
        "floor",
        WallShape::Plane {
            point: Vec3::new(0.0, -1.0, 0.0),
            normal: Vec3::Y,
        },
    )
}

#[test]
fn a_sphere_hitting_a_glued_sphere_meets_an_infinite_mass() {
    let speed = 0.5;
    let h = HertzImpact {
        effective_mass: BASE.density * 4.0 / 3.0 * scree_core::PI * BASE_RADIUS.powi(3),
        ..HertzImpact::particle_particle(BASE.young, BASE.poisson, BASE_RADIUS, BASE.density)
    };
    let dt = h.contact_time(speed) / 2000.0;
    let gap = 3.0 * speed * dt;
    let c = config(dt);
    let glued_at = Vec3::ZERO;
    let mut sim = Simulation::from_setup(
        &c,
        setup(
            &[sphere(
                Vec3::new(0.0, 2.0 * BASE_RADIUS + gap, 0.0),
                Vec3::new(0.0, -speed, 0.0),
            )],
            &[sphere(glued_at, Vec3::ZERO)],
            far_floor(),
        ),
    )
    .unwrap();
    let (mut max_overlap, mut touching, mut max_force) = (0.0 as Real, 0u64, 0.0 as Real);
    run_through_contact(&mut sim, 100_000, |s| {
        let d = overlap(s.particles());
        if d > 0.0 {
            touching += 1;
            max_overlap = max_overlap.max(d);
        }
        let slot = s.particles().slot_of_id()[1] as usize;
        max_force = max_force.max(s.loads().force[slot].truncate().length());
        assert_eq!(
            by_id(s.particles())[1].position,
            glued_at,
            "the glued sphere moved"
        );
    });
    let after = by_id(sim.particles());
    let duration = touching as Real * dt;
    // Hertz with R* = R/2 and m* = m: the partner of infinite mass takes no recoil, and the
    // elastic rebound returns the speed (to the integrator's accuracy at 2000 steps).
    for (what, got, theory) in [
        ("max overlap", max_overlap, h.max_overlap(speed)),
        ("max force", max_force, h.max_force(speed)),
        ("duration", duration, h.contact_time(speed)),
        ("rebound speed", after[0].velocity.y, speed),
    ] {
        assert!(rel(got, theory) < 5e-3, "{what}: {got} vs Hertz {theory}");
    }
    assert_eq!(after[1].velocity, Vec3::ZERO);
}

#[test]
fn a_glued_sphere_turns_rigidly_with_its_wall() {
    let omega = 4.7; // rad/s about +z, the small drum's speed
    let radius = 0.04 - BASE_RADIUS;
    let shell = Wall {
        name: "shell".into(),
        shape: WallShape::Cylinder {
            point: Vec3::ZERO,
            axis: Vec3::Z,
            radius: 0.04,
        },
        motion: WallMotion {
            angular_velocity: Vec3::new(0.0, 0.0, omega),
            ..WallMotion::default()
        },
        contact: Default::default(),
    };
    let dt = 1.5e-5;
    let c = config(dt);
    let start = Vec3::new(radius, 0.0, 0.0);
    let mut sim =
        Simulation::from_setup(&c, setup(&[], &[sphere(start, Vec3::ZERO)], shell)).unwrap();
    let steps = 100_000u64;
    sim.run(steps);
    let s = by_id(sim.particles())[0];
    let t = steps as Real * dt;
    let exact = Vec3::new(radius * (omega * t).cos(), radius * (omega * t).sin(), 0.0);
    // 1.5 s, about 1.1 revolutions: the position is the rigid rotation's to rounding.
    assert!(
        (s.position - exact).length() < 1e-12,
        "{:?} vs {exact:?}",
        s.position
    );
    // The half-step velocity is the chord of the last step, |v| = 2 r sin(ω dt / 2) / dt.
    let half = Vec3::new(
        -(omega * (t - 0.5 * dt)).sin(),
        (omega * (t - 0.5 * dt)).cos(),
        0.0,
    ) * (2.0 * radius * (0.5 * omega * dt).sin() / dt);
    assert!(
        (s.velocity - half).length() < 1e-9 * omega * radius,
        "{:?} vs {half:?}",
        s.velocity
    );
    assert_eq!(s.spin, Vec3::new(0.0, 0.0, omega));
    // A kinematic sphere carries no kinetic energy into the bed's.
    assert_eq!(sim.particles().kinetic_energy(), 0.0);
}
