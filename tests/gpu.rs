//! The GPU backend against the CPU backend (f64, verified against theory elsewhere), on the
//! adapter wgpu finds: Mesa's lavapipe in CI (`SCREE_REQUIRE_GPU=1` makes a missing adapter a
//! failure there), a real GPU where there is one; skipped with a notice where there is none.
//!
//! The GPU computes in f32 with fixed-point positions, so it agrees with the CPU to f32's
//! precision, not bit for bit: an impact's peak overlap and force to 1e-5, its restitution's
//! 1 − e to 1e-4 (e to 1e-6 when elastic), its contact time to one step. Two GPU runs agree bit
//! for bit.

use std::collections::BTreeMap;

use scree_broadphase::NeighborList;
use scree_config::{Backend, SceneConfig};
use scree_core::{Particles, Real, Vec3};
use scree_engine::{RunOptions, RunOutcome, SceneRunner, Simulation};
use scree_scene_drum::DrumScene;
use scree_scene_drum::run::{DrumSummary, rotating_state};
use scree_sweep::Field;
use scree_tests::{config_file, impact_of, rel, scene};

/// True when a GPU adapter is there; without one, panics if the environment requires it,
/// else prints a notice (the caller then skips).
fn adapter_present(test: &str) -> bool {
    match scree_gpu::device::find_adapter() {
        Ok(_) => true,
        Err(e) if scree_gpu::gpu_required() => {
            panic!(
                "{test}: {} is set but there is no adapter: {e}",
                scree_gpu::REQUIRE_GPU_VAR
            )
        }
        Err(e) => {
            eprintln!("{test}: skipped, no GPU adapter ({e})");
            false
        }
    }
}

fn on(mut config: SceneConfig, backend: Backend) -> SceneConfig {
    config.flags.backend = backend;
    config
}

#[test]
fn impacts_on_the_gpu_agree_with_the_cpu_to_f32_precision() {
    if !adapter_present("impacts") {
        return;
    }
    for file in [
        "impact/base_pair.toml",
        "impact/base_wall.toml",
        "impact/linear_wall.toml",
        "impact/chung_ooi_test1_glass.toml",
        "impact/chung_ooi_test2_rigid_wall.toml",
        "impact/chung_ooi_test4_oblique.toml",
        "impact/chung_ooi_test7_spin.toml",
    ] {
        let config = || scene(&config_file(file), &[]);
        let dt = scree_engine::resolve_dt(&config()).expect("time step");
        let cpu = impact_of(&on(config(), Backend::Cpu));
        let gpu = impact_of(&on(config(), Backend::Gpu));
        let close = |what: &str, a: Real, b: Real, tol: Real| {
            assert!(
                rel(a, b) <= tol,
                "{file}: {what}: GPU {b}, CPU {a} (tolerance {tol})"
            );
        };
        close("max overlap", cpu.max_overlap_m, gpu.max_overlap_m, 1e-5);
        close(
            "max force",
            cpu.max_normal_force_n,
            gpu.max_normal_force_n,
            1e-5,
        );
        assert!(
            (cpu.contact_duration_s - gpu.contact_duration_s).abs() <= 1.01 * dt,
            "{file}: contact time: GPU {}, CPU {} (one step {dt})",
            gpu.contact_duration_s,
            cpu.contact_duration_s
        );
        // 1 − e to 1e-4 of itself, or e to 1e-6 where the law is elastic (e = 1).
        let loss = 1.0 - cpu.restitution_normal;
        assert!(
            (cpu.restitution_normal - gpu.restitution_normal).abs() <= (1e-4 * loss).max(1e-6),
            "{file}: restitution: GPU {}, CPU {}",
            gpu.restitution_normal,
            cpu.restitution_normal
        );
        if let (Some(a), Some(b)) = (cpu.restitution_tangential, gpu.restitution_tangential) {
            close("tangential restitution", a, b, 1e-4);
        }
        let spin_scale = cpu.rebound_angular_velocity_rad_s.abs().max(1e-9);
        assert!(
            (cpu.rebound_angular_velocity_rad_s - gpu.rebound_angular_velocity_rad_s).abs()
                <= 1e-4 * spin_scale,
            "{file}: rebound spin: GPU {}, CPU {}",
            gpu.rebound_angular_velocity_rad_s,
            cpu.rebound_angular_velocity_rad_s
        );
    }
}

