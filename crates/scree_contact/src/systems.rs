//! The monomorphised systems of the contact and wall sets.
//!
//! Particle–particle contacts are computed per candidate pair in parallel into [`PairLoads`],
//! then gathered per particle in a fixed order ([`compute_pair_loads`]; on one thread, tile by
//! tile of slots): no atomics and no order-dependent sums, so results are bitwise identical
//! whatever the thread count.

use bevy_ecs::prelude::*;
use rayon::iter::Either;
use rayon::prelude::*;
use scree_broadphase::NeighborList;
use scree_core::{Loads, Particles, Real, SimClock, Vec3, Vec4, items_per_task};
use scree_walls::Walls;

use crate::kernel::{ContactHistory, ContactPoint, PairKernel};
use crate::lanes::{
    ContactLanes, LANES, RealLanes, Touching, lane_vec, lane_vecs, splat, vec_lanes,
};
use crate::rolling::{RollingContact, RollingResistance};
use crate::wall::WallMaterials;
use crate::wall_neighbors::WallNeighbors;
use wide::CmpLt;

/// Pair loops run as one task below this many pairs (about 0.1 ms of work on one core), else in
/// tasks of at most [`PAIRS_PER_TASK`] (see [`items_per_task`]).
const PARALLEL_PAIRS: usize = 4096;
/// The most pairs per rayon task of a parallel pair loop: the base drum's 21,627 candidates make
/// 22 tasks, which two threads share to within a few percent of a loop (`docs/performance.md`).
const PAIRS_PER_TASK: usize = 1024;
/// The pair loop tests this many candidates at a time before it evaluates the touching ones (a
/// block's indices fit in `u16`, and its pairs' particles are still in the L1 cache then).
const PAIR_BLOCK: usize = 256;
/// Slots per tile of the contact set on one thread (see [`compute_pair_loads`]): where the
/// records of the whole list outgrow the caches (the 1 mm drum's 22 MB), the sums of a tile
/// read them while they are still in L2, some 8192 · 1.9 touching pairs · 64 B = 1 MB (the
/// base drum's 6832 spheres are one tile).
const TILE_SLOTS: usize = 8192;
/// The particle loop of the contact set (the sums of the records) runs as one task below this
/// many particles.
const PARALLEL_PARTICLES: usize = 4096;
/// The wall loop runs as one task below this many particles near a wall (about 0.1 ms of work
/// on one core, a contact or two each).
const PARALLEL_WALL_PARTICLES: usize = 1024;
/// The most particles per rayon task of a parallel particle loop of the contact set, or of the
/// wall loop.
const PARTICLES_PER_TASK: usize = 512;

/// The particle–particle kernel of the installed law and its rolling resistance.
#[derive(Resource, Debug, Clone, Copy)]
pub struct Kernels<K: PairKernel, R: RollingResistance> {
    /// Kernel of particle–particle contacts.
    pub pair: K,
    /// Rolling resistance of particle–particle contacts.
    pub pair_rolling: R,
}

/// The kernel and rolling resistance of each wall material, and the material of each wall
/// (inserted only when the scene has walls).
#[derive(Resource, Debug, Clone)]
pub struct WallKernels<K: PairKernel, R: RollingResistance>(pub WallMaterials<(K, R)>);

/// Contact history of every candidate pair, parallel to the [`NeighborList`]'s pairs.
#[derive(Resource, Debug, Clone, serde::Serialize, serde::Deserialize)]
#[serde(bound = "")]
pub struct PairHistory<K: PairKernel> {
    /// One entry per candidate pair; `Default` while the pair does not touch.
    pub history: Vec<K::History>,
}

impl<K: PairKernel> Default for PairHistory<K> {
    fn default() -> Self {
        Self {
            history: Vec::new(),
        }
    }
}

/// Contact history of every particle–wall couple: entry `slot · walls + wall`.
#[derive(Resource, Debug, Clone, serde::Serialize, serde::Deserialize)]
#[serde(bound = "")]
pub struct WallHistory<K: PairKernel> {
    /// One entry per particle slot and wall.
    pub history: Vec<K::History>,
}

impl<K: PairKernel> Default for WallHistory<K> {
    fn default() -> Self {
        Self {
            history: Vec::new(),
        }
    }
}

/// What one candidate pair contributes, in one cache line: the force and the torque arm the
/// gather reads together.
#[repr(C, align(64))]
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PairLoad {
    /// Force on particle i, N (xyz); w = |normal force|, N.
    pub force: Vec4,
    /// F_t × n, N (xyz), and half the overlap δn/2, m (w): the torque on i is (R_i − δn/2)
    /// times it, and so is the torque on j with R_j. Zero for laws without tangential force.
    pub torque_arm: Vec4,
}

