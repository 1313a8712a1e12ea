//! Chung & Ooi (2011) benchmark tests for DEM codes at the particle-impact level (Granular
//! Matter 13:643–656, doi:10.1007/s10035-011-0277-0): the published test parameters of tests
//! 1, 2 and 4, plus the rigid-body formulas that the sliding branch of an oblique impact and a
//! rolling sphere must follow (reference document §8, steps 4, 5 and 8).
//!
//! The reference document lists no tabulated outputs of these tests, so scree's tests compare
//! the engine against Hertz theory ([`crate::hertz`]) with these materials, not against the
//! paper's figures. The parameter values here are the published test parameters as transcribed
//! in Yade's Chung & Ooi benchmark scripts (Angelidakis, Chareyre & Caulk 2023) and in PySPH's
//! DEM benchmark examples, which agree with each other; check them against the paper's
//! Table 1 before relying on a fourth significant figure.
//!
//! Test 1 is the elastic normal impact of two identical spheres (each moving at 10 m/s towards
//! the other); test 2 the elastic normal impact of a sphere on a rigid plane; test 4 the oblique
//! impact of a sphere on a rigid plane at constant speed and varying incidence angle.

use crate::Real;
use crate::hertz::HertzImpact;

/// An isotropic elastic sphere material (SI units).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Material {
    /// Young's modulus Y in Pa.
    pub young: Real,
    /// Poisson's ratio σ (dimensionless).
    pub poisson: Real,
    /// Density ρ in kg/m³.
    pub density: Real,
}

/// Glass of Chung & Ooi (2011) test 1: Y = 4.8e10 Pa, σ = 0.20, ρ = 2800 kg/m³.
pub const GLASS: Material = Material {
    young: 4.8e10,
    poisson: 0.20,
    density: 2800.0,
};
/// Limestone of Chung & Ooi (2011) test 1: Y = 2.0e10 Pa, σ = 0.25, ρ = 2500 kg/m³.
pub const LIMESTONE: Material = Material {
    young: 2.0e10,
    poisson: 0.25,
    density: 2500.0,
};
/// Aluminium alloy of Chung & Ooi (2011) test 2: Y = 7.0e10 Pa, σ = 0.30, ρ = 2699 kg/m³.
pub const ALUMINIUM_ALLOY: Material = Material {
    young: 7.0e10,
    poisson: 0.30,
    density: 2699.0,
};
/// Magnesium alloy of Chung & Ooi (2011) test 2: Y = 4.0e10 Pa, σ = 0.35, ρ = 1800 kg/m³.
pub const MAGNESIUM_ALLOY: Material = Material {
    young: 4.0e10,
    poisson: 0.35,
    density: 1800.0,
};
/// Aluminium oxide of Chung & Ooi (2011) test 4 (after Kharaz, Gorham & Salman 2001):
/// Y = 3.8e11 Pa, σ = 0.23, ρ = 4000 kg/m³.
pub const ALUMINIUM_OXIDE: Material = Material {
    young: 3.8e11,
    poisson: 0.23,
    density: 4000.0,
};

/// Sphere radius of Chung & Ooi (2011) test 1, in m.
pub const TEST1_RADIUS: Real = 0.010;
/// Speed of *each* sphere towards the other in Chung & Ooi (2011) test 1, in m/s.
pub const TEST1_SPEED: Real = 10.0;
/// Relative normal speed of the two spheres in test 1, 2 × [`TEST1_SPEED`], in m/s.
pub const TEST1_RELATIVE_SPEED: Real = 2.0 * TEST1_SPEED;
/// Sphere radius of Chung & Ooi (2011) test 2, in m.
pub const TEST2_RADIUS: Real = 0.10;
/// Impact speed of the sphere on the rigid plane in Chung & Ooi (2011) test 2, in m/s.
pub const TEST2_SPEED: Real = 0.2;
/// Sphere radius of Chung & Ooi (2011) test 4, in m.
pub const TEST4_RADIUS: Real = 0.0025;
/// Resultant impact speed of Chung & Ooi (2011) test 4, in m/s.
pub const TEST4_SPEED: Real = 3.9;
/// Sliding friction coefficient of Chung & Ooi (2011) test 4 (dimensionless).
pub const TEST4_FRICTION: Real = 0.092;
/// Normal coefficient of restitution of Chung & Ooi (2011) test 4 (dimensionless).
pub const TEST4_RESTITUTION: Real = 0.98;

