//! Normal impacts against theory, mostly of the `zhou_hertz_mindlin` law.
//!
//! - Elastic (η_n = 0): maximum overlap, maximum force and contact duration against Hertz theory
//!   (Johnson 1985, ch. 11; `scree_testkit::hertz::HertzImpact`) to 0.5 %, sphere–sphere and
//!   sphere–wall, at 0.1, 1 and 10 m/s, for the paper's base material (Qi et al. 2015) and the
//!   Chung & Ooi (2011) glass (test 1) and aluminium alloy (test 2, rigid plane); kinetic energy
//!   recovered to 1e-5 (normal restitution, and total KE of a frictionless run).
//! - Viscoelastic: the normal restitution against the contact ODE integrated by RK4
//!   (`scree_testkit::restitution::restitution_ode`, Brilliantov et al. 1996) and the
//!   Müller & Pöschel (2011) [3/6] Padé approximant (`pade_3_6`) to 0.5 %, at four speeds, for
//!   the paper's weak damping (η_n = 1e-6 s, e ≈ 0.98) and a strong damping (β chosen so that the
//!   Padé gives e = 0.5 at 1 m/s); and with `clamp_normal_force = false` against the unclamped
//!   ODE (whose e differs from the clamped one by far more than the tolerance); and for a wall of
//!   its own material and damping (`[contact.wall]` `young_modulus`, `poisson_ratio`,
//!   `normal_damping`, with the particles' weak damping left to pairs) against the ODE of the
//!   wall's E* and η_n.
//! - The scene files of `configs/impact/` reproduce the Hertz numbers stated in their headers.
//! - The `linear_spring_dashpot` law against the damped harmonic oscillator (restitution,
//!   contact duration, maximum overlap) to 0.5 %, sphere–wall and sphere–sphere.
//!
//! Every run uses dt = t_c/2000 of the collision time t_c (the impact scene's default).

use scree_core::Real;
use scree_engine::Simulation;
use scree_testkit::chung_ooi::{self, Material};
use scree_testkit::elastic::effective_modulus;
use scree_testkit::hertz::HertzImpact;
use scree_testkit::restitution::{beta, pade_3_6, restitution_ode};
use scree_tests::{
    BASE, BASE_RADIUS, ImpactSpec, Target, against_hertz, bisect, config_file, impact, rel,
    run_through_contact, zhou_contact,
};

/// Tolerance of engine against Hertz theory and the restitution references (relative).
const TOL: Real = 5e-3;
/// Steps per elastic Hertz contact time.
const STEPS_PER_CONTACT: Real = 2000.0;
/// Young's modulus standing for a rigid wall, Pa: changes E* by about 1e-19 relative.
const RIGID: Real = 1e30;

/// One contact configuration: material, radius, target, and whether the wall is rigid.
#[derive(Clone, Copy)]
struct Case {
    name: &'static str,
    material: Material,
    radius: Real,
    target: Target,
    rigid_wall: bool,
}

impl Case {
    /// The independent Hertz reference of this configuration.
    fn hertz(&self) -> HertzImpact {
        let m = self.material;
        match (self.target, self.rigid_wall) {
            (Target::Sphere, _) => {
                HertzImpact::particle_particle(m.young, m.poisson, self.radius, m.density)
            }
            (Target::Wall, false) => {
                HertzImpact::particle_wall_same(m.young, m.poisson, self.radius, m.density)
            }
            (Target::Wall, true) => HertzImpact {
                effective_modulus: effective_modulus(m.young, m.poisson, RIGID, m.poisson),
                ..HertzImpact::particle_wall_rigid(m.young, m.poisson, self.radius, m.density)
            },
        }
    }

