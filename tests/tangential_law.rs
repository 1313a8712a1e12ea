//! The tangential part of the `zhou_hertz_mindlin` law against Mindlin (1949) theory
//! (`scree_testkit::mindlin`, `scree_testkit::elastic`) and the rules of reference §4.2.
//!
//! Through the law's probes (`ContactLaw::build(walls)?.pair_probe()` / `wall_probe(0)`, the law
//! parsed from TOML):
//! - the full-slip displacement is δs,max = 3μF_n/(16G*a) (to 1e-6; G* and a = √(R*δn) from the
//!   testkit), with F_n the Hertz force (to 1e-12), for particle pairs and for walls of the same
//!   and of a different material;
//! - below it the force follows the monotonic loading curve μ|F_n|[1 − (1 − δs/δs,max)^{3/2}]
//!   (to 1e-9) with the initial slope 8G*a (to 1e-6);
//! - the force never exceeds μ|F_n|, and the displacement is truncated at δs,max, so on reversal
//!   the force drops below the cap at once and reaches the opposite cap after a reversal of
//!   exactly 2δs,max;
//! - `reset` forgets the history, and a rigid turn of the normal keeps |F_t| and keeps F_t in the
//!   tangent plane.
//!
//! Through the engine (`Simulation::from_setup`, two spheres or a sphere and a wall, no
//! gravity): a contact that separates and touches again starts from zero tangential history;
//! and a touching pair in rigid rotation (v_i = Ω × (x_i − c), ω_i = Ω) feels no tangential force
//! (|F_t| < 1e-6 |F_n|), while a spin off by the lever error δn/2R would be detected.

use scree_config::SceneSetup;
use scree_contact::{ContactLaw, ContactPoint, ContactProbe, WallMaterials};
use scree_core::{ParticleInit, Particles, Real, Vec3};
use scree_engine::Simulation;
use scree_testkit::chung_ooi;
use scree_testkit::elastic::{effective_modulus, effective_shear_modulus, sphere_mass};
use scree_testkit::hertz::{HertzImpact, contact_radius};
use scree_testkit::mindlin::{
    full_slip_displacement, initial_tangential_stiffness, monotonic_tangential_force,
    slip_displacement_max,
};
use scree_tests::{
    BASE, BASE_RADIUS, ImpactSpec, Target, bisect, by_id, geometry, rel, zhou_contact,
};
use scree_walls::{Wall, WallShape};

/// The law of `contact` (a `[contact]` table), parsed as a trait object.
fn law(contact: &str) -> Box<dyn ContactLaw> {
    toml::from_str(contact).unwrap_or_else(|e| panic!("{e}\n{contact}"))
}

/// One contact of the probe tests: the probe and its independent reference values.
struct ProbeCase {
    name: String,
    probe: Box<dyn ContactProbe>,
    mu: Real,
    /// Hertz configuration (E*, R*; m* unused by the law's tangential part).
    hertz: HertzImpact,
    /// Mindlin's G*, Pa.
    g_star: Real,
}

impl ProbeCase {
    fn contact(&self, overlap: Real, velocity: Vec3, normal: Vec3) -> ContactPoint {
        ContactPoint {
            normal,
            overlap,
            velocity,
            effective_radius: self.hertz.effective_radius,
            effective_mass: self.hertz.effective_mass,
        }
    }

    /// Force after one step of slip `slip` (m, along x, normal y) from a fresh history.
    fn one_step(&mut self, overlap: Real, slip: Real) -> (Real, Vec3) {
        self.probe.reset();
        let dt = 1e-6;
        let c = self.contact(overlap, Vec3::new(slip / dt, 0.0, 0.0), Vec3::Y);
        let f = self.probe.force(&c, dt);
        (f.normal, f.tangential)
    }

    /// Mindlin's δs,max at `overlap` with the Hertz force.
    fn slip_limit(&self, overlap: Real) -> Real {
        let a = contact_radius(self.hertz.effective_radius, overlap);
        full_slip_displacement(self.mu, self.hertz.force(overlap), self.g_star, a)
    }
}