/// Per-pair results of the contact loop: the records of the touching pairs, and for every pair
/// of the [`NeighborList`] where its record is ([`PairLoads::of`]).
///
/// Only touching pairs get a record: each task (or tile) of the pair loop packs those of its
/// pairs, in pair order, from its first pair index on, and the pairs apart point at one zero record
/// after all the others. In a dense bed about half the candidates are apart; a four-byte index
/// each is what the loop then writes for them, instead of a 64-byte record of zeros.
#[derive(Resource, Debug, Clone, Default, serde::Serialize, serde::Deserialize)]
#[serde(from = "PairLoadArrays", into = "PairLoadArrays")]
pub struct PairLoads {
    /// Records: force and torque arm of the touching pairs, then one zero record (the last).
    pub load: Vec<PairLoad>,
    /// Rolling-resistance torque on i, N·m (xyz; j receives the opposite), w unused, at the same
    /// index as the pair's record in [`PairLoads::load`]. Empty unless the rolling model gives
    /// pair torques.
    pub rolling: Vec<Vec4>,
    /// Index of each pair's record in [`PairLoads::load`] (of the zero record while apart).
    pub record: Vec<u32>,
}

/// How checkpoints store [`PairLoads`]: one array per quantity (an empty torque-arm array
/// reads as zero arms).
#[derive(serde::Serialize, serde::Deserialize)]
struct PairLoadArrays {
    force: Vec<Vec4>,
    torque_arm: Vec<Vec4>,
    rolling: Vec<Vec4>,
}

impl PairLoads {
    /// How many pairs touched at the last evaluation (those with a force; a pair apart has the
    /// zero record).
    pub fn touching_count(&self) -> usize {
        (0..self.record.len())
            .filter(|&k| self.of(k).force != Vec4::ZERO)
            .count()
    }

    /// The record of pair `k`.
    pub fn of(&self, k: usize) -> PairLoad {
        self.load[self.record[k] as usize]
    }

    /// The rolling-resistance torque on i of pair `k`, N·m (pair-torque models only).
    pub fn rolling_of(&self, k: usize) -> Vec4 {
        self.rolling[self.record[k] as usize]
    }
}

impl From<PairLoadArrays> for PairLoads {
    fn from(a: PairLoadArrays) -> Self {
        let arm = |k: usize| a.torque_arm.get(k).copied().unwrap_or(Vec4::ZERO);
        let n = a.force.len();
        let mut rolling = a.rolling;
        if !rolling.is_empty() {
            rolling.push(Vec4::ZERO);
        }
        Self {
            load: (a.force.iter().enumerate())
                .map(|(k, &force)| PairLoad {
                    force,
                    torque_arm: arm(k),
                })
                .chain([PairLoad::default()])
                .collect(),
            rolling,
            record: (0..n as u32).collect(),
        }
    }
}

impl From<PairLoads> for PairLoadArrays {
    fn from(p: PairLoads) -> Self {
        let pairs = 0..p.record.len();
        Self {
            force: pairs.clone().map(|k| p.of(k).force).collect(),
            torque_arm: pairs.clone().map(|k| p.of(k).torque_arm).collect(),
            rolling: if p.rolling.is_empty() {
                Vec::new()
            } else {
                pairs.map(|k| p.rolling_of(k)).collect()
            },
        }
    }
}

/// Carries each pair's history over a neighbour-list rebuild (matched by stable ids; reversed
/// where a re-sort turned the pair round).
pub fn carry_pair_history<K: PairKernel>(
    list: Res<NeighborList>,
    mut history: ResMut<PairHistory<K>>,
) {
    if !list.rebuilt && history.history.len() == list.i.len() {
        return;
    }
    let old = std::mem::take(&mut history.history);
    let reversed = |k: usize| list.previous_reversed.get(k).copied().unwrap_or(false);
    history.history = (list.previous_pair.iter().enumerate())
        .map(|(k, &p)| match old.get(p as usize) {
            Some(&h) if reversed(k) => h.reversed(),
            Some(&h) => h,
            None => K::History::default(),
        })
        .collect();
}

/// Applies the broadphase's latest re-sort to the particle–wall history.
pub fn permute_wall_history<K: PairKernel>(
    list: Res<NeighborList>,
    walls: Res<Walls>,
    mut history: ResMut<WallHistory<K>>,
) {
    let Some(order) = &list.last_order else {
        return;
    };
    let w = walls.walls.len();
    if history.history.len() != order.len() * w {
        return;
    }
    let old = std::mem::take(&mut history.history);
    history.history = order
        .iter()
        .flat_map(|&o| old[o as usize * w..(o as usize + 1) * w].iter().copied())
        .collect();
}

