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
/// once, oriented so that `i` is the smaller slot: a particle's partners as `j` then lie behind
/// it in the storage, so that the contact set reads their pair results back while they are still
/// in the cache. A re-sort can turn a pair round; [`NeighborList::previous_reversed`] says where,
/// so that contact history follows. Pairs are sorted by `i` slot, then by `j` slot. Until the
/// next rebuild the list is a superset of the touching pairs, as long as no particle moves more
/// than half the skin.
#[derive(Resource, Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct NeighborList {
    /// Slot of the first particle of each pair (the smaller slot).
    pub i: Vec<u32>,
    /// Slot of the second particle of each pair (the larger slot).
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
    /// Per pair: true when the pair at [`NeighborList::previous_pair`] was oriented the other way
    /// round (its `i` is this pair's `j`, after a re-sort), so that its history is seen from the
    /// other sphere. Empty in a list saved before pairs were oriented by slot (oriented by stable
    /// id, none reversed). Meaningful on the same step as `previous_pair`.
    #[serde(default)]
    pub previous_reversed: Vec<bool>,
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
    pub(crate) apart_at_build: u64,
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

/// The pairs found from `ROW_CHUNK` consecutive slots, each oriented from its smaller slot (so a
/// pair may belong to a row outside the chunk).
struct FoundPairs {
    /// (i, j) slots of each pair.
    pair: Vec<[u32; 2]>,
    /// Image shift of each pair, m (empty when no axis is periodic).
    shift: Vec<Vec3>,
    /// Found pairs that do not touch.
    apart: u64,
    /// Whether some axis is periodic, so that the shifts are kept.
    periodic: bool,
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
            } else if !(self.previous_reversed.is_empty() || self.previous_reversed.len() == m) {
                "reversal flags for a different pair count"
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
        let any_periodic = periodic.is_periodic();
        if any_periodic {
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

        // The slots sorted into cells; within a cell, slots increase.
        let mut cell_items = vec![0u32; n];
        let cell_start = counting_sort(
            grid.count(),
            cell_of.iter().copied().zip(0..n as u32),
            |at, s| cell_items[at] = s,
        );

        let cells = (&grid, &cell_of[..], &cell_start[..], &cell_items[..]);
        // A short periodic axis needs the minimum image of every pair; other axes take the
        // stencil's shift as it is, with no per-pair work.
        let found = if grid.has_short_axis() {
            find_pairs(particles, cells, config.skin, any_periodic, |d, s| {
                grid.min_image(d, s)
            })
        } else {
            find_pairs(particles, cells, config.skin, any_periodic, |_, s| s)
        };

        let old_j = std::mem::take(&mut self.j);
        let old_row_start = std::mem::take(&mut self.row_start);
        let old_ids = std::mem::take(&mut self.ids_at_build);

        let total: usize = found.iter().map(|f| f.pair.len()).sum();
        self.apart_at_build = found.iter().map(|f| f.apart).sum();
        assert!(
            total < u32::MAX as usize,
            "too many neighbour pairs for u32 indices"
        );
        (self.row_start, self.j, self.shift) = into_rows(&found, n, total, any_periodic);
        self.i.clear();
        self.i.reserve(total);
        for (s, row) in self.row_start.windows(2).enumerate() {
            self.i
                .extend(std::iter::repeat_n(s as u32, (row[1] - row[0]) as usize));
        }

        // Transposed index: the pairs sorted by j.
        let mut as_j_pairs = vec![0u32; total];
        let as_j_start = counting_sort(n, self.j.iter().copied().zip(0..total as u32), |at, p| {
            as_j_pairs[at] = p;
        });
        self.as_j_start = as_j_start;
        self.as_j_pairs = as_j_pairs;

        (self.previous_pair, self.previous_reversed) = map_previous(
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

/// Finds every pair within `r_i + r_j + skin`, `ROW_CHUNK` slots per rayon work item, each pair
/// once: from the slot in the cell of smaller index, or within one cell from the smaller slot
/// (a half stencil over the distinct neighbour cells, which is symmetric). Each pair is oriented
/// from its smaller slot and its separation computed in that orientation, as the contact loop
/// does.
///
/// The grid's fastest axis has consecutive cell indices, so the stencil's cells along it are one
/// run of `cell_items` (two where a periodic axis wraps): a slot reads some five runs of about
/// four candidates instead of fourteen cells of one or two, and tests each candidate without a
/// branch, since neither a cell's item count nor whether a candidate is near can be predicted.
/// `cells` is the grid with each slot's cell, the cell offsets and the slots per cell;
/// `periodic` says whether some axis is periodic, so that image shifts are kept; `image` maps a
/// candidate's separation `x_i − x_j` (m) and its stencil shift (m) to its image shift.
fn find_pairs(
    particles: &Particles,
    (grid, cell_of, cell_start, cell_items): (&Grid, &[u32], &[u32], &[u32]),
    skin: Real,
    periodic: bool,
    image: impl Fn(Vec3, Vec3) -> Vec3 + Sync,
) -> Vec<FoundPairs> {
    let n = particles.len();
    let pos = &particles.position;
    let a0 = grid.fastest_axis();
    let (a1, a2) = ((a0 + 1) % 3, (a0 + 2) % 3);
    (0..n.div_ceil(ROW_CHUNK))
        .into_par_iter()
        .with_max_len(1)
        .map(|k| {
            let mut out = FoundPairs {
                pair: Vec::new(),
                shift: Vec::new(),
                apart: 0,
                periodic,
            };
            // The runs of one slot: candidate range in `cell_items` and stencil shift (m).
            let mut runs: Vec<(Range<usize>, Vec3)> = Vec::with_capacity(18);
            let slots = k * ROW_CHUNK..n.min((k + 1) * ROW_CHUNK);
            for (s, &own_cell) in slots.clone().zip(&cell_of[slots]) {
                let own_cell = own_cell as usize;
                let c = grid.coords(own_cell);
                let own_row = own_cell - c[a0];
                let (s0, k0) = grid.stencil(a0, c[a0]);
                let (s1, k1) = grid.stencil(a1, c[a1]);
                let (s2, k2) = grid.stencil(a2, c[a2]);
                let along = runs_of(&s0[..k0]);
                runs.clear();
                for &(c2, d2) in &s2[..k2] {
                    for &(c1, d1) in &s1[..k1] {
                        let mut at = c;
                        (at[a0], at[a1], at[a2]) = (0, c1, c2);
                        let row = grid.index(at);
                        if row < own_row {
                            continue;
                        }
                        for &(first, last, d0) in along.iter().flatten() {
                            let mut from = cell_start[row + first] as usize;
                            if row == own_row {
                                if last < c[a0] {
                                    continue;
                                }
                                if first <= c[a0] {
                                    // From the slot after s in its cell (slots increase within
                                    // a cell): the cells before it come from the other side.
                                    let own = &cell_items[cell_start[own_cell] as usize
                                        ..cell_start[own_cell + 1] as usize];
                                    from = cell_start[own_cell] as usize
                                        + own.partition_point(|&j| j as usize <= s);
                                }
                            }
                            let mut offset = [0.0; 3];
                            (offset[a0], offset[a1], offset[a2]) = (d0, d1, d2);
                            let to = cell_start[row + last + 1] as usize;
                            runs.push((from..to, Vec3::from_array(offset)));
                        }
                    }
                }
                out.test(s, &runs, cell_items, pos, skin, &image);
            }
            out
        })
        .collect()
}

/// The stencil entries of the fastest axis (at most three) as runs of consecutive cells with the
/// same image shift: (first cell, last cell, shift in m); two at most for a stencil, which wraps
/// once at most.
fn runs_of(entries: &[(usize, Real)]) -> [Option<(usize, usize, Real)>; 3] {
    let mut runs: [Option<(usize, usize, Real)>; 3] = [None; 3];
    let mut k = 0;
    for &(cell, shift) in entries {
        if k > 0
            && let Some((_, last, d)) = &mut runs[k - 1]
            && cell == *last + 1
            && shift == *d
        {
            *last = cell;
        } else {
            runs[k] = Some((cell, cell, shift));
            k += 1;
        }
    }
    runs
}

impl FoundPairs {
    /// Tests slot `s` against the candidate slots of `runs` (ranges of `cell_items`, each with
    /// its stencil shift, m), keeping those within `r_i + r_j + skin` (m): every candidate is
    /// written, and the next one overwrites it unless it was near.
    #[inline(always)]
    fn test(
        &mut self,
        s: usize,
        runs: &[(Range<usize>, Vec3)],
        cell_items: &[u32],
        pos: &[Vec4],
        skin: Real,
        image: &impl Fn(Vec3, Vec3) -> Vec3,
    ) {
        let periodic = self.periodic;
        let mut len = self.pair.len();
        let candidates: usize = runs.iter().map(|r| r.0.len()).sum();
        self.pair.resize(len + candidates, [0, 0]);
        if periodic {
            self.shift.resize(len + candidates, Vec3::ZERO);
        }
        for (range, offset) in runs {
            for &j in &cell_items[range.clone()] {
                let j = j as usize;
                // Oriented from i, the smaller slot, with i's stencil shift.
                let flip = j < s;
                let (a, b) = if flip { (j, s) } else { (s, j) };
                let offset = if flip { Vec3::ZERO - *offset } else { *offset };
                let (pa, pb) = (pos[a], pos[b]);
                let (xa, xb) = (pa.truncate(), pb.truncate());
                let shift = image(xa - xb, offset);
                let d2 = (xa - (xb + shift)).length_squared();
                let reach = pa.w + pb.w;
                let cut = reach + skin;
                let near = d2 < cut * cut;
                self.pair[len] = [a as u32, b as u32];
                if periodic {
                    self.shift[len] = shift;
                }
                self.apart += u64::from(near & (d2 >= reach * reach));
                len += usize::from(near);
            }
        }
        self.pair.truncate(len);
        if periodic {
            self.shift.truncate(len);
        }
    }
}

/// The found pairs in rows: the row offsets (length `n + 1`), and the `j` slots and image shifts
/// (m; empty unless `periodic`) of the `total` pairs, sorted by `i` slot, then by `j` slot.
fn into_rows(
    found: &[FoundPairs],
    n: usize,
    total: usize,
    periodic: bool,
) -> (Vec<u32>, Vec<u32>, Vec<Vec3>) {
    // Sorted by i, each pair with its j and, on periodic axes, its shift.
    let mut j = vec![0u32; total];
    let mut shift = vec![Vec3::ZERO; if periodic { total } else { 0 }];
    let pairs = found.iter().flat_map(|f| {
        (f.pair.iter().enumerate()).map(move |(k, &[a, b])| (a, (b, f.shift.get(k).copied())))
    });
    let row_start = counting_sort(n, pairs, |at, (b, image)| {
        j[at] = b;
        if let Some(image) = image {
            shift[at] = image;
        }
    });
    // Each row sorted by j (each j occurs at most once per row: the stencil cells are distinct
    // and each pair is found from one side only), `ROW_CHUNK` rows per rayon work item.
    let groups: Vec<Range<usize>> = (0..n.div_ceil(ROW_CHUNK))
        .map(|k| row_start[k * ROW_CHUNK] as usize..row_start[n.min((k + 1) * ROW_CHUNK)] as usize)
        .collect();
    let row_start_ref = &row_start;
    let sort_group = |k: usize, j: &mut [u32], shift: Option<&mut [Vec3]>| {
        let base = row_start_ref[k * ROW_CHUNK] as usize;
        let rows = (k * ROW_CHUNK..n.min((k + 1) * ROW_CHUNK))
            .map(|s| row_start_ref[s] as usize - base..row_start_ref[s + 1] as usize - base);
        match shift {
            None => rows.for_each(|r| j[r].sort_unstable()),
            Some(shift) => {
                let mut row: Vec<(u32, Vec3)> = Vec::new();
                for r in rows {
                    row.clear();
                    row.extend(
                        j[r.clone()]
                            .iter()
                            .copied()
                            .zip(shift[r.clone()].iter().copied()),
                    );
                    row.sort_unstable_by_key(|e| e.0);
                    for ((jj, ss), e) in j[r.clone()].iter_mut().zip(&mut shift[r]).zip(&row) {
                        (*jj, *ss) = *e;
                    }
                }
            }
        }
    };
    let j_groups = split_at_ranges(&mut j, &groups);
    let shift_groups: Vec<Option<&mut [Vec3]>> = if periodic {
        split_at_ranges(&mut shift, &groups)
            .into_iter()
            .map(Some)
            .collect()
    } else {
        groups.iter().map(|_| None).collect()
    };
    j_groups
        .into_par_iter()
        .zip(shift_groups)
        .enumerate()
        .with_max_len(1)
        .for_each(|(k, (j, shift))| sort_group(k, j, shift));
    (row_start, j, shift)
}

/// Stable counting sort of `(key, item)` pairs into `buckets` buckets (keys below `buckets`):
/// hands each item to `put` with its place in key order (ties in the order of `items`), and
/// returns the bucket offsets, length `buckets + 1`.
fn counting_sort<T>(
    buckets: usize,
    items: impl Iterator<Item = (u32, T)> + Clone,
    mut put: impl FnMut(usize, T),
) -> Vec<u32> {
    let mut start = vec![0u32; buckets + 1];
    for (key, _) in items.clone() {
        start[key as usize + 1] += 1;
    }
    for b in 0..buckets {
        start[b + 1] += start[b];
    }
    let mut cursor = start[..buckets].to_vec();
    for (key, item) in items {
        let at = &mut cursor[key as usize];
        put(*at as usize, item);
        *at += 1;
    }
    start
}

/// `v` cut into the consecutive `ranges` (which tile it from index 0).
fn split_at_ranges<'a, T>(mut v: &'a mut [T], ranges: &[Range<usize>]) -> Vec<&'a mut [T]> {
    ranges
        .iter()
        .map(|r| {
            let (head, tail) = std::mem::take(&mut v).split_at_mut(r.len());
            v = tail;
            head
        })
        .collect()
}

/// For every new pair, the index of the pair with the same two ids in the old list (given by its
/// `j` slots, row offsets and slot ids), or [`NO_PAIR`], and whether the old pair was oriented
/// the other way round. The old pair is looked for in both rows, so that a list of either
/// orientation (by slot, or by stable id as saved before) maps.
fn map_previous(
    i: &[u32],
    j: &[u32],
    id: &[u32],
    old_j: &[u32],
    old_row_start: &[u32],
    old_ids: &[u32],
) -> (Vec<u32>, Vec<bool>) {
    let max_id = old_ids.iter().copied().max().map_or(0, |m| m as usize + 1);
    let mut old_slot_of_id = vec![NO_PAIR; max_id];
    for (s, &d) in old_ids.iter().enumerate() {
        old_slot_of_id[d as usize] = s as u32;
    }
    let old_slot = |d: u32| old_slot_of_id.get(d as usize).copied().unwrap_or(NO_PAIR);
    // The pair from old slot `from` to old slot `to`, if the old list has it.
    let old_pair = |from: u32, to: u32| {
        let row = old_row_start[from as usize] as usize..old_row_start[from as usize + 1] as usize;
        let at = old_j[row.clone()].binary_search(&to).ok()?;
        Some((row.start + at) as u32)
    };
    i.par_iter()
        .zip(j.par_iter())
        .map(|(&a, &b)| {
            let oa = old_slot(id[a as usize]);
            let ob = old_slot(id[b as usize]);
            if oa == NO_PAIR || ob == NO_PAIR {
                return (NO_PAIR, false);
            }
            old_pair(oa, ob)
                .map(|k| (k, false))
                .or_else(|| old_pair(ob, oa).map(|k| (k, true)))
                .unwrap_or((NO_PAIR, false))
        })
        .unzip()
}
