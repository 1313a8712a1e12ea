use scree_core::{Real, Vec3};

use crate::gpu::KernelWgsl;
use crate::lanes::{ContactLanes, ForceLanes, LANES, RealLanes, Touching};

/// Geometry and kinematics of one contact, as seen from body i (a particle) against body j
/// (another particle, or a wall of infinite radius and mass).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactPoint {
    /// Unit normal pointing from j towards i.
    pub normal: Vec3,
    /// Normal overlap δn, m (> 0 while touching).
    pub overlap: Real,
    /// Velocity of i's contact point relative to j's, m/s:
    /// (v_i − v_j) − (a_i ω_i + a_j ω_j) × n with the lever arms a = R − δn/2 to the middle of the
    /// overlap; against a wall, the wall's material velocity there replaces v_j + a_j ω_j × n.
    pub velocity: Vec3,
    /// Effective radius R̄ = R_i R_j / (R_i + R_j), m (R_i for a wall).
    pub effective_radius: Real,
    /// Effective mass m* = m_i m_j / (m_i + m_j), kg (m_i for a wall).
    pub effective_mass: Real,
}

impl ContactPoint {
    /// Normal component of the relative velocity, m/s (negative while approaching).
    #[inline]
    pub fn normal_velocity(&self) -> Real {
        self.velocity.dot(self.normal)
    }

    /// Tangential (slip) part of the relative contact-point velocity, m/s.
    #[inline]
    pub fn slip_velocity(&self) -> Vec3 {
        self.velocity - self.normal_velocity() * self.normal
    }

    /// A stored tangential displacement (m) turned into this contact's tangent plane with its
    /// length kept, so that a pair whose normal rotates rigidly keeps the same tangential state.
    #[inline]
    pub fn turn_into_tangent_plane(&self, displacement: Vec3) -> Vec3 {
        let in_plane = displacement - displacement.dot(self.normal) * self.normal;
        match in_plane.length_squared() {
            l2 if l2 > 0.0 => in_plane * (displacement.length_squared() / l2).sqrt(),
            _ => Vec3::ZERO,
        }
    }
}

/// What a kernel returns for one contact.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ContactForce {
    /// Normal force along the normal (from j to i), N; positive pushes i away from j.
    pub normal: Real,
    /// Tangential force on i at the contact point, N (perpendicular to the normal).
    pub tangential: Vec3,
}

/// A contact's history as the other sphere of the pair sees it: what the engine carries over
/// when a re-sort turns a pair round (sphere j becomes i).
///
/// A displacement or a force changes sign; a scalar (a largest overlap, a contact age) stays.
/// Implemented for `()` and for [`Vec3`] (a displacement from sphere i's side).
pub trait ContactHistory {
    /// The same history seen from the other sphere.
    fn reversed(self) -> Self;
}

impl ContactHistory for () {
    fn reversed(self) -> Self {}
}

impl ContactHistory for Vec3 {
    fn reversed(self) -> Self {
        -self
    }
}

