//! Two contacts at once: the structure-of-arrays form the pair loop hands to
//! [`PairKernel::force_lanes`](crate::PairKernel::force_lanes).
//!
//! The pair loop gathers the touching candidate pairs into groups of [`LANES`] and computes
//! their geometry with SIMD arithmetic (`wide`'s `f64x2` through `ultraviolet`'s `DVec3x2`):
//! every operation is the IEEE operation the scalar code does, in the same order, so a lane
//! holds bit for bit what [`ContactPoint`] would. A law may evaluate its force the same way; the
//! default evaluates the scalar kernel lane by lane.
//!
//! Why two lanes: on the 2-core AMD EPYC machine of `docs/performance.md` four lanes were
//! 15–20 % slower than two for the base drum's contact set, on x86-64's baseline SSE2 (vectors
//! of four spill the 16 registers) and built for AVX2 (`-C target-cpu=native`) alike; two lanes
//! made the set 1.19 times as fast as the scalar loop. Two lanes are also what every x86-64 and
//! aarch64 processor has.

pub use ultraviolet::{DVec3x2 as Vec3Lanes, f64x2 as RealLanes};
/// Lane-wise comparisons of [`RealLanes`], giving masks for `blend`.
pub use wide::{CmpEq, CmpGe, CmpGt, CmpLe, CmpLt};

use scree_core::{Real, Vec3};

use crate::kernel::{ContactForce, ContactPoint};

/// Contacts evaluated together.
pub const LANES: usize = 2;

/// Which lanes hold a touching contact: the others carry arbitrary values (NaN included) and
/// their results are discarded.
#[derive(Debug, Clone, Copy)]
pub struct Touching {
    /// All bits set in a touching lane, clear elsewhere (a comparison's result).
    pub mask: RealLanes,
    /// The same as booleans.
    pub lanes: [bool; LANES],
}

impl Touching {
    /// Every lane touching.
    pub fn all() -> Self {
        Self::from_mask(RealLanes::ZERO.cmp_eq(RealLanes::ZERO))
    }

    /// From a comparison's mask.
    #[inline(always)]
    pub fn from_mask(mask: RealLanes) -> Self {
        let bits = mask.move_mask();
        Self {
            mask,
            lanes: std::array::from_fn(|l| bits & (1 << l) != 0),
        }
    }
}

/// [`LANES`] contacts as seen from their bodies i, lane by lane what [`ContactPoint`] holds (same
/// meanings, same units).
#[derive(Debug, Clone, Copy)]
pub struct ContactLanes {
    /// Unit normals pointing from j towards i.
    pub normal: Vec3Lanes,
    /// Normal overlaps δn, m.
    pub overlap: RealLanes,
    /// Contact-point velocities of i relative to j, m/s.
    pub velocity: Vec3Lanes,
    /// Effective radii R̄, m.
    pub effective_radius: RealLanes,
    /// Effective masses m*, kg.
    pub effective_mass: RealLanes,
}

impl ContactLanes {
    /// Normal components of the relative velocities, m/s, as [`ContactPoint::normal_velocity`].
    #[inline(always)]
    pub fn normal_velocity(&self) -> RealLanes {
        self.velocity.dot(self.normal)
    }

    /// Slip velocities, m/s, as [`ContactPoint::slip_velocity`].
    #[inline(always)]
    pub fn slip_velocity(&self) -> Vec3Lanes {
        self.velocity - self.normal * self.normal_velocity()
    }

    /// Stored tangential displacements (m) turned into each contact's tangent plane with their
    /// lengths kept, as [`ContactPoint::turn_into_tangent_plane`].
    #[inline(always)]
    pub fn turn_into_tangent_plane(&self, displacement: Vec3Lanes) -> Vec3Lanes {
        let in_plane = displacement - self.normal * displacement.dot(self.normal);
        let l2 = in_plane.mag_sq();
        let turned = in_plane * (displacement.mag_sq() / l2).sqrt();
        Vec3Lanes::blend(l2.cmp_gt(RealLanes::ZERO), turned, Vec3Lanes::zero())
    }

    /// [`LANES`] contacts as lanes.
    pub fn from_points(c: &[ContactPoint; LANES]) -> Self {
        Self {
            normal: vec_lanes(c.map(|c| c.normal)),
            overlap: RealLanes::from(c.map(|c| c.overlap)),
            velocity: vec_lanes(c.map(|c| c.velocity)),
            effective_radius: RealLanes::from(c.map(|c| c.effective_radius)),
            effective_mass: RealLanes::from(c.map(|c| c.effective_mass)),
        }
    }

    /// Lane `l` as a [`ContactPoint`].
    pub fn lane(&self, l: usize) -> ContactPoint {
        ContactPoint {
            normal: lane_vec(self.normal, l),
            overlap: self.overlap.to_array()[l],
            velocity: lane_vec(self.velocity, l),
            effective_radius: self.effective_radius.to_array()[l],
            effective_mass: self.effective_mass.to_array()[l],
        }
    }
}

/// What [`PairKernel::force_lanes`](crate::PairKernel::force_lanes) returns, lane by lane a
/// [`ContactForce`].
#[derive(Debug, Clone, Copy)]
pub struct ForceLanes {
    /// Normal forces along the normals, N.
    pub normal: RealLanes,
    /// Tangential forces on i, N.
    pub tangential: Vec3Lanes,
}

impl ForceLanes {
    /// [`LANES`] scalar results as lanes.
    pub fn from_forces(f: [ContactForce; LANES]) -> Self {
        Self {
            normal: RealLanes::from(f.map(|f| f.normal)),
            tangential: vec_lanes(f.map(|f| f.tangential)),
        }
    }
}

/// [`LANES`] vectors as lanes.
#[inline(always)]
pub fn vec_lanes(v: [Vec3; LANES]) -> Vec3Lanes {
    Vec3Lanes::new(
        RealLanes::from(v.map(|v| v.x)),
        RealLanes::from(v.map(|v| v.y)),
        RealLanes::from(v.map(|v| v.z)),
    )
}

/// Lane `l` of `v`.
#[inline(always)]
pub fn lane_vec(v: Vec3Lanes, l: usize) -> Vec3 {
    Vec3::new(v.x.to_array()[l], v.y.to_array()[l], v.z.to_array()[l])
}

/// The lanes of `v` as [`LANES`] vectors.
#[inline(always)]
pub fn lane_vecs(v: Vec3Lanes) -> [Vec3; LANES] {
    let (x, y, z) = (v.x.to_array(), v.y.to_array(), v.z.to_array());
    std::array::from_fn(|l| Vec3::new(x[l], y[l], z[l]))
}

/// `x` in every lane.
#[inline(always)]
pub fn splat(x: Real) -> RealLanes {
    RealLanes::splat(x)
}
