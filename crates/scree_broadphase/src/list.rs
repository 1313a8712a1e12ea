//! The half pair list and its rebuild.

use std::ops::Range;

use bevy_ecs::prelude::Resource;
use rayon::prelude::*;
use scree_core::{Particles, Real, Vec3, Vec4, gather, items_per_task};

use crate::BroadphaseConfig;
use crate::grid::Grid;
use crate::settings::CELL_MARGIN;

/// The per-step skin check runs as one task below this many particles.
const PARALLEL_SKIN_CHECKS: usize = 4096;
/// The most particles per rayon task of the per-step skin check.
const SKIN_CHECKS_PER_TASK: usize = 4096;

/// Slots per rayon work item when building rows. Fixed, so that the work split (and hence the
/// result) does not depend on the number of threads.
const ROW_CHUNK: usize = 256;

/// Marks "no such pair" in [`NeighborList::previous_pair`].
pub const NO_PAIR: u32 = u32::MAX;

/// Half list of candidate contact pairs, rebuilt with a Verlet skin.
///
/// A pair (i, j) of storage slots is listed when the centre distance was below
/// `r_i + r_j + skin` at the last rebuild (minimum image on periodic axes). Each pair appears
/// once, oriented so that `i` is the slot of the particle with the smaller stable id
/// ([`Particles::id`]); this orientation survives re-sorting and is what contact history relies
/// on. Pairs are sorted by `i` slot, then by `j` slot. Until the next rebuild the list is a
/// superset of the touching pairs, as long as no particle moves more than half the skin.
#[derive(Resource, Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct NeighborList {
    /// Slot of the first particle of each pair (the one with the smaller id).
    pub i: Vec<u32>,
    /// Slot of the second particle of each pair (the one with the larger id).
    pub j: Vec<u32>,
    /// Row offsets, length `n + 1`: the pairs whose `i` is slot `s` are
    /// `row_start[s]..row_start[s + 1]`.
    pub row_start: Vec<u32>,
    /// Offsets of the transposed index, length `n + 1`: the pairs whose `j` is slot `s` are
    /// `as_j_pairs[as_j_start[s]..as_j_start[s + 1]]`.
    pub as_j_start: Vec<u32>,
    /// Transposed index: pair indices grouped by their `j` slot, increasing within each group.
    pub as_j_pairs: Vec<u32>,
    /// Per pair, m: the periodic image displacement to add to `x_j`, so that
    /// `x_i - (x_j + shift)` is the minimum-image separation. Constant until the next rebuild.
    /// Empty when no axis is periodic.
    pub shift: Vec<Vec3>,
    /// Per pair: index of the same pair (same two stable ids) in the list before the latest
    /// rebuild, or [`NO_PAIR`] when the pair is new. Refers to the latest rebuild, so it is only
    /// meaningful on the step where [`NeighborList::rebuilt`] is true.
    pub previous_pair: Vec<u32>,
    /// True on the step where a rebuild happened.
    pub rebuilt: bool,
    /// The slot permutation applied to [`Particles`] by a re-sort on this step (new slot `k`
    /// holds what old slot `order[k]` held), `None` on steps without one. Other per-particle
    /// arrays must follow it with [`scree_core::gather`].
    pub last_order: Option<Vec<u32>>,
    /// Number of rebuilds so far.
    pub rebuilds: u64,
    /// Number of re-sorts so far.
    pub sorts: u64,
    /// Centres (m) and radii (m) at the last rebuild, per slot: the reference of the skin check.
    reference: Vec<Vec4>,
    /// Stable ids per slot at the last rebuild.
    ids_at_build: Vec<u32>,
    /// Skin of the last rebuild, m: with an adaptive skin, also where the next one starts from.
    built_skin: Real,
    /// Forces a rebuild on the next update.
    stale: bool,
    /// Steps since the last rebuild (count): the rebuild interval the adaptive skin weighs.
    #[serde(default)]
    steps_since_build: u64,
    /// Listed pairs that did not touch at the last rebuild (count): what the skin costs a step.
    #[serde(default)]
    apart_at_build: u64,
    /// True when the next rebuild may adapt the skin: set by [`NeighborList::update`] when a
    /// particle moved out of the skin, false after a forced rebuild (first, invalidated,
    /// particles added or removed), whose interval says nothing of the flow.
    #[serde(default)]
    adapt_on_rebuild: bool,
}