    /// A normal impact at `speed` with dt = t_c/2000 and the given `[contact]` table (a rigid
    /// wall table is appended where the case has one).
    fn spec(&self, speed: Real, mut contact: String) -> ImpactSpec {
        if self.rigid_wall {
            contact += &format!(
                "[contact.wall]\nyoung_modulus = {RIGID:e}\npoisson_ratio = {:e}\n",
                self.material.poisson
            );
        }
        let mut s = ImpactSpec::normal(self.target, self.material, self.radius, speed, contact);
        s.dt = Some(self.hertz().contact_time(speed) / STEPS_PER_CONTACT);
        s
    }
}

const CASES: [Case; 6] = [
    Case {
        name: "base pp",
        material: BASE,
        radius: BASE_RADIUS,
        target: Target::Sphere,
        rigid_wall: false,
    },
    Case {
        name: "base pw-same",
        material: BASE,
        radius: BASE_RADIUS,
        target: Target::Wall,
        rigid_wall: false,
    },
    Case {
        name: "glass pp (C&O 1)",
        material: chung_ooi::GLASS,
        radius: chung_ooi::TEST1_RADIUS,
        target: Target::Sphere,
        rigid_wall: false,
    },
    Case {
        name: "glass pw-rigid",
        material: chung_ooi::GLASS,
        radius: chung_ooi::TEST1_RADIUS,
        target: Target::Wall,
        rigid_wall: true,
    },
    Case {
        name: "Al alloy pp",
        material: chung_ooi::ALUMINIUM_ALLOY,
        radius: chung_ooi::TEST2_RADIUS,
        target: Target::Sphere,
        rigid_wall: false,
    },
    Case {
        name: "Al alloy pw-rigid (C&O 2)",
        material: chung_ooi::ALUMINIUM_ALLOY,
        radius: chung_ooi::TEST2_RADIUS,
        target: Target::Wall,
        rigid_wall: true,
    },
];

const ELASTIC_SPEEDS: [Real; 3] = [0.1, 1.0, 10.0];
const DAMPED_SPEEDS: [Real; 4] = [0.1, 0.3, 1.0, 3.0];

#[test]
fn elastic_impacts_match_hertz() {
    let (mut worst, mut worst_e) = ([0.0 as Real; 3], 0.0 as Real);
    for case in CASES {
        let h = case.hertz();
        for v in ELASTIC_SPEEDS {
            let r = case
                .spec(v, zhou_contact(case.material, 0.5, 0.002, 0.0))
                .run();
            for (k, (what, got, theory)) in against_hertz(&r, &h, v).into_iter().enumerate() {
                let d = rel(got, theory);
                worst[k] = worst[k].max(d);
                assert!(
                    d < TOL,
                    "{} at {v} m/s: {what} {got} vs Hertz {theory}",
                    case.name
                );
            }
            let de = (r.restitution_normal - 1.0).abs();
            worst_e = worst_e.max(de);
            assert!(
                de < 1e-5,
                "{} at {v} m/s: e = {}",
                case.name,
                r.restitution_normal
            );
        }
    }
    println!(
        "elastic: worst deviation from Hertz: δmax {:.2e}, Fmax {:.2e}, t_c {:.2e}; worst |e - 1| {worst_e:.2e}",
        worst[0], worst[1], worst[2]
    );
}

#[test]
fn frictionless_elastic_impacts_conserve_kinetic_energy() {
    let mut worst = 0.0 as Real;
    for case in CASES {
        for v in ELASTIC_SPEEDS {
            let config = case
                .spec(v, zhou_contact(case.material, 0.0, 0.0, 0.0))
                .config();
            let mut sim = Simulation::new(&config).unwrap();
            let before = sim.particles().kinetic_energy();
            run_through_contact(&mut sim, 100_000, |_| {});
            let after = sim.particles().kinetic_energy();
            let d = rel(after, before);
            worst = worst.max(d);
            assert!(d < 1e-5, "{} at {v} m/s: KE {after} vs {before}", case.name);
        }
    }
    println!("elastic frictionless: worst relative KE change {worst:.2e}");
}

