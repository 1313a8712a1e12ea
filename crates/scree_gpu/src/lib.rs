//! scree's GPU backend, on wgpu (Vulkan, Metal, DX12: any vendor's GPU).
//!
//! The backend installs its systems into the same [`scree_core::StepSystems`] sets as the CPU's
//! ([`install_systems`]): each encodes compute passes over particle data that stays on the GPU
//! between output intervals ([`GpuState`]); the CPU's [`scree_core::Particles`] is a mirror,
//! brought up to date only when the CPU reads it ([`mirror`]). The kernels are WGSL in the
//! repository's `shaders/`, composed with the selected law's `law.wgsl` and only the parts the
//! scene needs ([`compose`]). Positions are fixed-point integers ([`layout::FixedFrame`]), the
//! arithmetic f32; results are bitwise reproducible (no float atomics, a fixed summation order).

pub mod compose;
pub mod device;
pub mod layout;
mod pipelines;
pub mod state;
pub mod systems;

pub use compose::{ENGINE_SHADERS, KernelParts, compose};
pub use device::{
    AdapterDescription, DeviceNeeds, GpuDevice, GpuError, REQUIRE_GPU_VAR, gpu_required,
};
pub use state::{BATCH_STEPS, GpuScene, GpuState, HISTORY_SLOTS, device_needs};
pub use systems::{GpuFault, install_systems, mirror, prepare_checkpoint, restore_checkpoint};