/// Computes the record of every candidate pair with the law's kernel (and its rolling torque,
/// for pair-torque models) and sums the records per particle into [`Loads`] (overwriting them).
///
/// On a pool of several threads, or for a list of one tile ([`TILE_SLOTS`] slots or fewer),
/// these are two parallel loops: over the pairs, in tasks of [`items_per_task`] pairs, then over
/// the particles. On one thread a larger list goes tile by tile: the pairs of the tile's rows,
/// then the sums of the tile's particles. A particle's pairs lie in its own row and in rows of
/// smaller slots (pairs are oriented from the smaller slot), so all of them are computed when
/// its tile is summed, and the records the sums read were written moments before, still in the
/// cache. (On several threads, a wait for the slowest task at each tile's end, or bands of
/// tiles one task each, cost what the cache saves: `docs/performance.md`.) A list saved while
/// pairs were oriented by stable id may have a particle's pairs in later rows until its first
/// rebuild; such a particle is summed after the last tile. A record does not depend on its task
/// or its SIMD lane (each lane is computed on its own), and each particle adds its records in a
/// fixed order, so the loads do not depend on the thread count.
pub fn compute_pair_loads<K: PairKernel, R: RollingResistance>(
    particles: Res<Particles>,
    list: Res<NeighborList>,
    kernels: Res<Kernels<K, R>>,
    clock: Res<SimClock>,
    mut history: ResMut<PairHistory<K>>,
    mut pairs: ResMut<PairLoads>,
    mut loads: ResMut<Loads>,
) {
    let n = list.i.len();
    history.history.resize(n, K::History::default());
    // The records, then one zero record (the last) for the pairs apart.
    pairs.load.resize(n + 1, PairLoad::default());
    pairs.load[n] = PairLoad::default();
    let rolling = if R::PAIR_TORQUE { n + 1 } else { 0 };
    pairs.rolling.resize(rolling, Vec4::ZERO);
    if let Some(zero) = pairs.rolling.last_mut() {
        *zero = Vec4::ZERO;
    }
    pairs.record.resize(n, 0);
    let slots = particles.len();
    loads.force.resize(slots, Vec4::ZERO);
    loads.torque.resize(slots, Vec4::ZERO);
    let pass = ContactPass {
        kernels: &kernels,
        p: &particles,
        l: &list,
        dt: clock.dt,
        // Particle j of a pair lies up to a slab of cells away in the storage: where the
        // particle data outgrow a core's cache, the pair loop prefetches it.
        far: outgrows_the_cache(&particles),
    };
    if slots <= TILE_SLOTS || rayon::current_num_threads() > 1 {
        pass.pair_forces(&mut pairs, &mut history.history);
        pass.sum_all(&pairs, &mut loads);
    } else {
        pass.tiles(&mut pairs, &mut history.history, &mut loads);
    }
}

/// What the contact set's loops share: the kernels, the particles, the list, the time step, s,
/// and whether the pair loop prefetches.
struct ContactPass<'a, K: PairKernel, R: RollingResistance> {
    kernels: &'a Kernels<K, R>,
    p: &'a Particles,
    l: &'a NeighborList,
    dt: Real,
    far: bool,
}

/// Whether the pairs where particle `s` is j all lie before pair `end` (in rows computed when
/// the tile of `s` is summed, those up to the tile's end): in a list oriented by slot they lie in
/// rows of smaller slots. Each is tested (a particle has a few), so that no order of the
/// transposed index, even in a damaged checkpoint, has a particle summed from records not yet
/// computed.
#[inline(always)]
fn pairs_as_j_before(l: &NeighborList, s: usize, end: usize) -> bool {
    let group = l.as_j_start[s] as usize..l.as_j_start[s + 1] as usize;
    l.as_j_pairs[group].iter().all(|&k| (k as usize) < end)
}

