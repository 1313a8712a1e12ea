//! Assembles a simulation from a scene file.
//!
//! [`Simulation::new`] asks the scene for its initial state, then builds the step schedule from
//! what the scene needs: the broadphase; the contact law's monomorphised systems (which install
//! no tangential history for a frictionless law, no rolling code for μr = 0, and no wall system
//! for a scene without walls); wall motion only for walls whose surface moves; leap-frog
//! translation, and rotation only for laws that make torques. [`Simulation::step`] runs the
//! schedule once. The [`ScheduleManifest`] lists what was built (`scree schedule`).

pub mod backend;
pub mod checkpoint;
pub mod health;
pub mod runner;
pub mod time_step;

pub use backend::BackendReport;
pub use checkpoint::{
    CHECKPOINT_FILE, RunControl, checkpoint_config, read_checkpoint, set_aside_damaged_checkpoint,
};
pub use health::{
    HealthLimits, HealthRecord, HealthReport, KINETIC_ENERGY_JUMP, OVERLAP_LIMIT_FACTOR,
    hertz_overlap,
};
pub use runner::{
    FAILURE_FILES, RunOptions, RunOutcome, SUMMARY_FILE, SceneQuantity, SceneRunner,
    check_output_dir, io_error, run_scene, scene_runner, write_failure, write_json,
};
pub use time_step::{
    AUTO_DT_SAFETY, DtSource, MIN_STEPS_PER_COLLISION, TimeStep, resolve_dt, time_step,
};

use bevy_ecs::prelude::*;
use scree_broadphase::BroadphaseConfig;
use scree_config::{SceneConfig, SceneSetup};
use scree_contact::{KernelOutputs, WallMaterials, registered_keys};
use scree_core::{
    ConfigError, ConfigResult, Gravity, Loads, Particles, Real, ScheduleManifest, SetTimes,
    SimClock, StepSchedule, StepSystems, register_state, register_state_check,
};
use scree_gpu::{GpuScene, GpuState};
use scree_integrate::IntegrateNeeds;
use scree_walls::{Walls, advance_walls, move_glued_particles};

/// A running simulation: the ECS world holding the state and the step schedule.
pub struct Simulation {
    /// All state, as bevy resources ([`Particles`], [`Loads`], [`SimClock`], [`Walls`], the
    /// neighbour list, contact histories, samplers).
    pub world: World,
    schedule: StepSchedule,
    times: Option<SetTimes>,
    backend: BackendReport,
}

/// Steps between two runs of the sample set (0: never): part of the state, so that a resumed or
/// benchmarked state samples as the run that made it did.
#[derive(
    Resource, Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize,
)]
pub struct SampleInterval(pub u64);

/// Duration of a particle–particle collision of the configured spheres at the scene's impact
/// speed, s.
pub fn collision_time(config: &SceneConfig) -> Real {
    let d = config.particles.mean_diameter();
    let m = config.particles.mass();
    config
        .contact
        .collision_time(0.5 * m, 0.25 * d, config.scene.impact_speed(config))
}

impl Simulation {
    /// Builds the scene's initial state and the schedule for it.
    pub fn new(config: &SceneConfig) -> ConfigResult<Self> {
        let setup = config.scene.setup(config)?;
        Self::from_setup(config, setup)
    }

