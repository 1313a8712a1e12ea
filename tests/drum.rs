//! The rotating drum (Qi et al. 2015): particle counts from the fill level, overlap-free filling,
//! and a seeded small drum in the rolling regime checked against what steady rolling flow must
//! satisfy — a stationary surface, no cataracting, particles inside the drum, the downslope flux
//! of the flowing layer balanced by the rigid rotation of the bed, and the passive bed turning
//! with the drum — plus the paper's 7 mm drum on a periodic axis of two broadphase cells, and the
//! clear error of each bad drum config.

use std::collections::BTreeMap;
use std::sync::OnceLock;

use scree_broadphase::{BroadphaseConfig, NeighborList, PeriodicBox};
use scree_core::{ConfigError, Particles, Real, Vec3};
use scree_engine::Simulation;
use scree_engine::{RunOptions, RunOutcome, SceneRunner};
use scree_scene_drum::DrumScene;
use scree_scene_drum::run::{DrumSummary, STEADY_ANGLE_TOLERANCE_DEG, STEADY_KE_TOLERANCE};
use scree_testkit::pairs::brute_force_pairs;
use scree_tests::{config_file, rel, scene, touching_pairs};

fn drum(config: &scree_config::SceneConfig) -> DrumScene {
    config.scene_as("drum").expect("a drum")
}

#[test]
fn fill_level_gives_the_papers_particle_counts() {
    // 150 x 24 mm drum, 35 % fill, packing fraction 0.65: Qi et al. report 6832 (3 mm),
    // 184,608 (1 mm) and 543 (7 mm) spheres.
    let text = config_file("paper/base.toml").replace("particles = 6832", "fill_level = 0.35");
    for (d, paper, tolerance) in [
        (0.003, 6832.0, 0.01),
        (0.001, 184_608.0, 0.01),
        (0.007, 543.0, 0.012),
    ] {
        let config = scene(&text, &[&format!("particles.diameter={d}")]);
        let n = drum(&config).particle_count(&config) as Real;
        // 7 mm: the paper's 543 implies a packing fraction of 0.657; 0.65 gives 537 (-1.1 %),
        // the one count the stated packing fraction cannot bring within 1 %.
        assert!(rel(n, paper) < tolerance, "d = {d}: {n} vs {paper}");
    }
}

#[test]
fn the_largest_paper_drum_fills_without_overlaps() {
    let config = scene(&config_file("paper/d1mm.toml"), &[]);
    let setup = config.scene.setup(&config).expect("fills");
    let mut particles = setup.particles;
    assert_eq!(particles.len(), 184_608);
    let r = 0.075;
    assert!(
        particles
            .position
            .iter()
            .all(|x| x.x.hypot(x.y) + x.w <= r && x.z.abs() + x.w <= 0.012)
    );
    // Every candidate pair at zero skin is an overlap.
    let bp = BroadphaseConfig {
        skin: 1e-9,
        adaptive_skin: false,
        sort_every: 0,
        periodic: PeriodicBox::NONE,
    };
    let mut list = NeighborList::default();
    list.rebuild(&mut particles, &bp);
    assert_eq!(touching_pairs(&particles, &list), 0);
}

/// The seeded small drum of `configs/drum/small.toml`, run once for all the tests below.
fn small_drum() -> &'static DrumSummary {
    static RUN: OnceLock<DrumSummary> = OnceLock::new();
    RUN.get_or_init(|| {
        let config = scene(&config_file("drum/small.toml"), &[]);
        let out_dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("small_drum");
        let options = RunOptions {
            out_dir,
            ..Default::default()
        };
        match drum(&config)
            .run(&config, None, &options)
            .expect("the small drum runs")
        {
            RunOutcome::Finished { summary, .. } => {
                serde_json::from_value(summary).expect("a drum summary")
            }
            RunOutcome::Stopped { phase } => panic!("stopped after {phase}"),
        }
    })
}