/// Probe cases: base and glass pairs (μ = 0.5, 0.3), their walls of the same material, and a
/// glass sphere on an aluminium-alloy wall (dissimilar materials).
fn probe_cases() -> Vec<ProbeCase> {
    let mut out = Vec::new();
    for (m, r, mu) in [
        (BASE, BASE_RADIUS, 0.5),
        (chung_ooi::GLASS, chung_ooi::TEST1_RADIUS, 0.3),
    ] {
        let built = law(&zhou_contact(m, mu, 0.0, 0.0))
            .build(&WallMaterials::plain(1))
            .unwrap();
        let g = effective_shear_modulus(m.young, m.poisson, m.young, m.poisson);
        out.push(ProbeCase {
            name: format!("pair E = {:e}", m.young),
            probe: built.pair_probe(),
            mu,
            hertz: HertzImpact::particle_particle(m.young, m.poisson, r, m.density),
            g_star: g,
        });
        out.push(ProbeCase {
            name: format!("same-material wall E = {:e}", m.young),
            probe: built.wall_probe(0).expect("one wall"),
            mu,
            hertz: HertzImpact::particle_wall_same(m.young, m.poisson, r, m.density),
            g_star: g,
        });
    }
    let (m, w) = (chung_ooi::GLASS, chung_ooi::ALUMINIUM_ALLOY);
    let text = zhou_contact(m, 0.4, 0.0, 0.0)
        + &format!(
            "[wall]\nyoung_modulus = {:e}\npoisson_ratio = {:e}\n",
            w.young, w.poisson
        );
    let r = chung_ooi::TEST1_RADIUS;
    out.push(ProbeCase {
        name: "glass on Al-alloy wall".into(),
        probe: law(&text)
            .build(&WallMaterials::plain(1))
            .unwrap()
            .wall_probe(0)
            .expect("one wall"),
        mu: 0.4,
        hertz: HertzImpact {
            effective_modulus: effective_modulus(m.young, m.poisson, w.young, w.poisson),
            effective_radius: r,
            effective_mass: sphere_mass(r, m.density),
        },
        g_star: effective_shear_modulus(m.young, m.poisson, w.young, w.poisson),
    });
    out
}

/// Overlaps of the probe tests: 0.1 % and 1 % of the effective radius.
fn overlaps(c: &ProbeCase) -> [Real; 2] {
    [1e-3, 1e-2].map(|f| f * c.hertz.effective_radius)
}

#[test]
fn slip_limit_loading_curve_and_initial_slope_are_mindlin() {
    let (mut worst_limit, mut worst_curve, mut worst_slope) =
        (0.0 as Real, 0.0 as Real, 0.0 as Real);
    for mut c in probe_cases() {
        for dn in overlaps(&c) {
            let reference = c.slip_limit(dn);
            let (fnorm, _) = c.one_step(dn, 0.0);
            assert!(rel(fnorm, c.hertz.force(dn)) < 1e-12, "{}: F_n", c.name);
            let cap = c.mu * fnorm;
            // Where the force first reaches the cap (the deficit there is x^{3/2} ≈ 1e-13).
            let limit = bisect(0.5 * reference, 2.0 * reference, |d| {
                c.one_step(dn, d).1.length() - cap * (1.0 - 1e-13)
            });
            worst_limit = worst_limit.max(rel(limit, reference));
            assert!(
                rel(limit, reference) < 1e-6,
                "{} δn = {dn:e}: δs,max {limit:e} vs 3μFn/(16G*a) = {reference:e}",
                c.name
            );
            for frac in [0.05, 0.3, 0.6, 0.9, 0.99] {
                let d = frac * reference;
                let (_, ft) = c.one_step(dn, d);
                let theory = monotonic_tangential_force(c.mu, fnorm, d, reference);
                worst_curve = worst_curve.max(rel(ft.length(), theory));
                assert!(rel(ft.length(), theory) < 1e-9, "{} at {frac}", c.name);
                assert!(ft.x < 0.0 && ft.y == 0.0 && ft.z == 0.0, "opposes the slip");
            }
            let d = 1e-7 * reference;
            let slope = c.one_step(dn, d).1.length() / d;
            let kt0 = initial_tangential_stiffness(
                c.g_star,
                contact_radius(c.hertz.effective_radius, dn),
            );
            worst_slope = worst_slope.max(rel(slope, kt0));
            assert!(
                rel(slope, kt0) < 1e-6,
                "{}: slope {slope} vs 8G*a {kt0}",
                c.name
            );
        }
    }
    // Zhou's form of the limit for identical materials (reference §1.3).
    let d = slip_displacement_max(0.5, BASE.poisson, 1e-5);
    assert!(rel(d, 7.5e-6) < 1e-12);
    println!(
        "Mindlin: δs,max {worst_limit:.1e}, loading curve {worst_curve:.1e}, slope 8G*a {worst_slope:.1e}"
    );
}

