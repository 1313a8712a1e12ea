//! Pure force functions of the law; no ECS, no allocation. The CPU systems call them per contact.

use scree_contact::{
    ContactForce, ContactHistory, ContactPoint, HasNormal, NormalForce, PairKernel,
};
use scree_core::{Real, Vec3};

/// Hertz normal force with damping γ_n = d·√(S_n·m*): the whole law when μ = 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HertzNormalKernel {
    /// Effective modulus E* of the pair, Pa.
    pub effective_modulus: Real,
    /// Damping constant d, dimensionless: γ = d·√(S·m*); LIGGGHTS' −2√(5/6)·β.
    pub damping: Real,
    /// Clamp the normal force at zero (no viscous attraction).
    pub clamp: bool,
}

impl HertzNormalKernel {
    /// F_n = (2/3)·S_n·δn − d·√(S_n·m*)·(v·n̂), N, with S_n = 2E*·a and the contact radius
    /// `radius` a = √(R*δn), m (clamped at 0 if so configured).
    #[inline(always)]
    fn force_at(&self, c: &ContactPoint, radius: Real) -> Real {
        let stiffness = 2.0 * self.effective_modulus * radius;
        let f = stiffness * (2.0 / 3.0) * c.overlap
            - self.damping * (stiffness * c.effective_mass).sqrt() * c.normal_velocity();
        if self.clamp { f.max(0.0) } else { f }
    }
}

impl NormalForce for HertzNormalKernel {
    /// F_n = (4/3)E*√R*·δn^{3/2} − γ_n·(v·n̂), N (see [`HertzNormalKernel`]).
    #[inline(always)]
    fn normal_force(&self, c: &ContactPoint) -> Real {
        self.force_at(c, (c.effective_radius * c.overlap).sqrt())
    }
}

/// Elastic tangential displacement ξ of a contact, m (in the current tangent plane).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct TangentialDisplacement(pub Vec3);

impl ContactHistory for TangentialDisplacement {
    /// From the other sphere the displacement points the other way.
    fn reversed(self) -> Self {
        Self(-self.0)
    }
}

/// The full law: Hertz normal force plus the Mindlin tangential spring with history.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HertzMindlinKernel {
    /// The normal part.
    pub normal: HertzNormalKernel,
    /// Effective shear modulus G* of the pair, Pa.
    pub effective_shear_modulus: Real,
    /// Sliding friction coefficient μ, dimensionless (≥ 0).
    pub sliding_friction: Real,
    /// Damp the tangential spring with γ_t = d·√(S_t·m*).
    pub tangential_damping: bool,
}

impl HertzMindlinKernel {
    /// Updates ξ with this step's slip and returns the tangential force on i, N.
    ///
    /// ξ is turned into the tangent plane of the current normal (length kept) and grows by
    /// v_s·Δt. With S_t = 8G*·a (`radius` a = √(R*δn), m): if the spring force S_t·|ξ| exceeds
    /// μ|F_n| the contact slides, ξ is truncated to μ|F_n|/S_t and F_t = −S_t·ξ; otherwise
    /// F_t = −S_t·ξ − γ_t·v_s, capped at μ|F_n|.
    #[inline(always)]
    pub fn tangential_force(
        &self,
        c: &ContactPoint,
        radius: Real,
        normal_force: Real,
        history: &mut TangentialDisplacement,
        dt: Real,
    ) -> Vec3 {
        let slip = c.slip_velocity();
        let mut xi = c.turn_into_tangent_plane(history.0) + slip * dt;
        let stiffness = 8.0 * self.effective_shear_modulus * radius;
        let cap = self.sliding_friction * normal_force.abs();
        let spring = stiffness * xi.length();
        let force = if spring > cap {
            xi *= cap / spring;
            -stiffness * xi
        } else if self.tangential_damping {
            let f = -stiffness * xi
                - self.normal.damping * (stiffness * c.effective_mass).sqrt() * slip;
            let len = f.length();
            if len > cap { f * (cap / len) } else { f }
        } else {
            -stiffness * xi
        };
        history.0 = xi;
        force
    }
}