/// Hertz configuration of Chung & Ooi (2011) test 1: two identical spheres of `material`
/// with radius [`TEST1_RADIUS`] (E* = E/2, R* = R/2, m* = m/2); impact at
/// [`TEST1_RELATIVE_SPEED`].
pub fn test1_impact(material: Material) -> HertzImpact {
    HertzImpact::particle_particle(
        material.young,
        material.poisson,
        TEST1_RADIUS,
        material.density,
    )
}

/// Hertz configuration of Chung & Ooi (2011) test 2: a sphere of `material` with radius
/// [`TEST2_RADIUS`] on a rigid plane (E* = E, R* = R, m* = m); impact at [`TEST2_SPEED`].
pub fn test2_impact(material: Material) -> HertzImpact {
    HertzImpact::particle_wall_rigid(
        material.young,
        material.poisson,
        TEST2_RADIUS,
        material.density,
    )
}

/// Change of the centre-of-mass tangential velocity, μ(1+e)v_n in m/s, of a sphere that slides
/// throughout an oblique impact on a fixed plane (Coulomb friction with coefficient `mu`,
/// normal restitution `restitution`, incident normal speed `normal_speed` in m/s). Rigid-body
/// impact theory (Maw, Barber & Fawcett 1976; Chung & Ooi 2011, test 4; reference §8 step 5).
pub fn sliding_tangential_velocity_change(mu: Real, restitution: Real, normal_speed: Real) -> Real {
    mu * (1.0 + restitution) * normal_speed
}

/// Rebound spin (5/2)μ(1+e)v_n/R in rad/s of an initially non-spinning solid sphere of radius
/// `radius` (m) that slides throughout an oblique impact on a fixed plane (friction `mu`,
/// restitution `restitution`, incident normal speed `normal_speed` in m/s); I = (2/5)mR².
/// Rigid-body impact theory (Chung & Ooi 2011, test 4; reference document §8 step 5).
pub fn sliding_rebound_spin(mu: Real, restitution: Real, normal_speed: Real, radius: Real) -> Real {
    2.5 * mu * (1.0 + restitution) * normal_speed / radius
}

/// Gross-sliding threshold (7/2)μ(1+e) (dimensionless) on v_t/v_n = tan θ (θ from the normal)
/// for an initially non-spinning solid sphere on a fixed plane: at and above it the contact
/// point slides throughout the impact and [`sliding_tangential_velocity_change`] and
/// [`sliding_rebound_spin`] apply. Rigid-body impact theory (Maw, Barber & Fawcett 1976);
/// ≈ 32.5° for test 4's aluminium oxide, between the reference's microslip (θ < 30°) and
/// sliding (θ ≥ 35°) branches (§8 step 5).
pub fn gross_sliding_threshold(mu: Real, restitution: Real) -> Real {
    3.5 * mu * (1.0 + restitution)
}

