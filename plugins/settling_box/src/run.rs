//! `scree run` of a settling box: the spheres fall and settle for `scene.duration` seconds, with
//! health checks 200 times over the run, checkpoints every `output.checkpoint_wall_interval`
//! seconds and on a stop signal, and a `summary.json` of what the bed came to.

use std::time::Instant;

use bevy_ecs::prelude::Resource;
use indicatif::{ProgressBar, ProgressStyle};
use scree_checkpoint::Checkpoint;
use scree_config::SceneConfig;
use scree_core::{ConfigError, Real, Vec3};
use scree_engine::{
    CHECKPOINT_FILE, HealthLimits, HealthReport, RunControl, RunError, RunOptions, RunOutcome,
    SceneRunner, Simulation, check_output_dir, write_failure,
};
use serde::{Deserialize, Serialize};

use crate::SettlingBox;

/// Wall-clock time spent stepping, over every session of the run, s: part of the state, so that
/// a resumed run reports the cost of the whole run.
#[derive(Resource, Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct BoxProgress {
    /// Wall-clock seconds spent stepping so far, s.
    pub wall_time: Real,
}

/// `summary.json` of a settling box.
#[derive(Debug, Clone, Serialize)]
pub struct BoxSummary {
    /// Number of particles.
    pub particles: usize,
    /// Steps simulated.
    pub steps: u64,
    /// Simulated time, s.
    pub simulated_time_s: Real,
    /// Time step, s.
    pub dt_s: Real,
    /// Total kinetic energy (translation and rotation) at the end, J.
    pub kinetic_energy_j: Real,
    /// Largest sphere speed at the end, m/s.
    pub max_speed_m_s: Real,
    /// Height of the highest sphere top above the floor, against gravity, m.
    pub bed_top_m: Real,
    /// Wall-clock time of the stepping (all sessions), s.
    pub wall_time_s: Real,
    /// particles × steps / wall time, 1/s.
    pub particle_steps_per_s: Real,
    /// What the health checks saw: the peak overlap against the Hertz overlap at the impact
    /// speed, and the peak kinetic energy.
    pub health: HealthReport,
    /// Backend that ran the steps (`backend`, and `adapter` on the GPU).
    #[serde(flatten)]
    pub backend: scree_engine::BackendReport,
    /// Worker threads of the CPU.
    pub threads: usize,
    /// Version of scree that ran.
    pub scree_version: &'static str,
    /// The resolved config.
    pub config: serde_json::Value,
}

impl SettlingBox {
    /// Steps of the whole run at time step `dt` (s).
    fn run_steps(&self, dt: Real) -> Result<u64, RunError> {
        let duration = self.duration.ok_or_else(|| ConfigError::Invalid {
            key: "scene.duration".into(),
            message: "`scree run` of a box needs the simulated time it covers, in s (e.g. `duration = 0.5`)".into(),
        })?;
        Ok((duration / dt).round() as u64)
    }

    /// What the bed came to.
    fn summary(&self, config: &SceneConfig, sim: &Simulation, limits: &HealthLimits) -> BoxSummary {
        let p = sim.particles();
        let clock = sim.clock();
        let up = -Vec3::from(self.gravity).normalize_or_zero();
        // The box corner lowest along `up`.
        let floor = (up * Vec3::from(self.size)).min(Vec3::ZERO).element_sum();
        let bed_top = p
            .position
            .iter()
            .map(|x| up.dot(x.truncate()) + x.w - floor)
            .fold(0.0, Real::max);
        let max_speed = p
            .velocity
            .iter()
            .map(|v| v.truncate().length())
            .fold(0.0, Real::max);
        let wall_time = sim.world.resource::<BoxProgress>().wall_time;
        BoxSummary {
            particles: p.len(),
            steps: clock.step,
            simulated_time_s: clock.time,
            dt_s: clock.dt,
            kinetic_energy_j: p.kinetic_energy(),
            max_speed_m_s: max_speed,
            bed_top_m: bed_top,
            wall_time_s: wall_time,
            particle_steps_per_s: p.len() as Real * clock.step as Real / wall_time,
            health: sim.health_report(limits),
            backend: sim.backend().clone(),
            threads: rayon::current_num_threads(),
            scree_version: env!("CARGO_PKG_VERSION"),
            config: serde_json::to_value(config).unwrap_or(serde_json::Value::Null),
        }
    }

