//! Time-step criteria (reference document §1.1 and §7).

use crate::Real;
use crate::elastic::shear_modulus;

/// Rayleigh time t_R = π R √(ρ/G) / (0.1631 σ + 0.8766) in s, with G = Y/(2(1+σ)): the time a
/// Rayleigh surface wave takes to cross a particle of radius `radius` (m), density `density`
/// (kg/m³), Young's modulus `young` (Pa) and Poisson's ratio `poisson`. Use the smallest radius
/// of the packing. Li, Xu & Thornton (2005, Powder Technol. 160:219); the formula of LIGGGHTS'
/// `fix check/timestep/gran` (reference document §1.1, §7).
pub fn rayleigh_time(radius: Real, density: Real, young: Real, poisson: Real) -> Real {
    std::f64::consts::PI * radius * (density / shear_modulus(young, poisson)).sqrt()
        / (0.1631 * poisson + 0.8766)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rel;

    /// Reference §1.1: base case (R = 1.5 mm, ρ = 2500, Y = 1e7, σ = 0.5) t_R = 1.3469e-4 s;
    /// with the paper's dt = 4e-7 s, dt/t_R = 0.00297 (t_R/dt = 337).
    #[test]
    fn base_case() {
        let t = rayleigh_time(1.5e-3, 2500.0, 1e7, 0.5);
        assert!(rel(t, 1.3469e-4) < 1e-4, "{t}");
        assert!((4e-7 / t - 0.00297).abs() < 5e-6);
        assert_eq!((t / 4e-7).round(), 337.0);
    }

    /// Reference §7: dt = 2e-6 s is 1.5 % of t_R in the base case.
    #[test]
    fn coarse_step_fraction() {
        let t = rayleigh_time(1.5e-3, 2500.0, 1e7, 0.5);
        assert!((2e-6 / t - 0.015).abs() < 5e-4);
    }
}
