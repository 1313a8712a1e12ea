//! `scree analyse` against the run's own analysis: the in-situ sampling of a drum run and the
//! analysis of the snapshots it wrote at the same cadence share one code path, and must agree
//! exactly; the same frames as a LIGGGHTS-style dump in another frame (axis y, up z) must give
//! the same metrics.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use scree_analysis::{Axis, FrameAxes};
use scree_config::SceneConfig;
use scree_engine::{RunOptions, RunOutcome, SceneRunner};
use scree_scene_drum::DrumScene;
use scree_scene_drum::analyse::{
    AnalyseRequest, RotationSense, SnapshotFormat, analyse_snapshots, vtp_series,
};
use scree_scene_drum::run::DrumSummary;
use scree_tests::{config_file, scene};

/// The small drum with short phases (one revolution sampled), a snapshot at every sample.
fn config() -> SceneConfig {
    scene(
        &config_file("drum/small.toml"),
        &[
            "run.settle_time=0.15",
            "run.revolutions=0.5",
            "run.sample_revolutions=1.0",
            "run.snapshots_per_revolution=60",
            "output.snapshots_at_samples=true",
        ],
    )
}

fn drum(config: &SceneConfig) -> DrumScene {
    config.scene_as("drum").expect("a drum")
}

fn tmp(name: &str) -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR")).join(name)
}

/// The run, once for every test here.
fn run() -> &'static (DrumSummary, PathBuf) {
    static RUN: OnceLock<(DrumSummary, PathBuf)> = OnceLock::new();
    RUN.get_or_init(|| {
        let config = config();
        let out_dir = tmp("analyse_run");
        let _ = std::fs::remove_dir_all(&out_dir);
        let options = RunOptions {
            out_dir: out_dir.clone(),
            ..Default::default()
        };
        match drum(&config)
            .run(&config, None, &options)
            .expect("the drum runs")
        {
            RunOutcome::Finished { summary, .. } => (
                serde_json::from_value(summary).expect("a drum summary"),
                out_dir,
            ),
            RunOutcome::Stopped { phase } => panic!("stopped after {phase}"),
        }
    })
}

fn request(
    files: Vec<PathBuf>,
    format: SnapshotFormat,
    axes: FrameAxes,
    dt: Option<f64>,
    out: &str,
) -> AnalyseRequest {
    AnalyseRequest {
        files,
        format,
        axes,
        dt,
        window: run().0.flow.window_s,
        out_dir: tmp(out),
    }
}

#[test]
fn the_snapshots_give_the_runs_own_analysis_exactly() {
    let (summary, dir) = run();
    let config = config();
    let files = vtp_series(&dir.join("snapshots")).unwrap();
    let r = request(
        files,
        SnapshotFormat::Vtp,
        FrameAxes::default(),
        None,
        "analyse_vtp",
    );
    let a = analyse_snapshots(&drum(&config), &config, &r).expect("analysed");
    assert_eq!(a.rotation_sense, RotationSense::Clockwise);
    // Every flow metric, the errors, the steady-state check and the passive profile, bit for bit.
    assert_eq!(
        serde_json::to_value(&a.flow).unwrap(),
        serde_json::to_value(&summary.flow).unwrap()
    );
    for file in ["field.csv", "profile.csv"] {
        assert_eq!(
            std::fs::read(dir.join(file)).unwrap(),
            std::fs::read(r.out_dir.join(file)).unwrap(),
            "{file}"
        );
    }
}

/// The frames written as one LIGGGHTS `dump custom` file in LIGGGHTS's frame of the peer's drum
/// (axis y, gravity −z): x_L = −x, y_L = z, z_L = y.
fn write_dump(files: &[PathBuf], path: &Path) {
    let mut text = String::new();
    for file in files {
        let step = scree_analysis::vtp_step(file).unwrap();
        let p = scree_analysis::read_particles_vtp(file, FrameAxes::default(), 2500.0).unwrap();
        let _ = write!(
            text,
            "ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ATOMS\n{}\nITEM: BOX BOUNDS ff ff ff\n-0.05 0.05\n-0.01 0.01\n-0.05 0.05\nITEM: ATOMS id type x y z vx vy vz omegax omegay omegaz radius\n",
            p.len()
        );
        for i in 0..p.len() {
            let (x, v, w) = (p.position[i], p.velocity[i], p.angular_velocity[i]);
            let _ = writeln!(
                text,
                "{} 1 {:e} {:e} {:e} {:e} {:e} {:e} {:e} {:e} {:e} {:e}",
                p.id[i] + 1,
                -x.x,
                x.z,
                x.y,
                -v.x,
                v.z,
                v.y,
                -w.x,
                w.z,
                w.y,
                x.w
            );
        }
    }
    std::fs::write(path, text).unwrap();
}

#[test]
fn a_dump_in_another_frame_gives_the_same_metrics() {
    let (summary, dir) = run();
    let config = config();
    let files = vtp_series(&dir.join("snapshots")).unwrap();
    let dump = tmp("analyse_dump.liggghts");
    write_dump(&files, &dump);
    let axes = FrameAxes::new(Axis::Y, Axis::Z).unwrap();
    let dt = scree_engine::resolve_dt(&config).unwrap();
    let r = request(
        vec![dump.clone()],
        SnapshotFormat::Lammps,
        axes,
        Some(dt),
        "analyse_dump",
    );
    let a = analyse_snapshots(&drum(&config), &config, &r).expect("analysed");
    assert_eq!(a.rotation_sense, RotationSense::Clockwise);
    assert_eq!(a.flow.snapshots, summary.flow.snapshots);
    // The frame change is exact (a sign and a swap); the text keeps 17 significant digits, so
    // the metrics agree to round-off of the drum's own.
    let close = |x: f64, y: f64| (x - y).abs() <= 1e-9 * y.abs().max(1.0);
    let (f, g) = (&a.flow, &summary.flow);
    assert!(close(
        f.dynamic_angle_of_repose_deg,
        g.dynamic_angle_of_repose_deg
    ));
    assert!(close(
        f.flowing_layer_thickness_m,
        g.flowing_layer_thickness_m
    ));
    assert!(close(
        f.max_surface_velocity_m_s,
        g.max_surface_velocity_m_s
    ));
    assert!(close(
        f.steady_state.kinetic_energy_j.unwrap(),
        g.steady_state.kinetic_energy_j.unwrap()
    ));

    // Without --dt the dump's steps have no time; with the wrong axes there is no bed surface.
    let no_dt = AnalyseRequest {
        dt: None,
        ..r.clone()
    };
    let e = analyse_snapshots(&drum(&config), &config, &no_dt)
        .unwrap_err()
        .to_string();
    assert!(e.contains("--dt") && e.contains("TIMESTEP"), "{e}");
    let wrong = AnalyseRequest {
        axes: FrameAxes::new(Axis::Z, Axis::Y).unwrap(),
        ..r
    };
    let e = analyse_snapshots(&drum(&config), &config, &wrong)
        .unwrap_err()
        .to_string();
    assert!(e.contains("--axis") && e.contains("--up"), "{e}");
}
