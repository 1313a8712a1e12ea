//! Oblique and spinning impacts of the `zhou_hertz_mindlin` law against rigid-body impact theory.
//!
//! - Gross sliding (Chung & Ooi 2011, test 4, sliding branch; Maw, Barber & Fawcett 1976): an
//!   aluminium-oxide sphere hits a wall above the gross-sliding threshold
//!   tan θ ≥ (7/2)μ(1+e) (`scree_testkit::chung_ooi::gross_sliding_threshold`), so the contact
//!   slides throughout; the tangential velocity change must be μ(1+e)v_n and the rebound spin
//!   (5/2)μ(1+e)v_n/R (`sliding_tangential_velocity_change`, `sliding_rebound_spin`) to 1 %,
//!   with e the normal restitution measured in the same run. δ_max/R ≤ 0.3 %, so the engine's
//!   lever R − δ/2 is R to better than 0.2 %.
//! - No slip (Chung & Ooi 2011, test 7): two spheres meeting head-on whose spins make their
//!   contact points move together feel no tangential force: each spin is unchanged to 1e-9
//!   relative and no tangential velocity appears. A control run with co-rotating spins (which do
//!   slip) shows the check can fail.

use scree_conformance::against_gross_sliding;
use scree_core::Real;
use scree_engine::Simulation;
use scree_testkit::chung_ooi::{
    TEST4_FRICTION, TEST4_RADIUS, TEST4_SPEED, gross_sliding_threshold,
};
use scree_tests::{by_id, config_file, impact, loads_of, rel, run_through_contact, scene};

#[test]
fn gross_sliding_impact_matches_rigid_body_theory() {
    let text = config_file("impact/chung_ooi_test4_oblique.toml");
    let (mut worst_dv, mut worst_spin) = (0.0 as Real, 0.0 as Real);
    for angle in [40.0 as Real, 45.0, 60.0, 80.0] {
        let r = impact(&text, &[&format!("scene.angle_deg={angle}")]);
        let s = against_gross_sliding(&r, TEST4_SPEED, angle, TEST4_FRICTION, TEST4_RADIUS);
        let ((vn, vt), e) = (s.incoming, s.restitution);
        assert!(e > 0.95 && e < 1.0, "e = {e}");
        assert!(
            vt / vn > 1.1 * gross_sliding_threshold(TEST4_FRICTION, e),
            "{angle}° is not in gross sliding"
        );
        let ((dv, dv_theory), (spin, spin_theory)) = (s.tangential_velocity_change, s.rebound_spin);
        worst_dv = worst_dv.max(rel(dv, dv_theory));
        worst_spin = worst_spin.max(rel(spin, spin_theory));
        assert!(
            rel(dv, dv_theory) < 0.01,
            "{angle}°: Δv_t = {dv} vs μ(1+e)v_n = {dv_theory}"
        );
        assert!(
            rel(spin, spin_theory) < 0.01,
            "{angle}°: ω = {spin} vs (5/2)μ(1+e)v_n/R = {spin_theory}"
        );
    }
    println!(
        "gross sliding: worst deviation of Δv_t {worst_dv:.2e}, of the rebound spin {worst_spin:.2e}"
    );
}

/// Runs the test-7 scene through its contact, with the second sphere's spin multiplied by
/// `second_spin_sign` (−1 as the scene sets it: contact points move together); returns the
/// largest |F_t|/|F_n| seen, and the final states.
fn spinning_pair(second_spin_sign: Real) -> (Real, Vec<scree_tests::State>) {
    let config = scene(&config_file("impact/chung_ooi_test7_spin.toml"), &[]);
    let mut sim = Simulation::new(&config).unwrap();
    if second_spin_sign != -1.0 {
        let mut p = sim.particles_mut();
        let s = p.slot_of_id()[1] as usize;
        p.angular_velocity[s].z *= -second_spin_sign;
    }
    let mut ratio = 0.0 as Real;
    run_through_contact(&mut sim, 100_000, |sim| {
        let (f, _, _) = loads_of(sim, 0);
        if f.y != 0.0 {
            ratio = ratio.max((f.x * f.x + f.z * f.z).sqrt() / f.y.abs());
        }
    });
    (ratio, by_id(sim.particles()))
}

#[test]
fn spinning_pair_with_matching_contact_points_feels_no_tangential_force() {
    let (ratio, s) = spinning_pair(-1.0);
    let (w0, v) = (10.0, 0.2);
    assert!(ratio == 0.0, "tangential force: |F_t|/|F_n| = {ratio}");
    assert!(rel(s[0].spin.z, w0) < 1e-9, "spin 0: {:?}", s[0].spin);
    assert!(rel(s[1].spin.z, -w0) < 1e-9, "spin 1: {:?}", s[1].spin);
    for p in &s {
        assert!(p.spin.x == 0.0 && p.spin.y == 0.0);
        let tangential = (p.velocity.x.powi(2) + p.velocity.z.powi(2)).sqrt();
        assert!(
            tangential <= 1e-12 * v,
            "tangential velocity {:?}",
            p.velocity
        );
        assert!(
            p.velocity.y.abs() > 0.4 * v,
            "the spheres rebound: {:?}",
            p.velocity
        );
    }
    println!(
        "spinning pair: |F_t|/|F_n| max {ratio:e}, spin change {:.1e} / {:.1e}",
        rel(s[0].spin.z, w0),
        rel(s[1].spin.z, -w0)
    );
    // Control: co-rotating spins slip at 2Rω, and the same checks fail.
    let (ratio, s) = spinning_pair(1.0);
    assert!(
        ratio > 0.05,
        "co-rotating spheres slip: |F_t|/|F_n| = {ratio}"
    );
    assert!(rel(s[0].spin.z, w0) > 1e-3);
}
