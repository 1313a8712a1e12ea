//! Mindlin (1949) tangential compliance of a Hertz contact under monotonic tangential loading
//! at constant normal force, and its agreement with Zhou et al.'s (1999) tangential law
//! (reference document §1.2 remarks, §1.3 and §4.2).
//!
//! With a = √(R*δ_n) and 1/G* = (2−ν1)/G1 + (2−ν2)/G2 ([`crate::elastic::effective_shear_modulus`]),
//! full slip is reached at the tangential displacement δ_s,max = 3μF_n/(16G*a); for identical
//! materials (or a sphere on a rigid wall) this equals Zhou's μ(2−σ)/(2(1−σ)) δ_n. The initial
//! tangential stiffness is 8G*a.

use crate::Real;

/// Zhou's full-slip tangential displacement δ_s,max = μ (2−σ)/(2(1−σ)) δ_n in m, from the
/// sliding friction coefficient `mu`, Poisson's ratio `poisson` (one material) and the normal
/// overlap `overlap` (m). Zhou et al. (1999, Physica A 269:536), as used by Qi et al.; equal to
/// [`full_slip_displacement`] for identical spheres and for a sphere on a rigid wall
/// (reference document §1.3).
pub fn slip_displacement_max(mu: Real, poisson: Real, overlap: Real) -> Real {
    mu * (2.0 - poisson) / (2.0 * (1.0 - poisson)) * overlap
}

/// Mindlin's full-slip tangential displacement 3μF_n/(16 G* a) in m, from the friction
/// coefficient `mu`, the normal force `normal_force` (N), the effective shear modulus
/// `effective_shear_modulus` G* (Pa) and the contact radius `contact_radius` a (m).
/// Mindlin (1949); Johnson (1985), eq. 7.42 with the pair compliance of §7.2.
pub fn full_slip_displacement(
    mu: Real,
    normal_force: Real,
    effective_shear_modulus: Real,
    contact_radius: Real,
) -> Real {
    3.0 * mu * normal_force.abs() / (16.0 * effective_shear_modulus * contact_radius)
}

/// Mindlin's initial (no-slip) tangential stiffness k_t0 = 8 G* a in N/m, from the effective
/// shear modulus G* (Pa) and the contact radius a (m). Mindlin (1949); Johnson (1985), eq. 7.40.
pub fn initial_tangential_stiffness(effective_shear_modulus: Real, contact_radius: Real) -> Real {
    8.0 * effective_shear_modulus * contact_radius
}

/// Magnitude of the tangential force of the Mindlin monotonic loading curve,
/// μ|F_n| [1 − (1 − min(|δ_s|, δ*)/δ*)^{3/2}] in N, from the friction coefficient `mu`, the
/// normal force `normal_force` (N), the tangential displacement `displacement` (m) and the
/// full-slip displacement `slip_displacement` δ* (m). Mindlin (1949); Qi/Zhou form,
/// reference document §4.2.
pub fn monotonic_tangential_force(
    mu: Real,
    normal_force: Real,
    displacement: Real,
    slip_displacement: Real,
) -> Real {
    let r = displacement.abs().min(slip_displacement) / slip_displacement;
    mu * normal_force.abs() * (1.0 - (1.0 - r).powf(1.5))
}

/// Ratio k_t0/k_n = 8G*a / (2E*a) = 2(1−σ)/(2−σ) (dimensionless) of the initial tangential
/// to the incremental normal stiffness of a contact between identical materials of Poisson's
/// ratio `poisson` (reference document §1.2 remarks; Mindlin 1949).
pub fn tangential_normal_stiffness_ratio(poisson: Real) -> Real {
    2.0 * (1.0 - poisson) / (2.0 - poisson)
}

