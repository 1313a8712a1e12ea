use std::collections::BTreeMap;

use bevy_ecs::prelude::*;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use scree_core::{ConfigError, ParticleInit, Particles, Real, SimClock, StepSchedule, Vec3, Vec4};

use crate::*;

/// `n` polydisperse particles (radii in `[0.5, 1.5]·r`) uniform in `[0, size)` per axis, spread
/// to `[-0.2, 1.2)·size` on periodic axes to exercise wrapping; ids are shuffled against slots.
fn packing(seed: u64, n: usize, size: Vec3, r: Real, periodic: &PeriodicBox) -> Particles {
    let mut rng = Pcg64::seed_from_u64(seed);
    let mut p = Particles::default();
    for _ in 0..n {
        let x: [Real; 3] = std::array::from_fn(|a| {
            let (lo, hi) = if periodic.bounds(a).is_some() {
                (-0.2, 1.2)
            } else {
                (0.0, 1.0)
            };
            rng.random_range(lo..hi) * size[a]
        });
        p.push(ParticleInit {
            position: Vec3::from_array(x),
            velocity: Vec3::ZERO,
            angular_velocity: Vec3::ZERO,
            radius: r * rng.random_range(0.5..1.5),
            density: 2500.0,
        });
    }
    // Shuffle the slots so that ids and slots disagree.
    let mut order: Vec<u32> = (0..n as u32).collect();
    for k in (1..n).rev() {
        order.swap(k, rng.random_range(0..=k));
    }
    p.permute(&order);
    p
}

fn periodic_box(mask: [bool; 3], size: Vec3) -> PeriodicBox {
    (0..3).filter(|&a| mask[a]).fold(PeriodicBox::NONE, |b, a| {
        b.with_axis(a, 0.0, size[a], "test.size")
    })
}

/// Brute force: (smaller id, larger id) → shift for every pair with centre distance below
/// `r_i + r_j + extra` (minimum image).
fn brute_force(p: &Particles, extra: Real, periodic: &PeriodicBox) -> BTreeMap<(u32, u32), Vec3> {
    scree_testkit::pairs::brute_force_pairs(p, extra, std::array::from_fn(|a| periodic.period(a)))
}

/// The list as (smaller id, larger id) → shift in that orientation (m), after checking its
/// structural invariants.
fn listed(list: &NeighborList, p: &Particles) -> BTreeMap<(u32, u32), Vec3> {
    let n = p.len();
    let np = list.len();
    assert_eq!(list.j.len(), np);
    assert_eq!(list.previous_pair.len(), np);
    assert_eq!(list.previous_reversed.len(), np);
    assert_eq!(list.row_start.len(), n + 1);
    assert_eq!(list.row_start[n] as usize, np);
    assert_eq!(list.as_j_start.len(), n + 1);
    assert_eq!(list.as_j_pairs.len(), np);
    assert!(list.shift.is_empty() || list.shift.len() == np);
    for s in 0..n {
        for k in list.row(s) {
            assert_eq!(list.i[k] as usize, s, "row_start");
        }
    }
    for k in 1..np {
        assert!(
            (list.i[k - 1], list.j[k - 1]) < (list.i[k], list.j[k]),
            "pairs sorted by (i, j) and unique"
        );
    }
    // Transposed index.
    let mut seen = vec![false; np];
    for s in 0..n {
        let pairs = list.pairs_as_j(s);
        for w in pairs.windows(2) {
            assert!(w[0] < w[1], "as_j_pairs increasing");
        }
        for &q in pairs {
            assert_eq!(list.j[q as usize] as usize, s, "as_j_pairs");
            assert!(!seen[q as usize]);
            seen[q as usize] = true;
        }
    }
    assert!(
        seen.iter().all(|&b| b),
        "every pair in the transposed index"
    );
    let mut out = BTreeMap::new();
    for k in 0..np {
        let (a, b) = (list.i[k] as usize, list.j[k] as usize);
        assert!(a < b, "oriented from the smaller slot");
        let (ids, sign) = scree_testkit::pairs::by_ids(&p.id, a, b);
        let shift = sign * list.shift_of(k);
        assert!(
            out.insert(ids, shift).is_none(),
            "pair {ids:?} listed twice"
        );
    }
    out
}

fn config(skin: Real, sort_every: u32, periodic: PeriodicBox) -> BroadphaseConfig {
    BroadphaseConfig {
        skin,
        adaptive_skin: false,
        sort_every,
        periodic,
    }
}