impl<K: PairKernel, R: RollingResistance> ContactPass<'_, K, R> {
    /// Computes the records of all the pairs in parallel, in tasks of [`items_per_task`] pairs.
    fn pair_forces(&self, pairs: &mut PairLoads, history: &mut [K::History]) {
        let n = self.l.i.len();
        let PairLoads {
            load,
            rolling,
            record,
        } = pairs;
        let rolling = if rolling.is_empty() {
            &mut rolling[..]
        } else {
            &mut rolling[..n]
        };
        let task = items_per_task(n, PARALLEL_PAIRS, PAIRS_PER_TASK);
        // Optional outputs split into the same tasks as the forces (absent ones as `None`).
        let tasks = n.div_ceil(task);
        load[..n]
            .par_chunks_mut(task)
            .zip(record.par_chunks_mut(task))
            .zip(history.par_chunks_mut(task))
            .zip(optional_chunks(rolling, task, tasks))
            .enumerate()
            .with_max_len(1)
            .for_each(|(t, (((load, record), history), rolling))| {
                TaskLoads::<K> {
                    first: t * task,
                    load,
                    record,
                    history,
                    rolling,
                }
                .compute(self);
            });
    }

    /// Computes the records and sums them tile by tile, on one thread; then sums the particles
    /// with a pair in a later tile (in a list not oriented by slot).
    fn tiles(&self, pairs: &mut PairLoads, history: &mut [K::History], loads: &mut Loads) {
        let (l, slots) = (self.l, loads.force.len());
        let tile_end = |s: usize| ((s / TILE_SLOTS + 1) * TILE_SLOTS).min(slots);
        for first in (0..slots).step_by(TILE_SLOTS) {
            let tile = first..tile_end(first);
            let rows = l.row_start[tile.start] as usize..l.row_start[tile.end] as usize;
            let PairLoads {
                load,
                rolling,
                record,
            } = &mut *pairs;
            TaskLoads::<K> {
                first: rows.start,
                load: &mut load[rows.clone()],
                record: &mut record[rows.clone()],
                history: &mut history[rows.clone()],
                rolling: (!rolling.is_empty()).then(|| &mut rolling[rows.clone()]),
            }
            .compute(self);
            for s in tile.filter(|&s| pairs_as_j_before(l, s, rows.end)) {
                (loads.force[s], loads.torque[s]) = self.sum(pairs, s);
            }
        }
        for s in 0..slots {
            if !pairs_as_j_before(l, s, l.row_start[tile_end(s)] as usize) {
                (loads.force[s], loads.torque[s]) = self.sum(pairs, s);
            }
        }
    }

    /// Sums the records of every particle, in parallel over particles.
    fn sum_all(&self, pairs: &PairLoads, loads: &mut Loads) {
        let task = items_per_task(loads.force.len(), PARALLEL_PARTICLES, PARTICLES_PER_TASK);
        let Loads { force, torque } = loads;
        force
            .par_chunks_mut(task)
            .zip(torque.par_chunks_mut(task))
            .enumerate()
            .with_max_len(1)
            .for_each(|(c, (force, torque))| {
                for (s, (f, t)) in (c * task..).zip(force.iter_mut().zip(torque.iter_mut())) {
                    (*f, *t) = self.sum(pairs, s);
                }
            });
    }
}

/// One task's share of the pair loop's outputs and histories.
struct TaskLoads<'a, K: PairKernel> {
    /// Index of the task's first pair in the list.
    first: usize,
    load: &'a mut [PairLoad],
    record: &'a mut [u32],
    history: &'a mut [K::History],
    rolling: Option<&'a mut [Vec4]>,
}