/// The per-contact force of a law: a plain `Copy` struct of mixed parameters and a pure function.
///
/// This is what runs inside the contact loop, once per touching pair per step, so it must not
/// allocate, lock or call through a vtable. The engine owns the geometry (normals, overlaps,
/// relative velocities, torques, rolling resistance); the kernel owns only the force law.
///
/// # History
///
/// [`PairKernel::History`] is the per-contact state the law keeps (e.g. the tangential
/// displacement), seen from sphere i of the pair. The engine stores one per candidate pair,
/// carries it across neighbour-list rebuilds and particle re-sorting (keyed by stable particle
/// ids; where a re-sort turns a pair round, as [`ContactHistory::reversed`]), and resets it to
/// `Default::default()` when the contact opens. A law without history uses `()`, which costs no
/// memory and removes the history carriers from the schedule.
///
/// # Example
///
/// ```
/// use scree_contact::{ContactForce, ContactPoint, PairKernel};
/// use scree_core::Real;
///
/// /// Frictionless linear spring, k in N/m.
/// #[derive(Clone, Copy)]
/// struct Spring { k: Real }
///
/// impl PairKernel for Spring {
///     type History = ();
///     const HAS_TANGENTIAL: bool = false;
///     fn force(&self, c: &ContactPoint, _: &mut (), _dt: Real) -> ContactForce {
///         ContactForce { normal: self.k * c.overlap, ..Default::default() }
///     }
/// }
/// ```
pub trait PairKernel: Copy + Send + Sync + 'static {
    /// Per-contact state, reset to `Default` when the contact opens. It is part of every
    /// checkpoint, hence serde: derive `Serialize` and `Deserialize` on it.
    type History: ContactHistory
        + Copy
        + Default
        + Send
        + Sync
        + std::fmt::Debug
        + serde::Serialize
        + serde::de::DeserializeOwned
        + 'static;

    /// False when the law never produces a tangential force: the engine then computes no
    /// contact torques at all.
    const HAS_TANGENTIAL: bool;

    /// Force of one touching contact (`c.overlap > 0`); `dt` is the time step, s.
    fn force(&self, c: &ContactPoint, history: &mut Self::History, dt: Real) -> ContactForce;

    /// Forces of [`LANES`] contacts at once, what the pair loop calls: lane by lane, bit for bit,
    /// what [`PairKernel::force`] gives, for the lanes `touching` marks (the others' results
    /// and histories are discarded). The default calls [`PairKernel::force`] on each touching
    /// lane; a law overrides it with SIMD arithmetic (see [`crate::lanes`]) where that pays, and
    /// the conformance suite checks that both agree.
    #[inline(always)]
    fn force_lanes(
        &self,
        c: &ContactLanes,
        touching: &Touching,
        history: &mut [Self::History; LANES],
        dt: Real,
    ) -> ForceLanes {
        ForceLanes::from_forces(std::array::from_fn(|l| {
            if touching.lanes[l] {
                self.force(&c.lane(l), &mut history[l], dt)
            } else {
                ContactForce::default()
            }
        }))
    }

    /// The kernel's force law as WGSL with its parameters, for the GPU backend (see
    /// [`crate::gpu`]); `None` (the default) keeps the law on the CPU.
    fn wgsl(&self) -> Option<KernelWgsl> {
        None
    }

    /// A contact's history as the GPU keeps it, a vector (m): what checkpoints of GPU runs
    /// carry across backends. Laws with [`PairKernel::wgsl`] whose history is a vector
    /// override it (the default, for laws without history, is zero).
    fn history_vector(_history: &Self::History) -> Vec3 {
        Vec3::ZERO
    }

    /// The history of a contact whose GPU vector is `v` (m), the inverse of
    /// [`PairKernel::history_vector`] (the default: no history).
    fn history_from_vector(_v: Vec3) -> Self::History {
        Self::History::default()
    }
}

/// The normal part of a law, on its own: what a law installs when μ = 0.
pub trait NormalForce: Copy + Send + Sync + std::fmt::Debug + 'static {
    /// Normal force of a touching contact along `c.normal`, N (positive repels).
    fn normal_force(&self, c: &ContactPoint) -> Real;

    /// Normal forces of [`LANES`] contacts, lane by lane what [`NormalForce::normal_force`] gives
    /// (see [`PairKernel::force_lanes`]); the default evaluates it lane by lane.
    #[inline(always)]
    fn normal_force_lanes(&self, c: &ContactLanes) -> RealLanes {
        RealLanes::from(std::array::from_fn::<Real, LANES, _>(|l| {
            self.normal_force(&c.lane(l))
        }))
    }

    /// The law as WGSL with the parameters of this normal part, for the GPU backend (the
    /// frictionless kernel [`NormalOnly`] uses only its `law_normal_force`); `None` (the
    /// default) keeps the law on the CPU.
    fn wgsl(&self) -> Option<KernelWgsl> {
        None
    }
}

/// A frictionless kernel made of a law's [`NormalForce`]: no history, no tangential force, so
/// the schedule carries no history and computes no torques.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NormalOnly<N: NormalForce>(pub N);

impl<N: NormalForce> PairKernel for NormalOnly<N> {
    type History = ();
    const HAS_TANGENTIAL: bool = false;

    #[inline(always)]
    fn force(&self, c: &ContactPoint, _: &mut (), _dt: Real) -> ContactForce {
        ContactForce {
            normal: self.0.normal_force(c),
            tangential: Vec3::ZERO,
        }
    }

    #[inline(always)]
    fn force_lanes(
        &self,
        c: &ContactLanes,
        _: &Touching,
        _: &mut [(); LANES],
        _dt: Real,
    ) -> ForceLanes {
        ForceLanes {
            normal: self.0.normal_force_lanes(c),
            tangential: crate::lanes::Vec3Lanes::zero(),
        }
    }

    fn wgsl(&self) -> Option<KernelWgsl> {
        self.0.wgsl()
    }
}
