//! Contact history survives neighbour-list rebuilds and particle re-sorting (the engine's
//! contract for laws with memory, such as the Mindlin tangential displacement of Zhou et al.):
//! a cluster of touching, sliding, spinning spheres evolves the same whether the neighbour list
//! is rebuilt and the storage re-sorted almost every step, or never. A history that was lost or
//! attached to the wrong pair at a rebuild would reset the tangential forces and change the run.

use scree_broadphase::NeighborList;
use scree_config::SceneSetup;
use scree_core::{ParticleInit, Particles, Real, Vec3};
use scree_engine::Simulation;
use scree_tests::{config_file, scene};

/// Five 3 mm spheres of the base material in a slightly overlapping chain, each sliding and
/// spinning differently (gravity off, no walls).
fn cluster() -> SceneSetup {
    let r = 0.0015;
    let mut particles = Particles::default();
    for k in 0..5 {
        let t = k as Real;
        particles.push(ParticleInit {
            position: Vec3::new(t * 1.98 * r, 0.01 * r * (t * 1.7).sin(), 0.0),
            velocity: Vec3::new(0.0, 0.02 * (t - 2.0), 0.01 * (t * 0.9).cos()),
            angular_velocity: Vec3::new(3.0 * t, -2.0, 5.0 - t),
            radius: r,
            density: 2500.0,
        });
    }
    // Reverse the storage order so that the first re-sort really moves slots.
    let order: Vec<u32> = (0..5).rev().collect();
    particles.permute(&order);
    SceneSetup {
        particles,
        walls: vec![],
        gravity: Vec3::ZERO,
        periodic: Default::default(),
        glued: Default::default(),
    }
}

/// Runs the cluster for `steps` with the given broadphase overrides; returns the state by id and
/// the number of rebuilds.
fn run(overrides: &[&str], steps: u64) -> (Vec<[Real; 9]>, u64) {
    run_reversed_at(overrides, steps, None)
}

/// [`run`], with the storage order reversed after `reverse_at` steps when given: every slot then
/// holds another sphere, so the next step rebuilds the list and turns every pair round (the
/// smaller slot is now the other sphere), as a re-sort can.
fn run_reversed_at(
    overrides: &[&str],
    steps: u64,
    reverse_at: Option<u64>,
) -> (Vec<[Real; 9]>, u64) {
    let mut all = vec!["contact.rolling_friction=0.0", "time.dt=1e-7"];
    all.extend_from_slice(overrides);
    let config = scene(&config_file("impact/base_pair.toml"), &all);
    let mut sim = Simulation::from_setup(&config, cluster()).expect("builds");
    if let Some(at) = reverse_at {
        sim.run(at);
        let n = sim.particles().len() as u32;
        let order: Vec<u32> = (0..n).rev().collect();
        sim.world.resource_mut::<Particles>().permute(&order);
        sim.run(steps - at);
    } else {
        sim.run(steps);
    }
    let p = sim.particles();
    let mut state = vec![[0.0; 9]; p.len()];
    for (slot, &id) in p.id.iter().enumerate() {
        let (x, v, w) = (p.position[slot], p.velocity[slot], p.angular_velocity[slot]);
        state[id as usize] = [x.x, x.y, x.z, v.x, v.y, v.z, w.x, w.y, w.z];
    }
    (state, sim.world.resource::<NeighborList>().rebuilds)
}

#[test]
fn tangential_history_survives_rebuilds_and_resorting() {
    let steps = 3000;
    let (still, still_rebuilds) = run(&["broadphase.skin=1e-3", "broadphase.sort_every=0"], steps);
    let (churned, churned_rebuilds) =
        run(&["broadphase.skin=1e-9", "broadphase.sort_every=1"], steps);
    assert_eq!(still_rebuilds, 1, "the reference run builds its list once");
    assert!(
        churned_rebuilds > steps / 2,
        "the churned run rebuilds often: {churned_rebuilds}"
    );
    // The two runs differ only in the order of the few per-particle force sums after re-sorts.
    for (a, b) in still.iter().zip(&churned) {
        for (x, y) in a.iter().zip(b) {
            assert!((x - y).abs() <= 1e-9 * x.abs().max(1e-6), "{a:?}\n{b:?}");
        }
    }
    // And the tangential forces mattered: without friction the spins would not change.
    let (frictionless, _) = run(
        &["broadphase.skin=1e-3", "contact.sliding_friction=0.0"],
        steps,
    );
    let spin_change = (still[2][6] - frictionless[2][6]).abs();
    assert!(
        spin_change > 1e-3,
        "friction changed the spin by only {spin_change} rad/s"
    );
}

#[test]
fn tangential_history_follows_a_pair_turned_round() {
    let steps = 3000;
    let fixed = ["broadphase.skin=1e-3", "broadphase.sort_every=0"];
    let (straight, _) = run(&fixed, steps);
    let (turned, rebuilds) = run_reversed_at(&fixed, steps, Some(steps / 2));
    assert_eq!(rebuilds, 2, "the reversed storage is rebuilt once");
    // Seen from the other sphere the tangential displacement changes sign: carried as it was,
    // it would push the other way from mid-run on.
    for (a, b) in straight.iter().zip(&turned) {
        for (x, y) in a.iter().zip(b) {
            assert!((x - y).abs() <= 1e-9 * x.abs().max(1e-6), "{a:?}\n{b:?}");
        }
    }
}