#[test]
fn a_law_without_wgsl_is_refused_on_the_gpu_by_name() {
    let config = on(
        scene(&config_file("impact/hertz_mindlin_pair.toml"), &[]),
        Backend::Gpu,
    );
    let Err(e) = Simulation::new(&config) else {
        panic!("the Hertz-Mindlin law has no WGSL, yet it was accepted on the GPU");
    };
    let message = e.to_string();
    assert!(
        message.contains("--backend") && message.contains("HertzMindlinKernel"),
        "{message}"
    );
}

/// A box of 800 spheres settling for `steps` steps, on `backend`.
fn settled_box(backend: Backend, steps: u64) -> Particles {
    let text = r#"
seed = 3
[scene]
type = "box"
size = [0.024, 0.060, 0.024]
particles = 800
[particles]
diameter = 0.003
density = 2500.0
[contact]
model = "zhou_hertz_mindlin"
young_modulus = 1.0e7
poisson_ratio = 0.5
sliding_friction = 0.5
rolling_friction = 0.002
normal_damping = 1.0e-6
[time]
dt = 1.0e-5
"#;
    let mut sim = Simulation::new(&on(scene(text, &[]), backend)).expect("the box builds");
    sim.run(steps);
    sim.sync().expect("a healthy run");
    sim.particles().clone()
}

/// Height of the centre of mass above the floor and the kinetic energy per particle (J).
fn bed(p: &Particles) -> (Real, Real) {
    let n = p.len() as Real;
    let height = p.position.iter().map(|x| x.y).sum::<Real>() / n;
    let energy = (0..p.len())
        .map(|s| 0.5 * p.mass(s) * p.velocity[s].truncate().length_squared())
        .sum::<Real>()
        / n;
    (height, energy)
}

#[test]
fn a_settling_box_is_bitwise_reproducible_on_the_gpu_and_settles_as_on_the_cpu() {
    if !adapter_present("settling box") {
        return;
    }
    // 0.04 s: the spheres have fallen onto the floor and onto each other.
    let steps = 4000;
    let first = settled_box(Backend::Gpu, steps);
    let second = settled_box(Backend::Gpu, steps);
    assert_eq!(first, second, "two GPU runs of one config differ");
    let cpu = settled_box(Backend::Cpu, steps);
    let ((h_gpu, e_gpu), (h_cpu, e_cpu)) = (bed(&first), bed(&cpu));
    // The bed's height is set by its packing: the same to a fraction of a diameter.
    assert!(
        (h_gpu - h_cpu).abs() < 0.05 * 0.003,
        "centre of mass: GPU {h_gpu} m, CPU {h_cpu} m"
    );
    // The bed is still settling: its kinetic energy, an aggregate of a chaotic flow, agrees to
    // the spread that f32 round-off grows into (8 % seen).
    assert!(
        rel(e_gpu, e_cpu) < 0.15,
        "kinetic energy per sphere: GPU {e_gpu} J, CPU {e_cpu} J"
    );
}

/// The small drum of `configs/drum/small.toml`, shortened to half a revolution of approach and
/// one of sampling, run from `checkpoint` on `backend` into `dir`: its summary and field.
fn drum_from(
    checkpoint: &scree_checkpoint::Checkpoint,
    backend: Backend,
    dir: &str,
) -> (DrumSummary, Field) {
    let config = on(small_drum_config(), backend);
    let out_dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join(dir);
    let _ = std::fs::remove_dir_all(&out_dir);
    let options = RunOptions {
        out_dir: out_dir.clone(),
        ..Default::default()
    };
    let drum = config.scene_as::<DrumScene>("drum").expect("a drum");
    match drum
        .run(&config, Some(checkpoint), &options)
        .expect("the drum runs")
    {
        RunOutcome::Finished { summary, .. } => (
            serde_json::from_value(summary).expect("a drum summary"),
            Field::read(&out_dir.join("field.csv")).expect("the field"),
        ),
        RunOutcome::Stopped { phase } => panic!("stopped after {phase}"),
    }
}

fn small_drum_config() -> SceneConfig {
    scene(
        &config_file("drum/small.toml"),
        &["run.revolutions=0.5", "run.sample_revolutions=1.0"],
    )
}

