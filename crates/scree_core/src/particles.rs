use bevy_ecs::prelude::Resource;

use crate::{PI, Real, Vec3, Vec4};

/// One particle to add: what a scene hands to [`Particles::push`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParticleInit {
    /// Centre, m.
    pub position: Vec3,
    /// Velocity, m/s.
    pub velocity: Vec3,
    /// Angular velocity, rad/s.
    pub angular_velocity: Vec3,
    /// Radius, m.
    pub radius: Real,
    /// Material density, kg/m³.
    pub density: Real,
}

/// Dense particle storage (structure of arrays), indexed by storage slot.
///
/// Each field is one contiguous array of [`Vec4`] (32 bytes, `#[repr(C)]`, `bytemuck::Pod`), so a
/// field mirrors to a GPU storage buffer by a plain byte copy. The fourth component carries the
/// per-particle scalar that the same kernels need next to the vector:
///
/// | array | xyz | w |
/// |---|---|---|
/// | `position` | centre, m | radius, m |
/// | `velocity` | velocity, m/s (at the half step in leap-frog) | 1/mass, 1/kg |
/// | `angular_velocity` | angular velocity, rad/s (half step) | 1/moment of inertia, 1/(kg·m²) |
///
/// Slots are reordered now and then for cache locality ([`Particles::permute`]); `id` is the
/// stable identity that survives it, and contact history is keyed by it.
#[derive(Resource, Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Particles {
    /// Stable particle id, unique, in `0..len()`.
    pub id: Vec<u32>,
    /// Centre (m) and radius (m).
    pub position: Vec<Vec4>,
    /// Velocity (m/s) and inverse mass (1/kg).
    pub velocity: Vec<Vec4>,
    /// Angular velocity (rad/s) and inverse moment of inertia (1/(kg·m²)).
    pub angular_velocity: Vec<Vec4>,
}

impl Particles {
    /// Checks that every array has one entry per particle and the ids are `0..len()` (as a
    /// restored checkpoint must). Returns what disagrees.
    pub fn check_consistent(&self) -> Result<(), String> {
        let n = self.id.len();
        let lengths = [
            self.position.len(),
            self.velocity.len(),
            self.angular_velocity.len(),
        ];
        if lengths.iter().any(|&l| l != n) {
            return Err(format!("{n} ids but arrays of {lengths:?} entries"));
        }
        if !is_permutation(&self.id, n) {
            return Err(format!("the ids are not a permutation of 0..{n}"));
        }
        Ok(())
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.id.len()
    }

    /// True when there are no particles.
    pub fn is_empty(&self) -> bool {
        self.id.is_empty()
    }

    /// Appends a solid sphere; its id is the next free one. Mass = ρ·4/3·π·R³, I = 2/5·m·R².
    pub fn push(&mut self, p: ParticleInit) {
        let mass = p.density * 4.0 / 3.0 * PI * p.radius.powi(3);
        let inertia = 0.4 * mass * p.radius * p.radius;
        self.id.push(self.id.len() as u32);
        self.position.push(p.position.extend(p.radius));
        self.velocity.push(p.velocity.extend(1.0 / mass));
        self.angular_velocity
            .push(p.angular_velocity.extend(1.0 / inertia));
    }

    /// Appends a kinematic sphere: infinite mass and moment of inertia (1/m = 1/I = 0), so
    /// contact forces do not move it; its motion is prescribed (e.g. glued to a wall, see
    /// `scree_walls::GluedParticles`). It takes part in particle contacts, where its partner's
    /// effective mass is the partner's own, and keeps its contact history like any sphere.
    pub fn push_kinematic(&mut self, p: ParticleInit) {
        self.id.push(self.id.len() as u32);
        self.position.push(p.position.extend(p.radius));
        self.velocity.push(p.velocity.extend(0.0));
        self.angular_velocity.push(p.angular_velocity.extend(0.0));
    }

