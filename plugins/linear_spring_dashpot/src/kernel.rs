//! Pure force functions of the law; no ECS, no allocation.

use scree_contact::gpu::{GPU_LAW_PARAMS, KernelWgsl};
use scree_contact::{ContactForce, ContactPoint, HasNormal, NormalForce, PairKernel};

/// The law in WGSL, for the GPU backend (the same operations as this file, in f32).
pub const LAW_WGSL: &str = include_str!("law.wgsl");

/// The GPU parameters in the order `law.wgsl` reads them.
fn gpu_params(
    normal: &LinearNormalKernel,
    tangential_stiffness: Real,
    friction: Real,
) -> KernelWgsl {
    let mut params = [0.0; GPU_LAW_PARAMS];
    params[..4].copy_from_slice(&[
        normal.stiffness as f32,
        normal.damping_ratio as f32,
        tangential_stiffness as f32,
        friction as f32,
    ]);
    KernelWgsl {
        source: LAW_WGSL,
        params,
    }
}
use scree_core::{Real, Vec3};

/// Linear spring and dashpot along the normal: the whole law when μ = 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearNormalKernel {
    /// Normal stiffness k_n, N/m.
    pub stiffness: Real,
    /// Damping ratio ζ, dimensionless (c_n = 2ζ√(k_n m*)).
    pub damping_ratio: Real,
}

impl NormalForce for LinearNormalKernel {
    /// F_n = k_n·δn − 2ζ√(k_n m*)·(v·n̂), N.
    #[inline(always)]
    fn normal_force(&self, c: &ContactPoint) -> Real {
        let damping = 2.0 * self.damping_ratio * (self.stiffness * c.effective_mass).sqrt();
        self.stiffness * c.overlap - damping * c.normal_velocity()
    }

    fn wgsl(&self) -> Option<KernelWgsl> {
        Some(gpu_params(self, 0.0, 0.0))
    }
}

/// Normal spring–dashpot plus a Coulomb-capped tangential spring.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearKernel {
    /// The normal part.
    pub normal: LinearNormalKernel,
    /// Tangential stiffness k_t, N/m.
    pub tangential_stiffness: Real,
    /// Sliding friction coefficient μ, dimensionless.
    pub sliding_friction: Real,
}

impl HasNormal for LinearKernel {
    type Normal = LinearNormalKernel;
    fn normal_part(&self) -> LinearNormalKernel {
        self.normal
    }
}

impl PairKernel for LinearKernel {
    /// Tangential spring elongation δs, m.
    type History = Vec3;
    const HAS_TANGENTIAL: bool = true;

    #[inline(always)]
    fn force(&self, c: &ContactPoint, history: &mut Vec3, dt: Real) -> ContactForce {
        let normal = self.normal.normal_force(c);
        let turned = c.turn_into_tangent_plane(*history);
        let mut ds = turned + c.slip_velocity() * dt;
        let cap = self.sliding_friction * normal.abs();
        let len = ds.length();
        if self.tangential_stiffness * len > cap && len > 0.0 {
            ds *= cap / (self.tangential_stiffness * len);
        }
        *history = ds;
        ContactForce {
            normal,
            tangential: -self.tangential_stiffness * ds,
        }
    }

    fn wgsl(&self) -> Option<KernelWgsl> {
        Some(gpu_params(
            &self.normal,
            self.tangential_stiffness,
            self.sliding_friction,
        ))
    }

    fn history_vector(history: &Vec3) -> Vec3 {
        *history
    }

    fn history_from_vector(v: Vec3) -> Vec3 {
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn contact(overlap: Real, velocity: Vec3) -> ContactPoint {
        ContactPoint {
            normal: Vec3::Z,
            overlap,
            velocity,
            effective_radius: 1e-3,
            effective_mass: 1e-3,
        }
    }

    #[test]
    fn spring_and_cap() {
        let k = LinearKernel {
            normal: LinearNormalKernel {
                stiffness: 1000.0,
                damping_ratio: 0.0,
            },
            tangential_stiffness: 2000.0 / 7.0,
            sliding_friction: 0.5,
        };
        let mut h = Vec3::ZERO;
        let f = k.force(&contact(1e-4, Vec3::new(1e-3, 0.0, 0.0)), &mut h, 1e-4);
        assert!((f.normal - 0.1).abs() < 1e-15);
        assert!((f.tangential.x + 2000.0 / 7.0 * 1e-7).abs() < 1e-15);
        for _ in 0..10_000 {
            k.force(&contact(1e-4, Vec3::new(1e-1, 0.0, 0.0)), &mut h, 1e-4);
        }
        let f = k.force(&contact(1e-4, Vec3::new(1e-1, 0.0, 0.0)), &mut h, 1e-4);
        assert!((f.tangential.length() - 0.05).abs() < 1e-12);
    }
}