/// Cost of rebuilding the list, per particle, in units of what one listed pair that does not
/// touch costs a step (its distance test and zero loads), dimensionless. Measured on the base
/// drum (6832 spheres, 2-core Intel Xeon, `docs/performance.md`): on one thread a rebuild took
/// 3 to 4.5 ms, a listed pair apart 17 to 27 ns a step, hence 16 to 39; a rebuild's counting
/// sorts run on one thread where the pair loop runs on all, so the figure leans high. The
/// optimum it sets is flat: the skin goes as its square root.
pub const REBUILD_COST_IN_PAIR_STEPS: Real = 50.0;

/// The smallest adaptive skin, as a fraction of the configured one (dimensionless).
pub const MIN_ADAPTIVE_SKIN_FRACTION: Real = 1.0 / 40.0;

/// The most an adaptive skin changes at one rebuild (factor, dimensionless).
const MAX_SKIN_CHANGE: Real = 4.0;

/// The rows of `ROW_CHUNK` consecutive slots.
struct RowChunk {
    count: Vec<u32>,
    /// Listed pairs of these rows that do not touch.
    apart: u64,
    j: Vec<u32>,
    shift: Vec<Vec3>,
}

impl NeighborList {
    /// Number of pairs.
    pub fn len(&self) -> usize {
        self.i.len()
    }

    /// True when there is no pair.
    pub fn is_empty(&self) -> bool {
        self.i.is_empty()
    }

    /// Pair indices whose `i` is slot `s`.
    pub fn row(&self, s: usize) -> Range<usize> {
        self.row_start[s] as usize..self.row_start[s + 1] as usize
    }

    /// Pair indices whose `j` is slot `s`, increasing.
    pub fn pairs_as_j(&self, s: usize) -> &[u32] {
        &self.as_j_pairs[self.as_j_start[s] as usize..self.as_j_start[s + 1] as usize]
    }

    /// Periodic image displacement of pair `p`, m (zero when no axis is periodic).
    pub fn shift_of(&self, p: usize) -> Vec3 {
        self.shift.get(p).copied().unwrap_or(Vec3::ZERO)
    }

    /// Checks that the list fits `n` particles (as a restored checkpoint must): pair indices in
    /// range, row and transposed offsets of length n + 1 ending at the pair count, per-pair
    /// arrays as long as the list, a re-sort order that is a permutation. An empty list (never
    /// built) fits any count. Returns what disagrees.
    pub fn check_consistent(&self, n: usize) -> Result<(), String> {
        let m = self.i.len();
        if self.rebuilds == 0 && m == 0 && self.row_start.is_empty() {
            return Ok(());
        }
        let offsets_ok = |o: &[u32]| {
            o.len() == n + 1
                && o.first() == Some(&0)
                && o.last() == Some(&(m as u32))
                && o.windows(2).all(|w| w[0] <= w[1])
        };
        let problem =
            if self.j.len() != m || self.as_j_pairs.len() != m || self.previous_pair.len() != m {
                "pair arrays of different lengths"
            } else if !(self.shift.is_empty() || self.shift.len() == m) {
                "image shifts for a different pair count"
            } else if self.i.iter().chain(&self.j).any(|&s| s as usize >= n) {
                "a pair refers to a particle slot beyond the particle count"
            } else if !offsets_ok(&self.row_start) || !offsets_ok(&self.as_j_start) {
                "row offsets that do not fit the pairs"
            } else if self.as_j_pairs.iter().any(|&k| k as usize >= m) {
                "a transposed index beyond the pair count"
            } else if self.reference.len() != n || self.ids_at_build.len() != n {
                "reference positions for a different particle count"
            } else if self
                .last_order
                .as_ref()
                .is_some_and(|o| !scree_core::is_permutation(o, n))
            {
                "a re-sort order that is not a permutation of the slots"
            } else {
                return Ok(());
            };
        Err(format!("{m} pairs over {n} particles: {problem}"))
    }

    /// Forces a rebuild on the next update (e.g. after particles were teleported or added).
    pub fn invalidate(&mut self) {
        self.stale = true;
    }

    /// A rebuild whatever the particles did: on the first call, after
    /// [`NeighborList::invalidate`], or when the particle count changed.
    fn must_rebuild(&self, particles: &Particles) -> bool {
        self.stale || self.rebuilds == 0 || particles.len() != self.reference.len()
    }

