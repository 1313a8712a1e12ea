//! Determinism of the engine: bitwise-identical results whatever the number of rayon threads,
//! and for the same seed; a different seed gives a different initial state.
//!
//! The scene is `configs/box/settling_10k.toml` with its 10 000 spheres (enough that every
//! parallel loop splits into several rayon tasks), made periodic in x and z, with gravity raised
//! to 1000 m/s² and dt = 4 µs (within the scene's stability bound) so that within 500 steps the
//! bottom layers land on the floor and on each other: the contact, wall, gather and broadphase
//! loops (rebuilds, re-sorting, periodic images) all run. The reference is the 1-thread run
//! itself: the 2- and 3-thread runs (whose loops split into other tasks) must reproduce every
//! particle's position, velocity and spin (and radius, 1/m, 1/I), by id, bit for bit.

use scree_config::SceneConfig;
use scree_engine::Simulation;
use scree_tests::{FALLING_PERIODIC_BOX, by_id, config_file, scene};

const STEPS: u64 = 500;

fn config(seed: u64) -> SceneConfig {
    scene(
        &config_file("box/settling_10k.toml"),
        &[FALLING_PERIODIC_BOX, &[&format!("seed={seed}")]].concat(),
    )
}

/// Bits of every particle's position, velocity and spin (with radius, 1/m and 1/I), by id.
fn bits(sim: &Simulation) -> Vec<[u64; 12]> {
    let p = sim.particles();
    p.slot_of_id()
        .iter()
        .map(|&s| {
            let s = s as usize;
            let mut out = [0u64; 12];
            for (k, v) in [p.position[s], p.velocity[s], p.angular_velocity[s]]
                .iter()
                .enumerate()
            {
                for (c, x) in v.to_array().iter().enumerate() {
                    out[4 * k + c] = x.to_bits();
                }
            }
            out
        })
        .collect()
}

/// Runs the scene for [`STEPS`] steps in a pool of `threads` threads.
fn run(threads: usize, seed: u64) -> (Vec<[u64; 12]>, f64) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let mut sim = Simulation::new(&config(seed)).unwrap();
        sim.run(STEPS);
        (bits(&sim), sim.particles().kinetic_energy())
    })
}

#[test]
fn thread_count_does_not_change_a_bit() {
    let (one, ke) = run(1, 1);
    let (two, _) = run(2, 1);
    // Three threads split the loops into other tasks (a multiple of three of them).
    let (three, _) = run(3, 1);
    // Something happened: the spheres fell, landed (the floor is at y = 0) and spun up.
    let states = {
        let sim = Simulation::new(&config(1)).unwrap();
        by_id(sim.particles())
    };
    assert!(ke > 0.0);
    let spinning = one
        .iter()
        .filter(|b| (8..11).any(|c| f64::from_bits(b[c]) != 0.0))
        .count();
    assert!(
        spinning > one.len() / 10,
        "contacts with friction happened: {spinning} spheres spin"
    );
    println!(
        "1 thread: KE {ke:.3e} J, {spinning} of {} spheres spin",
        one.len()
    );
    assert_eq!(states.len(), one.len());
    for (threads, other) in [(2, &two), (3, &three)] {
        let differing = one.iter().zip(other).filter(|(a, b)| a != b).count();
        assert_eq!(
            differing,
            0,
            "{differing} of {} particles differ between 1 and {threads} threads",
            one.len()
        );
    }
}

#[test]
fn same_seed_same_run_different_seed_different_start() {
    let (a, _) = run(2, 7);
    let (b, _) = run(2, 7);
    assert!(a == b, "two runs with the same seed differ");
    let start = |seed| bits(&Simulation::new(&config(seed)).unwrap());
    assert_eq!(start(7), start(7));
    let (s7, s8) = (start(7), start(8));
    let moved = s7.iter().zip(&s8).filter(|(p, q)| p[..3] != q[..3]).count();
    assert!(
        moved > s7.len() / 2,
        "seeds 7 and 8 place only {moved} spheres differently"
    );
}