/// The flow is steady as far as a drum of a few hundred spheres can tell: the changes of the mean
/// kinetic energy and of the mean surface angle from one revolution to the next within three
/// times their seed-to-seed rms. Measured over 24 runs of this config (seeds 1–12, with two
/// particle orderings; `scree --threads 1 run configs/drum/small.toml --set seed=N`): the
/// angle changed by 0.83° rms (at most 1.65°), the kinetic energy by 1.8 % rms (at most 5.1 %),
/// so the summary's criteria (0.5°, 2 %), meant for the paper's drums of thousands of spheres,
/// are below one sigma here, and the test allows 2.5° and 5.5 %. `steady` must say what the
/// criteria say.
fn assert_steady_within_noise(s: &DrumSummary) {
    let st = &s.flow.steady_state;
    let (ke, angle) = (
        st.kinetic_energy_rel_change.expect("two revolutions"),
        st.angle_change_deg.expect("two revolutions"),
    );
    assert!(ke < 0.055 && angle < 2.5, "{st:?}");
    assert_eq!(
        st.steady,
        ke < STEADY_KE_TOLERANCE && angle < STEADY_ANGLE_TOLERANCE_DEG,
        "{st:?}"
    );
}

#[test]
fn small_drum_reaches_a_steady_rolling_flow() {
    let s = small_drum();
    assert_steady_within_noise(s);
    // Block averaging over the window's four sub-windows: every block analysed, errors well
    // below the metrics' seed-to-seed spread on this drum (0.4°, 0.04 d, 1.5 % of ωR).
    let e = s.flow.standard_errors;
    assert_eq!((e.blocks, e.analysed), (4, 4), "{e:?}");
    let (angle, thickness, speed) = (
        e.angle_deg.unwrap(),
        e.thickness_d.unwrap(),
        e.surface_velocity_wr.unwrap(),
    );
    assert!(angle > 0.0 && angle < 1.0, "{e:?}");
    assert!(thickness > 0.0 && thickness < 0.5, "{e:?}");
    assert!(speed > 0.0 && speed < 0.1, "{e:?}");
    // The passive bed on the centre line turns with the drum: u/(ωr) near 1.
    let passive = &s.flow.centre_line_passive;
    assert!(passive.len() >= 3, "{passive:?}");
    for p in passive
        .iter()
        .filter(|p| p.depth_m > 2.0 * s.flow.flowing_layer_thickness_m)
    {
        assert!((p.u_over_omega_r - 1.0).abs() < 0.15, "{p:?}");
    }
    // Rolling regime: a surface inclined well below 90°, a flowing layer of a few diameters,
    // surface velocity of the order of the wall speed.
    assert!(
        (25.0..60.0).contains(&s.flow.dynamic_angle_of_repose_deg),
        "{}",
        s.flow.dynamic_angle_of_repose_deg
    );
    assert!((1.0..10.0).contains(&s.flow.flowing_layer_thickness_over_d));
    assert!((0.5..5.0).contains(&s.flow.surface_velocity_over_wall_speed));
    // Mass balance across the centre line: the layer carries down what the bed carries up.
    assert!(
        s.flow.flux_balance_rel < 0.10,
        "flux balance {}",
        s.flow.flux_balance_rel
    );
    // The settled bed packs looser than the nominal 0.65 and stands higher than 35 %.
    assert!(
        (0.45..0.65).contains(&s.settled_solid_fraction),
        "{}",
        s.settled_solid_fraction
    );
    assert!(s.settled_fill_level > 0.35);
}