impl<K: PairKernel> TaskLoads<'_, K> {
    /// Computes the task's records and keeps its histories.
    ///
    /// Each block of candidates is first tested without a branch: each pair's record index
    /// written in order (the next packed record, or the zero record), the touching pairs listed.
    /// A branch on touching is mispredicted for a good part of the candidates (about half of
    /// them are apart in a dense bed at dt = 1e-5 s), and each misprediction discards the work
    /// the processor had started past it. The listed pairs are then evaluated in groups of
    /// LANES, so that no lane is wasted.
    fn compute<R: RollingResistance>(&mut self, pass: &ContactPass<'_, K, R>) {
        let (p, l, far) = (pass.p, pass.l, pass.far);
        let zero_record = l.i.len() as u32;
        let first = self.first;
        let mut packed = 0;
        let mut touching = [0u16; PAIR_BLOCK];
        for start in (0..self.record.len()).step_by(PAIR_BLOCK) {
            let block = start..(start + PAIR_BLOCK).min(self.record.len());
            let (mut nt, block_packed) = (0, packed);
            for (b, local) in block.enumerate() {
                let k = first + local;
                // Where the particles outgrow the cache, ask for particle j's position some
                // pairs ahead, and for a touching pair's j velocities now: they then arrive
                // before the touches test and the evaluation at the block's end read them
                // (particle i's are read in order, which the processor foresees by itself). A
                // pair apart asks for slot 0 instead, without a branch.
                if far && let Some(&j) = l.j.get(k + PAIR_PREFETCH) {
                    prefetch(&p.position[j as usize]);
                }
                let touches = touches(p, l, k);
                if far {
                    let j = [0, l.j[k] as usize][usize::from(touches)];
                    prefetch(&p.velocity[j]);
                    prefetch(&p.angular_velocity[j]);
                }
                self.keep_history_if(local, touches);
                self.record[local] = [zero_record, (first + packed) as u32][usize::from(touches)];
                touching[nt] = b as u16;
                nt += usize::from(touches);
                packed += usize::from(touches);
            }
            for (g, group) in touching[..nt].chunks(LANES).enumerate() {
                let mut locals = [0; LANES];
                for (local, &b) in locals.iter_mut().zip(group) {
                    *local = start + usize::from(b);
                }
                let to = block_packed + g * LANES;
                self.evaluate(pass.kernels, p, l, &locals[..group.len()], to, pass.dt);
            }
        }
    }

    /// Keeps the history of pair `local` if it `touches`, forgets it otherwise, without a
    /// branch.
    #[inline(always)]
    fn keep_history_if(&mut self, local: usize, touches: bool) {
        let kept = [K::History::default(), self.history[local]];
        self.history[local] = kept[usize::from(touches)];
    }

    /// Evaluates the touching pairs `locals` (1 to [`LANES`] of them, indices within the task)
    /// together and writes their histories, and their records from the task's packed record
    /// `to` on.
    #[inline(always)]
    fn evaluate<R: RollingResistance>(
        &mut self,
        kernels: &Kernels<K, R>,
        p: &Particles,
        list: &NeighborList,
        locals: &[usize],
        to: usize,
        dt: Real,
    ) {
        let first = self.first;
        let pairs: [usize; LANES] =
            std::array::from_fn(|lane| first + locals[lane.min(locals.len() - 1)]);
        let r = pair_lanes::<K, R>(p, list, pairs, locals.len());
        let mut history: [K::History; LANES] = pairs.map(|k| self.history[k - first]);
        let loads = r.forces(&kernels.pair, &mut history, dt);
        for (lane, &local) in locals.iter().enumerate() {
            self.load[to + lane] = PairLoad {
                force: loads.force[lane],
                torque_arm: loads.torque_arm[lane],
            };
            self.history[local] = history[lane];
            if let Some(q) = self.rolling.as_deref_mut() {
                q[to + lane] = r
                    .rolling(&kernels.pair_rolling, &loads, lane, dt)
                    .extend(0.0);
            }
        }
    }
}

/// Whether candidate pair `k` touches: the same test, on the same numbers, as [`pair_lanes`]'s.
#[inline(always)]
fn touches(p: &Particles, list: &NeighborList, k: usize) -> bool {
    let (pa, pb) = (
        p.position[list.i[k] as usize],
        p.position[list.j[k] as usize],
    );
    let mut d = pa.truncate() - pb.truncate();
    if let Some(s) = list.shift.get(k) {
        d -= *s;
    }
    let reach = pa.w + pb.w;
    d.length_squared() < reach * reach
}

/// `v` in chunks of `task`, or `tasks` times `None` when `v` is empty (an output the law
/// does not produce), as a parallel iterator that allocates nothing.
fn optional_chunks(
    v: &mut [Vec4],
    task: usize,
    tasks: usize,
) -> impl IndexedParallelIterator<Item = Option<&mut [Vec4]>> {
    if v.is_empty() {
        Either::Right((0..tasks).into_par_iter().map(|_| None))
    } else {
        Either::Left(v.par_chunks_mut(task).map(Some))
    }
}

/// The geometry of [`LANES`] touching candidate pairs, computed lane by lane with the scalar
/// formulas (see [`crate::lanes`]).
///
/// The contact point is the middle of the overlap, at R − δn/2 from each centre: the lever arms
/// then add up to the centre distance, so a touching pair in rigid rotation has zero slip.
struct PairLanes {
    /// Lanes of touching pairs (padding lanes past the list's end are not touching).
    touching: Touching,
    contact: ContactLanes,
    /// Half the overlaps δn/2, m.
    half: RealLanes,
    /// Radii of the spheres i, m.
    radius: RealLanes,
    /// ω_i − ω_j, rad/s, and 1/I_i + 1/I_j, 1/(kg·m²) (w), per lane.
    relative_spin: [Vec4; LANES],
}

