//! The wall neighbour list keeps every particle–wall couple that can touch: the wall system
//! evaluates only its couples, so a touching couple left out would lose its force and its
//! tangential history. Checked at every step of a turning drum, through rebuilds and re-sorts,
//! and from a checkpoint written between two rebuilds (where the list is made from positions
//! that have already moved); and at the bound itself, with spheres driven at a plane so that
//! each moves just half the skin between two rebuilds, at every phase of that cycle.

use scree_broadphase::NeighborList;
use scree_config::SceneSetup;
use scree_contact::WallNeighbors;
use scree_core::{ParticleInit, Particles, Real, Vec3};
use scree_engine::Simulation;
use scree_scene_drum::DrumScene;
use scree_scene_drum::run::rotating_state;
use scree_tests::{BASE, BASE_RADIUS, ImpactSpec, Target, config_file, scene, zhou_contact};
use scree_walls::{Wall, WallShape};

/// The touching couples (slot, wall) of `sim` that its wall neighbour list lacks, when the
/// next step keeps the list (no rebuild due); none when a rebuild will remake it.
fn touching_couples_left_out(sim: &Simulation) -> Vec<(usize, usize)> {
    let (p, walls) = (sim.particles(), &sim.walls().walls);
    if sim.world.resource::<NeighborList>().needs_rebuild(p) {
        return Vec::new();
    }
    let near = sim.world.resource::<WallNeighbors>();
    let listed: std::collections::HashSet<(usize, usize)> = near
        .in_slots(0..p.len())
        .flat_map(|(s, w)| w.iter().map(move |&w| (s, w as usize)))
        .collect();
    (0..p.len())
        .flat_map(|s| (0..walls.len()).map(move |w| (s, w)))
        .filter(|&(s, w)| {
            walls[w]
                .contact(p.position[s].truncate(), p.position[s].w)
                .is_some()
                && !listed.contains(&(s, w))
        })
        .collect()
}

/// Runs `steps` steps, checking the list after each; returns the rebuilds they made.
fn run_checking(sim: &mut Simulation, steps: u64) -> u64 {
    let before = sim.world.resource::<NeighborList>().rebuilds;
    for step in 0..steps {
        sim.run(1);
        let missing = touching_couples_left_out(sim);
        assert!(
            missing.is_empty(),
            "step {step}: touching couples (slot, wall) not listed: {missing:?}"
        );
    }
    sim.world.resource::<NeighborList>().rebuilds - before
}

#[test]
fn the_wall_neighbour_list_holds_every_touching_couple_of_a_turning_drum() {
    let config = scene(
        &config_file("drum/small.toml"),
        &["run.settle_time=0.1", "run.spin_up_revolutions=0.05"],
    );
    let drum = config.scene_as::<DrumScene>("drum").expect("a drum");
    let mut sim = rotating_state(&drum, &config).expect("the drum turns");
    let rebuilds = run_checking(&mut sim, 600);
    assert!(rebuilds >= 3, "only {rebuilds} rebuilds in 600 steps");

    // A state between two rebuilds, resumed: the list is made where the spheres are now.
    sim.run(3);
    let checkpoint = sim
        .checkpoint(&config, "between rebuilds".into())
        .expect("a checkpoint");
    let mut resumed = Simulation::from_checkpoint(&config, &checkpoint).expect("it resumes");
    run_checking(&mut resumed, 600);

    // The list is a small part of all the couples: spheres in the bulk are far from the walls.
    let (near, all) = (
        resumed.world.resource::<WallNeighbors>().couples(),
        resumed.particles().len() * resumed.walls().walls.len(),
    );
    assert!(near > 0 && 2 * near < all, "{near} couples listed of {all}");
}

#[test]
fn spheres_driven_at_a_plane_are_listed_before_they_touch_at_every_phase_of_the_skin() {
    let r = BASE_RADIUS;
    let spec = ImpactSpec::normal(
        Target::Wall,
        BASE,
        r,
        0.5,
        zhou_contact(BASE, 0.5, 0.0, 1e-6),
    );
    let config = spec.config();
    // Skin of the config: a first build with one sphere far from the floor.
    let far = |y: Real| ParticleInit {
        position: Vec3::new(0.0, y, 0.0),
        velocity: Vec3::ZERO,
        angular_velocity: Vec3::ZERO,
        radius: r,
        density: BASE.density,
    };
    let floor = || {
        Wall::fixed(
            "floor",
            WallShape::Plane {
                point: Vec3::ZERO,
                normal: Vec3::Y,
            },
        )
    };
    let setup = |particles: Particles| SceneSetup {
        particles,
        walls: vec![floor()],
        gravity: Vec3::ZERO,
        periodic: Default::default(),
        glued: Default::default(),
    };
    let mut probe = Particles::default();
    probe.push(far(1.0));
    let mut sim = Simulation::from_setup(&config, setup(probe)).expect("the probe builds");
    sim.run(1);
    let skin = sim.world.resource::<NeighborList>().skin();
    assert!(skin > 0.0, "skin {skin} m");
    // 196 spheres 10 mm apart (no pairs), falling at 0.5 m/s without gravity, their gaps to
    // the floor spread over four skins at irrational steps: each sphere crosses into contact
    // at another phase of the rebuild cycle, since all move half a skin between rebuilds.
    let mut particles = Particles::default();
    for k in 0..196 {
        let gap = skin * (2.0 + 4.0 * (k as Real * 0.618_033_988_75).fract());
        let mut p = far(r + gap);
        p.position.x = 0.01 * (k % 14) as Real;
        p.position.z = 0.01 * (k / 14) as Real;
        p.velocity = Vec3::new(0.0, -0.5, 0.0);
        particles.push(p);
    }
    let mut sim = Simulation::from_setup(&config, setup(particles)).expect("the row builds");
    let dt = sim.clock().dt;
    // Until the last sphere has reached the floor, with a margin.
    let steps = (7.0 * skin / (0.5 * dt)) as u64;
    let rebuilds = run_checking(&mut sim, steps);
    assert!(rebuilds >= 8, "only {rebuilds} rebuilds");
}