fn assert_wrapped(p: &Particles, periodic: &PeriodicBox) {
    for x in &p.position {
        for a in 0..3 {
            if let Some((lo, hi)) = periodic.bounds(a) {
                assert!(x[a] >= lo && x[a] < hi, "wrapped: {x}");
            }
        }
    }
}

#[test]
fn matches_brute_force_open_and_periodic() {
    let size = Vec3::new(0.5, 0.4, 0.35);
    let masks = [
        [false, false, false],
        [true, false, false],
        [false, true, true],
        [true, true, true],
    ];
    for (k, mask) in masks.into_iter().enumerate() {
        let periodic = periodic_box(mask, size);
        let mut p = packing(10 + k as u64, 1200, size, 0.02, &periodic);
        let cfg = config(0.01, 20, periodic);
        let mut list = NeighborList::default();
        assert!(list.update(&mut p, &cfg));
        assert_wrapped(&p, &periodic);
        assert_eq!(list.shift.is_empty(), !periodic.is_periodic());
        let brute = brute_force(&p, cfg.skin, &periodic);
        assert!(brute.len() > 1000, "{mask:?}: {} pairs", brute.len());
        assert_eq!(listed(&list, &p), brute, "periodic mask {mask:?}");
        let touching = brute_force(&p, 0.0, &periodic).len();
        assert_eq!(
            list.apart_at_build as usize,
            brute.len() - touching,
            "pairs apart"
        );
        assert!(list.previous_pair.iter().all(|&q| q == NO_PAIR));
        if periodic.is_periodic() {
            assert!(list.shift.iter().any(|s| *s != Vec3::ZERO));
        }
    }
}

#[test]
fn matches_brute_force_on_short_periods() {
    // Radii in [0.01, 0.03) m with one of exactly 0.03 m, skin 0.01 m: cut-off c = 0.07 m, the
    // shortest period 2c = 0.14 m, which holds 1 cell. Periods of 1, 2 and 3 cells, alone and
    // together; 1.5c is below the shortest period and refused by the config, yet the rebuild
    // still lists every pair once with its minimum image.
    let (r, skin) = (0.02, 0.01);
    let c = 2.0 * 1.5 * r + skin;
    let cases: [([Real; 3], [usize; 3]); 7] = [
        ([2.0 * c, 0.0, 0.0], [1, 7, 7]),
        ([0.0, 2.0 * c * (1.0 + 1e-9), 0.0], [7, 2, 7]),
        ([0.0, 0.0, 2.9 * c], [7, 7, 2]),
        ([3.0 * c * (1.0 + 1e-9), 0.0, 0.0], [3, 7, 7]),
        ([2.0 * c, 2.5 * c, 3.5 * c], [1, 2, 3]),
        ([0.0, 2.5 * c, 2.5 * c], [7, 2, 2]),
        ([0.0, 1.5 * c, 0.0], [7, 1, 7]),
    ];
    for (k, (periods, cells)) in cases.into_iter().enumerate() {
        let size = Vec3::from_array(periods.map(|l| if l > 0.0 { l } else { 0.5 }));
        let periodic = periodic_box(periods.map(|l| l > 0.0), size);
        let n = 400;
        let mut p = packing(40 + k as u64, n, size, r, &periodic);
        p.position[0].w = 1.5 * r;
        let cfg = config(skin, 20, periodic);
        assert_eq!(cfg.cell_size(p.max_radius()), c);
        let valid = BroadphaseConfig::resolve(
            &BroadphaseSettings {
                skin: Some(skin),
                ..Default::default()
            },
            periodic,
            p.max_radius(),
        );
        assert_eq!(valid.is_ok(), k < 6, "case {k}: {valid:?}");
        let mut list = NeighborList::default();
        assert!(list.update(&mut p, &cfg));
        let cell_min = c * (1.0 + crate::settings::CELL_MARGIN);
        let grid = crate::grid::Grid::new(&p.position, cell_min, &periodic, 8 * n + 64);
        for a in 0..3 {
            if periods[a] > 0.0 {
                assert_eq!(grid.n[a], cells[a], "case {k}: cells {:?}", grid.n);
            }
        }
        assert_wrapped(&p, &periodic);
        let brute = brute_force(&p, skin, &periodic);
        let listed = listed(&list, &p);
        assert!(brute.len() > 500, "case {k}: {} pairs", brute.len());
        let across = brute.values().filter(|s| **s != Vec3::ZERO).count();
        assert!(across > 100, "case {k}: {across} pairs across a boundary");
        assert_eq!(listed, brute, "case {k}: periods {periods:?}");
        let touching = brute_force(&p, 0.0, &periodic).len();
        assert_eq!(
            list.apart_at_build as usize,
            brute.len() - touching,
            "case {k}: apart"
        );
        // The same list on one thread.
        let single = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap()
            .install(|| {
                let mut q = p.clone();
                let mut l = NeighborList::default();
                l.update(&mut q, &config(skin, 0, periodic));
                l
            });
        assert_eq!(
            (&single.i, &single.j, &single.shift),
            (&list.i, &list.j, &list.shift)
        );
    }
}