/// What [`LANES`] pairs contribute, lane by lane: see [`PairLoads`].
struct PairLaneLoads {
    /// Force on i (xyz), N, and |F_n| (w), N.
    force: [Vec4; LANES],
    /// F_t × n (xyz), N, and δn/2 (w), m.
    torque_arm: [Vec4; LANES],
    /// |F_n| per lane, N.
    normal_force: [Real; LANES],
}

/// The geometry of the candidate pairs `pairs`, the first `m` of them real; the lanes past `m`
/// repeat a real pair and are marked not touching.
#[inline(always)]
fn pair_lanes<K: PairKernel, R: RollingResistance>(
    p: &Particles,
    list: &NeighborList,
    pairs: [usize; LANES],
    m: usize,
) -> PairLanes {
    let pair = |lane: usize| pairs[lane];
    let a: [usize; LANES] = std::array::from_fn(|lane| list.i[pair(lane)] as usize);
    let b: [usize; LANES] = std::array::from_fn(|lane| list.j[pair(lane)] as usize);
    let xyz = |v: &[Vec4], s: [usize; LANES]| vec_lanes(s.map(|s| v[s].truncate()));
    let w = |v: &[Vec4], s: [usize; LANES]| RealLanes::from(s.map(|s| v[s].w));
    let mut d = xyz(&p.position, a) - xyz(&p.position, b);
    if !list.shift.is_empty() {
        d -= vec_lanes(std::array::from_fn(|lane| list.shift[pair(lane)]));
    }
    let (ra, rb) = (w(&p.position, a), w(&p.position, b));
    let reach = ra + rb;
    let dist2 = d.mag_sq();
    let in_list = RealLanes::from(std::array::from_fn::<Real, LANES, _>(|l| l as Real))
        .cmp_lt(splat(m as Real));
    let touching = Touching::from_mask(dist2.cmp_lt(reach * reach) & in_list);
    let dist = dist2.sqrt();
    // One division per lane instead of three.
    let normal = d * (RealLanes::ONE / dist);
    let overlap = reach - dist;
    let half = splat(0.5) * overlap;
    let mut velocity = xyz(&p.velocity, a) - xyz(&p.velocity, b);
    let (wa, wb) = (xyz(&p.angular_velocity, a), xyz(&p.angular_velocity, b));
    if K::HAS_TANGENTIAL {
        let spin = wa * (ra - half) + wb * (rb - half);
        velocity -= spin.cross(normal);
    }
    // Inverse masses are stored: m* = 1 / (1/m_a + 1/m_b).
    let effective_mass = RealLanes::ONE / (w(&p.velocity, a) + w(&p.velocity, b));
    let relative_spin = if R::PAIR_TORQUE {
        let (wa, wb) = (
            a.map(|s| p.angular_velocity[s]),
            b.map(|s| p.angular_velocity[s]),
        );
        std::array::from_fn(|lane| {
            (wa[lane].truncate() - wb[lane].truncate()).extend(wa[lane].w + wb[lane].w)
        })
    } else {
        [Vec4::ZERO; LANES]
    };
    PairLanes {
        touching,
        contact: ContactLanes {
            normal,
            overlap,
            velocity,
            effective_radius: ra * rb / reach,
            effective_mass,
        },
        half,
        radius: ra,
        relative_spin,
    }
}

impl PairLanes {
    /// The kernel's forces on the touching lanes, with their histories.
    #[inline(always)]
    fn forces<K: PairKernel>(
        &self,
        kernel: &K,
        history: &mut [K::History; LANES],
        dt: Real,
    ) -> PairLaneLoads {
        if self.touching.mask.none() {
            return PairLaneLoads {
                force: [Vec4::ZERO; LANES],
                torque_arm: [Vec4::ZERO; LANES],
                normal_force: [0.0; LANES],
            };
        }
        let f = kernel.force_lanes(&self.contact, &self.touching, history, dt);
        let normal = self.contact.normal;
        let total = lane_vecs(normal * f.normal + f.tangential);
        let magnitude = f.normal.abs().to_array();
        let arm = lane_vecs(f.tangential.cross(normal));
        let half = self.half.to_array();
        PairLaneLoads {
            force: std::array::from_fn(|l| total[l].extend(magnitude[l])),
            torque_arm: std::array::from_fn(|l| arm[l].extend(half[l])),
            normal_force: magnitude,
        }
    }