impl HasNormal for HertzMindlinKernel {
    type Normal = HertzNormalKernel;
    fn normal_part(&self) -> HertzNormalKernel {
        self.normal
    }
}

impl PairKernel for HertzMindlinKernel {
    type History = TangentialDisplacement;
    const HAS_TANGENTIAL: bool = true;

    #[inline(always)]
    fn force(
        &self,
        c: &ContactPoint,
        history: &mut TangentialDisplacement,
        dt: Real,
    ) -> ContactForce {
        let radius = (c.effective_radius * c.overlap).sqrt();
        let normal = self.normal.force_at(c, radius);
        ContactForce {
            normal,
            tangential: self.tangential_force(c, radius, normal, history, dt),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Glass-like material (Y = 4.8e10 Pa, σ = 0.2) of identical spheres: E* = Y/(2(1−σ²)),
    /// G* = G/(2(2−σ)); μ = 0.3.
    fn glass(damping: Real) -> HertzMindlinKernel {
        let (y, s): (Real, Real) = (4.8e10, 0.2);
        HertzMindlinKernel {
            normal: HertzNormalKernel {
                effective_modulus: y / (2.0 * (1.0 - s * s)),
                damping,
                clamp: true,
            },
            effective_shear_modulus: y / (2.0 * (1.0 + s)) / (2.0 * (2.0 - s)),
            sliding_friction: 0.3,
            tangential_damping: true,
        }
    }

    const R_EFF: Real = 1e-3;
    const M_EFF: Real = 1e-5;

    fn contact(overlap: Real, velocity: Vec3) -> ContactPoint {
        ContactPoint {
            normal: Vec3::Z,
            overlap,
            velocity,
            effective_radius: R_EFF,
            effective_mass: M_EFF,
        }
    }

    #[test]
    fn elastic_normal_force_is_hertz() {
        let k = glass(0.0);
        let e_star = k.normal.effective_modulus;
        for delta in [1e-8, 1e-6, 1e-5] {
            let f = k.normal.normal_force(&contact(delta, Vec3::ZERO));
            let hertz = 4.0 / 3.0 * e_star * R_EFF.sqrt() * (delta as Real).powf(1.5);
            assert!((f - hertz).abs() < 1e-12 * hertz, "{f} vs {hertz}");
        }
    }

    #[test]
    fn normal_damping_is_d_root_stiffness_mass_times_the_approach_speed() {
        let (d, delta, v) = (0.5, 2e-6, 0.3);
        let k = glass(d);
        let elastic = k.normal.normal_force(&contact(delta, Vec3::ZERO));
        let approaching = k
            .normal
            .normal_force(&contact(delta, Vec3::new(0.0, 0.0, -v)));
        let s_n = 2.0 * k.normal.effective_modulus * (R_EFF * delta).sqrt();
        let gamma = d * (s_n * M_EFF).sqrt();
        assert!((approaching - elastic - gamma * v).abs() < 1e-9 * gamma * v);
        // Separating fast at a tiny overlap: clamped to zero, or attractive without the clamp.
        let c = contact(1e-12, Vec3::new(0.0, 0.0, 10.0));
        assert_eq!(k.normal.normal_force(&c), 0.0);
        let literal = HertzNormalKernel {
            clamp: false,
            ..k.normal
        };
        assert!(literal.normal_force(&c) < 0.0);
    }

    #[test]
    fn initial_tangential_stiffness_is_mindlin() {
        // Without damping the first small step gives F_t = −8G*a·v_s·Δt, opposing the slip.
        let k = HertzMindlinKernel {
            tangential_damping: false,
            ..glass(0.5)
        };
        let delta = 1e-6;
        let c = contact(delta, Vec3::new(1e-3, 0.0, 0.0));
        let a = (R_EFF * delta).sqrt();
        let fn_ = k.normal.normal_force(&c);
        let mut h = TangentialDisplacement::default();
        let ft = k.tangential_force(&c, a, fn_, &mut h, 1e-9);
        let mindlin = 8.0 * k.effective_shear_modulus * a;
        assert!(
            (ft.x + mindlin * 1e-12).abs() < 1e-9 * mindlin * 1e-12,
            "{ft:?}"
        );
        assert!(ft.y == 0.0 && ft.z == 0.0);
        assert!(
            (h.0 - Vec3::new(1e-12, 0.0, 0.0)).length() < 1e-26,
            "{:?}",
            h.0
        );
    }

    #[test]
    fn tangential_damping_opposes_the_slip() {
        let k = glass(0.5);
        let delta = 1e-6;
        let a = (R_EFF * delta).sqrt();
        let c = contact(delta, Vec3::new(0.0, 1e-4, 0.0));
        let mut h = TangentialDisplacement::default();
        let ft = k.tangential_force(&c, a, 1e3, &mut h, 1e-9);
        let s_t = 8.0 * k.effective_shear_modulus * a;
        let expected = -s_t * 1e-13 - 0.5 * (s_t * M_EFF).sqrt() * 1e-4;
        assert!((ft.y - expected).abs() < 1e-9 * expected.abs(), "{ft:?}");
    }

    #[test]
    fn sliding_caps_at_coulomb_and_truncates_the_displacement() {
        let k = glass(0.5);
        let delta = 1e-6;
        let a = (R_EFF * delta).sqrt();
        let c = contact(delta, Vec3::new(0.1, 0.0, 0.0));
        let fn_ = k.normal.normal_force(&c);
        let s_t = 8.0 * k.effective_shear_modulus * a;
        let mut h = TangentialDisplacement::default();
        let mut last = Vec3::ZERO;
        for _ in 0..1000 {
            last = k.tangential_force(&c, a, fn_, &mut h, 1e-8);
            assert!(last.length() <= 0.3 * fn_ * (1.0 + 1e-12));
        }
        assert!((last.length() - 0.3 * fn_).abs() < 1e-12 * fn_);
        assert!((h.0.length() - 0.3 * fn_ / s_t).abs() < 1e-12 * h.0.length());
        // Reversal: the truncated spring unloads at once.
        let back = contact(delta, Vec3::new(-0.1, 0.0, 0.0));
        let f = k.tangential_force(&back, a, fn_, &mut h, 1e-8);
        assert!(f.length() < 0.3 * fn_);
    }

    #[test]
    fn frictionless_kernel_keeps_no_tangential_state() {
        let k = HertzMindlinKernel {
            sliding_friction: 0.0,
            ..glass(0.5)
        };
        let c = contact(1e-6, Vec3::new(0.1, 0.2, 0.0));
        let mut h = TangentialDisplacement(Vec3::new(1e-9, 0.0, 0.0));
        let f = k.force(&c, &mut h, 1e-8);
        assert_eq!(f.tangential, Vec3::ZERO);
        assert_eq!(h.0, Vec3::ZERO);
    }

    #[test]
    fn rigid_rotation_of_the_normal_turns_the_displacement_without_changing_its_length() {
        let k = glass(0.5);
        let mut h = TangentialDisplacement(Vec3::new(2e-9, 0.0, 0.0));
        let n = Vec3::new((0.1 as Real).sin(), 0.0, (0.1 as Real).cos());
        let c = ContactPoint {
            normal: n,
            ..contact(1e-6, Vec3::ZERO)
        };
        let f = k.force(&c, &mut h, 1e-8).tangential;
        assert!((h.0.length() - 2e-9).abs() < 1e-21);
        assert!(h.0.dot(n).abs() < 1e-21);
        assert!(f.dot(n).abs() < 1e-12 * f.length());
    }
}