#[test]
fn verlet_guarantee_and_rebuilds_with_resort() {
    let size = Vec3::new(0.6, 0.6, 0.6);
    let periodic = periodic_box([true, false, true], size);
    let mut p = packing(3, 1000, size, 0.02, &periodic);
    let cfg = config(0.008, 2, periodic);
    let mut list = NeighborList::default();
    let mut rng = Pcg64::seed_from_u64(99);
    let mut rebuilds = 0;
    for step in 0..40 {
        let rebuilt = list.update(&mut p, &cfg);
        if rebuilt {
            rebuilds += 1;
            assert_wrapped(&p, &periodic);
            assert_eq!(listed(&list, &p), brute_force(&p, cfg.skin, &periodic));
        } else {
            assert!(!list.rebuilt && list.last_order.is_none());
        }
        // Every touching pair is listed, and the listed shift is its minimum image.
        let listed = listed(&list, &p);
        for (ids, shift) in brute_force(&p, 0.0, &periodic) {
            assert_eq!(
                listed.get(&ids),
                Some(&shift),
                "step {step}: missing {ids:?}"
            );
        }
        // Random drift up to 0.1 skin per step; every 7th step one particle jumps.
        for x in p.position.iter_mut() {
            let d = Vec3::from_array(std::array::from_fn(|_| rng.random_range(-1.0..1.0)));
            *x += (d * 0.1 * cfg.skin / 3.0_f64.sqrt()).extend(0.0);
        }
        if step % 7 == 3 {
            let s = rng.random_range(0..p.len());
            p.position[s] += Vec4::new(0.2, -0.1, 0.3, 0.0);
        }
    }
    assert_eq!(list.rebuilds, rebuilds);
    assert!(rebuilds >= 5, "{rebuilds} rebuilds");
    assert_eq!(list.sorts, rebuilds.div_ceil(2));
}

/// The adaptive skin shrinks while the particles crawl and grows when they speed up, stays
/// within its bounds, and the list keeps every touching pair while it changes; a fixed skin
/// stays as given.
#[test]
fn adaptive_skin_follows_the_motion() {
    let size = Vec3::splat(0.5);
    let mut p = packing(5, 1500, size, 0.02, &PeriodicBox::NONE);
    let fixed = config(0.012, 0, PeriodicBox::NONE);
    let cfg = BroadphaseConfig {
        adaptive_skin: true,
        ..fixed
    };
    let mut rng = Pcg64::seed_from_u64(17);
    // Each particle moves along its own random direction at a common speed (m per step).
    let heading: Vec<Vec3> = (0..p.len())
        .map(|_| Vec3::from_array(std::array::from_fn(|_| rng.random_range(-1.0..1.0))).normalize())
        .collect();
    let mut list = NeighborList::default();
    let mut skins = Vec::new();
    for (speed, steps) in [(2e-5, 1500), (2e-4, 300)] {
        for step in 0..steps {
            let rebuilt = list.update(&mut p, &cfg);
            let skin = list.skin();
            assert!(
                (cfg.skin * MIN_ADAPTIVE_SKIN_FRACTION..=cfg.skin).contains(&skin),
                "skin {skin} m"
            );
            if rebuilt || step % 25 == 0 {
                let listed = listed(&list, &p);
                for ids in brute_force(&p, 0.0, &PeriodicBox::NONE).keys() {
                    assert!(listed.contains_key(ids), "touching pair {ids:?} not listed");
                }
            }
            for (x, h) in p.position.iter_mut().zip(&heading) {
                *x += (*h * speed).extend(0.0);
            }
        }
        skins.push(list.skin());
    }
    let (crawling, fast) = (skins[0], skins[1]);
    // Rebuilds cost a step about 50 N / interval pair tests against one per listed pair apart:
    // at 2e-5 m a step they balance near a quarter of the configured skin, ten times faster
    // near three times that.
    assert!(
        (cfg.skin / 8.0..=cfg.skin / 2.0).contains(&crawling),
        "crawling: skin {crawling} m"
    );
    assert!(
        fast >= 2.0 * crawling,
        "fast: skin {fast} m, crawling {crawling} m"
    );

    let mut q = packing(5, 1500, size, 0.02, &PeriodicBox::NONE);
    let mut list = NeighborList::default();
    for _ in 0..300 {
        list.update(&mut q, &fixed);
        for (x, h) in q.position.iter_mut().zip(&heading) {
            *x += (*h * 2e-5).extend(0.0);
        }
    }
    assert_eq!(list.skin(), fixed.skin);
}