#[test]
fn small_drum_has_no_cataracting_and_keeps_every_particle_inside() {
    let s = small_drum();
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("small_drum");
    let field = std::fs::read_to_string(dir.join("field.csv")).expect("field.csv");
    let header: Vec<&str> = field.lines().next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (x, y, phi) = (col("x"), col("y"), col("solid_fraction"));
    let cells: Vec<(Real, Real, Real)> = field
        .lines()
        .skip(1)
        .map(|l| {
            let v: Vec<Real> = l.split(',').map(|t| t.parse().unwrap()).collect();
            (v[x], v[y], v[phi])
        })
        .collect();
    // No particles in flight: every cell more than 4 d above the fitted free surface, and beyond
    // the coarse-graining kernel's reach of 1.5 d (and clear of the shell, where the surface
    // bends up the rising wall), is empty.
    let (d, r) = (0.004, 0.040);
    let flying: Real = cells
        .iter()
        .filter(|c| {
            c.1 > s.flow.surface_intercept_m + s.flow.surface_slope * c.0 + 5.5 * d
                && c.0.hypot(c.1) < r - 2.0 * d
        })
        .map(|c| c.2)
        .fold(0.0, Real::max);
    assert!(
        flying < 0.02,
        "solid fraction {flying} more than 4 d above the free surface"
    );
    // Inside the drum: no cell holding particles lies beyond the shell, farther than the
    // coarse-graining kernel reaches (3 widths of d/2 along x and along y, so 1.5·√2 d along a
    // diagonal, past a centre at most R − d/2 from the axis) plus half a cell diagonal.
    let reach = r - 0.5 * d + 2.0 * std::f64::consts::SQRT_2 * d;
    assert!(cells.iter().all(|c| c.0.hypot(c.1) <= reach || c.2 == 0.0));
}

#[test]
fn small_drum_passive_bed_turns_with_the_drum() {
    // The bed well below the flowing layer turns rigidly with the drum, apart from the slip of
    // the spheres rolling along the smooth shell: measured 0.119 here (count-weighted mean of
    // |u − ω×r|/(ωr)), 0.057 in configs/quick.toml with more layers between layer and shell.
    let e = small_drum()
        .flow
        .passive_solid_body_error
        .expect("passive cells");
    assert!(e < 0.15, "passive bed error {e}");
}

#[derive(serde::Serialize)]
struct RoundedMetrics {
    particles: usize,
    angle_of_repose_deg: String,
    flowing_layer_thickness_over_d: String,
    surface_velocity_over_wall_speed: String,
}

/// The band of width `width` that holds `value`, as "lo–hi".
fn band(value: f64, width: f64) -> String {
    let lo = (value / width).floor() * width;
    format!("{lo}–{}", lo + width)
}

/// The metrics in bands wide enough that round-off cannot move them: over 24 seeded runs
/// (see [`assert_steady_within_noise`]) the angle was 46.7° ± 0.5° (sd), the layer 3.88 ± 0.02 d,
/// the surface velocity 2.40 ± 0.03 ωR, each three or more sigma from its band's edges. The
/// snapshot catches a change of regime or of the scene, not the flow's chaos; the values
/// themselves are checked against the physics by the tests above.
#[test]
fn small_drum_metrics_snapshot() {
    let s = small_drum();
    insta::assert_yaml_snapshot!(RoundedMetrics {
        particles: s.flow.particles,
        angle_of_repose_deg: band(s.flow.dynamic_angle_of_repose_deg, 10.0),
        flowing_layer_thickness_over_d: band(s.flow.flowing_layer_thickness_over_d, 1.0),
        surface_velocity_over_wall_speed: band(s.flow.surface_velocity_over_wall_speed, 1.0),
    });
}