    /// True when the list must be rebuilt: on the first call, after [`NeighborList::invalidate`],
    /// when the particle count or the slot order changed, or when some particle moved more than
    /// half the skin (its radius growth counted as movement) since the last rebuild.
    pub fn needs_rebuild(&self, particles: &Particles) -> bool {
        self.must_rebuild(particles) || self.moved_out_of_skin(particles)
    }

    /// Whether some particle moved more than half the skin (its radius growth counted as
    /// movement), or a slot holds another particle, since the last rebuild.
    fn moved_out_of_skin(&self, particles: &Particles) -> bool {
        let half = 0.5 * self.built_skin;
        let task = items_per_task(particles.len(), PARALLEL_SKIN_CHECKS, SKIN_CHECKS_PER_TASK);
        particles
            .position
            .par_chunks(task)
            .zip(particles.id.par_chunks(task))
            .zip(
                self.reference
                    .par_chunks(task)
                    .zip(self.ids_at_build.par_chunks(task)),
            )
            .with_max_len(1)
            .any(|((p, id), (r, rid))| {
                // |Δx| + max(ΔR, 0) > skin/2, without the square root; every particle of the
                // task is tested (no early exit), which keeps the loop free of branches.
                let moved = p.iter().zip(r).fold(false, |out, (p, r)| {
                    let room = half - (p.w - r.w).max(0.0);
                    out | (room < 0.0)
                        | ((p.truncate() - r.truncate()).length_squared() > room * room)
                });
                moved || id != rid
            })
    }

    /// Rebuilds when [`NeighborList::needs_rebuild`] says so or a fixed skin is not the one the
    /// list was built with (a state resumed with another skin), else clears
    /// [`NeighborList::rebuilt`] and [`NeighborList::last_order`]. Returns whether it rebuilt.
    pub fn update(&mut self, particles: &mut Particles, config: &BroadphaseConfig) -> bool {
        let forced = self.must_rebuild(particles)
            || (!config.adaptive_skin && self.built_skin != config.skin);
        if forced || self.moved_out_of_skin(particles) {
            self.adapt_on_rebuild = !forced;
            self.rebuild(particles, config);
            true
        } else {
            self.steps_since_build += 1;
            self.rebuilt = false;
            self.last_order = None;
            false
        }
    }

    /// The skin of a rebuild now, m: the configured one, or with [`BroadphaseConfig::adaptive_skin`]
    /// the last one scaled towards the cheapest. A step costs the rebuilds, about
    /// [`REBUILD_COST_IN_PAIR_STEPS`] × N per rebuild interval, plus one unit per listed pair
    /// apart; both vary about linearly with the skin (the interval in one way, the pairs apart in
    /// the other), so their sum is least where they are equal: the skin is scaled by the square
    /// root of their ratio, by at most [`MAX_SKIN_CHANGE`], and kept between
    /// [`MIN_ADAPTIVE_SKIN_FRACTION`] of the configured skin and the configured skin. Pure
    /// counts, so the choice does not depend on timing or on the thread count.
    fn skin_for_rebuild(&self, particles: usize, config: &BroadphaseConfig) -> Real {
        if !config.adaptive_skin || self.built_skin <= 0.0 {
            return config.skin;
        }
        // With no listed pair apart (or none counted, in a state saved before they were) the
        // skin's cost is unknown: it stays.
        let skin = if self.adapt_on_rebuild && self.apart_at_build > 0 {
            let interval = (self.steps_since_build + 1) as Real;
            let rebuilds = REBUILD_COST_IN_PAIR_STEPS * particles as Real / interval;
            let apart = self.apart_at_build as Real;
            self.built_skin
                * (rebuilds / apart)
                    .sqrt()
                    .clamp(1.0 / MAX_SKIN_CHANGE, MAX_SKIN_CHANGE)
        } else {
            self.built_skin
        };
        skin.clamp(config.skin * MIN_ADAPTIVE_SKIN_FRACTION, config.skin)
    }

    /// Skin of the last rebuild, m.
    pub fn skin(&self) -> Real {
        self.built_skin
    }

