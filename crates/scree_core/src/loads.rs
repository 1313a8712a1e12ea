use bevy_ecs::prelude::Resource;

use crate::Vec4;

/// Per-particle loads of the current step, indexed by storage slot.
///
/// The contact set overwrites them, the wall set adds to them, the integrate set reads them.
#[derive(Resource, Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Loads {
    /// Contact force, N (xyz); w unused.
    pub force: Vec<Vec4>,
    /// Contact torque about the centre, N·m (xyz); w = magnitude of the rolling-resistance torque,
    /// N·m, which acts against the particle's spin and is applied by the integrator so that it
    /// never reverses the spin within a step.
    pub torque: Vec<Vec4>,
}

impl Loads {
    /// Zeroed loads for `n` particles.
    pub fn zeroed(n: usize) -> Self {
        Self {
            force: vec![Vec4::ZERO; n],
            torque: vec![Vec4::ZERO; n],
        }
    }
}