    /// Builds the schedule for an initial state made elsewhere (tests, restarts).
    pub fn from_setup(config: &SceneConfig, setup: SceneSetup) -> ConfigResult<Self> {
        let dt = resolve_dt(config)?;
        let SceneSetup {
            particles,
            mut walls,
            gravity,
            periodic,
            glued,
        } = setup;
        glued
            .check(&particles, walls.len())
            .map_err(|message| ConfigError::Invalid {
                key: "scene".into(),
                message: format!("the scene's glued particles are inconsistent: {message}"),
            })?;
        // The scene's own walls are named by name in messages, those of `[[walls]]` by index.
        let mut keys: Vec<String> = walls
            .iter()
            .map(|w| format!("{}.contact", w.name))
            .collect();
        for (k, w) in config.walls.iter().enumerate() {
            walls.push(w.clone().validated(&format!("walls[{k}]"))?);
            keys.push(format!("walls[{k}].contact"));
        }
        let materials = WallMaterials::collect(
            registered_keys(config.contact_model()),
            keys.into_iter().zip(walls.iter().map(|w| &w.contact)),
        )?;
        let law = config.contact.build(&materials)?;
        let broadphase =
            BroadphaseConfig::resolve(&config.broadphase, periodic, particles.max_radius())?;
        let gpu = backend::choose(
            config.flags.backend,
            law.as_ref(),
            &periodic,
            &glued,
            particles.len(),
        )?;

        let mut world = World::new();
        let mut schedule = StepSchedule::new();
        world.insert_resource(SimClock::new(dt));
        world.insert_resource(Loads::zeroed(particles.len()));
        world.insert_resource(Gravity(gravity));
        world.insert_resource(particles);
        register_state::<SimClock>(&mut world, "clock");
        register_state::<Particles>(&mut world, "particles");
        register_state::<Loads>(&mut world, "loads");
        register_state_check(&mut world, "particles", |w| {
            let n = w.resource::<Particles>().len();
            let loads = w.resource::<Loads>();
            w.resource::<Particles>().check_consistent()?;
            if loads.force.len() != n || loads.torque.len() != n {
                return Err(format!("loads of {} particles for {n}", loads.force.len()));
            }
            Ok(())
        });
        world.insert_resource(SampleInterval::default());
        register_state::<SampleInterval>(&mut world, "sample_interval");
        world.insert_resource(HealthRecord::default());
        register_state::<HealthRecord>(&mut world, "health");

        let backend = match gpu {
            Some((device, gpu_law)) => {
                let adapter = device.adapter.clone();
                let state = GpuState::new(
                    device,
                    &GpuScene {
                        law: &gpu_law,
                        particles: world.resource::<Particles>(),
                        walls: &walls,
                        gravity,
                        dt,
                    },
                )
                .map_err(|e| ConfigError::Invalid {
                    key: "--backend".into(),
                    message: e.to_string(),
                })?;
                let parts = state.parts();
                scree_gpu::install_systems(&mut schedule, &mut world, state);
                // The CPU's checkpoint parts, filled from the GPU when a checkpoint is written.
                scree_broadphase::insert_state(&mut world, broadphase);
                law.install_state(&mut world);
                world.insert_resource(KernelOutputs {
                    torques: parts.rotation(),
                    spin_capped_rolling: parts.rolling,
                    pair_rolling_torque: false,
                });
                BackendReport::gpu(adapter)
            }
            None => {
                scree_broadphase::install(&mut schedule, &mut world, broadphase);
                let outputs = law.install(&mut schedule, &mut world);
                if !glued.is_empty() {
                    // Before the drift: it gives the glued particles their wall's motion for the
                    // step.
                    schedule.add(StepSystems::Integrate, move_glued_particles);
                    world.insert_resource(glued);
                }
                // What is integrated follows from what the installed kernels produce.
                scree_integrate::install(
                    &mut schedule,
                    IntegrateNeeds {
                        rotation: outputs.torques,
                        rolling: outputs.spin_capped_rolling,
                    },
                );
                BackendReport::cpu()
            }
        };
        // After the backend's wall forces: the walls move once the step's forces are known.
        if walls.iter().any(|w| w.geometry_moves()) {
            schedule.add(StepSystems::Wall, advance_walls);
        }
        world.insert_resource(Walls { walls });
        register_state::<Walls>(&mut world, "walls");
        schedule.add(StepSystems::Integrate, advance_clock);
        config
            .scene
            .install_samplers(config, &mut schedule, &mut world);
        Ok(Self {
            world,
            schedule,
            times: None,
            backend,
        })
    }

    /// The backend the step runs on.
    pub fn backend(&self) -> &BackendReport {
        &self.backend
    }

    /// Brings the CPU's particles and loads up to date with the GPU's (a no-op on the CPU
    /// backend); an error is what the GPU flagged (a contact-history overflow, non-finite
    /// velocities), as a divergence.
    pub fn sync(&mut self) -> Result<(), RunError> {
        scree_gpu::mirror(&mut self.world).map_err(|diagnosis| self.diverged(diagnosis))
    }

    /// The divergence `diagnosis` at the current step.
    fn diverged(&self, diagnosis: String) -> RunError {
        let clock = self.clock();
        RunError::Diverged {
            step: clock.step,
            time: clock.time,
            diagnosis,
        }
    }

    /// Runs the sample set after every `steps`-th step (0: never).
    pub fn set_sample_interval(&mut self, steps: u64) {
        self.world.insert_resource(SampleInterval(steps));
    }