/// The error of the small drum with `overrides`.
fn error(overrides: &[&str]) -> String {
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let text = config_file("drum/small.toml");
    let result = scree_config::SceneConfig::from_toml(&text, &overrides)
        .and_then(|(c, _)| scree_engine::resolve_dt(&c).map(|_| ()));
    match result {
        Ok(()) => panic!("accepted {overrides:?}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn bad_drum_configs_name_key_value_range_and_unit() {
    let cases: [(&[&str], &[&str]); 16] = [
        (
            &["scene.fill_level=1e-6"],
            &["scene.fill_level", "no particle"],
        ),
        (
            &["sampling.end_margin=0.008"],
            &["sampling.end_margin", "8e-3", "value < 8e-3", "(m)"],
        ),
        (
            &["particles.diameter=1e-5"],
            &["particles.diameter", "fill sites"],
        ),
        (
            &["scene.diameter=-0.1"],
            &["scene.diameter", "-0.1", "value > 0", "(m)"],
        ),
        (
            &["scene.length=0"],
            &["scene.length", "= 0", "value > 0", "(m)"],
        ),
        (
            &["particles.diameter=-0.004"],
            &["particles.diameter", "-4e-3", "value > 0", "(m)"],
        ),
        (
            &["scene.fill_level=1.2"],
            &[
                "scene.fill_level",
                "1.2",
                "0 < value < 1",
                "fraction of the drum volume",
            ],
        ),
        (
            &["scene.fill_level=0"],
            &["scene.fill_level", "= 0", "0 < value < 1"],
        ),
        (
            &["particles.diameter=0.01"],
            &[
                "particles.diameter",
                "0.01",
                "8e-3",
                "a tenth of the drum diameter",
            ],
        ),
        (
            &["scene.rpm=30"],
            &["scene.rpm", "scene.froude", "both given"],
        ),
        (
            &["time.dt=1e-3"],
            &[
                "time.dt",
                "1e-3",
                "value ≤",
                "(s",
                "steps per particle-particle collision",
            ],
        ),
        (
            &["scene.shell={ kind = \"rough\" }"],
            &[
                "scene.shell.sphere_diameter",
                "diameter of its glued spheres",
            ],
        ),
        (
            &["scene.shell={ kind = \"rough\", sphere_diameter = 0.004, coverage = 1.5 }"],
            &[
                "scene.shell.coverage",
                "1.5",
                "0 < value ≤ 1",
                "hexagonal cover",
            ],
        ),
        (
            &["scene.shell={ kind = \"smooth\", coverage = 0.5 }"],
            &["scene.shell.coverage", "only a rough shell"],
        ),
        (
            &["scene.shell={ contact = { sliding_friction = -0.5 } }"],
            &["scene.shell.contact.sliding_friction", "-0.5", "value ≥ 0"],
        ),
        (
            &[
                "scene.axial=\"periodic\"",
                "scene.plates={ contact = { sliding_friction = 0.9 } }",
            ],
            &["scene.plates", "no end plates"],
        ),
    ];
    for (overrides, needles) in cases {
        let e = error(overrides);
        for n in needles {
            assert!(e.contains(n), "{overrides:?}: `{e}` lacks `{n}`");
        }
    }
    let by_rpm = config_file("drum/small.toml").replace("froude = 0.0894", "rpm = 200.0");
    let e = scree_config::SceneConfig::from_toml(&by_rpm, &[])
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("scene.rpm") && e.contains("200") && e.contains("centrifuges"),
        "{e}"
    );
    let mut neither = config_file("drum/small.toml").replace("froude = 0.0894\n", "");
    let e = scree_config::SceneConfig::from_toml(&neither, &[])
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("scene.rpm") && e.contains("neither given"),
        "{e}"
    );
    neither = config_file("drum/small.toml").replace("fill_level = 0.35\n", "");
    let e = scree_config::SceneConfig::from_toml(&neither, &[])
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("scene.fill_level") && e.contains("scene.particles"),
        "{e}"
    );
    let e = scree_config::SceneConfig::from_toml(
        &config_file("drum/small.toml"),
        &["scene.fill_level=2".into()],
    )
    .unwrap_err();
    assert!(matches!(e.inner(), ConfigError::OutOfRange { .. }), "{e:?}");
}

/// The pairs of `list` as (smaller id, larger id) → image shift in that orientation (m),
/// checked to be oriented from the smaller slot and listed once each.
fn pairs_by_id(list: &NeighborList, p: &Particles) -> BTreeMap<(u32, u32), Vec3> {
    let pairs: BTreeMap<_, _> = (0..list.len())
        .map(|k| {
            let (i, j) = (list.i[k] as usize, list.j[k] as usize);
            assert!(i < j, "pair {k} not oriented from the smaller slot");
            let (ids, sign) = scree_testkit::pairs::by_ids(&p.id, i, j);
            (ids, sign * list.shift_of(k))
        })
        .collect();
    assert_eq!(pairs.len(), list.len(), "a pair listed twice");
    pairs
}