    /// Rebuilds the list now: wraps positions on periodic axes into `[lo, hi)`, re-sorts the
    /// particles in cell order when due (every `config.sort_every` rebuilds, starting with the
    /// first), bins them into cells of at least `2 · max radius + skin` and collects the pairs.
    /// Periodic axes of any length are handled; below the length that
    /// [`BroadphaseConfig::resolve`] accepts (twice the cut-off), a pair that touches through
    /// two images is listed once, with its minimum image.
    ///
    /// # Panics
    /// When the number of particles or pairs does not fit in `u32`.
    pub fn rebuild(&mut self, particles: &mut Particles, config: &BroadphaseConfig) {
        let n = particles.len();
        assert!(n < u32::MAX as usize, "too many particles for u32 slots");
        let periodic = config.periodic;
        if periodic.is_periodic() {
            particles
                .position
                .par_iter_mut()
                .for_each(|p| *p = periodic.wrap(p.truncate()).extend(p.w));
        }

        let config = &BroadphaseConfig {
            skin: self.skin_for_rebuild(n, config),
            ..*config
        };
        let cell_min = config.cell_size(particles.max_radius()) * (1.0 + CELL_MARGIN);
        let grid = Grid::new(&particles.position, cell_min, &periodic, 8 * n + 64);
        let mut cell_of: Vec<u32> = particles
            .position
            .par_iter()
            .map(|p| grid.cell_of(p.truncate()) as u32)
            .collect();

        self.last_order = None;
        if config.sort_every > 0 && self.rebuilds.is_multiple_of(u64::from(config.sort_every)) {
            let id = &particles.id;
            let mut order: Vec<u32> = (0..n as u32).collect();
            // Keys are unique (ids are), so the unstable sort is deterministic.
            order.par_sort_unstable_by_key(|&s| (cell_of[s as usize], id[s as usize]));
            particles.permute(&order);
            cell_of = gather(&cell_of, &order);
            self.last_order = Some(order);
            self.sorts += 1;
        }

        // Counting sort of the slots into cells; within a cell, slots increase.
        let n_cells = grid.count();
        let mut cell_start = vec![0u32; n_cells + 1];
        for &c in &cell_of {
            cell_start[c as usize + 1] += 1;
        }
        for c in 0..n_cells {
            cell_start[c + 1] += cell_start[c];
        }
        let mut cursor = cell_start[..n_cells].to_vec();
        let mut cell_items = vec![0u32; n];
        for (s, &c) in cell_of.iter().enumerate() {
            cell_items[cursor[c as usize] as usize] = s as u32;
            cursor[c as usize] += 1;
        }

        let cells = (&grid, &cell_of[..], &cell_start[..], &cell_items[..]);
        // A short periodic axis needs the minimum image of every pair; other axes take the
        // stencil's shift as it is, with no per-pair work.
        let chunks = if grid.has_short_axis() {
            build_rows(particles, cells, config.skin, |d, s| grid.min_image(d, s))
        } else {
            build_rows(particles, cells, config.skin, |_, s| s)
        };

        let old_j = std::mem::take(&mut self.j);
        let old_row_start = std::mem::take(&mut self.row_start);
        let old_ids = std::mem::take(&mut self.ids_at_build);

        let total: usize = chunks.iter().map(|c| c.j.len()).sum();
        self.apart_at_build = chunks.iter().map(|c| c.apart).sum();
        assert!(
            total < u32::MAX as usize,
            "too many neighbour pairs for u32 indices"
        );
        self.i.clear();
        self.i.reserve(total);
        self.j.reserve(total);
        self.shift.clear();
        self.row_start.reserve(n + 1);
        self.row_start.push(0);
        let mut s = 0u32;
        for chunk in chunks {
            for &count in &chunk.count {
                self.i.extend(std::iter::repeat_n(s, count as usize));
                self.row_start.push(self.i.len() as u32);
                s += 1;
            }
            self.j.extend_from_slice(&chunk.j);
            self.shift.extend_from_slice(&chunk.shift);
        }

        // Transposed index: counting sort of the pairs by j.
        let mut as_j_start = vec![0u32; n + 1];
        for &j in &self.j {
            as_j_start[j as usize + 1] += 1;
        }
        for s in 0..n {
            as_j_start[s + 1] += as_j_start[s];
        }
        let mut cursor = as_j_start[..n].to_vec();
        let mut as_j_pairs = vec![0u32; total];
        for (p, &j) in self.j.iter().enumerate() {
            as_j_pairs[cursor[j as usize] as usize] = p as u32;
            cursor[j as usize] += 1;
        }
        self.as_j_start = as_j_start;
        self.as_j_pairs = as_j_pairs;

        self.previous_pair = map_previous(
            &self.i,
            &self.j,
            &particles.id,
            &old_j,
            &old_row_start,
            &old_ids,
        );

        self.reference.clone_from(&particles.position);
        self.ids_at_build.clone_from(&particles.id);
        self.built_skin = config.skin;
        self.steps_since_build = 0;
        self.adapt_on_rebuild = false;
        self.stale = false;
        self.rebuilt = true;
        self.rebuilds += 1;
    }
}