#[test]
fn force_is_capped_and_the_displacement_truncated() {
    for mut c in probe_cases() {
        let dn = overlaps(&c)[1];
        let limit = c.slip_limit(dn);
        let cap = c.mu * c.hertz.force(dn);
        let dt = 1e-6;
        let push = |c: &mut ProbeCase, slip: Real| {
            let contact = c.contact(dn, Vec3::new(slip / dt, 0.0, 0.0), Vec3::Y);
            c.probe.force(&contact, dt).tangential
        };
        c.probe.reset();
        // Load to 5 δs,max in steps of δs,max/10: never above the cap, at the cap beyond δs,max.
        let mut f = Vec3::ZERO;
        for k in 1..=50 {
            f = push(&mut c, 0.1 * limit);
            assert!(f.length() <= cap * (1.0 + 1e-12), "{}: step {k}", c.name);
            if k > 10 {
                assert!(
                    rel(f.length(), cap) < 1e-12,
                    "{}: sliding at step {k}",
                    c.name
                );
            }
        }
        assert!(f.x < 0.0);
        // Reverse by δs,max/100: truncated at δs,max, the force leaves the cap at once.
        let f = push(&mut c, -0.01 * limit);
        let expected = monotonic_tangential_force(c.mu, cap / c.mu, 0.99 * limit, limit);
        assert!(
            rel(f.length(), expected) < 1e-9,
            "{}: {f} vs {expected}",
            c.name
        );
        assert!(f.x < 0.0 && f.length() < cap * (1.0 - 5e-4));
        // Reverse further to 1.98 δs,max in all: the force is now along +x, below the cap.
        let f = push(&mut c, -1.97 * limit);
        assert!(
            f.x > 0.0 && f.length() < cap * (1.0 - 1e-4),
            "{}: {f}",
            c.name
        );
        // And at 2.01 δs,max it is at the opposite cap.
        let f = push(&mut c, -0.03 * limit);
        assert!(f.x > 0.0 && rel(f.length(), cap) < 1e-12, "{}: {f}", c.name);
        // Reset forgets: a tiny slip gives the initial slope, not the cap.
        c.probe.reset();
        let f = push(&mut c, 1e-7 * limit);
        let kt0 =
            initial_tangential_stiffness(c.g_star, contact_radius(c.hertz.effective_radius, dn));
        assert!(
            rel(f.length(), kt0 * 1e-7 * limit) < 1e-6,
            "{}: after reset",
            c.name
        );
    }
}

#[test]
fn rigid_turn_of_the_normal_keeps_the_force() {
    for mut c in probe_cases() {
        let dn = overlaps(&c)[0];
        let limit = c.slip_limit(dn);
        let (_, f0) = c.one_step(dn, 0.5 * limit);
        // Turn the normal by 0.3 rad about z with no slip: |F_t| stays, F_t stays tangent.
        for k in 1..=3 {
            let a = 0.1 * k as Real;
            let n = Vec3::new(-a.sin(), a.cos(), 0.0);
            let contact = c.contact(dn, Vec3::ZERO, n);
            let f = c.probe.force(&contact, 1e-6);
            assert!(
                rel(f.tangential.length(), f0.length()) < 1e-12,
                "{}",
                c.name
            );
            assert!(
                f.tangential.dot(n).abs() < 1e-12 * f0.length(),
                "{}",
                c.name
            );
        }
    }
}

/// A config of base-material spheres (μ = 0.5, no rolling friction, η_n = 1e-6 s) with
/// dt = 2e-7 s, used with `Simulation::from_setup`.
fn base_config() -> scree_config::SceneConfig {
    let mut s = ImpactSpec::normal(
        Target::Sphere,
        BASE,
        BASE_RADIUS,
        0.1,
        zhou_contact(BASE, 0.5, 0.0, 1e-6),
    );
    s.dt = Some(2e-7);
    s.config()
}

fn sphere(position: Vec3, velocity: Vec3, spin: Vec3) -> ParticleInit {
    ParticleInit {
        position,
        velocity,
        angular_velocity: spin,
        radius: BASE_RADIUS,
        density: BASE.density,
    }
}

fn setup(spheres: &[ParticleInit], walls: Vec<Wall>) -> SceneSetup {
    let mut particles = Particles::default();
    for s in spheres {
        particles.push(*s);
    }
    SceneSetup {
        particles,
        walls,
        gravity: Vec3::ZERO,
        periodic: Default::default(),
        glued: Default::default(),
    }
}

/// |F_t| and |F_n| on sphere 0 in the last step, with the normal `n` of that step.
fn split(sim: &Simulation, n: Vec3) -> (Real, Real) {
    let (f, _, _) = scree_tests::loads_of(sim, 0);
    let fnorm = f.dot(n);
    ((f - fnorm * n).length(), fnorm.abs())
}