#[test]
fn a_small_drum_resumed_on_the_gpu_flows_as_on_the_cpu_and_back() {
    if !adapter_present("small drum") {
        return;
    }
    // Settled and spun up on the CPU, then the same state on each backend.
    let config = small_drum_config();
    let drum = config.scene_as::<DrumScene>("drum").expect("a drum");
    let mut sim = rotating_state(&drum, &config).expect("the drum turns");
    let checkpoint = sim
        .checkpoint(&config, "spun up".into())
        .expect("a checkpoint");
    // The chaotic flow's own spread: the CPU from the same state with its velocities rounded
    // to f32, the GPU's first perturbation.
    for v in sim.particles_mut().velocity.iter_mut() {
        *v = v.as_vec4().as_dvec4();
    }
    let rounded = sim
        .checkpoint(&config, "spun up, f32 velocities".into())
        .expect("a checkpoint");
    let (cpu, cpu_field) = drum_from(&checkpoint, Backend::Cpu, "drum-cpu");
    let (_, rounded_field) = drum_from(&rounded, Backend::Cpu, "drum-cpu-rounded");
    let spread = rounded_field
        .relative_l2(&cpu_field)
        .expect("the fields share cells");
    let (gpu, gpu_field) = drum_from(&checkpoint, Backend::Gpu, "drum-gpu");
    // After half a revolution the two runs are independent realisations of the flow: over 12
    // seeds of this config (`scree --threads 1 run configs/drum/small.toml --set seed=N --set
    // run.revolutions=0.5 --set run.sample_revolutions=1.0`) the angle's sd was 0.66°, so two
    // runs differ by 0.93° at one sigma; the test allows three.
    assert!(
        (gpu.flow.dynamic_angle_of_repose_deg - cpu.flow.dynamic_angle_of_repose_deg).abs() < 2.8,
        "angle of repose: GPU {}°, CPU {}°",
        gpu.flow.dynamic_angle_of_repose_deg,
        cpu.flow.dynamic_angle_of_repose_deg
    );
    assert!(
        (gpu.flow.flowing_layer_thickness_over_d - cpu.flow.flowing_layer_thickness_over_d).abs()
            < 1.0,
        "flowing layer: GPU {} d, CPU {} d",
        gpu.flow.flowing_layer_thickness_over_d,
        cpu.flow.flowing_layer_thickness_over_d
    );
    let l2 = gpu_field
        .relative_l2(&cpu_field)
        .expect("the fields share cells");
    // Within 5 %, or within twice what rounding the velocities alone does to the CPU's field
    // (one revolution of sampling of 546 spheres is noisy).
    assert!(
        l2 < (2.0 * spread).max(0.05),
        "velocity field: relative L2 difference {l2}, the CPU's own spread {spread}"
    );
    eprintln!(
        "velocity field: GPU against CPU {l2:.4}, CPU against CPU with f32 velocities {spread:.4}"
    );

    // A GPU run's checkpoint resumes on the CPU: one step on each gives the same particles to
    // f32's precision.
    let mut on_gpu =
        Simulation::from_checkpoint(&on(small_drum_config(), Backend::Gpu), &checkpoint)
            .expect("the checkpoint resumes on the GPU");
    on_gpu.run(200);
    on_gpu.sync().expect("a healthy run");
    // The turning wall, rolling friction and the tangential history slots give the same bits
    // on every run, as the settling box does without them.
    let mut twice =
        Simulation::from_checkpoint(&on(small_drum_config(), Backend::Gpu), &checkpoint)
            .expect("the checkpoint resumes on the GPU again");
    twice.run(200);
    twice.sync().expect("a healthy run");
    assert_eq!(
        on_gpu.particles(),
        twice.particles(),
        "two GPU runs of the drum from one checkpoint differ"
    );
    let handed_over = on_gpu
        .checkpoint(&small_drum_config(), "from the GPU".into())
        .expect("a GPU run writes a checkpoint");
    let mut back = Simulation::from_checkpoint(&small_drum_config(), &handed_over)
        .expect("the GPU's checkpoint resumes on the CPU");
    let mut again =
        Simulation::from_checkpoint(&on(small_drum_config(), Backend::Gpu), &handed_over)
            .expect("and on the GPU");
    back.run(1);
    again.run(1);
    again.sync().expect("a healthy run");
    let (a, b) = (back.particles(), again.particles());
    let by_id = |p: &Particles| {
        let mut v: Vec<_> = (0..p.len()).map(|s| (p.id[s], p.position[s])).collect();
        v.sort_by_key(|e| e.0);
        v
    };
    let worst = by_id(a)
        .iter()
        .zip(by_id(b))
        .map(|(x, y)| (x.1.truncate() - y.1.truncate()).length())
        .fold(0.0, Real::max);
    // One step moves a sphere by at most ωR·dt ≈ 3e-6 m; f32 velocities and the fixed-point
    // frame (1e-10 m) keep the two within a few 1e-10 m.
    assert!(
        worst < 1e-8,
        "positions differ by up to {worst} m after one step"
    );
    // The histories went across: the CPU's first step finds the tangential displacements, and
    // each pair's agrees with the GPU's (written back in the CPU's layout by a checkpoint) to
    // f32's precision, in sign too, whichever of its spheres has the smaller slot.
    again
        .checkpoint(&small_drum_config(), "one step on".into())
        .expect("a GPU run writes a checkpoint");
    let (cpu, gpu) = (history_by_ids(&back), history_by_ids(&again));
    assert!(
        cpu.values().any(|h| *h != Vec3::ZERO),
        "no tangential history came back from the GPU"
    );
    let (list, p) = (back.world.resource::<NeighborList>(), back.particles());
    let history = back
        .world
        .resource::<scree_contact::PairHistory<scree_law_zhou_hertz_mindlin::ZhouKernel>>();
    let turned = (0..list.len())
        .filter(|&k| {
            p.id[list.i[k] as usize] > p.id[list.j[k] as usize]
                && history.history[k].0 != Vec3::ZERO
        })
        .count();
    assert!(
        turned > 0,
        "some touching pair's smaller slot holds the larger id"
    );
    for (pair, h) in &cpu {
        let g = gpu.get(pair).copied().unwrap_or(Vec3::ZERO);
        assert!(
            (*h - g).length() <= 1e-3 * h.length() + 1e-12,
            "pair {pair:?}: tangential displacement {h} m on the CPU, {g} m on the GPU"
        );
    }
}

