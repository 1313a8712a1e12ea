//! Independent reference solutions for scree's physics tests.
//!
//! This crate is the *independent* side of every engine-versus-theory comparison: it depends on
//! [`scree_core`] only for its scalar, vector and particle-storage types and never on an engine
//! or contact-law crate, so a bug in a law cannot leak into the number it is checked against.
//! Everything is in SI units (m, kg, s, N, Pa). The formulas and the reference numbers the tests reproduce are
//! those of `shared/reference-verification.md` (§1.1–§1.3, §3, §7, §8).
//!
//! - [`elastic`]: effective pair properties (E*, G*, R*, m*) and sphere mass.
//! - [`hertz`]: elastic Hertz impact — stiffness, maximum overlap and force, contact duration
//!   (Johnson 1985, *Contact Mechanics*, ch. 11).
//! - [`restitution`]: coefficient of restitution of the viscoelastic Hertz model (Brilliantov et
//!   al. 1996) by direct RK4 integration of the contact ODE, and the Müller & Pöschel (2011)
//!   [3/6] Padé approximant.
//! - [`timestep`]: the Rayleigh time step (Li, Xu & Thornton 2005).
//! - [`mindlin`]: Mindlin (1949) tangential compliance — full-slip displacement, initial
//!   tangential stiffness, the monotonic loading curve.
//! - [`chung_ooi`]: materials of the Chung & Ooi (2011) benchmark tests 1, 2 and 4, rigid-body
//!   sliding formulas for oblique impact, and the rolling-friction deceleration.
//! - [`pairs`]: brute-force minimum-image neighbour pairs, the reference of the cell list.

pub mod chung_ooi;
pub mod elastic;
pub mod hertz;
pub mod mindlin;
pub mod pairs;
pub mod restitution;
pub mod timestep;

pub use scree_core::Real;

/// Relative difference |a − b| / |b| (dimensionless), used by the tests of this crate.
#[cfg(test)]
pub(crate) fn rel(a: Real, b: Real) -> Real {
    ((a - b) / b).abs()
}

/// The base material of the reference (§1.2, Qi et al. 2015 Table 1), shared by this crate's
/// tests: Y (Pa), σ, ρ (kg/m³) and the radius R (m) of the 3 mm spheres.
#[cfg(test)]
pub(crate) mod base {
    use super::Real;
    /// Young's modulus, Pa.
    pub const Y: Real = 1e7;
    /// Poisson's ratio.
    pub const NU: Real = 0.5;
    /// Density, kg/m³.
    pub const RHO: Real = 2500.0;
    /// Radius, m.
    pub const R: Real = 1.5e-3;
}
