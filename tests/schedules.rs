//! The step schedule that each scene assembles: "model only what the scene requires".
//!
//! - Every scene file under `configs/` (walked recursively; study files, with their top-level
//!   `[study]` table, are left out) must load and build, and the manifest
//!   of its schedule (`sim.manifest()`, what `scree schedule` prints) must match its insta
//!   snapshot, named after the file's path (`schedules__impact__base_wall.snap` for
//!   `configs/impact/base_wall.toml`). A file whose build takes more than 2 s is reported and
//!   not snapshotted; the impact and box files must always be covered.
//! - The rules themselves, asserted directly on the manifest's system names: a frictionless law
//!   keeps no tangential history (no `carry_pair_history`, no `permute_wall_history`, the normal-
//!   only kernel) and integrates rotation only for rolling friction; μr = 0 instantiates the
//!   contact, gather and wall systems with `NoRolling` and `integrate_motion<false>` (or none),
//!   and what is integrated follows from what the installed kernels produce; a scene
//!   without walls has no `compute_wall_forces`; `advance_walls` only when a wall's surface moves.
//! - Walls count as much as pairs: friction or rolling friction of one wall's own `contact` table
//!   installs the friction kernels or the rolling model for the whole scene, while
//!   `[contact.wall]` values of a scene without walls install nothing.

use std::time::{Duration, Instant};

use scree_core::StepSystems;
use scree_engine::Simulation;
use scree_tests::{config_file, configs_dir, scene, scene_files};

#[test]
fn every_config_builds_and_its_schedule_matches_its_snapshot() {
    let root = configs_dir();
    let mut covered = Vec::new();
    let files = scene_files();
    for path in &files {
        let rel = path
            .strip_prefix(&root)
            .unwrap()
            .to_string_lossy()
            .replace('\\', "/");
        let start = Instant::now();
        let (config, _warnings) =
            scree_config::load(path, &[]).unwrap_or_else(|e| panic!("{rel}: {e}"));
        let sim = Simulation::new(&config).unwrap_or_else(|e| panic!("{rel}: {e}"));
        let took = start.elapsed();
        if took > Duration::from_secs(2) {
            println!("note: {rel} took {took:.1?} to build; its schedule is not snapshotted");
            continue;
        }
        let name = rel.trim_end_matches(".toml").replace('/', "__");
        insta::assert_snapshot!(name.as_str(), format!("# {rel}\n{}", sim.manifest()));
        covered.push(rel);
    }
    for dir in ["impact", "box"] {
        let all: Vec<_> = files
            .iter()
            .filter(|f| f.starts_with(root.join(dir)))
            .collect();
        assert!(!all.is_empty(), "configs/{dir} is empty");
        for f in all {
            let rel = f
                .strip_prefix(&root)
                .unwrap()
                .to_string_lossy()
                .replace('\\', "/");
            assert!(covered.contains(&rel), "{rel} not covered");
        }
    }
    println!(
        "schedules: {} of {} scene files snapshotted",
        covered.len(),
        files.len()
    );
}

/// The system names of a scene's schedule, per set.
fn systems(text: &str, overrides: &[&str]) -> Vec<(StepSystems, String)> {
    Simulation::new(&scene(text, overrides))
        .unwrap()
        .manifest()
        .systems
        .clone()
}

fn has(s: &[(StepSystems, String)], set: StepSystems, prefix: &str) -> bool {
    s.iter().any(|(k, n)| *k == set && n.starts_with(prefix))
}

fn names(s: &[(StepSystems, String)]) -> Vec<&str> {
    s.iter().map(|(_, n)| n.as_str()).collect()
}

#[test]
fn frictionless_laws_keep_no_tangential_history() {
    let wall = config_file("impact/base_wall.toml");
    let linear = config_file("impact/linear_wall.toml");
    for (text, kernel) in [
        (&wall, "NormalOnly<ZhouNormalKernel>"),
        (&linear, "NormalOnly<LinearNormalKernel>"),
    ] {
        for rolling in ["0.0", "0.002"] {
            let s = systems(
                text,
                &[
                    "contact.sliding_friction=0.0",
                    &format!("contact.rolling_friction={rolling}"),
                ],
            );
            let n = names(&s);
            assert!(
                !n.iter().any(|n| n.starts_with("carry_pair_history")
                    || n.starts_with("permute_wall_history")),
                "{n:?}"
            );
            let rolling_model = if rolling == "0.0" {
                "NoRolling"
            } else {
                "OwnSpinCap"
            };
            assert!(has(
                &s,
                StepSystems::Contact,
                &format!("compute_pair_loads<{kernel}, {rolling_model}>")
            ));
            // Rotation is integrated only when rolling friction makes torques.
            let rotation = n.iter().any(|n| n.starts_with("integrate_motion"));
            assert_eq!(rotation, rolling != "0.0", "{n:?}");
        }
        // With friction: the tangential history is carried.
        let s = systems(text, &[]);
        assert!(
            has(&s, StepSystems::Broadphase, "carry_pair_history<"),
            "{s:?}"
        );
        assert!(
            has(&s, StepSystems::Broadphase, "permute_wall_history<"),
            "{s:?}"
        );
    }
}