/// The base-case scene file, elastic: the numbers of its header (reference §1.2, pw-same 1 m/s).
#[test]
fn base_wall_config_matches_elastic_hertz() {
    let text = config_file("impact/base_wall.toml");
    let r = impact(&text, &["contact.normal_damping=0.0", "time.dt=1.6e-7"]);
    let h = HertzImpact::particle_wall_same(BASE.young, BASE.poisson, BASE_RADIUS, BASE.density);
    assert!((h.max_overlap(1.0) - 110.49e-6).abs() < 0.01e-6);
    assert!((h.max_force(1.0) - 0.39984).abs() < 1e-5);
    for (what, got, theory) in against_hertz(&r, &h, 1.0) {
        assert!(rel(got, theory) < TOL, "{what}: {got} vs Hertz {theory}");
    }
    assert!((r.restitution_normal - 1.0).abs() < 1e-5);
}

/// The two damped configurations of the base material: particle–particle and particle–wall.
const DAMPED: [Case; 2] = [CASES[0], CASES[1]];

/// Runs the damped impacts of `case` with damping `eta_n` (s) at [`DAMPED_SPEEDS`] and checks
/// e against the ODE (clamped or not) and, when clamped, the Padé. Returns the worst relative
/// deviations (ODE, Padé).
fn damped(case: Case, eta_n: Real, clamp: bool) -> (Real, Real) {
    let h = case.hertz();
    let (k, m) = (h.stiffness(), h.effective_mass);
    let b = beta(k, m, eta_n);
    let mut contact = zhou_contact(case.material, 0.5, 0.002, eta_n);
    if !clamp {
        contact += "clamp_normal_force = false\n";
    }
    let (mut worst_ode, mut worst_pade) = (0.0 as Real, 0.0 as Real);
    for v in DAMPED_SPEEDS {
        let e = case.spec(v, contact.clone()).run().restitution_normal;
        let ode = restitution_ode(k, m, eta_n, v, clamp).restitution;
        let d = rel(e, ode);
        worst_ode = worst_ode.max(d);
        assert!(
            d < TOL,
            "{} η_n = {eta_n:e} clamp {clamp} at {v} m/s: e = {e} vs ODE {ode}",
            case.name
        );
        if clamp {
            let pade = pade_3_6(b, v);
            let d = rel(e, pade);
            worst_pade = worst_pade.max(d);
            assert!(
                d < TOL,
                "{} η_n = {eta_n:e} at {v} m/s: e = {e} vs Padé {pade}",
                case.name
            );
        }
    }
    (worst_ode, worst_pade)
}

/// η_n (s) of `case` for which the Padé gives e = 0.5 at 1 m/s.
fn strong_damping(case: Case) -> Real {
    let h = case.hertz();
    let b = bisect(0.01, 5.0, |b| pade_3_6(b, 1.0) - 0.5);
    let eta = b / (1.5 * h.alpha().powf(0.4));
    assert!(rel(beta(h.stiffness(), h.effective_mass, eta), b) < 1e-12);
    eta
}

#[test]
fn weak_damping_restitution_matches_ode_and_pade() {
    for case in DAMPED {
        let (ode, pade) = damped(case, 1.0e-6, true);
        println!(
            "{} η_n = 1e-6 s: worst deviation from ODE {ode:.2e}, from Padé {pade:.2e}",
            case.name
        );
    }
    // The reference table of §1.2 (pp, 1 m/s: 0.98057) as a check of the setup itself.
    let h = DAMPED[0].hertz();
    let e = restitution_ode(h.stiffness(), h.effective_mass, 1e-6, 1.0, true).restitution;
    assert!((e - 0.98057).abs() < 2e-5);
}

#[test]
fn strong_damping_restitution_matches_ode_and_pade() {
    for case in DAMPED {
        let eta = strong_damping(case);
        let (ode, pade) = damped(case, eta, true);
        println!(
            "{} η_n = {eta:.3e} s (e = 0.5 at 1 m/s): worst deviation from ODE {ode:.2e}, from Padé {pade:.2e}",
            case.name
        );
    }
}