    /// Steps `sim` to the end of the run, with health checks against `limits`, checkpoints and
    /// stops on signals; `last_good` holds the state at the latest passed check.
    fn settle(
        &self,
        config: &SceneConfig,
        sim: &mut Simulation,
        control: &mut RunControl,
        bar: &ProgressBar,
        limits: &HealthLimits,
        last_good: &mut Option<Checkpoint>,
    ) -> Result<(), RunError> {
        let total = self.run_steps(sim.clock().dt)?;
        let chunk = (total / 200).max(1);
        bar.set_length(total);
        while sim.clock().step < total {
            let done = sim.clock().step;
            let n = (chunk - done % chunk).min(total - done);
            let start = Instant::now();
            for _ in 0..n {
                sim.step();
                if let Some((signal, name)) = control.stop_requested() {
                    sim.world.resource_mut::<BoxProgress>().wall_time +=
                        start.elapsed().as_secs_f64();
                    let step = sim.clock().step;
                    let checkpoint = sim.checkpoint(config, format!("step {step}"))?;
                    return Err(control.stop(&checkpoint, signal, name));
                }
                if control.periodic_due() {
                    let step = sim.clock().step;
                    control.write(&sim.checkpoint(config, format!("step {step}"))?)?;
                }
            }
            sim.world.resource_mut::<BoxProgress>().wall_time += start.elapsed().as_secs_f64();
            bar.set_position(sim.clock().step);
            sim.check_health(limits)?;
            let step = sim.clock().step;
            *last_good = Some(sim.checkpoint(config, format!("step {step}"))?);
        }
        Ok(())
    }
}

#[typetag::serde(name = "box")]
impl SceneRunner for SettlingBox {
    /// Lets the spheres settle for `scene.duration` seconds and returns its [`BoxSummary`], with
    /// checkpoints in `<out_dir>/checkpoint`; from a checkpoint, the run goes on to the same end.
    fn run(
        &self,
        config: &SceneConfig,
        checkpoint: Option<&Checkpoint>,
        options: &RunOptions,
    ) -> Result<RunOutcome, RunError> {
        let mut sim = match checkpoint {
            Some(c) => Simulation::from_checkpoint(config, c)?,
            None => Simulation::new(config)?,
        };
        self.run_steps(sim.clock().dt)?;
        check_output_dir(&options.out_dir)?;
        let mut control = RunControl::new(
            Some(options.out_dir.join(CHECKPOINT_FILE)),
            config.output.checkpoint_wall_interval,
            options.stop.clone(),
        );
        let bar = if options.progress {
            ProgressBar::new(0)
        } else {
            ProgressBar::hidden()
        };
        bar.set_style(
            ProgressStyle::with_template("settling [{bar:30}] {percent:>3}% ETA {eta}")
                .expect("valid template")
                .progress_chars("=> "),
        );
        // Nothing in a settling box moves faster than ten times the free-fall speed.
        let max_speed = 10.0 * scree_config::Scene::impact_speed(self, config);
        let limits = HealthLimits::new(config, sim.particles(), max_speed);
        let mut last_good = None;
        match self.settle(
            config,
            &mut sim,
            &mut control,
            &bar,
            &limits,
            &mut last_good,
        ) {
            Ok(()) => bar.finish_and_clear(),
            Err(e @ RunError::Interrupted { .. }) => {
                bar.abandon();
                return Err(e);
            }
            Err(e) => {
                bar.abandon();
                write_failure(
                    &options.out_dir,
                    &e,
                    &sim,
                    last_good.as_ref(),
                    serde_json::Value::Null,
                )?;
                return Err(e);
            }
        }
        control.write(&sim.checkpoint(config, "every step done".into())?)?;
        let summary = self.summary(config, &sim, &limits);
        Ok(RunOutcome::Finished {
            headline: format!(
                "settled for {} s: kinetic energy {:.3e} J, fastest sphere {:.3e} m/s, bed top {:.4} m; {} particles, {} steps in {:.1} s ({:.3e} particle-steps/s)\n",
                summary.simulated_time_s,
                summary.kinetic_energy_j,
                summary.max_speed_m_s,
                summary.bed_top_m,
                summary.particles,
                summary.steps,
                summary.wall_time_s,
                summary.particle_steps_per_s
            ),
            summary: serde_json::to_value(&summary).map_err(|e| RunError::Output(e.to_string()))?,
        })
    }
}
