//! Effective elastic properties of a contact pair, in the notation of the reference document:
//! E = Y/(1−σ²), G = Y/(2(1+σ)), 1/E* = Σ(1−ν²)/Y, 1/G* = Σ(2−ν)/G, 1/R* = Σ1/R, 1/m* = Σ1/m
//! (Johnson 1985, *Contact Mechanics*, §4.2 and §7.2; Mindlin 1949).
//!
//! A rigid wall is passed as `Real::INFINITY` for its Young's modulus, radius or mass: the
//! corresponding term of each harmonic sum then vanishes.

use crate::Real;

/// Plane-strain modulus E = Y/(1−σ²) in Pa, from Young's modulus `young` (Pa) and Poisson's
/// ratio `poisson` (dimensionless). Johnson (1985), eq. 4.22.
pub fn plane_strain_modulus(young: Real, poisson: Real) -> Real {
    young / (1.0 - poisson * poisson)
}

/// Shear modulus G = Y/(2(1+σ)) in Pa, from Young's modulus `young` (Pa) and Poisson's ratio
/// `poisson` (dimensionless). Standard isotropic elasticity (Johnson 1985, §2.1).
pub fn shear_modulus(young: Real, poisson: Real) -> Real {
    young / (2.0 * (1.0 + poisson))
}

/// Hertz effective modulus E* in Pa, 1/E* = (1−ν1²)/Y1 + (1−ν2²)/Y2, from the Young's moduli
/// (Pa) and Poisson's ratios (dimensionless) of the two bodies; `young2 = INFINITY` is a rigid
/// body. Johnson (1985), eq. 4.22.
pub fn effective_modulus(young1: Real, poisson1: Real, young2: Real, poisson2: Real) -> Real {
    1.0 / ((1.0 - poisson1 * poisson1) / young1 + (1.0 - poisson2 * poisson2) / young2)
}

/// Mindlin effective shear modulus G* in Pa, 1/G* = (2−ν1)/G1 + (2−ν2)/G2, from the Young's
/// moduli (Pa) and Poisson's ratios of the two bodies; `young2 = INFINITY` is a rigid body.
/// Mindlin (1949); Johnson (1985), §7.2; reference document §1.3.
pub fn effective_shear_modulus(young1: Real, poisson1: Real, young2: Real, poisson2: Real) -> Real {
    1.0 / ((2.0 - poisson1) / shear_modulus(young1, poisson1)
        + (2.0 - poisson2) / shear_modulus(young2, poisson2))
}

/// Effective radius R* in m, 1/R* = 1/R1 + 1/R2 (radii in m; `INFINITY` for a flat wall).
/// Johnson (1985), eq. 4.17.
pub fn effective_radius(radius1: Real, radius2: Real) -> Real {
    1.0 / (1.0 / radius1 + 1.0 / radius2)
}

/// Reduced mass m* in kg, 1/m* = 1/m1 + 1/m2 (masses in kg; `INFINITY` for a fixed wall).
/// Two-body problem of a central impact (Johnson 1985, §11.4).
pub fn effective_mass(mass1: Real, mass2: Real) -> Real {
    1.0 / (1.0 / mass1 + 1.0 / mass2)
}

/// Mass of a solid sphere, (4/3)πR³ρ in kg, from its radius (m) and density (kg/m³).
pub fn sphere_mass(radius: Real, density: Real) -> Real {
    4.0 / 3.0 * std::f64::consts::PI * radius.powi(3) * density
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rel;

    /// Reference §1.2: the base material (Y = 1e7 Pa, σ = 0.5) gives E* = E/2 = 6.667e6 Pa for a
    /// particle pair.
    #[test]
    fn base_pair_effective_modulus() {
        let e_star = effective_modulus(1e7, 0.5, 1e7, 0.5);
        assert!((e_star - 6.667e6).abs() < 0.5e3, "{e_star}");
        assert!(rel(e_star, plane_strain_modulus(1e7, 0.5) / 2.0) < 1e-14);
        // Rigid wall: E* = E.
        let e_wall = effective_modulus(1e7, 0.5, Real::INFINITY, 0.5);
        assert!(rel(e_wall, 2.0 * 6.6667e6) < 1e-4, "{e_wall}");
    }

    /// Reference §1.3: for identical materials E*/G* = 2(2−ν)/(1−ν) (= 6 at ν = 0.5), and the
    /// same ratio holds against a rigid wall.
    #[test]
    fn modulus_ratio_identical_and_rigid() {
        for nu in [0.2, 0.3, 0.5] {
            let expected = 2.0 * (2.0 - nu) / (1.0 - nu);
            let pair =
                effective_modulus(1e7, nu, 1e7, nu) / effective_shear_modulus(1e7, nu, 1e7, nu);
            let wall = effective_modulus(1e7, nu, Real::INFINITY, nu)
                / effective_shear_modulus(1e7, nu, Real::INFINITY, nu);
            assert!(rel(pair, expected) < 1e-12);
            assert!(rel(wall, expected) < 1e-12);
        }
        assert!(rel(2.0 * (2.0 - 0.5) / (1.0 - 0.5), 6.0) < 1e-15);
    }

    /// Reference §1.2: R̄ = 0.75 mm and m* = m/2 for the 3 mm particle pair.
    #[test]
    fn pair_radius_and_mass() {
        assert!(rel(effective_radius(1.5e-3, 1.5e-3), 0.75e-3) < 1e-14);
        assert!(rel(effective_radius(1.5e-3, Real::INFINITY), 1.5e-3) < 1e-14);
        let m = sphere_mass(1.5e-3, 2500.0);
        // (4/3)π(1.5e-3)³·2500 = 3.5343e-5 kg.
        assert!(rel(m, 3.5343e-5) < 1e-4, "{m}");
        assert!(rel(effective_mass(m, m), m / 2.0) < 1e-14);
        assert!(rel(effective_mass(m, Real::INFINITY), m) < 1e-14);
    }
}