#[test]
fn unclamped_strong_damping_matches_unclamped_ode() {
    for case in DAMPED {
        let eta = strong_damping(case);
        let h = case.hertz();
        // The clamp matters here: the two ODE solutions differ by much more than the tolerance.
        let clamped = restitution_ode(h.stiffness(), h.effective_mass, eta, 1.0, true);
        let free = restitution_ode(h.stiffness(), h.effective_mass, eta, 1.0, false);
        assert!(
            rel(free.restitution, clamped.restitution) > 10.0 * TOL,
            "{clamped:?} {free:?}"
        );
        let (ode, _) = damped(case, eta, false);
        println!(
            "{} unclamped η_n = {eta:.3e} s: worst deviation from the unclamped ODE {ode:.2e}",
            case.name
        );
    }
}

/// A base sphere on a wall of its own material (Y = 1e9 Pa, σ = 0.3) and its own damping: the
/// strong η_n that gives e = 0.5 at 1 m/s for that E*, while pairs keep the paper's 1e-6 s. The
/// restitution follows the ODE of the wall's E* and η_n, not the particles'.
#[test]
fn a_wall_of_its_own_material_and_damping_rebounds_as_its_ode() {
    let (young, poisson) = (1.0e9, 0.3);
    let h = HertzImpact {
        effective_modulus: effective_modulus(BASE.young, BASE.poisson, young, poisson),
        ..HertzImpact::particle_wall_same(BASE.young, BASE.poisson, BASE_RADIUS, BASE.density)
    };
    let b = bisect(0.01, 5.0, |b| pade_3_6(b, 1.0) - 0.5);
    let eta = b / (1.5 * h.alpha().powf(0.4));
    let contact = zhou_contact(BASE, 0.5, 0.002, 1e-6)
        + &format!(
            "[contact.wall]\nyoung_modulus = {young:e}\npoisson_ratio = {poisson:e}\n\
             normal_damping = {eta:e}\n"
        );
    let mut worst = 0.0 as Real;
    for v in DAMPED_SPEEDS {
        let mut spec = ImpactSpec::normal(Target::Wall, BASE, BASE_RADIUS, v, contact.clone());
        spec.dt = Some(h.contact_time(v) / STEPS_PER_CONTACT);
        let e = spec.run().restitution_normal;
        let ode = restitution_ode(h.stiffness(), h.effective_mass, eta, v, true).restitution;
        worst = worst.max(rel(e, ode));
        assert!(
            rel(e, ode) < TOL,
            "{v} m/s: e = {e} vs the wall's ODE {ode}"
        );
    }
    println!(
        "base sphere on a wall of its own material, η_n = {eta:.3e} s: worst deviation from its ODE {worst:.2e}"
    );
}

/// A scene file, its overrides, the Hertz reference, the speed (m/s), the header's δmax (m),
/// Fmax (N) and t_c (s), and the restitution.
type HeaderCase = (
    &'static str,
    &'static [&'static str],
    HertzImpact,
    Real,
    [Real; 3],
    Real,
);

