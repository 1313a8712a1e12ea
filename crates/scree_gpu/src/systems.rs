//! The GPU backend's systems: each encodes its set's compute passes, in the same
//! [`StepSystems`] sets as the CPU's systems, and the mirror copies the state back for the CPU.

use bevy_ecs::prelude::*;
use scree_core::{Loads, Particles, SimClock, StepSchedule, StepSystems};
use scree_walls::Walls;

use crate::state::GpuState;

/// The first error the GPU flagged (see [`GpuState::download`]); `None` while healthy.
#[derive(Resource, Debug, Clone, Default, PartialEq)]
pub struct GpuFault(pub Option<String>);

/// Broadphase set: bins the particles and sorts them into cell order.
pub fn gpu_broadphase(mut gpu: ResMut<GpuState>) {
    gpu.encode_broadphase();
}

/// Contact set: the particle–particle forces, a per-particle gather.
pub fn gpu_pair_forces(mut gpu: ResMut<GpuState>) {
    gpu.encode_pair_forces();
}

/// Wall set: the particle–wall forces (the walls uploaded when they changed).
pub fn gpu_wall_forces(mut gpu: ResMut<GpuState>, walls: Res<Walls>) {
    gpu.encode_wall_forces(&walls.walls);
}

/// Integrate set: leap-frog on the GPU; submits a batch of steps now and then.
pub fn gpu_integrate(mut gpu: ResMut<GpuState>, clock: Res<SimClock>) {
    gpu.encode_integrate(clock.dt);
}

/// Sample set, first: copies the GPU's particles and loads into the CPU's [`Particles`] and
/// [`Loads`], which the scene's samplers read.
pub fn gpu_mirror(
    mut gpu: ResMut<GpuState>,
    mut particles: ResMut<Particles>,
    mut loads: ResMut<Loads>,
    mut fault: ResMut<GpuFault>,
) {
    if let Err(e) = gpu.download(&mut particles, &mut loads)
        && fault.0.is_none()
    {
        fault.0 = Some(e);
    }
}

/// Adds the GPU systems to the sets (the wall set only with walls) and the mirror at the head of
/// the sample set; `state` goes into the world.
pub fn install_systems(builder: &mut StepSchedule, world: &mut World, state: GpuState) {
    let walls = state.parts().walls;
    world.insert_resource(state);
    world.insert_resource(GpuFault::default());
    builder.add(StepSystems::Broadphase, gpu_broadphase);
    builder.add(StepSystems::Contact, gpu_pair_forces);
    if walls {
        builder.add(StepSystems::Wall, gpu_wall_forces);
    }
    builder.add(StepSystems::Integrate, gpu_integrate);
    builder.add(StepSystems::Sample, gpu_mirror);
}

/// Brings the CPU's mirror up to date (a no-op in a world without the GPU backend); the error is
/// what the GPU flagged, now or at an earlier mirror.
pub fn mirror(world: &mut World) -> Result<(), String> {
    if !world.contains_resource::<GpuState>() {
        return Ok(());
    }
    world.resource_scope(|world, mut gpu: Mut<GpuState>| {
        world.resource_scope(|world, mut particles: Mut<Particles>| {
            let mut loads = world.resource_mut::<Loads>();
            gpu.download(&mut particles, &mut loads)
        })
    })?;
    match &world.resource::<GpuFault>().0 {
        Some(e) => Err(e.clone()),
        None => Ok(()),
    }
}
