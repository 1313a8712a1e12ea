//! `scree bench`: whole-step throughput of a scene on this machine.

use std::fmt;
use std::time::Instant;

use scree_broadphase::NeighborList;
use scree_checkpoint::Checkpoint;
use scree_config::SceneConfig;
use scree_contact::{PairLoads, WallNeighbors};
use scree_core::{Real, SimClock, StepSystems};
use scree_engine::{RunError, Simulation, time_step};
use serde::{Deserialize, Serialize};

/// Seconds spent per set during the timed steps.
#[derive(Debug, Clone, Copy, Default, Serialize, Deserialize)]
pub struct SetSeconds {
    /// Neighbour search, s.
    pub broadphase: f64,
    /// Particle–particle contacts, s.
    pub contact: f64,
    /// Walls, s.
    pub wall: f64,
    /// Integration, s.
    pub integrate: f64,
    /// Sampling, s.
    pub sample: f64,
}

/// What `scree bench` reports (its `--json` output).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct BenchReport {
    /// Particles simulated.
    pub particles: usize,
    /// Steps timed.
    pub steps: u64,
    /// Wall-clock time of the timed steps, s.
    pub wall_time_s: f64,
    /// particles × steps / wall time, 1/s.
    pub particle_steps_per_s: f64,
    /// Worker threads of the CPU backend.
    pub threads: usize,
    /// Backend that ran the steps, and the GPU adapter where it was the GPU.
    #[serde(flatten)]
    pub backend: scree_engine::BackendReport,
    /// Candidate pairs of the neighbour list at the end (CPU backend; 0 on the GPU, which keeps
    /// no list).
    pub candidate_pairs: usize,
    /// Of those, the pairs touching at the end (a non-zero force; CPU backend).
    pub touching_pairs: usize,
    /// Particle–wall couples of the wall neighbour list at the end, of particles × walls (CPU
    /// backend; 0 without walls).
    pub wall_couples: usize,
    /// Neighbour-list rebuilds during the timed steps (CPU backend).
    pub rebuilds: u64,
    /// The neighbour list's skin at the end, m (CPU backend; adaptive unless the config fixes
    /// it).
    pub skin_m: Real,
    /// Resident memory of the process right after the timed steps, bytes (`None` where the
    /// platform does not tell).
    pub resident_memory_bytes: Option<u64>,
    /// Wall-clock seconds per set (CPU backend; `None` on the GPU, where the host only encodes
    /// the sets' passes and the GPU runs them later).
    pub seconds_per_set: Option<SetSeconds>,
    /// Warnings: a time step forced above the stability bound.
    pub warnings: Vec<String>,
}

impl fmt::Display for BenchReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "particles            {}", self.particles)?;
        writeln!(f, "steps                {}", self.steps)?;
        writeln!(f, "wall time            {:.3} s", self.wall_time_s)?;
        writeln!(f, "particle-steps/s     {:.4e}", self.particle_steps_per_s)?;
        if self.backend.adapter.is_none() {
            writeln!(
                f,
                "pairs                {} candidates, {} touching, {} wall couples, {} rebuilds, skin {:.4} mm",
                self.candidate_pairs,
                self.touching_pairs,
                self.wall_couples,
                self.rebuilds,
                self.skin_m * 1e3
            )?;
        }
        if let Some(bytes) = self.resident_memory_bytes {
            writeln!(
                f,
                "resident memory      {:.1} MB ({:.0} bytes per particle)",
                bytes as f64 / 1e6,
                bytes as f64 / self.particles.max(1) as f64
            )?;
        }
        match &self.backend.adapter {
            Some(a) => writeln!(f, "backend              gpu: {} ({})", a.name, a.backend)?,
            None => writeln!(f, "threads              {} (cpu)", self.threads)?,
        }
        let Some(s) = &self.seconds_per_set else {
            return self
                .warnings
                .iter()
                .try_for_each(|w| writeln!(f, "warning: {w}"));
        };
        for (name, t) in [
            ("broadphase", s.broadphase),
            ("contact", s.contact),
            ("wall", s.wall),
            ("integrate", s.integrate),
            ("sample", s.sample),
        ] {
            writeln!(
                f,
                "  {name:<18} {t:.3} s ({:.1} %)",
                100.0 * t / self.wall_time_s.max(1e-300)
            )?;
        }
        for w in &self.warnings {
            writeln!(f, "warning: {w}")?;
        }
        Ok(())
    }
}

/// Times `steps` steps of the scene: from `checkpoint`'s state when one is given, else from the
/// state its kind chooses ([`scree_engine::SceneRunner::bench_state`]: a drum settled and
/// turning, filled, settled and spun up first, not timed; other kinds their initial state).
///
/// A checkpoint's config may carry another `time.dt` than the one that made the state: the
/// clock then goes on with the new step, and the stored half-step velocities v(t − dt_old/2)
/// are taken as v(t − dt/2). That shifts the velocities of the first step by at most
/// |a|·|dt − dt_old|/2, well below the velocity fluctuations of a flowing bed, so the timed
/// steps are those of the new time step.
pub fn run(
    config: &SceneConfig,
    checkpoint: Option<&Checkpoint>,
    steps: u64,
) -> Result<BenchReport, RunError> {
    let time_step = time_step(config)?;
    if let Some(w) = &time_step.warning {
        tracing::warn!("{w}");
    }
    let mut sim = match checkpoint {
        Some(c) => {
            let mut sim = Simulation::from_checkpoint(config, c)?;
            sim.world.resource_mut::<SimClock>().set_dt(time_step.dt_s);
            sim
        }
        None => scree_engine::scene_runner(config)?.bench_state(config)?,
    };
    // The first step (neighbour-list build, allocations, the GPU's pipelines) is not timed.
    sim.step();
    sim.sync()?;
    let rebuilds = |sim: &Simulation| {
        sim.world
            .get_resource::<NeighborList>()
            .map_or(0, |l| l.rebuilds)
    };
    let rebuilds_before = rebuilds(&sim);
    sim.start_timing();
    let start = Instant::now();
    sim.run(steps);
    // The GPU's steps are done when their results are back.
    sim.sync()?;
    let wall = start.elapsed().as_secs_f64();
    let resident_memory_bytes = memory_stats::memory_stats().map(|m| m.physical_mem as u64);
    let t = sim.set_times().unwrap_or_default().seconds;
    let particles = sim.particles().len();
    let backend = sim.backend().clone();
    Ok(BenchReport {
        particles,
        steps,
        wall_time_s: wall,
        particle_steps_per_s: particles as f64 * steps as f64 / wall,
        threads: rayon::current_num_threads(),
        candidate_pairs: sim
            .world
            .get_resource::<NeighborList>()
            .map_or(0, |l| l.len()),
        touching_pairs: sim
            .world
            .get_resource::<PairLoads>()
            .map_or(0, PairLoads::touching_count),
        wall_couples: sim
            .world
            .get_resource::<WallNeighbors>()
            .map_or(0, WallNeighbors::couples),
        rebuilds: rebuilds(&sim) - rebuilds_before,
        skin_m: sim
            .world
            .get_resource::<NeighborList>()
            .map_or(0.0, NeighborList::skin),
        resident_memory_bytes,
        seconds_per_set: backend.adapter.is_none().then(|| SetSeconds {
            broadphase: t[StepSystems::Broadphase as usize],
            contact: t[StepSystems::Contact as usize],
            wall: t[StepSystems::Wall as usize],
            integrate: t[StepSystems::Integrate as usize],
            sample: t[StepSystems::Sample as usize],
        }),
        backend,
        warnings: time_step.warning.into_iter().collect(),
    })
}