/// The scene files of `configs/impact/` reproduce the numbers their headers state, and those
/// numbers are Hertz theory (to the digits printed).
#[test]
fn config_files_match_their_headers() {
    use scree_testkit::chung_ooi::{ALUMINIUM_ALLOY, ALUMINIUM_OXIDE, GLASS};
    let pp =
        |m: Material, r: Real| HertzImpact::particle_particle(m.young, m.poisson, r, m.density);
    let rigid = HertzImpact {
        effective_modulus: effective_modulus(
            ALUMINIUM_ALLOY.young,
            ALUMINIUM_ALLOY.poisson,
            RIGID,
            ALUMINIUM_ALLOY.poisson,
        ),
        ..chung_ooi::test2_impact(ALUMINIUM_ALLOY)
    };
    let cases: [HeaderCase; 4] = [
        (
            "impact/base_pair.toml",
            &["contact.normal_damping=0.0"],
            pp(BASE, BASE_RADIUS),
            1.0,
            [96.188e-6, 0.22965, 283.11e-6],
            1.0,
        ),
        (
            "impact/chung_ooi_test1_glass.toml",
            &[],
            chung_ooi::test1_impact(GLASS),
            chung_ooi::TEST1_RELATIVE_SPEED,
            [274.11e-6, 10.697e3, 40.34e-6],
            1.0,
        ),
        (
            "impact/chung_ooi_test2_rigid_wall.toml",
            &[],
            rigid,
            chung_ooi::TEST2_SPEED,
            [49.717e-6, 11.370e3, 731.66e-6],
            1.0,
        ),
        (
            "impact/chung_ooi_test7_spin.toml",
            &[],
            pp(ALUMINIUM_OXIDE, 2.5e-3),
            0.2,
            [0.8631e-6, 7.583, 12.70e-6],
            1.0,
        ),
    ];
    for (file, overrides, h, v, header, e) in cases {
        let r = impact(&config_file(file), overrides);
        for ((what, got, theory), header) in against_hertz(&r, &h, v).into_iter().zip(header) {
            assert!(
                rel(header, theory) < 5e-4,
                "{file}: header {what} {header} vs {theory}"
            );
            assert!(rel(got, theory) < TOL, "{file}: {what}: {got} vs {theory}");
        }
        assert!(
            (r.restitution_normal - e).abs() < 1e-5,
            "{file}: e = {}",
            r.restitution_normal
        );
    }
    // The damped base pair: e from the clamped ODE, as the header says.
    let h = pp(BASE, BASE_RADIUS);
    let e = impact(&config_file("impact/base_pair.toml"), &[]).restitution_normal;
    let ode = restitution_ode(h.stiffness(), h.effective_mass, 1e-6, 1.0, true).restitution;
    assert!(
        (ode - 0.98057).abs() < 1e-5 && rel(e, ode) < TOL,
        "{e} vs {ode}"
    );
}

/// The linear spring–dashpot law against the damped harmonic oscillator: restitution exactly the
/// configured e at every speed, contact π/(ω₀√(1−ζ²)) with ζ = −ln e/√(π² + ln² e), and the
/// maximum overlap (v/ω_d)·exp(−ζω₀t*)·sin(ω_d t*) at tan(ω_d t*) = ω_d/(ζω₀).
#[test]
fn linear_law_matches_the_damped_oscillator() {
    let text = config_file("impact/linear_wall.toml");
    let (k, e) = (1000.0 as Real, 0.9 as Real);
    let m = scree_testkit::elastic::sphere_mass(BASE_RADIUS, BASE.density);
    let zeta = -e.ln() / (std::f64::consts::PI.powi(2) + e.ln().powi(2)).sqrt();
    let mut worst = [0.0 as Real; 3];
    for (target, m_eff) in [("wall", m), ("sphere", 0.5 * m)] {
        let w0 = (k / m_eff).sqrt();
        let wd = w0 * (1.0 - zeta * zeta).sqrt();
        let tc = std::f64::consts::PI / wd;
        let t_peak = (wd / (zeta * w0)).atan() / wd;
        for v in [0.1, 0.5, 2.0] {
            let d_max = v / wd * (-zeta * w0 * t_peak).exp() * (wd * t_peak).sin();
            let r = impact(
                &text,
                &[
                    &format!("scene.target={target}"),
                    &format!("scene.speed={v}"),
                ],
            );
            for (k, (what, got, theory)) in [
                ("e", r.restitution_normal, e),
                ("t_c", r.contact_duration_s, tc),
                ("δmax", r.max_overlap_m, d_max),
            ]
            .into_iter()
            .enumerate()
            {
                worst[k] = worst[k].max(rel(got, theory));
                assert!(
                    rel(got, theory) < TOL,
                    "{target} {v} m/s: {what} {got} vs {theory}"
                );
            }
        }
    }
    println!(
        "linear law: worst deviation from the damped oscillator: e {:.2e}, t_c {:.2e}, δmax {:.2e}",
        worst[0], worst[1], worst[2]
    );
}