    /// True when slot `i` holds a kinematic sphere (see [`Particles::push_kinematic`]).
    #[inline]
    pub fn is_kinematic(&self, i: usize) -> bool {
        self.velocity[i].w == 0.0
    }

    /// Number of free (not kinematic) spheres.
    pub fn free_count(&self) -> usize {
        self.velocity.iter().filter(|v| v.w != 0.0).count()
    }

    /// Radius of slot `i`, m.
    #[inline]
    pub fn radius(&self, i: usize) -> Real {
        self.position[i].w
    }

    /// Mass of slot `i`, kg.
    #[inline]
    pub fn mass(&self, i: usize) -> Real {
        1.0 / self.velocity[i].w
    }

    /// Moment of inertia of slot `i`, kg·m².
    #[inline]
    pub fn inertia(&self, i: usize) -> Real {
        1.0 / self.angular_velocity[i].w
    }

    /// Largest radius, m (0 when empty).
    pub fn max_radius(&self) -> Real {
        self.position.iter().map(|p| p.w).fold(0.0, Real::max)
    }

    /// Smallest radius, m (0 when empty).
    pub fn min_radius(&self) -> Real {
        self.position
            .iter()
            .map(|p| p.w)
            .reduce(Real::min)
            .unwrap_or(0.0)
    }

    /// Reorders the slots: new slot `k` holds what old slot `order[k]` held.
    pub fn permute(&mut self, order: &[u32]) {
        assert_eq!(order.len(), self.len(), "permutation length");
        self.id = gather(&self.id, order);
        self.position = gather(&self.position, order);
        self.velocity = gather(&self.velocity, order);
        self.angular_velocity = gather(&self.angular_velocity, order);
    }

    /// Slot of every id: `slot_of_id()[id] = slot`.
    pub fn slot_of_id(&self) -> Vec<u32> {
        let mut slot = vec![0u32; self.len()];
        for (s, &id) in self.id.iter().enumerate() {
            slot[id as usize] = s as u32;
        }
        slot
    }

    /// Total kinetic energy (translation + rotation) of the free spheres, J (kinematic ones,
    /// of infinite mass, are left out).
    pub fn kinetic_energy(&self) -> Real {
        let t: Real = self
            .velocity
            .iter()
            .filter(|v| v.w != 0.0)
            .map(|v| 0.5 * v.truncate().length_squared() / v.w)
            .sum();
        let r: Real = self
            .angular_velocity
            .iter()
            .zip(&self.velocity)
            .filter(|(_, v)| v.w != 0.0)
            .map(|(w, _)| 0.5 * w.truncate().length_squared() / w.w)
            .sum();
        t + r
    }
}

/// True when `values` holds each of `0..n` exactly once.
pub fn is_permutation(values: &[u32], n: usize) -> bool {
    let mut seen = vec![false; n];
    values.len() == n
        && values.iter().all(|&v| match seen.get_mut(v as usize) {
            Some(s) if !*s => {
                *s = true;
                true
            }
            _ => false,
        })
}

/// `out[k] = data[order[k]]`: applies a slot permutation to any per-particle array.
pub fn gather<T: Copy>(data: &[T], order: &[u32]) -> Vec<T> {
    order.iter().map(|&o| data[o as usize]).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn storage_is_gpu_mirrorable() {
        assert_eq!(std::mem::size_of::<Vec4>(), 32);
        let mut p = Particles::default();
        p.push(ParticleInit {
            position: Vec3::new(1.0, 2.0, 3.0),
            velocity: Vec3::ZERO,
            angular_velocity: Vec3::ZERO,
            radius: 0.5,
            density: 1000.0,
        });
        let bytes: &[u8] = bytemuck::cast_slice(&p.position);
        assert_eq!(bytes.len(), 32);
        let m = 1000.0 * 4.0 / 3.0 * PI * 0.125;
        assert!((p.mass(0) - m).abs() < 1e-12 * m);
        assert!((p.inertia(0) - 0.4 * m * 0.25).abs() < 1e-12 * m);
    }
}