/// Ratio ω_t/ω_n = √((7/2) k_t0/k_n) (dimensionless) of the tangential to the normal contact
/// frequency of a solid sphere (tangential effective mass (2/7)m*), for Poisson's ratio
/// `poisson` (reference document §1.2 remarks).
pub fn tangential_normal_frequency_ratio(poisson: Real) -> Real {
    (3.5 * tangential_normal_stiffness_ratio(poisson)).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::base::{NU, Y};
    use crate::elastic::effective_shear_modulus;
    use crate::hertz::{HertzImpact, contact_radius};
    use crate::rel;
    const MU: Real = 0.5;
    const DN: Real = 1e-5;

    /// Reference §1.3: at δ_n = 1e-5 m, μ = 0.5, σ = 0.5 both expressions give 7.500e-6 m,
    /// for a particle pair (R̄ = 0.75 mm) and for a particle on a rigid wall (R̄ = R).
    #[test]
    fn slip_displacement_both_ways() {
        let zhou = slip_displacement_max(MU, NU, DN);
        assert!(rel(zhou, 7.500e-6) < 1e-6, "{zhou}");

        let pp = HertzImpact::particle_particle(Y, NU, 1.5e-3, 2500.0);
        let g_pp = effective_shear_modulus(Y, NU, Y, NU);
        let a_pp = contact_radius(pp.effective_radius, DN);
        let mindlin_pp = full_slip_displacement(MU, pp.force(DN), g_pp, a_pp);
        assert!(rel(mindlin_pp, 7.500e-6) < 1e-6, "{mindlin_pp}");

        let pw = HertzImpact::particle_wall_rigid(Y, NU, 1.5e-3, 2500.0);
        let g_pw = effective_shear_modulus(Y, NU, Real::INFINITY, NU);
        let a_pw = contact_radius(pw.effective_radius, DN);
        let mindlin_pw = full_slip_displacement(MU, pw.force(DN), g_pw, a_pw);
        assert!(rel(mindlin_pw, 7.500e-6) < 1e-6, "{mindlin_pw}");
    }

    /// Reference §1.3: the initial slope (3/2)μ|F_n|/δ_s,max of Zhou's law equals 8G*a,
    /// 769.80 N/m at δ_n = 1e-5 m "both ways" — with the base pair, R̄ = 0.75 mm.
    #[test]
    fn initial_stiffness_both_ways() {
        let pp = HertzImpact::particle_particle(Y, NU, 1.5e-3, 2500.0);
        let g = effective_shear_modulus(Y, NU, Y, NU);
        let a = contact_radius(pp.effective_radius, DN);
        let kt0 = initial_tangential_stiffness(g, a);
        assert!((kt0 - 769.80).abs() < 0.01, "{kt0}");

        let fnorm = pp.force(DN);
        let dsmax = slip_displacement_max(MU, NU, DN);
        let slope_formula = 1.5 * MU * fnorm / dsmax;
        assert!((slope_formula - 769.80).abs() < 0.01, "{slope_formula}");
        // The slope of the loading curve itself at δ_s → 0.
        let e = dsmax * 1e-7;
        let slope_numeric = monotonic_tangential_force(MU, fnorm, e, dsmax) / e;
        assert!(rel(slope_numeric, 769.80) < 1e-5, "{slope_numeric}");
    }

    /// Reference §4.2: |F_s| ≤ μ|F_n|, equal at and beyond δ_s,max.
    #[test]
    fn loading_curve_saturates() {
        let (fnorm, dsmax) = (1.0, 7.5e-6);
        assert_eq!(monotonic_tangential_force(MU, fnorm, 0.0, dsmax), 0.0);
        let mut last = 0.0;
        for i in 1..=20 {
            let f = monotonic_tangential_force(MU, fnorm, dsmax * i as Real / 10.0, dsmax);
            assert!(f >= last && f <= MU * fnorm + 1e-15);
            last = f;
        }
        assert!(
            rel(
                monotonic_tangential_force(MU, -fnorm, -2.0 * dsmax, dsmax),
                MU
            ) < 1e-15
        );
    }

    /// Reference §1.2 remarks: for σ = 0.5, k_t0/k_n = 2(1−σ)/(2−σ) = 0.667 and
    /// ω_t/ω_n = √(3.5 × 0.667) = 1.53; k_n = 2E*a from the Hertz law.
    #[test]
    fn tangential_to_normal_ratios() {
        let pp = HertzImpact::particle_particle(Y, NU, 1.5e-3, 2500.0);
        let g = effective_shear_modulus(Y, NU, Y, NU);
        let a = contact_radius(pp.effective_radius, DN);
        let ratio = initial_tangential_stiffness(g, a) / pp.incremental_stiffness(DN);
        assert!((ratio - 0.667).abs() < 5e-4, "{ratio}");
        assert!((tangential_normal_stiffness_ratio(NU) - 0.667).abs() < 5e-4);
        assert!((tangential_normal_frequency_ratio(NU) - 1.53).abs() < 5e-3);
    }
}
