//! What a contact law gives the GPU backend: its force law as WGSL and its parameters as numbers.
//!
//! A law that runs on the GPU ships a `law.wgsl` next to its Rust kernel. The GPU backend
//! composes the contact kernel from the engine's `shaders/contact.wgsl` and that file, keeping
//! only the parts a scene needs (see [`GpuLaw`]); a law whose kernel returns no [`KernelWgsl`] is
//! refused on the GPU with an error naming it.
//!
//! # The WGSL contract
//!
//! The law's file sees the engine's `Contact` struct (the [`crate::ContactPoint`] of one contact,
//! f32, SI units: `normal`, `overlap`, `velocity`, `effective_radius`, `effective_mass`) and
//! `Material`, whose `law: array<vec4<f32>, 2>` holds [`KernelWgsl::params`] in order. It defines
//!
//! ```wgsl
//! // Normal force along c.normal, N (positive repels): the whole law when μ = 0.
//! fn law_normal_force(c: Contact, m: Material) -> f32
//! // Tangential force on i, N, updating the contact's tangential history (m) in place.
//! fn law_tangential_force(c: Contact, m: Material, normal_force: f32,
//!                         history: ptr<function, vec3<f32>>, dt: f32) -> vec3<f32>
//! ```
//!
//! `law_tangential_force` is composed in only when some contact has μ > 0, between the lines
//! `//#if TANGENTIAL` and `//#endif` of the law's file.

use bevy_ecs::prelude::{Resource, World};
use scree_core::{Real, Vec3};

/// Number of f32 law parameters a material carries on the GPU.
pub const GPU_LAW_PARAMS: usize = 8;

/// A kernel's force law for the GPU: the WGSL source and the kernel's mixed parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct KernelWgsl {
    /// The law's WGSL (see the module docs for the functions it defines).
    pub source: &'static str,
    /// The kernel's parameters in the order its WGSL reads them (`m.law[k / 4][k % 4]`), in the
    /// units of the Rust kernel's fields, f32.
    pub params: [f32; GPU_LAW_PARAMS],
}

/// What the GPU does for rolling resistance.
#[derive(Debug, Clone, PartialEq)]
pub enum GpuRolling {
    /// None (μr = 0).
    None,
    /// Zhou's torque μr·R_i·|F_n| against each sphere's own spin, capped by the integrator;
    /// the coefficient μr, dimensionless.
    OwnSpinCap(Real),
    /// A model the GPU backend does not have; its name.
    Unsupported(String),
}

/// One kind of contact as the GPU evaluates it: the parameters of its law and rolling model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GpuMaterial {
    /// The law's parameters ([`KernelWgsl::params`]).
    pub law: [f32; GPU_LAW_PARAMS],
    /// Rolling friction coefficient μr of the spin-capped model, dimensionless (0: none).
    pub rolling_friction: f32,
}

/// A built law as the GPU backend composes it ([`crate::InstalledLaw::gpu`]).
#[derive(Debug, Clone, PartialEq)]
pub struct GpuLaw {
    /// The law's WGSL.
    pub source: &'static str,
    /// Some contact has a tangential force: the contact kernel keeps per-contact history.
    pub tangential: bool,
    /// Some contact has rolling resistance (spin-capped): torques carry its magnitude.
    pub rolling: bool,
    /// Particle–particle contacts.
    pub pair: GpuMaterial,
    /// One entry per wall (in the scene's order of walls), its material's parameters.
    pub walls: Vec<GpuMaterial>,
}

/// The contact histories of a world as vectors (m), in the CPU's layout: what a GPU run's
/// checkpoint carries, so that it resumes on either backend.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct HistoryVectors {
    /// One per candidate pair of the neighbour list, in its order (δs from the side of the
    /// pair's `i`).
    pub pairs: Vec<Vec3>,
    /// One per particle slot and wall: entry `slot · walls + wall`.
    pub walls: Vec<Vec3>,
}

/// Moves the installed law's histories between its checkpoint parts (`contact.pair_history`,
/// `contact.wall_history`, typed by its kernel) and [`HistoryVectors`]; inserted by
/// [`crate::InstalledLaw::install_state`].
#[derive(Resource, Debug, Clone, Copy)]
pub struct HistoryCodec {
    /// The law keeps a history (some contact has friction).
    pub keeps_history: bool,
    /// The histories of a world as vectors.
    pub export: fn(&World) -> HistoryVectors,
    /// Replaces the histories of a world by these.
    pub import: fn(&mut World, HistoryVectors),
}
