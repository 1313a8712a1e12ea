//! Pure force functions of the law; no ECS, no allocation. The CPU systems call them per contact.

use scree_contact::gpu::{GPU_LAW_PARAMS, KernelWgsl};
use scree_contact::lanes::{
    CmpEq, CmpGe, CmpLe, ContactLanes, ForceLanes, LANES, RealLanes, Touching, Vec3Lanes, splat,
    vec_lanes,
};
use scree_contact::{
    ContactForce, ContactHistory, ContactPoint, HasNormal, NormalForce, PairKernel,
};

/// The law in WGSL, for the GPU backend (the same operations as this file, in f32).
pub const LAW_WGSL: &str = include_str!("law.wgsl");
use scree_core::{Real, Vec3};

/// Hertz normal force with Zhou's viscous damping (eq. 3): the whole law when μ = 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ZhouNormalKernel {
    /// Zhou's E of the pair, Pa: Y/(1−σ²) for identical materials, 2E* for dissimilar ones.
    pub modulus: Real,
    /// Normal damping coefficient η_n, s.
    pub normal_damping: Real,
    /// Clamp the normal force at zero (no viscous attraction).
    pub clamp: bool,
}

impl NormalForce for ZhouNormalKernel {
    /// F_n = E√R̄·√δn·[(2/3)δn − η_n·(v·n̂)], N (clamped at 0 if so configured).
    #[inline(always)]
    fn normal_force(&self, c: &ContactPoint) -> Real {
        let root = (c.effective_radius * c.overlap).sqrt();
        let f = self.modulus
            * root
            * (2.0 / 3.0 * c.overlap - self.normal_damping * c.normal_velocity());
        if self.clamp { f.max(0.0) } else { f }
    }

    /// The same, [`LANES`] contacts at a time.
    #[inline(always)]
    fn normal_force_lanes(&self, c: &ContactLanes) -> RealLanes {
        let root = (c.effective_radius * c.overlap).sqrt();
        let f = splat(self.modulus)
            * root
            * (splat(2.0 / 3.0) * c.overlap - splat(self.normal_damping) * c.normal_velocity());
        if self.clamp {
            f.max(RealLanes::ZERO)
        } else {
            f
        }
    }

    fn wgsl(&self) -> Option<KernelWgsl> {
        Some(self.gpu_params(0.0, 0.0))
    }
}

impl ZhouNormalKernel {
    /// The GPU parameters with friction `sliding_friction` and slip ratio `slip_ratio` (the
    /// order `law.wgsl` reads them).
    fn gpu_params(&self, sliding_friction: Real, slip_ratio: Real) -> KernelWgsl {
        let mut params = [0.0; GPU_LAW_PARAMS];
        params[..5].copy_from_slice(&[
            self.modulus as f32,
            self.normal_damping as f32,
            if self.clamp { 1.0 } else { 0.0 },
            sliding_friction as f32,
            slip_ratio as f32,
        ]);
        KernelWgsl {
            source: LAW_WGSL,
            params,
        }
    }
}

/// Accumulated tangential displacement δs of a contact, m (in the current tangent plane).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct TangentialDisplacement(pub Vec3);

impl ContactHistory for TangentialDisplacement {
    /// From the other sphere the displacement points the other way.
    fn reversed(self) -> Self {
        Self(-self.0)
    }
}

/// The full law: normal force plus Mindlin's tangential force (eqs. 4–5).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ZhouKernel {
    /// The normal part.
    pub normal: ZhouNormalKernel,
    /// Sliding friction coefficient μ, dimensionless (> 0).
    pub sliding_friction: Real,
    /// δs,max/(μ·δn), dimensionless: (2−σ)/(2(1−σ)) for identical materials, E*/(4G*) in general.
    pub slip_ratio: Real,
}

impl ZhouKernel {
    /// δs,max = μ·slip_ratio·δn, m: the tangential displacement at which full sliding starts.
    #[inline(always)]
    pub fn slip_limit(&self, overlap: Real) -> Real {
        self.sliding_friction * self.slip_ratio * overlap
    }

    /// Updates δs with this step's slip and returns the tangential force on i, N.
    ///
    /// The stored δs is first turned into the tangent plane of the current normal, keeping its
    /// length, then grows by v_s·Δt; beyond δs,max it is truncated to δs,max (gross sliding).
    #[inline(always)]
    pub fn tangential_force(
        &self,
        c: &ContactPoint,
        normal_force: Real,
        history: &mut TangentialDisplacement,
        dt: Real,
    ) -> Vec3 {
        let turned = c.turn_into_tangent_plane(history.0);
        let mut ds = turned + c.slip_velocity() * dt;
        let limit = self.slip_limit(c.overlap);
        let len2 = ds.length_squared();
        if len2 == 0.0 || limit <= 0.0 {
            history.0 = Vec3::ZERO;
            return Vec3::ZERO;
        }
        let len = len2.sqrt();
        let dir = ds * (1.0 / len);
        let cap = self.sliding_friction * normal_force.abs();
        let magnitude = if len >= limit {
            ds = dir * limit;
            cap
        } else {
            let rest = 1.0 - len / limit;
            cap * (1.0 - rest * rest.sqrt())
        };
        history.0 = ds;
        -magnitude * dir
    }