#[test]
fn the_7mm_drum_settles_on_a_periodic_axis_of_two_cells() {
    // Qi et al.'s 7 mm case: 543 spheres in a 150 x 24 mm drum. The cut-off 2 x 3.5 mm + skin
    // 1.4 mm = 8.4 mm puts 2 broadphase cells along the 24 mm period, where cell +1 and cell -1
    // are the same cell. A dt of 4e-5 s (about 20 steps per collision instead of the paper's
    // 2000) keeps the 0.5 s of settling from the fill cheap.
    let config = scene(
        &config_file("paper/d7mm.toml"),
        &["scene.axial=\"periodic\"", "time.dt=4e-5"],
    );
    let mut sim = Simulation::new(&config).expect("a periodic 7 mm drum");
    let bp = *sim.world.resource::<BroadphaseConfig>();
    let (r_max, d) = (sim.particles().max_radius(), 0.007);
    assert_eq!((0.024 / bp.cell_size(r_max)).floor(), 2.0);
    assert_eq!(bp.periodic.period(2), Some(0.024));
    let period = [None, None, Some(0.024)];
    let dt = scree_engine::resolve_dt(&config).expect("dt given");
    sim.run((config.run.settle_time / dt).round() as u64);
    let p = sim.particles().clone();
    assert_eq!(p.len(), 543);

    // The list in use holds every touching pair, once, with its minimum-image shift.
    let listed = pairs_by_id(sim.world.resource::<NeighborList>(), &p);
    let touching = brute_force_pairs(&p, 0.0, period);
    for (ids, shift) in &touching {
        assert_eq!(listed.get(ids), Some(shift), "touching pair {ids:?}");
    }
    // A fresh rebuild of the settled bed equals the brute-force minimum-image list.
    let mut q = p.clone();
    let mut list = NeighborList::default();
    list.rebuild(&mut q, &bp);
    let brute = brute_force_pairs(&q, bp.skin, period);
    assert_eq!(pairs_by_id(&list, &q), brute);
    let across = brute.values().filter(|s| s.z != 0.0).count();
    assert!(across > 100, "{across} of {} pairs across z", brute.len());

    // The boundary carries the bed like any plane across the drum: no overlap beyond 1 % of d
    // anywhere, and as many contacts cross it as cross a plane z = const on average, which is
    // the sum of |Δz| / L over the contacts (Δz by minimum image).
    let x = |id: u32| p.position[p.slot_of_id()[id as usize] as usize];
    let (mut max_across, mut max_inside, mut n_across, mut mean_crossing) = (0.0, 0.0, 0, 0.0);
    for (&(a, b), shift) in &touching {
        let (xa, xb) = (x(a), x(b));
        let sep = xa.truncate() - (xb.truncate() + *shift);
        let o = (xa.w + xb.w - sep.length()) / d;
        mean_crossing += sep.z.abs() / 0.024;
        if shift.z != 0.0 {
            max_across = o.max(max_across);
            n_across += 1;
        } else {
            max_inside = o.max(max_inside);
        }
    }
    assert!(
        max_across < 0.01 && max_inside < 0.01,
        "largest overlap / d: {max_across} across, {max_inside} inside"
    );
    let crossing = n_across as Real / mean_crossing;
    assert!(
        (0.7..1.4).contains(&crossing),
        "{n_across} contacts across the boundary, {mean_crossing} across a mean plane"
    );
    // Every sphere inside the shell.
    let r = 0.075;
    assert!(
        p.position
            .iter()
            .all(|x| x.x.hypot(x.y) + x.w < r + 0.01 * d)
    );
}

