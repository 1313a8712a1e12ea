//! Rolling resistance: a part a law picks, installed as a type parameter of the contact
//! systems, so a scene runs only the rolling code its law asks for.
//!
//! - [`NoRolling`]: none (μr = 0); the schedule then carries no rolling code at all.
//! - [`OwnSpinCap`]: the model of Zhou et al. (1999, eq. 2), a torque of magnitude μr·R_i·|F_n|
//!   per contact against each sphere's own spin ω̂_i. The magnitudes are summed per particle and
//!   applied by the integrator after the other torques, capped so that they never reverse a spin.
//! - [`RelativeSpin`]: a constant directional torque (the "cdt" model of LIGGGHTS): magnitude
//!   μr·R*·|F_n| against the relative rolling spin of the pair, (ω_i − ω_j) with its torsion about
//!   the normal removed, equal and opposite on the two spheres (against a wall, the wall's spin
//!   replaces ω_j and R* = R_i). Its own cap keeps it from reversing the relative spin within a
//!   step, so it does not chatter as the relative spin goes to zero.

use std::fmt;

use scree_core::{Real, Vec3};

use crate::gpu::GpuRolling;

/// What the rolling resistance of one contact sees.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RollingContact {
    /// Unit normal from j to i.
    pub normal: Vec3,
    /// ω_i − ω_j (against a wall, ω_i − ω_wall), rad/s.
    pub relative_spin: Vec3,
    /// Magnitude of the normal force, N.
    pub normal_force: Real,
    /// Effective radius R*, m (R_i against a wall).
    pub effective_radius: Real,
    /// Radius R_i of sphere i, m.
    pub radius: Real,
    /// 1/I_i + 1/I_j, 1/(kg·m²) (1/I_i against a wall).
    pub inverse_inertia: Real,
    /// Time step, s.
    pub dt: Real,
}

/// A rolling-resistance model: what a law installs with its kernel (see the module docs).
pub trait RollingResistance: Copy + Send + Sync + fmt::Debug + 'static {
    /// True when the model gives a torque per pair (added by the gather, opposite on j).
    const PAIR_TORQUE: bool;
    /// True when the model gives a magnitude against each sphere's own spin, applied and capped
    /// by the integrator.
    const SPIN_CAP: bool;

    /// Magnitude of the resistance against sphere i's own spin from one contact, N·m
    /// ([`RollingResistance::SPIN_CAP`] models).
    fn own_spin_magnitude(&self, _c: &RollingContact) -> Real {
        0.0
    }

    /// Torque on sphere i from one contact, N·m ([`RollingResistance::PAIR_TORQUE`] models;
    /// sphere j receives the opposite).
    fn pair_torque(&self, _c: &RollingContact) -> Vec3 {
        Vec3::ZERO
    }

    /// What the GPU backend runs for this model (the default: it has none).
    fn gpu(&self) -> GpuRolling {
        GpuRolling::Unsupported(scree_core::short_type_name::<Self>())
    }
}

/// No rolling resistance.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct NoRolling;

impl RollingResistance for NoRolling {
    const PAIR_TORQUE: bool = false;
    const SPIN_CAP: bool = false;

    fn gpu(&self) -> GpuRolling {
        GpuRolling::None
    }
}

/// Zhou et al. (1999): μr·R_i·|F_n| against each sphere's own spin, capped in integration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OwnSpinCap {
    /// Rolling friction coefficient μr, dimensionless.
    pub coefficient: Real,
}

impl RollingResistance for OwnSpinCap {
    const PAIR_TORQUE: bool = false;
    const SPIN_CAP: bool = true;

    #[inline(always)]
    fn own_spin_magnitude(&self, c: &RollingContact) -> Real {
        self.coefficient * c.radius * c.normal_force
    }

    fn gpu(&self) -> GpuRolling {
        GpuRolling::OwnSpinCap(self.coefficient)
    }
}

/// Constant directional torque μr·R*·|F_n| against the relative rolling spin of the pair.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RelativeSpin {
    /// Rolling friction coefficient μr, dimensionless.
    pub coefficient: Real,
}

impl RollingResistance for RelativeSpin {
    const PAIR_TORQUE: bool = true;
    const SPIN_CAP: bool = false;

    /// −min(μr·R*·|F_n|, |ω_r|/(Δt·(1/I_i + 1/I_j)))·ω̂_r with ω_r the rolling part of the
    /// relative spin: the cap is the torque that alone would stop the relative rolling in one
    /// step, so the torque fades with the spin instead of flipping sign every step.
    #[inline(always)]
    fn pair_torque(&self, c: &RollingContact) -> Vec3 {
        let rolling = c.relative_spin - c.relative_spin.dot(c.normal) * c.normal;
        let speed = rolling.length();
        if speed == 0.0 {
            return Vec3::ZERO;
        }
        let magnitude = self.coefficient * c.effective_radius * c.normal_force;
        let cap = speed / (c.dt * c.inverse_inertia);
        -(magnitude.min(cap) / speed) * rolling
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn contact(spin: Vec3) -> RollingContact {
        RollingContact {
            normal: Vec3::Y,
            relative_spin: spin,
            normal_force: 2.0,
            effective_radius: 0.5e-3,
            radius: 1e-3,
            inverse_inertia: 1e9,
            dt: 1e-6,
        }
    }

    #[test]
    fn relative_spin_torque_opposes_rolling_and_ignores_torsion() {
        let law = RelativeSpin { coefficient: 0.01 };
        let t = law.pair_torque(&contact(Vec3::new(300.0, 50.0, 0.0)));
        // Magnitude μr R* |F_n| = 1e-5 N·m, along −x: the torsion (y) is left alone.
        assert!((t - Vec3::new(-1e-5, 0.0, 0.0)).length() < 1e-18, "{t}");
        assert_eq!(
            law.pair_torque(&contact(Vec3::new(0.0, 7.0, 0.0))),
            Vec3::ZERO
        );
    }

    #[test]
    fn relative_spin_torque_never_reverses_the_spin_in_a_step() {
        let law = RelativeSpin { coefficient: 0.01 };
        // 1 mrad/s: the full torque would change the spin by Δt·|T|·ΣI⁻¹ = 10 mrad/s.
        let c = contact(Vec3::new(0.0, 0.0, 1e-3));
        let t = law.pair_torque(&c);
        let after = c.relative_spin + c.dt * c.inverse_inertia * t;
        assert!(after.length() < 1e-15, "{after}");
        // Above the cap's reach the full magnitude acts.
        let fast = law.pair_torque(&contact(Vec3::new(0.0, 0.0, 1.0)));
        assert!((fast.length() - 1e-5).abs() < 1e-18, "{fast}");
    }

    #[test]
    fn own_spin_cap_is_zhou_eq_2() {
        let m = OwnSpinCap { coefficient: 0.002 }.own_spin_magnitude(&contact(Vec3::Z));
        assert!((m - 0.002 * 1e-3 * 2.0).abs() < 1e-20);
    }
}