#[test]
fn zero_rolling_friction_installs_no_rolling_model() {
    let wall = config_file("impact/base_wall.toml");
    let linear = config_file("impact/linear_wall.toml");
    for text in [&wall, &linear] {
        for (mu, rotation) in [("0.5", Some("integrate_motion<false>")), ("0.0", None)] {
            let s = systems(
                text,
                &[
                    "contact.rolling_friction=0.0",
                    &format!("contact.sliding_friction={mu}"),
                ],
            );
            let n = names(&s);
            let contact: Vec<_> = n
                .iter()
                .filter(|n| n.starts_with("compute_pair_loads"))
                .collect();
            let walls: Vec<_> = n
                .iter()
                .filter(|n| n.starts_with("compute_wall_forces"))
                .collect();
            assert!(
                contact.len() == 1 && contact[0].ends_with(", NoRolling>"),
                "{n:?}"
            );
            assert!(
                walls.len() == 1 && walls[0].ends_with(", NoRolling>"),
                "{n:?}"
            );
            let rot: Vec<_> = n
                .iter()
                .filter(|n| n.starts_with("integrate_motion"))
                .collect();
            match rotation {
                Some(name) => assert!(rot.len() == 1 && *rot[0] == name, "{n:?}"),
                None => assert!(rot.is_empty(), "{n:?}"),
            }
        }
        // And μr > 0 gives the systems of the law's rolling model (own spin, capped).
        let s = systems(text, &["contact.rolling_friction=0.002"]);
        let n = names(&s);
        assert!(
            n.iter()
                .any(|n| n.starts_with("compute_pair_loads") && n.ends_with(", OwnSpinCap>"))
        );
        assert!(
            n.iter()
                .any(|n| n.starts_with("compute_wall_forces") && n.ends_with(", OwnSpinCap>"))
        );
        assert!(n.contains(&"integrate_motion<true>"), "{n:?}");
    }
}

#[test]
fn scenes_without_walls_have_no_wall_system() {
    let pair = config_file("impact/base_pair.toml");
    let box_ = config_file("box/settling_10k.toml");
    for (text, overrides) in [
        (&pair, vec![]),
        (&pair, vec!["contact.sliding_friction=0.0"]),
        (
            &box_,
            vec![
                "scene.particles=100",
                "scene.periodic=[\"x\", \"y\", \"z\"]",
            ],
        ),
    ] {
        let s = systems(text, &overrides);
        let n = names(&s);
        assert!(
            !n.iter().any(|n| n.starts_with("compute_wall_forces")
                || n.starts_with("permute_wall_history")
                || n.starts_with("advance_walls")),
            "{n:?}"
        );
        assert!(!s.iter().any(|(k, _)| *k == StepSystems::Wall), "{n:?}");
    }
    // The box with its walls has the wall system, but no wall motion (its walls are fixed).
    let s = systems(&box_, &["scene.particles=100"]);
    assert!(has(&s, StepSystems::Wall, "compute_wall_forces<"));
    assert!(!has(&s, StepSystems::Wall, "advance_walls"));
}