#[test]
fn a_periodic_drum_shorter_than_twice_the_cutoff_is_refused() {
    // 4 mm spheres, default skin 0.8 mm: cut-off 4.8 mm, shortest period 9.6 mm (one cell).
    let build = |length: &str| {
        let config = scene(
            &config_file("drum/small.toml"),
            &[
                "scene.axial=\"periodic\"",
                &format!("scene.length={length}"),
            ],
        );
        Simulation::new(&config).map(|mut sim| sim.run(10))
    };
    assert!(build("0.0096").is_ok(), "the shortest period runs");
    let e = build("0.0095").expect_err("below twice the cut-off");
    assert!(
        matches!(&e, ConfigError::OutOfRange { key, .. } if key == "scene.length"),
        "{e:?}"
    );
    let text = e.to_string();
    for part in [
        "scene.length",
        "9.5e-3",
        "value ≥ 9.6e-3",
        "axis z",
        "4.8e-3 m",
        "(m)",
    ] {
        assert!(text.contains(part), "`{text}` lacks `{part}`");
    }
}

/// The periodic slice of `configs/drum/slice_rough.toml` with `overrides`, run once per set of
/// overrides: its summary and the run's headline.
fn slice(name: &str, overrides: &[&str]) -> (DrumSummary, String) {
    let config = scene(&config_file("drum/slice_rough.toml"), overrides);
    let options = RunOptions {
        out_dir: std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join(name),
        ..Default::default()
    };
    match drum(&config)
        .run(&config, None, &options)
        .expect("the slice runs")
    {
        RunOutcome::Finished { summary, headline } => (
            serde_json::from_value(summary).expect("a drum summary"),
            headline,
        ),
        RunOutcome::Stopped { phase } => panic!("stopped after {phase}"),
    }
}

#[test]
fn a_smooth_shell_lets_the_bed_of_a_periodic_slice_slip_and_says_so() {
    // No end plates carry this bed: spheres at a smooth shell roll along it, so the shell's
    // effective friction is far below μ and the bed slips.
    let (s, headline) = slice("slice_smooth", &["scene.shell={ kind = \"smooth\" }"]);
    let ratio = s
        .flow
        .shell
        .wall_layer_speed_ratio
        .expect("spheres at the shell");
    assert!(
        ratio < 1.0 - s.flow.shell.slip_threshold,
        "wall layer at {ratio}"
    );
    assert!(
        s.flow.shell.bed_slips && headline.contains("bed slips along the shell"),
        "{headline}"
    );
    assert_eq!(s.glued_particles, 0);
}

#[test]
fn a_rough_shell_carries_the_bed_of_a_periodic_slice_in_the_rolling_regime() {
    let (s, headline) = slice("slice_rough", &[]);
    assert!(!s.flow.shell.bed_slips, "{headline}");
    // The glued layer: 59 spheres per ring (chord ≥ d on the ring of radius R − d/2), 4 rings.
    assert_eq!(s.glued_particles, 236);
    // The passive bed turns with the drum: 0.963 of its rotation measured over one sampled
    // revolution, 0.959 over three. What lag remains is the creep next to the flowing layer, not
    // slip at the shell: 2.3 % 1.5 d from the shell, 9 % 4.5 d from it (`passive_profile`). The
    // smooth shell's bed turns at 0.47.
    let passive = s.flow.shell.passive_speed_ratio.expect("passive cells");
    assert!(
        (passive - 1.0).abs() < 0.05,
        "passive bed at {passive} of the drum's rotation"
    );
    // The spheres at the glued layer move at 0.961-0.964 of its speed (the smooth shell's at 0.61).
    let wall = s
        .flow
        .shell
        .wall_layer_speed_ratio
        .expect("spheres at the shell");
    assert!(wall > 0.9, "wall layer at {wall}");
    // Rolling regime: a steady inclined surface with a fast flowing layer.
    assert_steady_within_noise(&s);
    assert!(
        s.flow.surface_velocity_over_wall_speed > 2.0,
        "{}",
        s.flow.surface_velocity_over_wall_speed
    );
}