#[test]
fn engine_forgets_the_history_when_a_contact_opens() {
    let (r, d0, u) = (BASE_RADIUS, 1e-5, 0.05);
    let floor = Wall::fixed(
        "floor",
        WallShape::Plane {
            point: Vec3::ZERO,
            normal: Vec3::Y,
        },
    );
    let cases = [
        (
            "pair",
            setup(
                &[
                    sphere(Vec3::new(0.0, r - 0.5 * d0, 0.0), Vec3::X * u, Vec3::ZERO),
                    sphere(Vec3::new(0.0, -r + 0.5 * d0, 0.0), -Vec3::X * u, Vec3::ZERO),
                ],
                vec![],
            ),
        ),
        (
            "wall",
            setup(
                &[sphere(
                    Vec3::new(0.0, r - d0, 0.0),
                    Vec3::X * 2.0 * u,
                    Vec3::ZERO,
                )],
                vec![floor],
            ),
        ),
    ];
    for (name, s) in cases {
        let mut sim = Simulation::from_setup(&base_config(), s).unwrap();
        // Phase 1: sliding contact pushed open by the normal force; the history fills up.
        let mut sliding = 0.0 as Real;
        let mut separated = false;
        for _ in 0..20_000 {
            let (n, overlap) = geometry(&by_id(sim.particles()));
            sim.step();
            if overlap <= 0.0 {
                separated = true;
                break;
            }
            let (ft, fnorm) = split(&sim, n);
            sliding = sliding.max(ft / fnorm);
        }
        assert!(separated, "{name}: did not separate");
        assert!(
            sliding > 0.49,
            "{name}: history built up, |Ft|/|Fn| = {sliding}"
        );
        // Phase 2: send the bodies back along the normal without spin or tangential motion.
        let (n, overlap) = geometry(&by_id(sim.particles()));
        assert!(
            overlap < 0.0 && overlap > -1e-7,
            "{name}: just apart ({overlap})"
        );
        {
            let w = 0.02;
            let mut p = sim.particles_mut();
            let slot = p.slot_of_id();
            for (id, sign) in [(0usize, -1.0), (1, 1.0)] {
                let Some(&s) = slot.get(id) else { continue };
                let s = s as usize;
                let inv_mass = p.velocity[s].w;
                p.velocity[s] = (sign * w * n).extend(inv_mass);
                let inv_inertia = p.angular_velocity[s].w;
                p.angular_velocity[s] = Vec3::ZERO.extend(inv_inertia);
            }
        }
        let mut touched = 0;
        for _ in 0..100 {
            let (n, overlap) = geometry(&by_id(sim.particles()));
            sim.step();
            if overlap > 0.0 {
                touched += 1;
                let (ft, fnorm) = split(&sim, n);
                assert!(fnorm > 0.0);
                assert!(
                    ft < 1e-9 * fnorm,
                    "{name}: re-touching contact starts from zero: |Ft|/|Fn| = {}",
                    ft / fnorm
                );
            }
        }
        assert!(touched > 10, "{name}: touched again ({touched} steps)");
    }
}

/// Steps a touching base-material pair in rigid rotation Ω about its midpoint c for `steps`
/// steps, with spins `spin_factor`·Ω; returns the largest |F_t|/|F_n|.
fn rigid_rotation(spin_factor: Real, steps: usize) -> Real {
    let (r, d0) = (BASE_RADIUS, 1e-5);
    let c = Vec3::new(1e-3, -2e-3, 0.5e-3);
    let u = Vec3::new(1.0, 0.3, -0.2).normalize();
    let omega = 0.5 * Vec3::new(0.2, 1.0, 0.7).normalize();
    let x = [c + (r - 0.5 * d0) * u, c - (r - 0.5 * d0) * u];
    let spheres = x.map(|xi| sphere(xi, omega.cross(xi - c), spin_factor * omega));
    let mut sim = Simulation::from_setup(&base_config(), setup(&spheres, vec![])).unwrap();
    let mut worst = 0.0 as Real;
    for _ in 0..steps {
        let (n, overlap) = geometry(&by_id(sim.particles()));
        sim.step();
        assert!(overlap > 0.9 * d0, "still touching: {overlap}");
        let (ft, fnorm) = split(&sim, n);
        worst = worst.max(ft / fnorm);
    }
    worst
}

#[test]
fn touching_pair_in_rigid_rotation_feels_no_tangential_force() {
    let worst = rigid_rotation(1.0, 150);
    assert!(worst < 1e-6, "|Ft|/|Fn| = {worst}");
    // The lever R − δn/2 matters: spins off by δn/(2R) (what a lever R would imply) are seen.
    let off = rigid_rotation(1.0 - 1e-5 / (2.0 * BASE_RADIUS), 150);
    assert!(off > 3e-6, "a lever error would show: |Ft|/|Fn| = {off}");
    println!("rigid rotation: |Ft|/|Fn| ≤ {worst:.2e} (lever-error control {off:.2e})");
}
