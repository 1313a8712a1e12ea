//! The per-particle sums of the contact set (`compute_pair_loads`: the pairs' records, then their
//! sums; on one thread tile by tile of slots, and last the particles with a pair in a later
//! tile): each particle's force and torque are the sums of its pairs' records, whatever the
//! split of the loops into tasks and tiles (tiles on one thread, two whole loops on 2, 3 and 8
//! threads here).
//!
//! Every record and every load is set to NaN before the system runs, so a record left
//! unwritten, a record summed before its tile computed it, or a particle left unsummed shows.
//! The scene is 10 000 spheres of `configs/box/settling_10k.toml`, periodic in x and z (pairs
//! across the periodic boundary lie far apart in slot order), fallen onto each other under
//! 1000 m/s² for 1500 steps. The contact set is then run again on that state in pools of 1 to 8
//! threads, from the same history, and each particle's loads must be (a) bitwise the same on
//! every thread count and (b) the sums of the records, added here pair by pair (the system adds
//! them particle by particle), to round-off (1e-12 of the sum of the magnitudes); (c) each
//! touching pair, by its geometry computed here, has a record of its own, and each pair apart
//! reads a zero record. Both rolling models are covered: Zhou's own-spin torque (sums of normal
//! forces) and the Hertz–Mindlin law's relative-spin torque (a rolling record per pair). A bed
//! of 30 000 spheres takes the pair and wall loops' prefetching paths, where particle data
//! outgrow a core's cache.

use bevy_ecs::system::RunSystemOnce;
use scree_broadphase::NeighborList;
use scree_contact::{
    ContactHistory, OwnSpinCap, PairHistory, PairKernel, PairLoad, PairLoads, RelativeSpin,
    RollingResistance, WallNeighbors, compute_pair_loads,
};
use scree_core::{Loads, Particles, Vec3, Vec4};
use scree_engine::Simulation;
use scree_law_hertz_mindlin::HertzMindlinKernel;
use scree_law_zhou_hertz_mindlin::ZhouKernel;
use scree_tests::{FALLING_PERIODIC_BOX, config_file, scene};

/// The fallen bed of 10 000 spheres with the contact table `contact` (TOML lines), and the
/// overrides `larger` (more spheres in a longer box).
fn fallen_bed(contact: Option<&str>, larger: &[&str]) -> Simulation {
    let mut text = config_file("box/settling_10k.toml");
    if let Some(contact) = contact {
        let start = text.find("[contact]").unwrap();
        let end = start + text[start..].find("\n[time]").unwrap();
        text.replace_range(start..end, contact);
    }
    let config = scene(&text, &[FALLING_PERIODIC_BOX, larger].concat());
    let mut sim = Simulation::new(&config).unwrap();
    sim.run(1500);
    sim
}

/// Force and torque of every particle after one run of the contact set of kernel `K` and rolling
/// model `R` on `threads` threads, from the history `history`, with every record and load NaN
/// before it.
fn pair_loop<K: PairKernel, R: RollingResistance>(
    sim: &mut Simulation,
    history: &PairHistory<K>,
    threads: usize,
) -> (Vec<Vec4>, Vec<Vec4>) {
    let nan = Vec4::splat(f64::NAN);
    let world = &mut sim.world;
    world.insert_resource(history.clone());
    {
        let mut pairs = world.resource_mut::<PairLoads>();
        pairs.load.fill(PairLoad {
            force: nan,
            torque_arm: nan,
        });
        pairs.rolling.fill(nan);
    }
    {
        let mut loads = world.resource_mut::<Loads>();
        loads.force.fill(nan);
        loads.torque.fill(nan);
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        world.run_system_once(compute_pair_loads::<K, R>).unwrap();
    });
    let loads = world.resource::<Loads>();
    (loads.force.clone(), loads.torque.clone())
}

