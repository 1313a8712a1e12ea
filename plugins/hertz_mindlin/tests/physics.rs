//! The `hertz_mindlin` law (LIGGGHTS' `model hertz tangential history`) against theory.
//!
//! Material: Chung & Ooi (2011) glass (Y = 4.8e10 Pa, σ = 0.2, ρ = 2800 kg/m³), R = 10 mm;
//! δmax/R stays below 1.1 % up to 5 m/s, sphere–sphere and sphere–wall (wall of the same glass).
//!
//! - Restitution, `restitution_mapping = "exact"` (default, clamped force): a normal impact
//!   rebounds with the configured e to 1 % of 1 − e, for e = 0.9 and 0.5 at 0.1, 1 and 5 m/s,
//!   sphere–sphere and sphere–wall: with damping ∝ √(m*·k_n(δ)) e does not depend on speed.
//! - Elastic (e = 1): maximum overlap, maximum force and contact duration against Hertz theory
//!   (Johnson 1985; `scree_testkit::hertz::HertzImpact`) to 2e-6 (overlap, force) and one step
//!   in 2000 (duration), at 0.1, 1 and 10 m/s.
//! - `restitution_mapping = "liggghts"`: the engine rebounds with the restitution the contact
//!   equation gives for LIGGGHTS' damping constant
//!   (`scree_law_hertz_mindlin::restitution::restitution`), to 1 % of its 1 − e: with the clamp
//!   (0.9020 for e = 0.9, 0.5503 for e = 0.5) it is not the configured e, without it it is.
//! - Gross sliding (Chung & Ooi 2011, test 4 material, μ = 0.092): Δv_t = μ(1+e)v_n and the
//!   rebound spin (5/2)μ(1+e)v_n/R of rigid-body theory to 1 %, with e measured in the run.
//! - `configs/impact/hertz_mindlin_pair.toml` reproduces the numbers of its header.

use scree_conformance::{ImpactSpec, Target, against_gross_sliding, against_hertz, rel};
use scree_core::Real;
use scree_law_hertz_mindlin::restitution::{liggghts_damping, restitution};
use scree_scene_impact::ImpactReport;
use scree_testkit::chung_ooi::{
    self, ALUMINIUM_OXIDE, GLASS, Material, TEST4_FRICTION, TEST4_RADIUS, TEST4_SPEED,
    gross_sliding_threshold,
};
use scree_testkit::hertz::HertzImpact;

/// A file of the workspace's `configs/`.
fn config_file(path: &str) -> String {
    let file = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../configs")
        .join(path);
    std::fs::read_to_string(&file).unwrap_or_else(|e| panic!("{}: {e}", file.display()))
}

/// The impact of a scene text with overrides, as `scree run` measures it.
fn impact(text: &str, overrides: &[&str]) -> ImpactReport {
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let (config, _) = scree_config::SceneConfig::from_toml(text, &overrides)
        .unwrap_or_else(|e| panic!("config error: {e}"));
    scree_conformance::run_impact(&config)
}

/// Sphere radius of the normal impacts, m.
const RADIUS: Real = chung_ooi::TEST1_RADIUS;
/// Tolerance of the engine's maximum overlap and force against Hertz theory (relative): the
/// peak is sampled once per step, t_c/2000 apart, so it is missed by O((π/2000)²) at most.
const TOL: Real = 2e-6;
/// Tolerance of the contact duration (relative): one step in 2000.
const TIME_TOL: Real = 6e-4;
/// Tolerance on the restitution, as a fraction of 1 − e.
const E_TOL: Real = 0.01;
/// Steps per elastic Hertz contact time.
const STEPS_PER_CONTACT: Real = 2000.0;
const TARGETS: [Target; 2] = [Target::Sphere, Target::Wall];

