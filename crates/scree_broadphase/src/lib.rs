//! Neighbour search of scree: an O(N) cell list with a Verlet skin.
//!
//! Every step, [`update_neighbor_list`] checks whether some particle has moved more than half the
//! skin since the last rebuild. Only then does it rebuild the [`NeighborList`]: positions on
//! periodic axes are wrapped into the box, the particle storage is re-sorted in cell order every
//! [`BroadphaseConfig::sort_every`] rebuilds for memory locality, particles are binned into
//! cells of at least `2 · max radius + skin` (the cell count is capped at `8 N + 64` by
//! enlarging cells, so a stray particle cannot blow up memory), and each particle's partners are
//! gathered from the 27 surrounding cells in parallel with rayon (fewer on a periodic axis of one
//! or two cells, whose cells are each visited once and whose image shifts are taken by minimum
//! image; a period must be at least twice the cut-off, see [`PeriodicBox::validate`]). The list is a half list whose
//! pairs are oriented from the smaller slot, sorted by slot, and bitwise identical whatever the
//! number of rayon threads. A transposed index, per-pair periodic image shifts and a map to the
//! pairs of the previous list (with the pairs a re-sort turned round) let the contact crates
//! scatter forces and carry contact history across rebuilds and re-sorts.

mod grid;
mod list;
mod settings;
#[cfg(test)]
mod tests;

use bevy_ecs::prelude::*;
use scree_core::{Particles, StepSchedule, StepSystems};

pub use list::{MIN_ADAPTIVE_SKIN_FRACTION, NO_PAIR, NeighborList, REBUILD_COST_IN_PAIR_STEPS};
pub use settings::{
    BroadphaseConfig, BroadphaseSettings, DEFAULT_SKIN_FRACTION, DEFAULT_SORT_EVERY, PeriodicBox,
};

/// The broadphase system: rebuilds the [`NeighborList`] when the skin check asks for it (see
/// [`NeighborList::needs_rebuild`] and [`NeighborList::rebuild`]), else clears
/// [`NeighborList::rebuilt`] and [`NeighborList::last_order`]. On a rebuild it may wrap and
/// re-sort [`Particles`].
pub fn update_neighbor_list(
    mut particles: ResMut<Particles>,
    mut list: ResMut<NeighborList>,
    settings: Res<BroadphaseConfig>,
) {
    list.update(&mut particles, &settings);
}

/// Inserts `config` and an empty [`NeighborList`] into `world` and adds
/// [`update_neighbor_list`] to [`StepSystems::Broadphase`]. The first run builds the list.
pub fn install(builder: &mut StepSchedule, world: &mut World, config: BroadphaseConfig) {
    insert_state(world, config);
    builder.add(StepSystems::Broadphase, update_neighbor_list);
}

/// Inserts `config` and an empty [`NeighborList`] into `world` and registers the list as a
/// checkpoint part, without the system: for a backend that searches neighbours its own way but
/// writes checkpoints the CPU resumes (the GPU builds the list when it writes one).
pub fn insert_state(world: &mut World, config: BroadphaseConfig) {
    world.insert_resource(config);
    world.insert_resource(NeighborList::default());
    scree_core::register_state::<NeighborList>(world, "broadphase.neighbor_list");
    scree_core::register_state_check(world, "broadphase.neighbor_list", |w| {
        let n = w.get_resource::<Particles>().map_or(0, Particles::len);
        w.resource::<NeighborList>().check_consistent(n)
    });
}