#[test]
fn a_wall_of_its_own_friction_or_rolling_installs_them() {
    let pair = config_file("impact/base_pair.toml");
    let with_plate = |contact: &str| {
        format!(
            "{pair}\n[[walls]]\nname = \"plate\"\nshape = \"plane\"\npoint = [0.0, -0.01, 0.0]\n\
             normal = [0.0, 1.0, 0.0]\ncontact = {{ {contact} }}\n"
        )
    };
    let still = [
        "contact.sliding_friction=0.0",
        "contact.rolling_friction=0.0",
    ];
    let cases = [
        (with_plate(""), "NormalOnly<ZhouNormalKernel>, NoRolling"),
        (
            with_plate("sliding_friction = 0.8"),
            "ZhouKernel, NoRolling",
        ),
        (
            with_plate("rolling_friction = 0.01"),
            "NormalOnly<ZhouNormalKernel>, OwnSpinCap",
        ),
        // [contact.wall] without walls: pairs alone decide.
        (
            format!("{pair}\n[contact.wall]\nsliding_friction = 0.8\nrolling_friction = 0.01\n"),
            "NormalOnly<ZhouNormalKernel>, NoRolling",
        ),
    ];
    for (text, parts) in cases {
        let s = systems(&text, &still);
        let n = names(&s);
        assert!(
            has(
                &s,
                StepSystems::Contact,
                &format!("compute_pair_loads<{parts}>")
            ),
            "{parts}: {n:?}"
        );
        let history = n.iter().any(|n| n.contains("history"));
        assert_eq!(history, parts.starts_with("ZhouKernel"), "{n:?}");
    }
}

#[test]
fn only_a_moving_wall_surface_is_advanced() {
    let pair = config_file("impact/base_pair.toml");
    let plate = |motion: &str| {
        format!(
            "{pair}\n[[walls]]\nname = \"plate\"\nshape = \"plane\"\npoint = [0.0, -0.01, 0.0]\n\
             normal = [0.0, 1.0, 0.0]\n{motion}"
        )
    };
    // A plane spinning about its own normal maps onto itself: no advance_walls.
    let still = plate("motion = { angular_velocity = [0.0, 2.0, 0.0] }\n");
    let s = systems(&still, &[]);
    assert!(has(&s, StepSystems::Wall, "compute_wall_forces<"));
    assert!(!has(&s, StepSystems::Wall, "advance_walls"), "{s:?}");
    let moving = plate("motion = { velocity = [0.0, 0.1, 0.0] }\n");
    let s = systems(&moving, &[]);
    assert!(has(&s, StepSystems::Wall, "advance_walls"), "{s:?}");
}

/// A law whose kernel makes tangential forces while its config reports μ = 0 and μr = 0: what is
/// integrated must follow the kernel, not the report.
mod misreporting {
    use scree_contact::{
        ContactForce, ContactLaw, ContactPoint, InstalledLaw, LawBundle, NoRolling, PairKernel,
        WallMaterials,
    };
    use scree_core::{ConfigResult, Real, Vec3};

    /// A constant tangential force of 1 mN along x on every touching contact, plus a stiff spring.
    #[derive(Debug, Clone, Copy)]
    pub struct Sideways;

    impl PairKernel for Sideways {
        type History = ();
        const HAS_TANGENTIAL: bool = true;
        fn force(&self, c: &ContactPoint, _: &mut (), _dt: Real) -> ContactForce {
            let t = Vec3::X - Vec3::X.dot(c.normal) * c.normal;
            ContactForce {
                normal: 1e5 * c.overlap,
                tangential: 1e-3 * t,
            }
        }
    }

    #[derive(Debug, serde::Serialize, serde::Deserialize)]
    pub struct Misreporting {}

    #[typetag::serde(name = "test_misreporting")]
    impl ContactLaw for Misreporting {
        fn validate(&self) -> ConfigResult<Vec<String>> {
            Ok(Vec::new())
        }
        fn sliding_friction(&self) -> Real {
            0.0
        }
        fn rolling_friction(&self) -> Real {
            0.0
        }
        fn collision_time(&self, _m: Real, _r: Real, _v: Real) -> Real {
            1e-3
        }
        fn elastic_properties(&self) -> Option<(Real, Real)> {
            None
        }
        fn build(&self, walls: &WallMaterials) -> ConfigResult<Box<dyn InstalledLaw>> {
            Ok(Box::new(LawBundle {
                pair: Sideways,
                pair_rolling: NoRolling,
                walls: walls.map(|_| (Sideways, NoRolling)),
            }))
        }
    }
}

#[test]
fn what_is_integrated_follows_the_installed_kernels() {
    let mut config = scene(&config_file("impact/base_pair.toml"), &[]);
    config.contact = Box::new(misreporting::Misreporting {});
    let mut sim = Simulation::new(&config).unwrap();
    let n = names(&sim.manifest().systems).join(" ");
    assert!(n.contains("integrate_motion<false>"), "{n}");
    // The tangential force's torque turns the spheres: their spin is integrated.
    sim.run(20_000);
    let spin = sim
        .particles()
        .angular_velocity
        .iter()
        .map(|w| w.truncate().length())
        .fold(0.0, f64::max);
    assert!(spin > 0.0, "no spin after the impact");
}