    /// [`ZhouKernel::tangential_force`] of [`LANES`] contacts at a time, without branches: each
    /// case is computed and the lanes pick theirs.
    #[inline(always)]
    pub fn tangential_force_lanes(
        &self,
        c: &ContactLanes,
        normal_force: RealLanes,
        history: &mut [TangentialDisplacement; LANES],
        dt: Real,
    ) -> Vec3Lanes {
        let turned = c.turn_into_tangent_plane(vec_lanes(history.map(|h| h.0)));
        let ds = turned + c.slip_velocity() * splat(dt);
        let limit = splat(self.sliding_friction * self.slip_ratio) * c.overlap;
        let len2 = ds.mag_sq();
        let stuck = len2.cmp_eq(RealLanes::ZERO) | limit.cmp_le(RealLanes::ZERO);
        let len = len2.sqrt();
        let dir = ds * (RealLanes::ONE / len);
        let cap = splat(self.sliding_friction) * normal_force.abs();
        let sliding = len.cmp_ge(limit);
        let rest = RealLanes::ONE - len / limit;
        let magnitude = sliding.blend(cap, cap * (RealLanes::ONE - rest * rest.sqrt()));
        let ds = Vec3Lanes::blend(sliding, dir * limit, ds);
        let kept = Vec3Lanes::blend(stuck, Vec3Lanes::zero(), ds);
        *history = scree_contact::lanes::lane_vecs(kept).map(TangentialDisplacement);
        Vec3Lanes::blend(stuck, Vec3Lanes::zero(), dir * -magnitude)
    }
}

impl HasNormal for ZhouKernel {
    type Normal = ZhouNormalKernel;
    fn normal_part(&self) -> ZhouNormalKernel {
        self.normal
    }
}

impl PairKernel for ZhouKernel {
    type History = TangentialDisplacement;
    const HAS_TANGENTIAL: bool = true;

    #[inline(always)]
    fn force(
        &self,
        c: &ContactPoint,
        history: &mut TangentialDisplacement,
        dt: Real,
    ) -> ContactForce {
        let normal = self.normal.normal_force(c);
        ContactForce {
            normal,
            tangential: self.tangential_force(c, normal, history, dt),
        }
    }

    #[inline(always)]
    fn force_lanes(
        &self,
        c: &ContactLanes,
        _: &Touching,
        history: &mut [TangentialDisplacement; LANES],
        dt: Real,
    ) -> ForceLanes {
        let normal = self.normal.normal_force_lanes(c);
        ForceLanes {
            normal,
            tangential: self.tangential_force_lanes(c, normal, history, dt),
        }
    }

    fn wgsl(&self) -> Option<KernelWgsl> {
        Some(
            self.normal
                .gpu_params(self.sliding_friction, self.slip_ratio),
        )
    }

    fn history_vector(history: &TangentialDisplacement) -> Vec3 {
        history.0
    }