/// The `[contact]` table of a `hertz_mindlin` law of material `m` with restitution `e`, sliding
/// friction `mu` and the given extra lines.
fn contact(m: Material, e: Real, mu: Real, extra: &str) -> String {
    format!(
        "model = \"hertz_mindlin\"\nyoung_modulus = {:e}\npoisson_ratio = {:e}\n\
         restitution = {e:e}\nsliding_friction = {mu:e}\nrolling_friction = 0.0\n{extra}",
        m.young, m.poisson
    )
}

/// The elastic Hertz reference of a glass impact on `target` (a wall of the same glass).
fn hertz(target: Target) -> HertzImpact {
    let g = GLASS;
    match target {
        Target::Sphere => HertzImpact::particle_particle(g.young, g.poisson, RADIUS, g.density),
        Target::Wall => HertzImpact::particle_wall_same(g.young, g.poisson, RADIUS, g.density),
    }
}

/// A normal glass impact on `target` at `speed` (m/s), dt = t_c/2000 of the elastic contact.
fn normal(target: Target, speed: Real, contact: String) -> ImpactSpec {
    let mut s = ImpactSpec::normal(target, GLASS, RADIUS, speed, contact);
    s.dt = Some(hertz(target).contact_time(speed) / STEPS_PER_CONTACT);
    s
}

/// Runs the normal impacts of e ∈ {0.9, 0.5} at 0.1, 1 and 5 m/s with the `[contact]` extra
/// lines `extra`, and checks the restitution against `expected(e)` to [`E_TOL`] of 1 − expected.
/// Returns the worst |e − expected|/(1 − expected) and the largest δmax/R.
fn restitution_runs(extra: &str, expected: impl Fn(Real) -> Real) -> (Real, Real) {
    let (mut worst, mut strain) = (0.0 as Real, 0.0 as Real);
    for e in [0.9, 0.5] {
        let want = expected(e);
        for target in TARGETS {
            for v in [0.1, 1.0, 5.0] {
                let r = normal(target, v, contact(GLASS, e, 0.3, extra)).run();
                let d = (r.restitution_normal - want).abs() / (1.0 - want);
                worst = worst.max(d);
                strain = strain.max(r.max_overlap_m / RADIUS);
                println!(
                    "e = {e} {target:?} {v} m/s: e = {:.6} (expected {want:.6}, error {d:.2e} of 1 - e), δmax/R = {:.2e}",
                    r.restitution_normal,
                    r.max_overlap_m / RADIUS
                );
                assert!(
                    d < E_TOL,
                    "e = {e} {target:?} {v} m/s: {} vs {want}",
                    r.restitution_normal
                );
            }
        }
    }
    assert!(strain < 0.011, "δmax/R = {strain}");
    (worst, strain)
}

#[test]
fn exact_mapping_rebounds_with_the_configured_restitution_at_every_speed() {
    let (worst, strain) = restitution_runs("", |e| e);
    println!("exact mapping: worst error {worst:.2e} of 1 - e; δmax/R ≤ {strain:.2e}");
}

#[test]
fn liggghts_mapping_rebounds_with_what_the_contact_equation_predicts() {
    for e in [0.9, 0.5] {
        let predicted = restitution(liggghts_damping(e), true);
        assert!(
            (predicted - e).abs() > 1.5 * E_TOL * (1.0 - e),
            "the mappings differ: {predicted} vs {e}"
        );
    }
    let (worst, _) = restitution_runs("restitution_mapping = \"liggghts\"\n", |e| {
        restitution(liggghts_damping(e), true)
    });
    println!("liggghts mapping: worst error {worst:.2e} of 1 - e_predicted");
    // Without the clamp the contact equation says LIGGGHTS' mapping is exact.
    let unclamped = "restitution_mapping = \"liggghts\"\nclamp_normal_force = false\n";
    let (worst, _) = restitution_runs(unclamped, |e| restitution(liggghts_damping(e), false));
    println!("liggghts mapping, unclamped: worst error {worst:.2e} of 1 - e_predicted");
}