/// Collects the rows of all slots, `ROW_CHUNK` slots per rayon work item, each row sorted by `j`.
/// `cells` is the grid with each slot's cell, the cell offsets and the slots per cell; `image`
/// maps a candidate's separation `x_i − x_j` (m) and its stencil shift (m) to its image shift.
fn build_rows(
    particles: &Particles,
    (grid, cell_of, cell_start, cell_items): (&Grid, &[u32], &[u32], &[u32]),
    skin: Real,
    image: impl Fn(Vec3, Vec3) -> Vec3 + Sync,
) -> Vec<RowChunk> {
    let n = particles.len();
    let pos = &particles.position;
    let id = &particles.id;
    let periodic = grid.period.iter().any(Option::is_some);
    (0..n.div_ceil(ROW_CHUNK))
        .into_par_iter()
        .with_max_len(1)
        .map(|k| {
            let slots = k * ROW_CHUNK..n.min((k + 1) * ROW_CHUNK);
            let mut out = RowChunk {
                count: Vec::with_capacity(slots.len()),
                apart: 0,
                j: Vec::new(),
                shift: Vec::new(),
            };
            let mut row: Vec<(u32, Vec3)> = Vec::new();
            for s in slots {
                row.clear();
                let xi = pos[s].truncate();
                let ri = pos[s].w;
                let idi = id[s];
                let c = grid.coords(cell_of[s] as usize);
                let (sx, kx) = grid.stencil(0, c[0]);
                let (sy, ky) = grid.stencil(1, c[1]);
                let (sz, kz) = grid.stencil(2, c[2]);
                for &(cz, dz) in &sz[..kz] {
                    for &(cy, dy) in &sy[..ky] {
                        for &(cx, dx) in &sx[..kx] {
                            let cell = grid.index([cx, cy, cz]);
                            let offset = Vec3::new(dx, dy, dz);
                            let items = &cell_items
                                [cell_start[cell] as usize..cell_start[cell + 1] as usize];
                            for &j in items {
                                let pj = pos[j as usize];
                                if id[j as usize] <= idi {
                                    continue;
                                }
                                let xj = pj.truncate();
                                let shift = image(xi - xj, offset);
                                let d = xi - (xj + shift);
                                let reach = ri + pj.w;
                                let cut = reach + skin;
                                let d2 = d.length_squared();
                                if d2 < cut * cut {
                                    row.push((j, shift));
                                    out.apart += u64::from(d2 >= reach * reach);
                                }
                            }
                        }
                    }
                }
                // Each j occurs at most once per row (the stencil cells are distinct).
                row.sort_unstable_by_key(|e| e.0);
                out.count.push(row.len() as u32);
                out.j.extend(row.iter().map(|e| e.0));
                if periodic {
                    out.shift.extend(row.iter().map(|e| e.1));
                }
            }
            out
        })
        .collect()
}

/// For every new pair, the index of the pair with the same two ids in the old list (given by its
/// `j` slots, row offsets and slot ids), or [`NO_PAIR`].
fn map_previous(
    i: &[u32],
    j: &[u32],
    id: &[u32],
    old_j: &[u32],
    old_row_start: &[u32],
    old_ids: &[u32],
) -> Vec<u32> {
    let max_id = old_ids.iter().copied().max().map_or(0, |m| m as usize + 1);
    let mut old_slot_of_id = vec![NO_PAIR; max_id];
    for (s, &d) in old_ids.iter().enumerate() {
        old_slot_of_id[d as usize] = s as u32;
    }
    let old_slot = |d: u32| old_slot_of_id.get(d as usize).copied().unwrap_or(NO_PAIR);
    i.par_iter()
        .zip(j.par_iter())
        .map(|(&a, &b)| {
            let oa = old_slot(id[a as usize]);
            let ob = old_slot(id[b as usize]);
            if oa == NO_PAIR || ob == NO_PAIR {
                return NO_PAIR;
            }
            let start = old_row_start[oa as usize] as usize;
            let end = old_row_start[oa as usize + 1] as usize;
            match old_j[start..end].binary_search(&ob) {
                Ok(k) => (start + k) as u32,
                Err(_) => NO_PAIR,
            }
        })
        .collect()
}
