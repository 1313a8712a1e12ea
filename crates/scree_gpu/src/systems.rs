//! The GPU backend's systems: each encodes its set's compute passes, in the same
//! [`StepSystems`] sets as the CPU's systems, and the mirror copies the state back for the CPU.

use bevy_ecs::prelude::*;
use scree_broadphase::{BroadphaseConfig, NeighborList};
use scree_contact::gpu::{HistoryCodec, HistoryVectors};
use scree_core::{Loads, Particles, SimClock, StepSchedule, StepSystems, Vec3};
use scree_walls::Walls;

use crate::state::{GpuState, HISTORY_SLOTS};

/// The partner id that ends a row of history slots (`NO_PARTNER` in WGSL).
const NO_PARTNER: u32 = u32::MAX;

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

/// Puts the GPU's state into the world's checkpoint parts in the CPU's form, so that the
/// checkpoint resumes on either backend: the particles and loads (the mirror), a neighbour list
/// built over the current slots (without re-sorting them), and the law's histories aligned with
/// it ([`HistoryCodec`]). A no-op in a world without the GPU backend.
pub fn prepare_checkpoint(world: &mut World) -> Result<(), String> {
    if !world.contains_resource::<GpuState>() {
        return Ok(());
    }
    mirror(world)?;
    let (rows, walls) = world.resource_mut::<GpuState>().download_history();
    let mut config = *world.resource::<BroadphaseConfig>();
    config.sort_every = 0;
    let mut particles = world.resource::<Particles>().clone();
    let mut list = NeighborList::default();
    list.rebuild(&mut particles, &config);
    let codec = *world.resource::<HistoryCodec>();
    if codec.keeps_history {
        let slots = HISTORY_SLOTS as usize;
        let vector = |h: &[u32; 4]| {
            let c = |k: usize| f64::from(f32::from_bits(h[k]));
            Vec3::new(c(0), c(1), c(2))
        };
        let pairs = (0..list.len())
            .map(|k| {
                // Both rows of a pair hold its history from the smaller id's side, the side the
                // GPU evaluates it from; the list's from the side of its `i`.
                let (a, b) = (list.i[k] as usize, list.j[k] as usize);
                let partner = particles.id[b];
                let from_smaller_id = rows[a * slots..(a + 1) * slots]
                    .iter()
                    .take_while(|h| h[3] != NO_PARTNER)
                    .find(|h| h[3] == partner)
                    .map_or(Vec3::ZERO, vector);
                from_side_of_i(&particles.id, a, b, from_smaller_id)
            })
            .collect();
        let walls = walls
            .iter()
            .map(|w| Vec3::new(w[0].into(), w[1].into(), w[2].into()))
            .collect();
        (codec.import)(world, HistoryVectors { pairs, walls });
    }
    world.insert_resource(list);
    Ok(())
}

/// A pair history `v` (a displacement, m) seen from slot `a` instead of from the smaller stable
/// id of slots `a` and `b`, or the other way: the same where `a` has the smaller id, else
/// opposite (the map is its own inverse).
fn from_side_of_i(id: &[u32], a: usize, b: usize, v: Vec3) -> Vec3 {
    if id[a] < id[b] { v } else { -v }
}

/// Uploads a restored checkpoint's state (from either backend) to the GPU: the particles in
/// their slots and the law's histories turned into per-particle rows. A no-op in a world without
/// the GPU backend.
pub fn restore_checkpoint(world: &mut World) -> Result<(), String> {
    if !world.contains_resource::<GpuState>() {
        return Ok(());
    }
    let particles = world.resource::<Particles>().clone();
    let n = particles.len();
    let slots = HISTORY_SLOTS as usize;
    let mut rows = vec![[0, 0, 0, NO_PARTNER]; n * slots];
    let mut filled = vec![0usize; n];
    let codec = *world.resource::<HistoryCodec>();
    let vectors = if codec.keeps_history {
        (codec.export)(world)
    } else {
        HistoryVectors::default()
    };
    let list = world.resource::<NeighborList>();
    if vectors.pairs.len() == list.len() {
        for (k, v) in vectors.pairs.iter().enumerate() {
            if *v == Vec3::ZERO {
                continue;
            }
            let (a, b) = (list.i[k] as usize, list.j[k] as usize);
            // The list's history is from the side of its `i`; both rows get the smaller id's.
            let from_smaller_id = from_side_of_i(&particles.id, a, b, *v);
            let bits = from_smaller_id.as_vec3().to_array().map(f32::to_bits);
            for (own, partner) in [(a, b), (b, a)] {
                if filled[own] == slots {
                    return Err(format!(
                        "particle {} has more than the GPU's {HISTORY_SLOTS} contacts with history",
                        particles.id[own]
                    ));
                }
                rows[own * slots + filled[own]] =
                    [bits[0], bits[1], bits[2], particles.id[partner]];
                filled[own] += 1;
            }
        }
    }
    let walls: Vec<[f32; 4]> = vectors
        .walls
        .iter()
        .map(|v| v.as_vec3().extend(0.0).to_array())
        .collect();
    world
        .resource_mut::<GpuState>()
        .upload_state(&particles, &rows, &walls);
    Ok(())
}