/// Angular acceleration dω/dt = −(5/7) μ_r g / R in rad/s² of a solid sphere of radius `radius`
/// (m) rolling without slip on a flat wall under gravity `gravity` (m/s²), with the rolling
/// resistance torque M_r = μ_r R m g (μ_r dimensionless, the Qi/Zhou form of reference §4.3).
/// Rigid-body dynamics with I = (2/5)mR² (reference document §8 step 8).
pub fn rolling_angular_acceleration(mu_r: Real, gravity: Real, radius: Real) -> Real {
    -5.0 / 7.0 * mu_r * gravity / radius
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::elastic::{effective_modulus, sphere_mass};
    use crate::hertz::hertz_time_prefactor;
    use crate::rel;

    /// Tests 1 and 2 against Hertz theory: the contact time by the closed form
    /// 2.868 (m*²/(R*E*²v))^{1/5} (reference §3.1) equals C_t δ_max/v, the elastic work at
    /// δ_max equals the kinetic energy, and the strain δ_max/R stays below 5 % (under the 6–7 %
    /// of the reference's base case, §1.2).
    #[test]
    fn tests_1_and_2_are_hertzian() {
        let cases = [
            (
                "glass",
                test1_impact(GLASS),
                TEST1_RELATIVE_SPEED,
                TEST1_RADIUS,
            ),
            (
                "limestone",
                test1_impact(LIMESTONE),
                TEST1_RELATIVE_SPEED,
                TEST1_RADIUS,
            ),
            (
                "Al alloy",
                test2_impact(ALUMINIUM_ALLOY),
                TEST2_SPEED,
                TEST2_RADIUS,
            ),
            (
                "Mg alloy",
                test2_impact(MAGNESIUM_ALLOY),
                TEST2_SPEED,
                TEST2_RADIUS,
            ),
        ];
        for (name, h, v, r) in cases {
            let closed = 2.868
                * (h.effective_mass.powi(2)
                    / (h.effective_radius * h.effective_modulus.powi(2) * v))
                    .powf(0.2);
            assert!(rel(h.contact_time(v), closed) < 2e-4, "{name}");
            assert!(rel(hertz_time_prefactor(), 2.868) < 2e-4);
            let d = h.max_overlap(v);
            let work = 0.4 * h.stiffness() * d.powf(2.5);
            assert!(rel(work, 0.5 * h.effective_mass * v * v) < 1e-12, "{name}");
            assert!(d / r < 0.05, "{name}: δmax/R = {}", d / r);
        }
        // Test 1 glass: E* = E/2 = 2.5e10 Pa, R* = 5 mm, m* = m/2.
        let g = test1_impact(GLASS);
        assert!(rel(g.effective_modulus, 2.5e10) < 1e-12);
        assert!(rel(g.effective_radius, 0.005) < 1e-12);
        assert!(rel(g.effective_mass, sphere_mass(0.010, 2800.0) / 2.0) < 1e-12);
    }

    /// Test 2's plane as Yade models it (a wall 1000 times stiffer than the sphere) is rigid to
    /// better than 0.1 % in E*, hence in δ_max, F_max and t_c.
    #[test]
    fn test2_plane_is_rigid() {
        for m in [ALUMINIUM_ALLOY, MAGNESIUM_ALLOY] {
            let stiff = effective_modulus(m.young, m.poisson, 1000.0 * m.young, m.poisson);
            assert!(rel(stiff, test2_impact(m).effective_modulus) < 1e-3);
        }
    }

    /// Sliding formulas against an impulse balance: J_n = m(1+e)v_n, J_t = μJ_n,
    /// Δv_t = J_t/m, Δω = J_t R / ((2/5)mR²); at the threshold the contact point ends at rest.
    #[test]
    fn sliding_impact_impulses() {
        let (mu, e, r) = (TEST4_FRICTION, TEST4_RESTITUTION, TEST4_RADIUS);
        let m = sphere_mass(r, ALUMINIUM_OXIDE.density);
        for theta_deg in [35.0_f64, 45.0, 60.0, 80.0] {
            let th = theta_deg.to_radians();
            let (vn, vt) = (TEST4_SPEED * th.cos(), TEST4_SPEED * th.sin());
            assert!(vt / vn >= gross_sliding_threshold(mu, e));
            let jt = mu * m * (1.0 + e) * vn;
            let dv = jt / m;
            let dw = jt * r / (0.4 * m * r * r);
            assert!(rel(sliding_tangential_velocity_change(mu, e, vn), dv) < 1e-12);
            assert!(rel(sliding_rebound_spin(mu, e, vn, r), dw) < 1e-12);
            // Contact-point slip stays in the incident direction (still sliding at the end).
            assert!(vt - dv - r * dw >= 0.0);
        }
        // At the threshold the slip of the contact point just vanishes at the end of impact.
        let vn = 1.0;
        let vt = gross_sliding_threshold(mu, e) * vn;
        let slip = vt
            - sliding_tangential_velocity_change(mu, e, vn)
            - r * sliding_rebound_spin(mu, e, vn, r);
        assert!(slip.abs() < 1e-14);
        // Reference §8 step 5: sliding for θ ≥ 35°, microslip below 30° (aluminium oxide).
        let theta_star = gross_sliding_threshold(mu, e).atan().to_degrees();
        assert!(theta_star > 30.0 && theta_star < 35.0, "{theta_star}");
    }

    /// Rolling without slip against Newton–Euler: m a = −f, I α = f R − μ_r R m g with a = α R
    /// (f the friction force on the sphere at the contact); reference §4.3 base μ_r = 0.002,
    /// R = 1.5 mm.
    #[test]
    fn rolling_deceleration_newton_euler() {
        let (mu_r, g, r, rho) = (0.002, 9.81, 1.5e-3, 2500.0);
        let m = sphere_mass(r, rho);
        let i = 0.4 * m * r * r;
        // Substitute f = −m α R into I α = f R − M_r: (I + m R²) α = −M_r.
        let m_r = mu_r * r * m * g;
        let alpha = -m_r / (i + m * r * r);
        assert!(rel(rolling_angular_acceleration(mu_r, g, r), alpha) < 1e-12);
        // −(5/7)(0.002)(9.81)/(1.5e-3) = −9.343 rad/s².
        assert!((rolling_angular_acceleration(mu_r, g, r) + 9.343).abs() < 1e-3);
    }
}