#[test]
fn elastic_impacts_match_hertz() {
    let mut worst = [0.0 as Real; 3];
    for target in TARGETS {
        let h = hertz(target);
        for v in [0.1, 1.0, 10.0] {
            let r = normal(target, v, contact(GLASS, 1.0, 0.3, "")).run();
            for (k, (what, got, theory)) in against_hertz(&r, &h, v).into_iter().enumerate() {
                let d = rel(got, theory);
                worst[k] = worst[k].max(d);
                assert!(
                    d < if k == 2 { TIME_TOL } else { TOL },
                    "{target:?} {v} m/s: {what} {got} vs Hertz {theory}"
                );
            }
            assert!(
                (r.restitution_normal - 1.0).abs() < 1e-5,
                "{target:?} {v} m/s"
            );
        }
    }
    println!(
        "elastic: worst deviation from Hertz: δmax {:.2e}, Fmax {:.2e}, t_c {:.2e}",
        worst[0], worst[1], worst[2]
    );
}

#[test]
fn gross_sliding_impact_matches_rigid_body_theory() {
    let (mut worst_dv, mut worst_spin) = (0.0 as Real, 0.0 as Real);
    for angle in [40.0 as Real, 45.0, 60.0, 80.0] {
        let spec = ImpactSpec {
            angle_deg: angle,
            ..ImpactSpec::normal(
                Target::Wall,
                ALUMINIUM_OXIDE,
                TEST4_RADIUS,
                TEST4_SPEED,
                contact(ALUMINIUM_OXIDE, 0.98, TEST4_FRICTION, ""),
            )
        };
        let s = against_gross_sliding(
            &spec.run(),
            TEST4_SPEED,
            angle,
            TEST4_FRICTION,
            TEST4_RADIUS,
        );
        let ((vn, vt), e) = (s.incoming, s.restitution);
        assert!((e - 0.98).abs() < E_TOL * 0.02, "e = {e}");
        assert!(vt / vn > 1.1 * gross_sliding_threshold(TEST4_FRICTION, e));
        let ((dv, dv_theory), (spin, spin_theory)) = (s.tangential_velocity_change, s.rebound_spin);
        worst_dv = worst_dv.max(rel(dv, dv_theory));
        worst_spin = worst_spin.max(rel(spin, spin_theory));
        assert!(
            rel(dv, dv_theory) < 0.01,
            "{angle}°: Δv_t = {dv} vs {dv_theory}"
        );
        assert!(
            rel(spin, spin_theory) < 0.01,
            "{angle}°: ω = {spin} vs {spin_theory}"
        );
    }
    println!(
        "gross sliding: worst deviation of Δv_t {worst_dv:.2e}, of the rebound spin {worst_spin:.2e}"
    );
}

/// The scene file's header: elastic Hertz numbers (with `contact.restitution=1`) and the
/// configured restitution 0.9 at 1 m/s.
#[test]
fn pair_config_matches_its_header() {
    let text = config_file("impact/hertz_mindlin_pair.toml");
    let h = hertz(Target::Sphere);
    let header = [HEADER_OVERLAP, HEADER_FORCE, HEADER_TIME];
    let r = impact(&text, &["contact.restitution=1.0"]);
    for (k, ((what, got, theory), header)) in against_hertz(&r, &h, 1.0)
        .into_iter()
        .zip(header)
        .enumerate()
    {
        assert!(
            rel(header, theory) < 5e-4,
            "header {what}: {header} vs {theory}"
        );
        assert!(
            rel(got, theory) < if k == 2 { TIME_TOL } else { TOL },
            "{what}: {got} vs {theory}"
        );
    }
    let e = impact(&text, &[]).restitution_normal;
    assert!((e - 0.9).abs() < E_TOL * 0.1, "e = {e}");
}

/// The header of `configs/impact/hertz_mindlin_pair.toml`: δmax (m), Fmax (N), t_c (s).
const HEADER_OVERLAP: Real = 24.952e-6;
const HEADER_FORCE: Real = 293.78;
const HEADER_TIME: Real = 73.441e-6;