    /// Starts (or restarts) timing each set; see [`Simulation::set_times`].
    pub fn start_timing(&mut self) {
        self.times = Some(SetTimes::default());
    }

    /// Wall-clock seconds spent per set since [`Simulation::start_timing`].
    pub fn set_times(&self) -> Option<SetTimes> {
        self.times
    }

    /// Advances the simulation by one time step (the sample set runs if this step is an output
    /// step).
    pub fn step(&mut self) {
        let next = self.world.resource::<SimClock>().step + 1;
        let every = self.world.resource::<SampleInterval>().0;
        let sample = every > 0 && next.is_multiple_of(every);
        self.schedule
            .run(&mut self.world, sample, self.times.as_mut());
    }

    /// Advances the simulation by `steps` time steps, with the pool's threads kept awake
    /// between the steps' parallel loops on the CPU backend ([`Simulation::keep_awake`]).
    pub fn run(&mut self, steps: u64) {
        let awake = self.keep_awake();
        for _ in 0..steps {
            awake.rearm();
            self.step();
        }
    }

    /// What keeps the pool's threads awake through a run of this simulation's steps (rearm it
    /// before each step): polling on the CPU backend, none on the GPU's, whose steps leave the
    /// pool idle.
    pub fn keep_awake(&self) -> scree_core::KeepAwake {
        if self.backend.is_gpu() {
            scree_core::KeepAwake::off()
        } else {
            scree_core::KeepAwake::new()
        }
    }

    /// The systems of the schedule, per set.
    pub fn manifest(&self) -> &ScheduleManifest {
        self.schedule.manifest()
    }

    /// The particles (slots may be re-sorted; use `id` for identity).
    pub fn particles(&self) -> &Particles {
        self.world.resource::<Particles>()
    }

    /// Mutable access to the particles (e.g. to set velocities before a run).
    pub fn particles_mut(&mut self) -> Mut<'_, Particles> {
        self.world.resource_mut::<Particles>()
    }

    /// The loads of the last step.
    pub fn loads(&self) -> &Loads {
        self.world.resource::<Loads>()
    }

    /// The clock.
    pub fn clock(&self) -> SimClock {
        *self.world.resource::<SimClock>()
    }

    /// The walls.
    pub fn walls(&self) -> &Walls {
        self.world.resource::<Walls>()
    }
}

/// Last system of a step: advances the clock.
fn advance_clock(mut clock: ResMut<SimClock>) {
    clock.advance();
}

/// Why a run stopped early.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The config is wrong (see [`ConfigError`]).
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// The simulation became unphysical; the diagnosis says where and what to change.
    #[error("the run diverged at step {step} (t = {time:.6} s): {diagnosis}")]
    Diverged {
        /// Step at which the problem was found.
        step: u64,
        /// Simulated time, s.
        time: Real,
        /// What was found and what to try.
        diagnosis: String,
    },
    /// A result could not be written or computed.
    #[error("{0}")]
    Output(String),
    /// A signal stopped the run; its state was saved where one is written.
    #[error(
        "stopped by {name} at step {step} (t = {time:.6} s){}",
        match checkpoint {
            Some(p) => format!(
                "; the state is saved in {}: resume with `scree run --resume {}`",
                p.display(),
                p.parent()
                    .filter(|d| !d.as_os_str().is_empty())
                    .map_or(std::path::Path::new("."), |d| d)
                    .display()
            ),
            None => String::new(),
        }
    )]
    Interrupted {
        /// The signal's number (the process exits with 128 + it).
        signal: usize,
        /// The signal's name.
        name: &'static str,
        /// Steps completed.
        step: u64,
        /// Simulated time, s.
        time: Real,
        /// The checkpoint written, if any.
        checkpoint: Option<std::path::PathBuf>,
    },
}

/// The Rayleigh time step π·R·√(ρ/G)/(0.1631σ + 0.8766) of the smallest sphere, s (Li, Xu &
/// Thornton 2005), for laws with elastic constants.
pub fn rayleigh_time(config: &SceneConfig, min_radius: Real) -> Option<Real> {
    let (young, poisson) = config.contact.elastic_properties()?;
    let shear = young / (2.0 * (1.0 + poisson));
    Some(
        std::f64::consts::PI * min_radius * (config.particles.density / shear).sqrt()
            / (0.1631 * poisson + 0.8766),
    )
}