/// The tangential displacement of every pair of `sim`'s neighbour list, m, keyed by (smaller id,
/// larger id) and seen from the smaller id's sphere.
fn history_by_ids(sim: &Simulation) -> BTreeMap<(u32, u32), Vec3> {
    let list = sim.world.resource::<NeighborList>();
    let history = sim
        .world
        .resource::<scree_contact::PairHistory<scree_law_zhou_hertz_mindlin::ZhouKernel>>();
    let p = sim.particles();
    (0..list.len())
        .map(|k| {
            let (ids, sign) =
                scree_testkit::pairs::by_ids(&p.id, list.i[k] as usize, list.j[k] as usize);
            (ids, sign * history.history[k].0)
        })
        .collect()
}

/// What a scene builds on the GPU: its systems per set and the optional parts of its kernel.
fn gpu_plan(file: &str, overrides: &[&str]) -> String {
    let sim = Simulation::new(&on(scene(&config_file(file), overrides), Backend::Gpu))
        .expect("the scene builds on the GPU");
    let parts = sim.world.resource::<scree_gpu::GpuState>().parts();
    format!("{}kernel parts: {:?}\n", sim.manifest(), parts.defines())
}

#[test]
fn gpu_schedules_have_only_the_parts_their_scenes_need() {
    if !adapter_present("GPU schedules") {
        return;
    }
    // The drum: friction, rolling friction, walls.
    insta::assert_snapshot!("gpu_quick_drum", gpu_plan("quick.toml", &[]));
    // A frictionless pair without rolling friction: no history, no torques, no walls.
    insta::assert_snapshot!(
        "gpu_frictionless_pair",
        gpu_plan(
            "impact/base_pair.toml",
            &["contact.sliding_friction=0", "contact.rolling_friction=0"],
        )
    );
}

/// Inside a pool of two threads (no more than the machine's cores), a CPU run keeps the other
/// thread polling between its loops; a GPU run does not, since its steps leave the pool idle
/// and a polling thread would take a core from the driver (lavapipe's threads among them).
#[test]
fn only_cpu_runs_keep_the_pool_polling() {
    if !adapter_present("polling") {
        return;
    }
    let cores = std::thread::available_parallelism().map_or(1, |c| c.get());
    let config = || scene(&config_file("impact/base_pair.toml"), &[]);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    let polls = |backend| {
        let sim = Simulation::new(&on(config(), backend)).expect("the scene builds");
        pool.install(|| sim.keep_awake().polls())
    };
    assert!(!polls(Backend::Gpu), "a GPU run keeps the pool polling");
    assert_eq!(
        polls(Backend::Cpu),
        cores >= 2,
        "a CPU run on {cores} cores, two threads"
    );
}