    /// The rolling-resistance torque on i of lane `lane` (pair-torque models).
    #[inline(always)]
    fn rolling<R: RollingResistance>(
        &self,
        model: &R,
        loads: &PairLaneLoads,
        lane: usize,
        dt: Real,
    ) -> Vec3 {
        let spin = self.relative_spin[lane];
        model.pair_torque(&RollingContact {
            normal: lane_vec(self.contact.normal, lane),
            relative_spin: spin.truncate(),
            normal_force: loads.normal_force[lane],
            effective_radius: self.contact.effective_radius.to_array()[lane],
            radius: self.radius.to_array()[lane],
            inverse_inertia: spin.w,
            dt,
        })
    }
}

impl<K: PairKernel, R: RollingResistance> ContactPass<'_, K, R> {
    /// The force and torque on particle `s` (the rolling model's own-spin magnitude in the
    /// torque's w), the sums of its records: its own pairs, then those where it is j.
    #[inline(always)]
    fn sum(&self, pairs: &PairLoads, s: usize) -> (Vec4, Vec4) {
        let l = self.l;
        let own = l.row_start[s] as usize..l.row_start[s + 1] as usize;
        let as_j = l.as_j_start[s] as usize..l.as_j_start[s + 1] as usize;
        // The own rows' records are read in order; those read as j belong to rows of smaller
        // slots (pairs are oriented from the smaller slot), read as own rows a little earlier
        // and still in the cache.
        let other = &l.as_j_pairs[as_j];
        let load = |k: usize| &pairs.load[pairs.record[k] as usize];
        // One pass over each side: the force and the torque arm share a cache line.
        let radius = self.p.position[s].w;
        let lever = |q: Vec4| (radius - q.w) * q.truncate();
        let (mut sum, mut tsum) = (Vec4::ZERO, Vec3::ZERO);
        for k in own.clone() {
            let load = load(k);
            sum += load.force;
            if K::HAS_TANGENTIAL {
                tsum += lever(load.torque_arm);
            }
        }
        let mut normal_sum = sum.w;
        let mut fsum = sum.truncate();
        for &k in other {
            let load = load(k as usize);
            fsum -= load.force.truncate();
            normal_sum += load.force.w;
            if K::HAS_TANGENTIAL {
                tsum += lever(load.torque_arm);
            }
        }
        if R::PAIR_TORQUE {
            let rolling = |k: usize| pairs.rolling[pairs.record[k] as usize].truncate();
            for k in own {
                tsum += rolling(k);
            }
            for &k in other {
                tsum -= rolling(k as usize);
            }
        }
        // Own-spin models scale with the sum of the normal forces: one evaluation per particle
        // instead of one per contact.
        let rolling = if R::SPIN_CAP {
            self.kernels
                .pair_rolling
                .own_spin_magnitude(&RollingContact {
                    normal: Vec3::ZERO,
                    relative_spin: Vec3::ZERO,
                    normal_force: normal_sum,
                    effective_radius: radius,
                    radius,
                    inverse_inertia: 0.0,
                    dt: 0.0,
                })
        } else {
            0.0
        };
        (fsum.extend(0.0), tsum.extend(rolling))
    }
}

/// How many candidate pairs ahead the pair loop prefetches the position of particle j (some
/// four particles ahead: a particle has about four candidates as i).
const PAIR_PREFETCH: usize = 16;

/// How many particles near a wall ahead the wall loop prefetches the data of (a few hundred
/// nanoseconds of work ahead: a wall contact or two each).
const WALL_PREFETCH: usize = 4;

/// Whether the particles' positions and velocities take more than [`PREFETCH_ABOVE_BYTES`],
/// where the pair and wall loops prefetch what they read scattered.
fn outgrows_the_cache(p: &Particles) -> bool {
    3 * std::mem::size_of_val(&p.position[..]) > PREFETCH_ABOVE_BYTES
}

/// The pair and wall loops prefetch the particle data they read scattered (positions and
/// velocities of particle j; the data of the particles near a wall) only when the particles'
/// positions and velocities take more than this, bytes (a core's L2 cache or two). Below it
/// they stay in cache (the base drum's particles take 0.66 MB) and the prefetches cost more than
/// they save (`docs/performance.md`).
const PREFETCH_ABOVE_BYTES: usize = 2 << 20;

/// Asks the processor to bring `value`'s cache line in for a read (a hint; nothing on targets
/// without SSE's prefetch).
#[inline(always)]
fn prefetch<T>(value: &T) {
    #[cfg(target_feature = "sse")]
    safe_arch::prefetch_t0(value);
    #[cfg(not(target_feature = "sse"))]
    let _ = value;
}

