//! Rolling friction against rigid-body dynamics (reference §4.3 and §8 step 8).
//!
//! A base-material sphere rolls without slip on the plane y = 0 under gravity −y, with the
//! rolling-resistance torque M_r = μr·R·|F_n| (μr = 0.1). Newton–Euler with I = (2/5)mR² and
//! v = ωR gives a constant angular deceleration dω/dt = −(5/7)μr g/R
//! (`scree_testkit::chung_ooi::rolling_angular_acceleration`); the engine's, fitted by least
//! squares over the middle 60 % of the roll, must match it to 1 %. The sphere must then come to
//! rest and stay there: the spin never reverses and stays ≈ 0 after stopping (the integrator
//! caps the rolling torque so that it never reverses a spin).
//!
//! The sphere is placed at the Hertz equilibrium overlap (m g = k δ^{3/2}, k of the
//! same-material wall), settles there without motion, and is then given v = ω (R − δ/2)
//! (no slip at the contact point, which the engine puts at the middle of the overlap).

use scree_config::SceneSetup;
use scree_core::{ParticleInit, Particles, Real, Vec3};
use scree_engine::Simulation;
use scree_testkit::chung_ooi::rolling_angular_acceleration;
use scree_testkit::elastic::effective_shear_modulus;
use scree_testkit::hertz::{HertzImpact, contact_radius};
use scree_testkit::mindlin::initial_tangential_stiffness;
use scree_tests::{BASE, BASE_RADIUS, ImpactSpec, Target, by_id, rel, zhou_contact};
use scree_walls::{Wall, WallShape};

const G: Real = 9.81;
const MU_R: Real = 0.1;
const DT: Real = 5e-6;

#[test]
fn rolling_sphere_decelerates_at_five_sevenths_mu_r_g_over_r() {
    let r = BASE_RADIUS;
    let h = HertzImpact::particle_wall_same(BASE.young, BASE.poisson, r, BASE.density);
    let delta = (h.effective_mass * G / h.stiffness()).powf(2.0 / 3.0);
    let mut spec = ImpactSpec::normal(
        Target::Wall,
        BASE,
        r,
        0.01,
        zhou_contact(BASE, 0.5, MU_R, 1e-6),
    );
    spec.dt = Some(DT);
    let mut particles = Particles::default();
    particles.push(ParticleInit {
        position: Vec3::new(0.0, r - delta, 0.0),
        velocity: Vec3::ZERO,
        angular_velocity: Vec3::ZERO,
        radius: r,
        density: BASE.density,
    });
    let setup = SceneSetup {
        particles,
        walls: vec![Wall::fixed(
            "floor",
            WallShape::Plane {
                point: Vec3::ZERO,
                normal: Vec3::Y,
            },
        )],
        gravity: Vec3::new(0.0, -G, 0.0),
        periodic: Default::default(),
        glued: Default::default(),
    };
    let mut sim = Simulation::from_setup(&spec.config(), setup).unwrap();
    // Settle at rest (the sphere starts at the equilibrium overlap).
    sim.run(2000);
    let s = by_id(sim.particles())[0];
    assert!(
        s.velocity.length() < 1e-4 && s.spin.length() < 1e-6,
        "{s:?}"
    );
    assert!(
        rel(s.radius - s.position.y, delta) < 0.01,
        "at the equilibrium overlap"
    );

    // Roll in +x: ω_z = −v/(R − δ/2).
    let v0 = 0.02;
    let w0 = v0 / (r - 0.5 * delta);
    {
        let mut p = sim.particles_mut();
        let (iv, iw) = (p.velocity[0].w, p.angular_velocity[0].w);
        p.velocity[0] = Vec3::new(v0, 0.0, 0.0).extend(iv);
        p.angular_velocity[0] = Vec3::new(0.0, 0.0, -w0).extend(iw);
    }
    let alpha = rolling_angular_acceleration(MU_R, G, r);
    let t_stop = w0 / -alpha;
    let steps = (1.5 * t_stop / DT) as usize;
    let (mut spin, mut speed) = (Vec::with_capacity(steps), Vec::with_capacity(steps));
    for _ in 0..steps {
        sim.step();
        let s = by_id(sim.particles())[0];
        spin.push(s.spin);
        speed.push(s.velocity.x);
    }
    // Least-squares slope of |ω| over 20–80 % of the theoretical stopping time.
    let (a, b) = ((0.2 * t_stop / DT) as usize, (0.8 * t_stop / DT) as usize);
    let pts: Vec<(Real, Real)> = (a..b).map(|k| ((k + 1) as Real * DT, -spin[k].z)).collect();
    let n = pts.len() as Real;
    let (mt, mw) = (
        pts.iter().map(|p| p.0).sum::<Real>() / n,
        pts.iter().map(|p| p.1).sum::<Real>() / n,
    );
    let slope = pts.iter().map(|p| (p.0 - mt) * (p.1 - mw)).sum::<Real>()
        / pts.iter().map(|p| (p.0 - mt).powi(2)).sum::<Real>();
    println!(
        "rolling: dω/dt = {slope:.4} rad/s² vs −(5/7)μr g/R = {alpha:.4} ({:.2e})",
        rel(slope, alpha)
    );
    assert!(rel(slope, alpha) < 0.01, "dω/dt = {slope} vs {alpha}");
    // Comes to rest and stays there: no reversal, ≈ 0 after stopping.
    let tol = 1e-9 * w0;
    let reversed = spin.iter().map(|w| w.z).fold(Real::MIN, Real::max);
    let stop = spin
        .iter()
        .position(|w| w.length() <= tol)
        .expect("the sphere stops");
    let after = spin[stop..].iter().map(|w| w.length()).fold(0.0, Real::max);
    println!(
        "rolling: stopped at {:.4} s (theory {t_stop:.4} s); largest reversed spin {reversed:.2e} rad/s, largest |ω| after stopping {after:.2e} rad/s (ω0 = {w0:.2} rad/s)",
        (stop + 1) as Real * DT
    );
    assert!(reversed <= tol, "the spin reversed: ω_z = {reversed}");
    assert!(after <= tol, "|ω| after stopping: {after}");
    assert!(rel((stop + 1) as Real * DT, t_stop) < 0.03);
    // The centre is then held by the tangential spring alone, which this law does not damp
    // (reference §4.2): it oscillates about rest with the amplitude f/√(k_t m) that releasing
    // the rolling friction force f = (5/7)μr m g from k_t = 8G*a gives.
    let m = h.effective_mass;
    let g_star = effective_shear_modulus(BASE.young, BASE.poisson, BASE.young, BASE.poisson);
    let kt = initial_tangential_stiffness(g_star, contact_radius(r, delta));
    let amplitude = 5.0 / 7.0 * MU_R * m * G / (kt * m).sqrt();
    let drift = speed[stop..].iter().map(|v| v.abs()).fold(0.0, Real::max);
    println!(
        "rolling: centre speed after stopping ≤ {drift:.2e} m/s (spring amplitude {amplitude:.2e})"
    );
    assert!(drift < 1.5 * amplitude && drift < 0.02 * v0, "{drift}");
}