#[test]
fn previous_pair_maps_across_resort() {
    let size = Vec3::new(0.7, 0.5, 0.5);
    let periodic = periodic_box([false, true, false], size);
    let mut p = packing(5, 900, size, 0.02, &periodic);
    let cfg = config(0.01, 1, periodic);
    let mut list = NeighborList::default();
    list.update(&mut p, &cfg);
    let mut rng = Pcg64::seed_from_u64(6);
    for _round in 0..3 {
        let old_pairs: Vec<(u32, u32)> = (0..list.len())
            .map(|k| (p.id[list.i[k] as usize], p.id[list.j[k] as usize]))
            .collect();
        let old_ids = p.id.clone();
        let old_position = p.position.clone();
        for x in p.position.iter_mut() {
            let d = Vec3::from_array(std::array::from_fn(|_| rng.random_range(-1.0..1.0)));
            *x += (d * 0.006).extend(0.0);
        }
        let moved = p.position.clone();
        assert!(list.update(&mut p, &cfg));
        let order = list.last_order.clone().expect("re-sorted");
        assert_ne!(order, (0..p.len() as u32).collect::<Vec<_>>());
        for (k, &o) in order.iter().enumerate() {
            assert_eq!(
                p.id[k], old_ids[o as usize],
                "last_order is the applied permutation"
            );
            assert_eq!(
                p.position[k].truncate(),
                periodic.wrap(moved[o as usize].truncate())
            );
            assert_eq!(p.position[k].w, old_position[o as usize].w);
        }
        // Each old pair by its two ids in either order, with whether it was turned round.
        let old_index: BTreeMap<(u32, u32), (u32, bool)> = (old_pairs.iter().enumerate())
            .flat_map(|(k, &(a, b))| [((a, b), (k as u32, false)), ((b, a), (k as u32, true))])
            .collect();
        let (mut kept, mut reversed) = (0, 0);
        for k in 0..list.len() {
            let ids = (p.id[list.i[k] as usize], p.id[list.j[k] as usize]);
            let prev = (list.previous_pair[k], list.previous_reversed[k]);
            match old_index.get(&ids) {
                Some(&(q, turned)) => {
                    assert_eq!(prev, (q, turned), "pair {k} ({ids:?})");
                    kept += 1;
                    reversed += usize::from(turned);
                }
                None => assert_eq!(prev, (NO_PAIR, false)),
            }
        }
        assert!(kept > list.len() / 2, "{kept} of {} kept", list.len());
        assert!(kept < list.len(), "some pairs new");
        assert!(reversed > 0, "the re-sort turned some pairs round");
    }
}

