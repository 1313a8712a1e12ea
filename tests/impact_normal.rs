//! Normal impacts against Hertz theory (Johnson 1985) and the viscoelastic restitution of the
//! contact ODE (Brilliantov et al. 1996; Schwager & Pöschel 2008).

use scree_testkit::hertz::HertzImpact;
use scree_tests::{config_file, impact, rel};

#[test]
fn base_wall_impact_matches_elastic_hertz() {
    let text = config_file("impact/base_wall.toml");
    let r = impact(&text, &["contact.normal_damping=0.0"]);
    let h = HertzImpact::particle_wall_same(1.0e7, 0.5, 0.0015, 2500.0);
    assert!(
        rel(r.max_overlap_m, h.max_overlap(1.0)) < 5e-3,
        "{} vs {}",
        r.max_overlap_m,
        h.max_overlap(1.0)
    );
    assert!(rel(r.max_normal_force_n, h.max_force(1.0)) < 5e-3);
    assert!(rel(r.contact_duration_s, h.contact_time(1.0)) < 5e-3);
    assert!((r.restitution_normal - 1.0).abs() < 1e-5);
}
