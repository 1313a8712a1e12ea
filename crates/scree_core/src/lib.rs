//! Core types shared by every scree crate.
//!
//! - [`Real`], [`Vec3`], [`Vec4`]: the scalar and vector types of the CPU backend (f64). Every
//!   other crate names only these aliases, so an f32 build is a change here.
//! - [`Particles`]: the dense particle storage, one contiguous `#[repr(C)]` array per field, laid
//!   out so that each array can be copied byte for byte into a GPU storage buffer.
//! - [`Loads`]: per-particle force and torque accumulators written by the contact and wall sets.
//! - [`StepSystems`], [`StepSchedule`]: the step schedule and the record of
//!   which systems a scene installed (printed by `scree schedule`).
//! - [`register_state`], [`capture_state`], [`restore_state`]: the registry of what a checkpoint
//!   holds.
//! - [`write_atomic`]: the one way outputs are written, whole or not at all.
//! - [`ConfigError`]: the one error type of user input, naming key, value, allowed range and unit.
//! - [`format_number`]: the one formatter of numbers in messages (3 significant figures).

pub mod atomic_file;
mod clock;
mod error;
mod loads;
mod number;
mod particles;
mod schedule;
pub mod state;
pub mod tagged;
mod tasks;

pub use atomic_file::{write_atomic, write_atomic_with};
pub use clock::{Gravity, SimClock};
pub use error::{ConfigError, ConfigResult, Location, allowed_range};
pub use loads::Loads;
pub use number::{format_lower_bound, format_number, format_vector};
pub use particles::{ParticleInit, Particles, gather, is_permutation};
pub use schedule::{ScheduleManifest, SetTimes, StepSchedule, StepSystems, short_type_name};
pub use state::{StateError, capture_state, register_state, register_state_check, restore_state};
pub use tasks::{items_per_task, run_tasks};

/// Floating-point type of the CPU backend (f64). Units are SI wherever a value carries one.
pub type Real = f64;
/// Three-component vector of [`Real`] used in computations (m, m/s, N, …).
pub type Vec3 = glam::DVec3;
/// Four-component vector of [`Real`]: the storage type of per-particle arrays (xyz + one scalar),
/// 32 bytes with no padding, so arrays of it mirror to GPU storage buffers as they are.
pub type Vec4 = glam::DVec4;

/// π as a [`Real`].
pub const PI: Real = std::f64::consts::PI;