/// The largest difference between `force` and the sums of the records, in units of the sum of
/// the magnitudes summed (per particle and component).
fn worst_sum_error<K: PairKernel, R: RollingResistance>(
    sim: &Simulation,
    force: &[Vec4],
    torque: &[Vec4],
) -> f64 {
    let world = &sim.world;
    let (p, l, pairs) = (
        world.resource::<Particles>(),
        world.resource::<NeighborList>(),
        world.resource::<PairLoads>(),
    );
    let n = p.len();
    let (mut f, mut t) = (vec![Vec3::ZERO; n], vec![Vec3::ZERO; n]);
    let (mut f_scale, mut t_scale) = (vec![Vec3::ZERO; n], vec![Vec3::ZERO; n]);
    // Pair by pair (not particle by particle, as the loop does).
    for k in 0..l.len() {
        let (i, j) = (l.i[k] as usize, l.j[k] as usize);
        let load = pairs.of(k);
        let force = load.force.truncate();
        f[i] += force;
        f[j] -= force;
        f_scale[i] += force.abs();
        f_scale[j] += force.abs();
        if K::HAS_TANGENTIAL {
            for (s, lever) in [
                (i, p.position[i].w - load.torque_arm.w),
                (j, p.position[j].w - load.torque_arm.w),
            ] {
                let arm = lever * load.torque_arm.truncate();
                t[s] += arm;
                t_scale[s] += arm.abs();
            }
        }
        if R::PAIR_TORQUE {
            let rolling = pairs.rolling_of(k).truncate();
            t[i] += rolling;
            t[j] -= rolling;
            t_scale[i] += rolling.abs();
            t_scale[j] += rolling.abs();
        }
    }
    let mut worst: f64 = 0.0;
    for s in 0..n {
        for (got, want, scale) in [
            (force[s].truncate(), f[s], f_scale[s]),
            (torque[s].truncate(), t[s], t_scale[s]),
        ] {
            for c in 0..3 {
                let err = (got[c] - want[c]).abs() / scale[c].max(f64::MIN_POSITIVE);
                worst = worst.max(if err.is_nan() { f64::INFINITY } else { err });
            }
        }
    }
    worst
}

/// Checks that each touching pair (by its centres and radii, computed here) has a record of its
/// own, and that each pair apart reads a zero record.
fn check_records<R: RollingResistance>(sim: &Simulation, threads: usize) {
    let world = &sim.world;
    let (p, l, pairs) = (
        world.resource::<Particles>(),
        world.resource::<NeighborList>(),
        world.resource::<PairLoads>(),
    );
    let mut owner = vec![usize::MAX; pairs.load.len()];
    for k in 0..l.len() {
        let (a, b) = (p.position[l.i[k] as usize], p.position[l.j[k] as usize]);
        let shift = l.shift.get(k).copied().unwrap_or(Vec3::ZERO);
        let d = a.truncate() - (b.truncate() + shift);
        let touches = d.length_squared() < (a.w + b.w) * (a.w + b.w);
        let record = pairs.record[k] as usize;
        let rolling = if R::PAIR_TORQUE {
            pairs.rolling_of(k)
        } else {
            Vec4::ZERO
        };
        if touches {
            // Not the zero record (the last): a touching pair's force may be zero (a normal
            // force clamped at zero with it the friction cap).
            assert!(
                record + 1 < pairs.load.len(),
                "{threads} threads: touching pair {k} reads the zero record"
            );
            assert_eq!(
                owner[record],
                usize::MAX,
                "{threads} threads: pairs {} and {k} share record {record}",
                owner[record]
            );
            owner[record] = k;
        } else {
            assert!(
                pairs.of(k) == PairLoad::default() && rolling == Vec4::ZERO,
                "{threads} threads: pair {k} is apart but its record is {:?}, {rolling:?}",
                pairs.of(k)
            );
        }
    }
}

/// Runs the contact set on 1, 2, 3 and 8 threads on the fallen bed (with the overrides `larger`)
/// and checks its sums; returns the bytes of particle data (positions and velocities) and of
/// pair records, and the number of particles near a wall (those the wall loop evaluated through
/// the bed's fall).
fn check_sums<K: PairKernel, R: RollingResistance>(
    contact: Option<&str>,
    larger: &[&str],
) -> (usize, usize, usize) {
    check_sums_on::<K, R>(fallen_bed(contact, larger))
}

/// [`check_sums`] on the state of `sim`.
fn check_sums_on<K: PairKernel, R: RollingResistance>(
    mut sim: Simulation,
) -> (usize, usize, usize) {
    let history = sim.world.resource::<PairHistory<K>>().clone();
    let pairs = sim.world.resource::<NeighborList>().len();
    let (one_force, one_torque) = pair_loop::<K, R>(&mut sim, &history, 1);
    let touching = sim.world.resource::<PairLoads>().touching_count();
    assert!(
        pairs > 20_000 && touching > 5_000,
        "a bed with contacts: {pairs} pairs, {touching} touching"
    );
    check_records::<R>(&sim, 1);
    let error = worst_sum_error::<K, R>(&sim, &one_force, &one_torque);
    println!("{pairs} pairs, {touching} touching; 1 thread: worst sum error {error:.2e}");
    assert!(
        error < 1e-12,
        "1 thread: loads differ from the sums of the records by {error:.2e}"
    );
    for threads in [2, 3, 8] {
        let (force, torque) = pair_loop::<K, R>(&mut sim, &history, threads);
        check_records::<R>(&sim, threads);
        let error = worst_sum_error::<K, R>(&sim, &force, &torque);
        assert!(
            error < 1e-12,
            "{threads} threads: loads differ from the sums of the records by {error:.2e}"
        );
        let differing = (0..force.len())
            .filter(|&s| {
                force[s].to_array().map(f64::to_bits) != one_force[s].to_array().map(f64::to_bits)
                    || torque[s].to_array().map(f64::to_bits)
                        != one_torque[s].to_array().map(f64::to_bits)
            })
            .count();
        assert_eq!(
            differing, 0,
            "{differing} particles' loads differ between 1 and {threads} threads"
        );
    }
    let particles = sim.world.resource::<Particles>();
    (
        3 * std::mem::size_of_val(&particles.position[..]),
        touching * std::mem::size_of::<PairLoad>(),
        sim.world.resource::<WallNeighbors>().particles_near(),
    )
}

