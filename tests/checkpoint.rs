//! Checkpoints are exact: N steps, a checkpoint through its file format, a resumed simulation
//! and N more steps give the same state, bit for bit, as 2N steps straight, for the small drum
//! with friction (tangential history), rolling friction, a turning shell and end plates (and, on
//! the back plate, a second plate of its own contact material), on 1 and 2 threads,
//! also when the checkpoint is taken on the step just before a re-sort of the particle storage
//! (whose slot order fixes the summation order from then on).
//!
//! "The same state" is every part the schedule registered — particles, loads, clock, walls,
//! neighbour list with its reference positions and counters, pair and wall contact histories,
//! the drum's sampler and progress — compared as encoded bytes.

use scree_broadphase::NeighborList;
use scree_checkpoint::Checkpoint;
use scree_config::SceneConfig;
use scree_core::capture_state;
use scree_engine::Simulation;
use scree_scene_drum::DrumScene;
use scree_scene_drum::run::DrumSampler;
use scree_tests::{config_file, scene, touching_pairs};

/// The small drum, re-sorting every 2 rebuilds so that re-sorts happen within a few hundred
/// steps, with a second back plate of a more frictional wall material on the first (spheres at
/// the back touch both: two wall materials, each with its contact history).
fn config() -> SceneConfig {
    let plate = "\n[[walls]]\nname = \"grip\"\nshape = \"plane\"\npoint = [0.0, 0.0, -0.008]\n\
                 normal = [0.0, 0.0, 1.0]\ncontact = { sliding_friction = 0.8, rolling_friction = 0.01 }\n";
    scene(
        &(config_file("drum/small.toml") + plate),
        &["broadphase.sort_every=2"],
    )
}

/// The drum turning at full speed from the start, as a run's shell and plates turn, with its
/// sampler recording the flow state every 50 steps and averaging the field.
fn turning_drum(config: &SceneConfig) -> Simulation {
    let mut sim = Simulation::new(config).unwrap();
    sim.set_sample_interval(50);
    sim.world.resource_mut::<DrumSampler>().averaging = true;
    let drum: DrumScene = config.scene_as("drum").unwrap();
    let omega = drum.omega_z();
    for w in sim
        .world
        .resource_mut::<scree_walls::Walls>()
        .walls
        .iter_mut()
    {
        w.motion.angular_velocity = scree_core::Vec3::new(0.0, 0.0, omega);
    }
    sim
}

/// Through the file format and back into a new simulation.
fn resumed(sim: &mut Simulation, config: &SceneConfig) -> Simulation {
    let path = std::path::Path::new("checkpoint");
    let bytes = sim.checkpoint(config, "test".into()).unwrap().to_bytes();
    let checkpoint = Checkpoint::from_bytes(&bytes, path).unwrap();
    let stored = scree_engine::checkpoint_config(&checkpoint, &[], &[], "a test").unwrap();
    Simulation::from_checkpoint(&stored, &checkpoint).unwrap()
}

fn in_pool<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(f)
}

/// Touching particle pairs, particles touching the shell and particles touching the back
/// plates, so that the test is known to carry contact history across the checkpoint.
fn contacts(sim: &Simulation, config: &SceneConfig) -> (usize, usize, usize) {
    let p = sim.particles();
    let list = sim.world.resource::<NeighborList>();
    let pairs = touching_pairs(p, list);
    let r = config.scene_as::<DrumScene>("drum").unwrap().radius();
    let shell = p
        .position
        .iter()
        .filter(|x| x.x.hypot(x.y) + x.w > r)
        .count();
    let back = p.position.iter().filter(|x| x.z - x.w < -0.008).count();
    (pairs, shell, back)
}

/// The steps (1-based) on which the storage was re-sorted, within `steps` steps from the start.
fn resort_steps(config: &SceneConfig, steps: u64) -> Vec<u64> {
    let mut sim = turning_drum(config);
    let mut sorts = 0;
    let mut at = Vec::new();
    for k in 1..=steps {
        sim.step();
        let now = sim.world.resource::<NeighborList>().sorts;
        if now > sorts {
            at.push(k);
            sorts = now;
        }
    }
    at
}