#[test]
fn skin_rule() {
    // A simple cubic lattice, spacing 1 m, radius 0.4 m, skin 0.1 m.
    let mut p = Particles::default();
    for k in 0..64 {
        p.push(ParticleInit {
            position: Vec3::new((k % 4) as Real, ((k / 4) % 4) as Real, (k / 16) as Real),
            velocity: Vec3::ZERO,
            angular_velocity: Vec3::ZERO,
            radius: 0.4,
            density: 1.0,
        });
    }
    let cfg = config(0.1, 0, PeriodicBox::NONE);
    let mut list = NeighborList::default();
    assert!(list.update(&mut p, &cfg));
    assert!(list.rebuilt && list.last_order.is_none());
    assert_eq!(list.len(), 0);
    assert!(!list.update(&mut p, &cfg), "nothing moved");
    p.position[5].x += 0.049;
    p.position[6].y -= 0.049;
    p.position[7] += Vec4::new(0.03, 0.03, 0.03, 0.0); // |d| ≈ 0.052 > 0.05
    p.position[7] -= Vec4::new(0.002, 0.002, 0.002, 0.0); // |d| ≈ 0.0485
    assert!(!list.update(&mut p, &cfg), "every displacement < skin/2");
    assert!(!list.rebuilt);
    p.position[5].x += 0.002;
    assert!(
        list.update(&mut p, &cfg),
        "one particle moved more than skin/2"
    );
    assert!(list.rebuilt);
    assert_eq!(list.rebuilds, 2);
    // Radius growth counts as movement.
    p.position[9].w += 0.051;
    assert!(list.update(&mut p, &cfg));
    // So does a change in particle count, and invalidate().
    p.push(ParticleInit {
        position: Vec3::new(10.0, 10.0, 10.0),
        velocity: Vec3::ZERO,
        angular_velocity: Vec3::ZERO,
        radius: 0.4,
        density: 1.0,
    });
    assert!(list.update(&mut p, &cfg));
    assert_eq!(list.row_start.len(), 66);
    assert!(!list.update(&mut p, &cfg));
    list.invalidate();
    assert!(list.update(&mut p, &cfg));
    assert_eq!(list.rebuilds, 5);
    assert_eq!(
        listed(&list, &p),
        brute_force(&p, cfg.skin, &PeriodicBox::NONE)
    );
}

#[test]
fn identical_with_one_and_two_threads() {
    let size = Vec3::new(0.6, 0.5, 0.4);
    let periodic = periodic_box([true, true, false], size);
    let start = packing(21, 20_000, size, 0.012, &periodic);
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| {
                let mut p = start.clone();
                let cfg = config(0.005, 2, periodic);
                let mut list = NeighborList::default();
                let mut rng = Pcg64::seed_from_u64(4);
                let mut snapshots = Vec::new();
                for _ in 0..3 {
                    list.update(&mut p, &cfg);
                    snapshots.push(list.clone());
                    for x in p.position.iter_mut() {
                        let d =
                            Vec3::from_array(std::array::from_fn(|_| rng.random_range(-1.0..1.0)));
                        *x += (d * 0.004).extend(0.0);
                    }
                }
                (p, snapshots)
            })
    };
    let (p1, l1) = run(1);
    let (p2, l2) = run(2);
    assert!(l1[0].len() > 20_000);
    assert_eq!(l1.last().unwrap().rebuilds, 3);
    assert_eq!(p1, p2);
    assert_eq!(l1, l2);
}

#[test]
fn stray_particle_does_not_blow_up_the_grid() {
    let size = Vec3::splat(0.5);
    let mut p = packing(8, 500, size, 0.02, &PeriodicBox::NONE);
    p.position[17] = Vec4::new(1e12, -3e11, 5.0, 0.02);
    p.position[18] = Vec4::new(Real::INFINITY, 0.1, 0.1, 0.02);
    let cfg = config(0.01, 1, PeriodicBox::NONE);
    let grid = crate::grid::Grid::new(&p.position, 0.05, &PeriodicBox::NONE, 8 * 500 + 64);
    assert!(grid.count() <= 8 * 500 + 64);
    let mut list = NeighborList::default();
    list.update(&mut p, &cfg);
    assert_eq!(
        listed(&list, &p),
        brute_force(&p, cfg.skin, &PeriodicBox::NONE)
    );
}

#[test]
fn cells_are_numbered_along_the_axis_of_fewest_cells_first() {
    // A box like the base drum's bed: long in x, shorter in y, thin in z.
    let size = Vec3::new(0.37, 0.34, 0.06);
    let p = packing(9, 2000, size, 0.004, &PeriodicBox::NONE);
    let grid = crate::grid::Grid::new(&p.position, 0.01, &PeriodicBox::NONE, 8 * 2000 + 64);
    let [nx, ny, nz] = grid.n;
    assert!(nx > ny && ny > nz, "cells {:?}", grid.n);
    // z fastest, then y, then x; every index once; coordinates and index agree both ways.
    assert_eq!(grid.index([0, 0, 1]), 1);
    assert_eq!(grid.index([0, 1, 0]), nz);
    assert_eq!(grid.index([1, 0, 0]), nz * ny);
    let mut seen = vec![false; grid.count()];
    for x in 0..nx {
        for y in 0..ny {
            for z in 0..nz {
                let cell = grid.index([x, y, z]);
                assert!(!seen[cell], "cell {cell} twice");
                seen[cell] = true;
                assert_eq!(grid.coords(cell), [x, y, z]);
            }
        }
    }
    // A sphere's cell is the cell of its coordinates.
    for s in 0..p.len() {
        let cell = grid.cell_of(p.position[s].truncate());
        assert_eq!(grid.index(grid.coords(cell)), cell);
    }
}

