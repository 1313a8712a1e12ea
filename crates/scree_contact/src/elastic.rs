//! Elastic constants of two bodies in contact, mixed once on the host by the Hertzian laws:
//! E* of Hertz (Johnson 1985, eq. 4.22), G* of Mindlin (1949), and the elastic Hertz collision
//! time for the default time step.

use scree_core::Real;

/// Shear modulus G = Y/(2(1+σ)), Pa, from Young's modulus `young` (Pa) and Poisson's ratio
/// `poisson` (dimensionless).
pub fn shear_modulus(young: Real, poisson: Real) -> Real {
    young / (2.0 * (1.0 + poisson))
}

/// Plane-strain modulus E = Y/(1−σ²), Pa, from Young's modulus `young` (Pa) and Poisson's
/// ratio `poisson` (dimensionless).
pub fn plane_modulus(young: Real, poisson: Real) -> Real {
    young / (1.0 - poisson * poisson)
}

/// Hertz effective modulus E*, Pa: 1/E* = 1/E₁ + 1/E₂ with E = Y/(1−σ²) (Young's moduli in Pa,
/// Poisson's ratios dimensionless); E/2 for identical materials. Computed as the Zhou law has
/// always computed it, so that law's results stay the same bit for bit.
pub fn effective_modulus(young1: Real, poisson1: Real, young2: Real, poisson2: Real) -> Real {
    1.0 / (1.0 / plane_modulus(young1, poisson1) + 1.0 / plane_modulus(young2, poisson2))
}

/// Mindlin effective shear modulus G*, Pa: 1/G* = (2−σ₁)/G₁ + (2−σ₂)/G₂ (Young's moduli in Pa,
/// Poisson's ratios dimensionless).
pub fn effective_shear_modulus(young1: Real, poisson1: Real, young2: Real, poisson2: Real) -> Real {
    1.0 / ((2.0 - poisson1) / shear_modulus(young1, poisson1)
        + (2.0 - poisson2) / shear_modulus(young2, poisson2))
}

/// Duration of an elastic Hertz collision of two bodies of one material (Young's modulus
/// `young`, Pa; Poisson's ratio `poisson`), s (Johnson 1985, ch. 11): k = (2/3)E√R* with
/// E = Y/(1−σ²) (that is, (4/3)E*√R*), δmax = (5m*v²/(4k))^{2/5}, t_c = 2.9433·δmax/v, for the
/// effective mass `effective_mass` (kg), radius `effective_radius` (m) and the normal impact
/// speed `speed` (m/s). What a Hertzian law's `ContactLaw::collision_time` returns.
pub fn hertz_collision_time_of(
    young: Real,
    poisson: Real,
    effective_mass: Real,
    effective_radius: Real,
    speed: Real,
) -> Real {
    let k = 2.0 / 3.0 * plane_modulus(young, poisson) * effective_radius.sqrt();
    let delta = (5.0 * effective_mass * speed * speed / (4.0 * k)).powf(0.4);
    2.943_275 * delta / speed
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identical_materials() {
        // E* = Y/(2(1−σ²)); G* = G/(2(2−σ)).
        let (y, s) = (1.0e7, 0.3);
        let e = effective_modulus(y, s, y, s);
        assert!((e - y / (2.0 * 0.91)).abs() < 1e-9 * e);
        let g = effective_shear_modulus(y, s, y, s);
        let expected = y / 2.6 / (2.0 * 1.7);
        assert!((g - expected).abs() < 1e-9 * g);
    }
}