#[test]
fn pair_sums_with_own_spin_rolling() {
    check_sums::<ZhouKernel, OwnSpinCap>(None, &[]);
}

/// Where the particle data outgrow a core's cache (over 2 MiB), the pair loop and the wall loop
/// prefetch what they read scattered: 30 000 spheres, three times the bed along z, take 2.9 MB
/// of positions and velocities and some 4 MB of records, and the wall loop has run their fall
/// with thousands of them on the floor.
#[test]
fn pair_sums_where_the_particles_outgrow_the_cache() {
    let larger = ["scene.particles=30000", "scene.size=[0.066, 0.120, 0.198]"];
    let (particle_bytes, record_bytes, near_wall) =
        check_sums::<ZhouKernel, OwnSpinCap>(None, &larger);
    assert!(
        particle_bytes > 2 << 20 && record_bytes > 2 << 20,
        "{particle_bytes} B of particle data and {record_bytes} B of records: not over 2 MiB"
    );
    assert!(
        near_wall > 1000,
        "{near_wall} particles near a wall: the wall loop's prefetch barely ran"
    );
}

/// Turns every pair of the list round (i the larger slot), as in a list saved while pairs were
/// oriented by stable id, with the rows, the transposed index, the image shifts and the
/// histories to match.
fn turn_every_pair<K: PairKernel>(sim: &mut Simulation) {
    let list = sim.world.resource::<NeighborList>().clone();
    let n = sim.particles().len();
    let mut order: Vec<usize> = (0..list.len()).collect();
    order.sort_by_key(|&k| (list.j[k], list.i[k]));
    let mut turned = list.clone();
    turned.i = order.iter().map(|&k| list.j[k]).collect();
    turned.j = order.iter().map(|&k| list.i[k]).collect();
    if !list.shift.is_empty() {
        turned.shift = order.iter().map(|&k| -list.shift[k]).collect();
    }
    turned.row_start = vec![0; n + 1];
    for &i in &turned.i {
        turned.row_start[i as usize + 1] += 1;
    }
    for s in 0..n {
        turned.row_start[s + 1] += turned.row_start[s];
    }
    let mut as_j: Vec<u32> = (0..turned.len() as u32).collect();
    as_j.sort_by_key(|&k| (turned.j[k as usize], k));
    turned.as_j_start = vec![0; n + 1];
    for &j in &turned.j {
        turned.as_j_start[j as usize + 1] += 1;
    }
    for s in 0..n {
        turned.as_j_start[s + 1] += turned.as_j_start[s];
    }
    turned.as_j_pairs = as_j;
    turned.check_consistent(n).expect("the turned list fits");
    let history = &sim.world.resource::<PairHistory<K>>().history;
    let history = order.iter().map(|&k| history[k].reversed()).collect();
    sim.world.insert_resource(turned);
    sim.world.insert_resource(PairHistory::<K> { history });
}

/// A list whose pairs are not oriented by slot (one saved while they were oriented by stable id,
/// until its first rebuild): a particle's pairs as j then lie in rows after its own too, in
/// tiles not computed yet when its tile is summed; they must still be summed whole.
#[test]
fn pair_sums_on_a_list_turned_round() {
    let mut sim = fallen_bed(None, &[]);
    turn_every_pair::<ZhouKernel>(&mut sim);
    let l = sim.world.resource::<NeighborList>();
    assert!((0..l.len()).all(|k| l.i[k] > l.j[k]), "every pair turned");
    check_sums_on::<ZhouKernel, OwnSpinCap>(sim);
}

#[test]
fn pair_sums_with_relative_spin_rolling() {
    check_sums::<HertzMindlinKernel, RelativeSpin>(
        Some(
            "[contact]\nmodel = \"hertz_mindlin\"\nyoung_modulus = 1.0e7\npoisson_ratio = 0.5\n\
         restitution = 0.9\nsliding_friction = 0.5\nrolling_friction = 0.004\n",
        ),
        &[],
    );
}