#[test]
fn runs_in_a_schedule() {
    let size = Vec3::new(0.5, 0.5, 0.5);
    let periodic = periodic_box([true, true, true], size);
    let particles = packing(2, 400, size, 0.02, &periodic);
    let settings = BroadphaseSettings::default();
    let cfg = BroadphaseConfig::resolve(&settings, periodic, particles.max_radius()).unwrap();
    assert_eq!(cfg.skin, 0.4 * particles.max_radius());
    assert_eq!(cfg.sort_every, 20);

    let mut world = World::new();
    world.insert_resource(particles);
    world.insert_resource(SimClock::new(1e-5));
    let mut builder = StepSchedule::new();
    install(&mut builder, &mut world, cfg);
    assert_eq!(builder.manifest().systems.len(), 1);
    let mut schedule = builder;

    schedule.run(&mut world, false, None);
    {
        let list = world.resource::<NeighborList>();
        assert!(list.rebuilt);
        assert!(list.last_order.is_some(), "first rebuild sorts");
        let p = world.resource::<Particles>();
        assert_eq!(listed(list, p), brute_force(p, cfg.skin, &periodic));
    }
    schedule.run(&mut world, false, None);
    let list = world.resource::<NeighborList>();
    assert!(!list.rebuilt && list.last_order.is_none());
    assert_eq!(list.rebuilds, 1);
}

#[test]
fn settings_and_periodic_checks() {
    let s = BroadphaseSettings::default();
    assert_eq!(s.skin, None);
    assert_eq!(s.sort_every, 20);
    assert_eq!(s.resolved_skin(0.5), 0.2);
    assert!(s.validate().is_ok());
    let bad = BroadphaseSettings {
        skin: Some(-1.0),
        ..s
    };
    match bad.validate().unwrap_err() {
        ConfigError::OutOfRange { key, .. } => assert_eq!(key, "broadphase.skin"),
        e => panic!("{e}"),
    }
    // Cut-off = 2·0.1 + 0.04 = 0.24 m: the period must be at least 0.48 m.
    let y = |l: Real| PeriodicBox::NONE.with_axis(1, 0.0, l, "scene.size[1]");
    assert_eq!(PeriodicBox::shortest_period(0.24), 0.48);
    assert!(BroadphaseConfig::resolve(&s, y(0.48), 0.1).is_ok());
    let e = BroadphaseConfig::resolve(&s, y(0.479), 0.1).unwrap_err();
    match &e {
        ConfigError::OutOfRange {
            key,
            value,
            allowed,
            unit,
        } => {
            assert_eq!(
                (key.as_str(), *value, unit.as_str()),
                ("scene.size[1]", 0.479, "m")
            );
            assert!(
                allowed.starts_with("value ≥ 0.48 on periodic axis y")
                    && allowed.contains("0.24 m"),
                "{e}"
            );
        }
        e => panic!("{e}"),
    }
    let inverted = PeriodicBox::NONE.with_axis(0, 1.0, 0.0, "scene.size[0]");
    match BroadphaseConfig::resolve(&s, inverted, 0.1).unwrap_err() {
        ConfigError::Invalid { key, .. } => assert_eq!(key, "scene.size[0]"),
        e => panic!("{e}"),
    }
    assert_eq!(
        y(0.73).wrap(Vec3::new(5.0, -0.1, 2.0)),
        Vec3::new(5.0, 0.73 - 0.1, 2.0)
    );
    // Lower bounds round up, so the length shown is accepted; float noise does not bump them.
    let shown = scree_core::format_lower_bound;
    assert_eq!(shown(0.016_800_000_000_000_002 * (1.0 - 1e-9)), "0.0168");
    assert_eq!(shown(0.016_83), "0.0169");
    assert_eq!(shown(0.09995), "0.1");
}