/// Adds the particle–wall contact forces to [`Loads`], in parallel over particles, each contact
/// with the kernel and rolling resistance of its wall's material. Only the couples of the
/// [`WallNeighbors`] are evaluated: the others are apart.
pub fn compute_wall_forces<K: PairKernel, R: RollingResistance>(
    particles: Res<Particles>,
    walls: Res<Walls>,
    kernels: Res<WallKernels<K, R>>,
    neighbors: Res<WallNeighbors>,
    clock: Res<SimClock>,
    mut history: ResMut<WallHistory<K>>,
    mut loads: ResMut<Loads>,
) {
    let nw = walls.walls.len();
    let n = particles.len();
    let (materials, of_wall, dt) = (kernels.0.materials(), kernels.0.of_wall(), clock.dt);
    let p = &*particles;
    let walls = &walls.walls;
    let neighbors = &*neighbors;
    // The tasks are ranges of slots; whether to split follows from the particles near a wall,
    // which are the work.
    let task = if neighbors.particles_near() < PARALLEL_WALL_PARTICLES {
        n.max(1)
    } else {
        items_per_task(n, 0, PARTICLES_PER_TASK)
    };
    debug_assert_eq!(
        history.history.len(),
        n * nw,
        "update_wall_neighbors sizes the wall history"
    );
    let far = outgrows_the_cache(p);
    let Loads { force, torque } = &mut *loads;
    force
        .par_chunks_mut(task)
        .zip(torque.par_chunks_mut(task))
        .zip(history.history.par_chunks_mut(task * nw))
        .enumerate()
        .with_max_len(1)
        .for_each(|(c, ((f, t), hist))| {
            let first = c * task;
            let slots = first..first + f.len();
            // The particles near a wall lie scattered through the storage: where it outgrows
            // the cache, ask for the data of the one WALL_PREFETCH ahead (its reads and its
            // loads' read-modify-writes would each miss otherwise).
            let ahead = (neighbors.in_slots(slots.clone()))
                .take(if far { usize::MAX } else { 0 })
                .skip(WALL_PREFETCH)
                .map(Some)
                .chain(std::iter::repeat(None));
            for ((s, near), ahead) in neighbors.in_slots(slots).zip(ahead) {
                if let Some((a, walls_near)) = ahead {
                    prefetch(&p.position[a]);
                    prefetch(&p.velocity[a]);
                    prefetch(&p.angular_velocity[a]);
                    prefetch(&f[a - first]);
                    prefetch(&t[a - first]);
                    prefetch(&hist[(a - first) * nw + walls_near[0] as usize]);
                }
                let v = p.velocity[s];
                if v.w == 0.0 {
                    // A kinematic sphere moves with its wall: walls do not touch it.
                    continue;
                }
                let (f, t) = (&mut f[s - first], &mut t[s - first]);
                let x = p.position[s].truncate();
                let r = p.position[s].w;
                for &w in near {
                    let (wall, m) = (&walls[w as usize], of_wall[w as usize]);
                    let h = &mut hist[(s - first) * nw + w as usize];
                    let Some(c) = wall.contact(x, r) else {
                        *h = K::History::default();
                        continue;
                    };
                    let (kernel, rolling_model) = &materials[usize::from(m)];
                    // Contact point in the middle of the overlap, at R − δn/2 from the centre.
                    let lever = r - 0.5 * c.overlap;
                    let mut velocity = v.truncate() - wall.velocity_at(x - lever * c.normal);
                    if K::HAS_TANGENTIAL {
                        velocity -= lever * p.angular_velocity[s].truncate().cross(c.normal);
                    }
                    let contact = ContactPoint {
                        normal: c.normal,
                        overlap: c.overlap,
                        velocity,
                        effective_radius: r,
                        effective_mass: 1.0 / v.w,
                    };
                    let cf = kernel.force(&contact, h, dt);
                    *f += (cf.normal * c.normal + cf.tangential).extend(0.0);
                    if K::HAS_TANGENTIAL {
                        *t += (lever * cf.tangential.cross(c.normal)).extend(0.0);
                    }
                    if R::SPIN_CAP || R::PAIR_TORQUE {
                        let w = p.angular_velocity[s];
                        let c = RollingContact {
                            normal: c.normal,
                            relative_spin: w.truncate() - wall.motion.angular_velocity,
                            normal_force: cf.normal.abs(),
                            effective_radius: r,
                            radius: r,
                            inverse_inertia: w.w,
                            dt,
                        };
                        if R::SPIN_CAP {
                            t.w += rolling_model.own_spin_magnitude(&c);
                        } else {
                            *t += rolling_model.pair_torque(&c).extend(0.0);
                        }
                    }
                }
            }
        });
}