/// The state after `first` steps, a checkpoint and `second` more steps, and after
/// `first + second` steps straight.
fn split_and_straight(
    config: &SceneConfig,
    first: u64,
    second: u64,
) -> [Vec<(String, Vec<u8>)>; 2] {
    let mut straight = turning_drum(config);
    straight.run(first + second);
    let mut before = turning_drum(config);
    before.run(first);
    let (pairs, shell, back) = contacts(&before, config);
    assert!(
        pairs > 100 && shell > 10 && back > 5,
        "few contacts at the checkpoint: {pairs} pairs, {shell} at the shell, {back} at the back"
    );
    let series = before.world.resource::<DrumSampler>().series.len();
    assert!(
        series as u64 >= first / 50,
        "the sampler did not run: {series} records"
    );
    let mut after = resumed(&mut before, config);
    assert_eq!(
        capture_state(&after.world).unwrap(),
        capture_state(&before.world).unwrap()
    );
    after.run(second);
    [
        capture_state(&after.world).unwrap(),
        capture_state(&straight.world).unwrap(),
    ]
}

#[test]
fn a_resumed_drum_is_bitwise_the_uninterrupted_one_on_1_and_2_threads() {
    let config = config();
    let mut one = None;
    for threads in [1, 2] {
        let [resumed, straight] = in_pool(threads, || split_and_straight(&config, 6000, 3000));
        let names: Vec<&str> = straight.iter().map(|(n, _)| n.as_str()).collect();
        for part in [
            "particles",
            "broadphase.neighbor_list",
            "contact.pair_history",
            "contact.wall_history",
            "walls",
            "drum.progress",
        ] {
            assert!(
                names.contains(&part),
                "{part} is not in the state: {names:?}"
            );
        }
        assert_eq!(resumed.len(), straight.len());
        for ((name, a), (other, b)) in resumed.iter().zip(&straight) {
            assert_eq!(name, other);
            assert!(
                a == b,
                "{threads} threads: `{name}` differs after the restart"
            );
        }
        match &one {
            None => one = Some(straight),
            Some(first) => assert!(*first == straight, "the thread count changed the state"),
        }
    }
}

#[test]
fn a_checkpoint_just_before_a_resort_resumes_bitwise() {
    let config = config();
    let resorts = resort_steps(&config, 8000);
    // The first re-sort is the first rebuild's; take one of a settling bed with contacts.
    let k = *resorts
        .iter()
        .find(|&&k| k > 3000)
        .expect("a re-sort after step 3000");
    for threads in [1, 2] {
        let [resumed, straight] = in_pool(threads, || split_and_straight(&config, k - 1, 500));
        assert_eq!(resumed.len(), straight.len());
        for ((name, a), (other, b)) in resumed.iter().zip(&straight) {
            assert_eq!(name, other);
            assert!(
                a == b,
                "{threads} threads, checkpoint at step {}: `{name}` differs",
                k - 1
            );
        }
    }
}

#[test]
fn a_resumed_drum_with_a_rough_shell_is_bitwise_the_uninterrupted_one() {
    // The periodic slice with its glued layer turning: the glued spheres' positions and the
    // pair histories of the free spheres resting on them carry across the checkpoint.
    let config = scene(&config_file("drum/slice_rough.toml"), &[]);
    let mut straight = turning_drum(&config);
    straight.run(6000);
    let mut before = turning_drum(&config);
    before.run(3000);
    let p = before.particles();
    assert_eq!(p.len() - p.free_count(), 236, "glued spheres");
    let mut after = resumed(&mut before, &config);
    after.run(3000);
    let (a, b) = (
        capture_state(&after.world).unwrap(),
        capture_state(&straight.world).unwrap(),
    );
    assert_eq!(a.len(), b.len());
    for ((name, x), (other, y)) in a.iter().zip(&b) {
        assert_eq!(name, other);
        assert!(x == y, "`{name}` differs after the restart");
    }
}
