//! The particle–wall couples that may touch until the next neighbour-list rebuild.
//!
//! Most spheres of a bed are far from every wall: in the base drum the list holds about 1500 of
//! the 20,496 couples. The wall system evaluates only the couples this list holds; the list
//! is made again at every rebuild of the [`NeighborList`], whose skin check bounds how far a
//! sphere moves (and grows) before the next one, so a couple left out cannot touch before then.
//! Couples left out keep the default history, as a couple apart always does, so the wall forces
//! are bitwise those of evaluating every couple.

use bevy_ecs::prelude::*;
use scree_broadphase::NeighborList;
use scree_core::{Particles, Real};
use scree_walls::Walls;

use crate::kernel::PairKernel;
use crate::systems::WallHistory;

/// The couples of [`Walls`] and particle slots that may touch, grouped by slot (inserted by the
/// CPU backend only when the scene has walls; not state: a resumed run makes it on its first
/// step).
#[derive(Resource, Debug, Clone, Default, PartialEq)]
pub struct WallNeighbors {
    /// Slots of the particles near some wall, increasing.
    slots: Vec<u32>,
    /// Offsets into `walls`, one more than `slots`: the walls near `slots[k]` are
    /// `walls[start[k]..start[k + 1]]`.
    start: Vec<u32>,
    /// Wall indices of the couples, increasing within a slot.
    walls: Vec<u32>,
    /// Per wall, whether its geometry moved when the list was made: such a wall is near every
    /// particle.
    moving: Vec<bool>,
    /// [`NeighborList::rebuilds`] when the list was made; `None` before the first.
    made_at: Option<u64>,
    /// Number of particles when the list was made.
    particles: usize,
}

impl WallNeighbors {
    /// Whether the list no longer covers the step: the neighbour list was rebuilt, the particle
    /// count changed, or a wall started or stopped moving its geometry.
    fn is_stale(&self, list: &NeighborList, particles: usize, walls: &Walls) -> bool {
        self.made_at != Some(list.rebuilds)
            || self.particles != particles
            || self.moving.len() != walls.walls.len()
            || walls
                .walls
                .iter()
                .zip(&self.moving)
                .any(|(w, &m)| w.geometry_moves() != m)
    }

    /// Number of couples listed.
    pub fn couples(&self) -> usize {
        self.walls.len()
    }

    /// Number of particles near some wall.
    pub fn particles_near(&self) -> usize {
        self.slots.len()
    }

    /// The listed particles whose slots lie in `slots`, each with its near walls.
    pub fn in_slots(
        &self,
        slots: std::ops::Range<usize>,
    ) -> impl Iterator<Item = (usize, &[u32])> + '_ {
        let from = self.slots.partition_point(|&s| (s as usize) < slots.start);
        let to = self.slots.partition_point(|&s| (s as usize) < slots.end);
        (from..to).map(move |k| {
            let (a, b) = (self.start[k] as usize, self.start[k + 1] as usize);
            (self.slots[k] as usize, &self.walls[a..b])
        })
    }
}

/// Makes the [`WallNeighbors`] again when they are stale (see [`WallNeighbors::is_stale`]): the
/// couples within the margin of touching, every couple of a wall whose geometry moves, and the
/// default history for every couple left out (a couple that far does not touch now). On the
/// step of a rebuild the particles sit where the skin check measures from, so the margin is
/// half the skin (and a relative 1e-9 for round-off); on any other step (the first of a resumed
/// run, a wall that started or stopped moving) they may already have moved up to that much,
/// and the margin is the whole skin.
pub fn update_wall_neighbors<K: PairKernel>(
    particles: Res<Particles>,
    walls: Res<Walls>,
    list: Res<NeighborList>,
    mut neighbors: ResMut<WallNeighbors>,
    mut history: ResMut<WallHistory<K>>,
) {
    let n = particles.len();
    if !neighbors.is_stale(&list, n, &walls) {
        return;
    }
    let nw = walls.walls.len();
    history.history.resize(n * nw, K::History::default());
    let margin: Real = if list.rebuilt {
        0.5 * list.skin()
    } else {
        list.skin()
    } * (1.0 + 1e-9);
    let WallNeighbors {
        slots,
        start,
        walls: near,
        moving,
        made_at,
        particles: made_for,
    } = &mut *neighbors;
    moving.clear();
    moving.extend(walls.walls.iter().map(|w| w.geometry_moves()));
    slots.clear();
    near.clear();
    start.clear();
    start.push(0);
    for (s, (p, h)) in particles
        .position
        .iter()
        .zip(history.history.chunks_mut(nw.max(1)))
        .enumerate()
    {
        let before = near.len();
        for (w, (wall, h)) in walls.walls.iter().zip(h).enumerate() {
            if moving[w] || wall.may_touch(p.truncate(), p.w, margin) {
                near.push(w as u32);
            } else {
                *h = K::History::default();
            }
        }
        if near.len() > before {
            slots.push(s as u32);
            start.push(near.len() as u32);
        }
    }
    *made_at = Some(list.rebuilds);
    *made_for = n;
}