    fn history_from_vector(v: Vec3) -> TangentialDisplacement {
        TangentialDisplacement(v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Base material of Qi et al. (2015): Y = 1e7 Pa, σ = 0.5, μ = 0.5; 3 mm spheres.
    fn base(eta: Real) -> ZhouKernel {
        let sigma: Real = 0.5;
        ZhouKernel {
            normal: ZhouNormalKernel {
                modulus: 1.0e7 / (1.0 - sigma * sigma),
                normal_damping: eta,
                clamp: true,
            },
            sliding_friction: 0.5,
            slip_ratio: (2.0 - sigma) / (2.0 * (1.0 - sigma)),
        }
    }

    fn contact(overlap: Real, velocity: Vec3) -> ContactPoint {
        ContactPoint {
            normal: Vec3::Z,
            overlap,
            velocity,
            effective_radius: 0.75e-3,
            effective_mass: 1e-5,
        }
    }

    #[test]
    fn elastic_normal_force_is_hertz() {
        // (2/3)·E·√R̄·δ^{3/2} = (4/3)·E*·√R*·δ^{3/2} with E* = E/2 (Johnson 1985).
        let k = base(0.0);
        for delta in [1e-6, 1e-5, 5e-5] {
            let f = k.normal.normal_force(&contact(delta, Vec3::ZERO));
            let e_star = 0.5 * 1.0e7 / 0.75;
            let hertz = 4.0 / 3.0 * e_star * (0.75e-3 as Real).sqrt() * (delta as Real).powf(1.5);
            assert!((f - hertz).abs() < 1e-12 * hertz, "{f} vs {hertz}");
        }
    }

    #[test]
    fn damping_opposes_the_normal_velocity_and_the_clamp_forbids_attraction() {
        let k = base(1e-6);
        let elastic = k.normal.normal_force(&contact(1e-5, Vec3::ZERO));
        assert!(
            k.normal
                .normal_force(&contact(1e-5, Vec3::new(0.0, 0.0, -1.0)))
                > elastic
        );
        assert!(
            k.normal
                .normal_force(&contact(1e-5, Vec3::new(0.0, 0.0, 1.0)))
                < elastic
        );
        assert_eq!(
            k.normal
                .normal_force(&contact(1e-9, Vec3::new(0.0, 0.0, 100.0))),
            0.0
        );
        let literal = ZhouNormalKernel {
            clamp: false,
            ..k.normal
        };
        assert!(literal.normal_force(&contact(1e-9, Vec3::new(0.0, 0.0, 100.0))) < 0.0);
    }

    #[test]
    fn slip_limit_and_initial_slope_match_mindlin() {
        // Reference §1.3: δs,max = 7.500e-6 m at δn = 1e-5 m (μ = σ = 0.5), and the initial slope
        // (3/2)μ|Fn|/δs,max equals 8G*a with a = √(R̄δn), G* = G/(2(2−σ)).
        let k = base(0.0);
        let delta = 1e-5;
        assert!((k.slip_limit(delta) - 7.5e-6).abs() < 1e-18);
        let c = contact(delta, Vec3::new(1e-3, 0.0, 0.0));
        let fn_ = k.normal.normal_force(&c);
        let mut h = TangentialDisplacement::default();
        let dt = 1e-9; // δs = 1e-12 m: deep in the linear range
        let ft = k.tangential_force(&c, fn_, &mut h, dt);
        let slope = ft.length() / h.0.length();
        let g = 1.0e7 / (2.0 * 1.5);
        let g_star = g / (2.0 * (2.0 - 0.5));
        let mindlin = 8.0 * g_star * (0.75e-3 * delta as Real).sqrt();
        assert!(
            (slope - mindlin).abs() < 1e-5 * mindlin,
            "{slope} vs {mindlin}"
        );
        assert!((mindlin - 769.80).abs() < 0.01, "reference value {mindlin}");
        assert!(
            ft.x < 0.0 && ft.y == 0.0 && ft.z == 0.0,
            "opposes the slip: {ft:?}"
        );
    }

    #[test]
    fn sliding_caps_at_coulomb_and_truncates_the_displacement() {
        let k = base(0.0);
        let c = contact(1e-5, Vec3::new(0.1, 0.0, 0.0));
        let fn_ = k.normal.normal_force(&c);
        let mut h = TangentialDisplacement::default();
        let mut last = Vec3::ZERO;
        for _ in 0..1000 {
            last = k.tangential_force(&c, fn_, &mut h, 1e-7);
            assert!(last.length() <= 0.5 * fn_ * (1.0 + 1e-12));
        }
        assert!((last.length() - 0.5 * fn_).abs() < 1e-12 * fn_);
        assert!(
            (h.0.length() - k.slip_limit(1e-5)).abs() < 1e-18,
            "truncated at δs,max"
        );
        // Reversal: after truncation the force falls off the loading curve at once.
        let back = contact(1e-5, Vec3::new(-0.1, 0.0, 0.0));
        let f = k.tangential_force(&back, fn_, &mut h, 1e-7);
        assert!(f.length() < 0.5 * fn_);
    }

    #[test]
    fn force_is_the_loading_curve_below_full_slip() {
        let k = base(0.0);
        let c = contact(2e-5, Vec3::new(0.0, 1e-3, 0.0));
        let fn_ = k.normal.normal_force(&c);
        let limit = k.slip_limit(2e-5);
        let mut h = TangentialDisplacement::default();
        let dt = 0.3 * limit / 1e-3; // one step to 30 % of δs,max
        let f = k.tangential_force(&c, fn_, &mut h, dt);
        let expected = 0.5 * fn_ * (1.0 - (0.7 as Real).powf(1.5));
        assert!((f.length() - expected).abs() < 1e-10 * expected);
    }

    #[test]
    fn rigid_rotation_of_the_normal_turns_the_displacement_without_changing_its_length() {
        let k = base(0.0);
        let mut h = TangentialDisplacement(Vec3::new(2e-6, 0.0, 0.0));
        // The normal turns by 0.1 rad about y, with no slip: |δs| and |F| stay.
        let n = Vec3::new((0.1 as Real).sin(), 0.0, (0.1 as Real).cos());
        let c = ContactPoint {
            normal: n,
            ..contact(1e-5, Vec3::ZERO)
        };
        let f = k.tangential_force(&c, 1.0, &mut h, 1e-7);
        assert!((h.0.length() - 2e-6).abs() < 1e-18);
        assert!(h.0.dot(n).abs() < 1e-18);
        assert!(f.dot(n).abs() < 1e-15);
    }
}
