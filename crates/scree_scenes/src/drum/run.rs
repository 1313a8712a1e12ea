//! Driving a drum run: fill → settle → spin-up → approach to steady state → sampling window,
//! then the analysis and the output files.
//!
//! The drum's speed ramps linearly from rest over `run.spin_up_revolutions`, then turns at ω for
//! `run.revolutions` before the fields are averaged over `run.sample_revolutions`. From the start
//! of full speed a sample system ([`sample_drum`], in the sample set) records the kinetic energy
//! and the instantaneous surface angle `run.snapshots_per_revolution` times per revolution; during
//! the sampling window it also accumulates the time-averaged field. The state is checked 200 times
//! per phase; a run that blows up stops with a diagnosis, and writes it with the last state.

use std::path::{Path, PathBuf};
use std::time::Instant;

use bevy_ecs::prelude::*;
use indicatif::{ProgressBar, ProgressStyle};
use scree_analysis::{DrumAnalysis, FieldGrid, analyse_full, fit_surface};
use scree_config::SceneConfig;
use scree_core::{Particles, Real, SimClock, Vec3, format_number};
use scree_engine::{RunError, Simulation, rayleigh_time};
use serde::Serialize;

use super::{AxialEnds, DrumScene};

/// Options of a drum run that are not physics.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// Directory of the output files (created if missing).
    pub out_dir: PathBuf,
    /// Show a progress bar on stderr.
    pub progress: bool,
}

/// One record of the flow-state series.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FlowSample {
    /// Simulated time, s.
    pub time: Real,
    /// Total kinetic energy, J.
    pub kinetic_energy: Real,
    /// Instantaneous dynamic angle of repose, degrees (None when no surface was found).
    pub angle_deg: Option<Real>,
}

/// The sample set's state: the flow-state series and the time-averaged field.
#[derive(Resource, Debug, Clone)]
pub struct DrumSampler {
    /// Time-averaged cross-section field (filled during the sampling window only).
    pub field: FieldGrid,
    /// Axial slab that is averaged.
    pub slab: AxialSlab,
    /// Whether snapshots go into `field`.
    pub averaging: bool,
    /// Kinetic energy and surface angle per snapshot, from full speed on.
    pub series: Vec<FlowSample>,
}

impl DrumSampler {
    /// An empty sampler for `drum`: grid cell `sampling.cell_size` (default one mean diameter);
    /// axial slab leaving out `sampling.end_margin` next to each end plate (default one mean
    /// diameter), or the whole period with periodic ends.
    pub fn new(drum: &DrumScene, config: &SceneConfig) -> Self {
        let d = config.particles.mean_diameter();
        let cell = config.sampling.cell_size.unwrap_or(d);
        let h = 0.5 * drum.length;
        let slab = match drum.axial {
            AxialEnds::Walls => {
                let margin = config.sampling.end_margin.unwrap_or(d);
                AxialSlab {
                    z_range: (-h + margin, h - margin),
                    periodic: false,
                }
            }
            AxialEnds::Periodic => AxialSlab {
                z_range: (-h, h),
                periodic: true,
            },
        };
        Self {
            field: FieldGrid::new(drum.radius(), cell),
            slab,
            averaging: false,
            series: Vec::new(),
        }
    }
}

/// The part of the drum's length whose particles are sampled.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxialSlab {
    /// z range, m (the whole period when `periodic`).
    pub z_range: (Real, Real),
    /// True when the axis is periodic over `z_range`: z is wrapped into it before binning.
    pub periodic: bool,
}

impl AxialSlab {
    /// Adds one snapshot of `particles` to `grid`.
    pub fn add(self, grid: &mut FieldGrid, particles: &Particles) {
        if self.periodic {
            grid.accumulate_periodic(particles, self.z_range);
        } else {
            grid.accumulate(particles, self.z_range);
        }
    }
}

/// Sample system: records the flow state and, in the sampling window, accumulates the field.
pub fn sample_drum(
    particles: Res<Particles>,
    clock: Res<SimClock>,
    mut sampler: ResMut<DrumSampler>,
) {
    let mut snapshot = FieldGrid::new(sampler.field.radius(), sampler.field.cell_size());
    let slab = sampler.slab;
    slab.add(&mut snapshot, &particles);
    let angle_deg = fit_surface(&snapshot, scree_analysis::DEFAULT_CHORD_FRACTION)
        .ok()
        .map(|f| f.dynamic_angle_of_repose_deg);
    sampler.series.push(FlowSample {
        time: clock.time,
        kinetic_energy: particles.kinetic_energy(),
        angle_deg,
    });
    if sampler.averaging {
        slab.add(&mut sampler.field, &particles);
    }
}

/// The stationarity check of the sampling window against the revolution before it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SteadyState {
    /// True when every criterion holds.
    pub steady: bool,
    /// Mean kinetic energy over the sampling window, J.
    pub kinetic_energy_j: Real,
    /// Mean kinetic energy over the revolution before the window, J.
    pub kinetic_energy_before_j: Real,
    /// Relative change of the two, dimensionless (criterion: < 0.1).
    pub kinetic_energy_rel_change: Real,
    /// Mean instantaneous surface angle over the window, degrees.
    pub angle_deg: Real,
    /// Mean instantaneous surface angle over the revolution before, degrees.
    pub angle_before_deg: Real,
    /// Change between the two, degrees (criterion: < 2).
    pub angle_change_deg: Real,
    /// Drift of the angle over the window from a linear fit, degrees (criterion: < 2).
    pub angle_drift_deg: Real,
}

/// Largest relative kinetic-energy change of a steady flow.
pub const STEADY_KE_TOLERANCE: Real = 0.1;
/// Largest surface-angle change or drift of a steady flow, degrees.
pub const STEADY_ANGLE_TOLERANCE_DEG: Real = 2.0;

fn mean(values: impl Iterator<Item = Real>) -> Real {
    let (s, n) = values.fold((0.0, 0usize), |(s, n), v| (s + v, n + 1));
    if n == 0 { Real::NAN } else { s / n as Real }
}

/// Least-squares slope of (t, y), per unit t.
fn trend(points: &[(Real, Real)]) -> Real {
    let n = points.len() as Real;
    let (mt, my) = (
        mean(points.iter().map(|p| p.0)),
        mean(points.iter().map(|p| p.1)),
    );
    let (num, den) = points.iter().fold((0.0, 0.0), |(a, b), (t, y)| {
        (a + (t - mt) * (y - my), b + (t - mt).powi(2))
    });
    if n < 2.0 || den == 0.0 {
        0.0
    } else {
        num / den
    }
}

impl SteadyState {
    /// Compares the window [window_start, end] with the revolution before it.
    pub fn assess(series: &[FlowSample], window_start: Real, period: Real) -> Self {
        // The sample taken on the last step before the window belongs to the revolution before.
        let window: Vec<_> = series.iter().filter(|s| s.time > window_start).collect();
        let before: Vec<_> = series
            .iter()
            .filter(|s| s.time < window_start && s.time >= window_start - period)
            .collect();
        let ke = mean(window.iter().map(|s| s.kinetic_energy));
        let ke_before = mean(before.iter().map(|s| s.kinetic_energy));
        let angle = mean(window.iter().filter_map(|s| s.angle_deg));
        let angle_before = mean(before.iter().filter_map(|s| s.angle_deg));
        let angles: Vec<(Real, Real)> = window
            .iter()
            .filter_map(|s| s.angle_deg.map(|a| (s.time, a)))
            .collect();
        let span = angles.last().map_or(0.0, |l| l.0) - angles.first().map_or(0.0, |f| f.0);
        let drift = (trend(&angles) * span).abs();
        let ke_change = ((ke - ke_before) / ke_before).abs();
        let angle_change = (angle - angle_before).abs();
        Self {
            steady: ke_change < STEADY_KE_TOLERANCE
                && angle_change < STEADY_ANGLE_TOLERANCE_DEG
                && drift < STEADY_ANGLE_TOLERANCE_DEG,
            kinetic_energy_j: ke,
            kinetic_energy_before_j: ke_before,
            kinetic_energy_rel_change: ke_change,
            angle_deg: angle,
            angle_before_deg: angle_before,
            angle_change_deg: angle_change,
            angle_drift_deg: drift,
        }
    }
}

/// `summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct DrumSummary {
    /// Dynamic angle of repose of the time-averaged free surface, degrees.
    pub dynamic_angle_of_repose_deg: Real,
    /// Slope dy/dx of the fitted free surface (x right, y up, drum turning clockwise).
    pub surface_slope: Real,
    /// Height of the fitted free surface at x = 0, m.
    pub surface_intercept_m: Real,
    /// Depth on the centre line where the streamwise velocity changes sign, m.
    pub flowing_layer_thickness_m: Real,
    /// The same in mean particle diameters.
    pub flowing_layer_thickness_over_d: Real,
    /// Largest downslope velocity on the centre line, m/s.
    pub max_surface_velocity_m_s: Real,
    /// `max_surface_velocity_m_s` / (ωR), dimensionless.
    pub surface_velocity_over_wall_speed: Real,
    /// Fr = ω²R/g, dimensionless.
    pub froude_number: Real,
    /// ω, rad/s.
    pub rotation_rad_s: Real,
    /// Number of particles.
    pub particles: usize,
    /// Time step, s.
    pub dt_s: Real,
    /// Rayleigh time of the smallest sphere, s (null for laws without elastic constants).
    pub rayleigh_time_s: Option<Real>,
    /// dt / Rayleigh time.
    pub dt_over_rayleigh: Option<Real>,
    /// Steps simulated (all phases).
    pub steps: u64,
    /// Simulated time (all phases), s.
    pub simulated_time_s: Real,
    /// Wall-clock time of the stepping (all phases), s.
    pub wall_time_s: Real,
    /// particles × steps / wall time, 1/s.
    pub particle_steps_per_s: Real,
    /// Backend that ran the steps.
    pub backend: &'static str,
    /// Worker threads.
    pub threads: usize,
    /// Stationarity of the sampling window.
    pub steady_state: SteadyState,
    /// Bulk solid fraction of the settled bed before rotation (median over filled cells).
    pub settled_solid_fraction: Real,
    /// Bulk volume of the settled bed as a fraction of the drum volume.
    pub settled_fill_level: Real,
    /// Downslope flux above the zero-velocity depth on the centre line, m²/s.
    pub flux_downslope_m2_s: Real,
    /// Upslope flux below it, m²/s.
    pub flux_upslope_m2_s: Real,
    /// |down − up| / max(down, up): 0 in steady rolling flow.
    pub flux_balance_rel: Real,
    /// Mean |u − ω×r|/(ωr) deep in the passive region (null if no cell qualifies).
    pub passive_solid_body_error: Option<Real>,
    /// Snapshots averaged into the field.
    pub snapshots: usize,
    /// Version of scree that ran.
    pub scree_version: &'static str,
    /// The resolved config.
    pub config: serde_json::Value,
}

/// A drum simulation with its phases' bookkeeping.
pub struct DrumRun<'a> {
    /// The simulation.
    pub sim: Simulation,
    drum: &'a DrumScene,
    config: &'a SceneConfig,
    /// Wall-clock seconds spent stepping.
    pub wall_time: Real,
    bar: ProgressBar,
    /// Steps between particle snapshots and their directory (`output.snapshot_interval` > 0).
    snapshots: Option<(u64, PathBuf)>,
}

impl<'a> DrumRun<'a> {
    /// Fills the drum and builds the simulation (the scene installs its sample system).
    pub fn new(config: &'a SceneConfig, progress: bool) -> Result<Self, RunError> {
        let drum = drum_of(config)?;
        let sim = Simulation::new(config)?;
        let bar = if progress {
            ProgressBar::new(0)
        } else {
            ProgressBar::hidden()
        };
        bar.set_style(
            ProgressStyle::with_template("{msg:48} [{bar:30}] {percent:>3}% ETA {eta}")
                .expect("valid template")
                .progress_chars("=> "),
        );
        Ok(Self {
            sim,
            drum,
            config,
            wall_time: 0.0,
            bar,
            snapshots: None,
        })
    }

    /// Writes a ParaView snapshot (`particles_<step>.vtp`) to `dir` every
    /// `output.snapshot_interval` seconds of simulated time (none when it is 0).
    pub fn write_snapshots_to(&mut self, dir: &Path) {
        let interval = self.config.output.snapshot_interval;
        if interval > 0.0 {
            self.snapshots = Some((self.steps_for(interval).max(1), dir.to_path_buf()));
        }
    }

    fn write_snapshot_if_due(&self) -> Result<(), RunError> {
        let Some((every, dir)) = &self.snapshots else {
            return Ok(());
        };
        let step = self.sim.clock().step;
        if !step.is_multiple_of(*every) {
            return Ok(());
        }
        std::fs::create_dir_all(dir).map_err(io_error(dir))?;
        let path = dir.join(format!("particles_{step:010}.vtp"));
        scree_analysis::write_particles_vtp(&path, self.sim.particles()).map_err(io_error(&path))
    }

    /// Steps of `seconds` of simulated time at the current dt.
    pub fn steps_for(&self, seconds: Real) -> u64 {
        (seconds / self.sim.clock().dt).round() as u64
    }

    /// Sets the drum's angular velocity about +z (rad/s) on the shell and the end plates.
    pub fn set_rotation(&mut self, omega_z: Real) {
        let drum_walls = self.drum.walls().len();
        let mut walls = self.sim.world.resource_mut::<scree_walls::Walls>();
        // The drum's own walls come first; walls added under `[[walls]]` keep their motion.
        for w in walls.walls.iter_mut().take(drum_walls) {
            w.motion.angular_velocity = Vec3::new(0.0, 0.0, omega_z);
            w.motion.center = Vec3::ZERO;
        }
    }

    /// Runs `steps` steps, calling `before_step(self, k)` before each, in chunks between health
    /// checks.
    fn advance(
        &mut self,
        phase: &str,
        steps: u64,
        mut before_step: impl FnMut(&mut Self, u64),
    ) -> Result<(), RunError> {
        let chunk = (steps / 200).max(1);
        let max_speed = 50.0 * self.drum.omega() * self.drum.radius()
            + 10.0 * (self.drum.gravity * self.drum.diameter).sqrt();
        let mut done = 0;
        while done < steps {
            let n = chunk.min(steps - done);
            let start = Instant::now();
            for k in 0..n {
                before_step(self, done + k);
                self.sim.step();
                self.write_snapshot_if_due()?;
            }
            let seconds = start.elapsed().as_secs_f64();
            self.wall_time += seconds;
            done += n;
            self.bar.inc(n);
            self.bar.set_message(format!(
                "{phase}  t = {:.3} s  {:.0} steps/s",
                self.sim.clock().time,
                n as Real / seconds.max(1e-9)
            ));
            self.sim.check_health(max_speed)?;
            self.check_contained()?;
        }
        Ok(())
    }

    /// Fails when a particle has left the drum (more than one diameter beyond a wall).
    fn check_contained(&self) -> Result<(), RunError> {
        let p = self.sim.particles();
        let r = self.drum.radius();
        let h = 0.5 * self.drum.length;
        let d = self.config.particles.max_diameter();
        let periodic = self.drum.axial == AxialEnds::Periodic;
        let out = p
            .position
            .iter()
            .enumerate()
            .find(|(_, x)| x.x.hypot(x.y) > r + d || (!periodic && x.z.abs() > h + d));
        if let Some((slot, x)) = out {
            let clock = self.sim.clock();
            return Err(RunError::Diverged {
                step: clock.step,
                time: clock.time,
                diagnosis: format!(
                    "particle {} left the drum at {:?} m; lower `time.dt` (now {} s) or stiffen the contact",
                    p.id[slot],
                    x.truncate(),
                    format_number(clock.dt)
                ),
            });
        }
        Ok(())
    }

    /// Settles the bed, ramps the drum up to speed and leaves it turning at full speed.
    pub fn settle_and_spin_up(&mut self) -> Result<(Real, Real), RunError> {
        let run = self.config.run;
        let settle = self.steps_for(run.settle_time);
        let ramp = self.steps_for(run.spin_up_revolutions * self.drum.period());
        self.bar.inc_length(settle + ramp);
        self.advance("settle", settle, |_, _| {})?;
        let settled = self.settled_bed();
        let omega_z = self.drum.omega_z();
        self.advance("spin-up", ramp, |s, k| {
            s.set_rotation(omega_z * (k + 1) as Real / ramp as Real)
        })?;
        self.set_rotation(omega_z);
        Ok(settled)
    }

    /// Bulk solid fraction of the bed (median over filled cells of one snapshot) and the fill
    /// level it occupies.
    fn settled_bed(&self) -> (Real, Real) {
        let sampler = self.sim.world.resource::<DrumSampler>();
        let mut grid = FieldGrid::new(sampler.field.radius(), sampler.field.cell_size());
        let p = self.sim.particles();
        sampler.slab.add(&mut grid, p);
        let phi = grid.median_filled_solid_fraction().unwrap_or(Real::NAN);
        let solid: Real = p
            .position
            .iter()
            .map(|x| 4.0 / 3.0 * scree_core::PI * x.w.powi(3))
            .sum();
        (phi, solid / phi / self.drum.volume())
    }

    /// Turns the drum for `run.revolutions` and then samples for `run.sample_revolutions`.
    pub fn approach_and_sample(&mut self) -> Result<Real, RunError> {
        let run = self.config.run;
        let period = self.drum.period();
        let per_snapshot = self
            .steps_for(period / run.snapshots_per_revolution as Real)
            .max(1);
        self.sim.set_sample_interval(per_snapshot);
        let approach = self.steps_for(run.revolutions * period);
        let window = self.steps_for(run.sample_revolutions * period);
        self.bar.inc_length(approach + window);
        self.advance("approach to steady state", approach, |_, _| {})?;
        let window_start = self.sim.clock().time;
        self.sim.world.resource_mut::<DrumSampler>().averaging = true;
        self.advance("sampling", window, |_, _| {})?;
        self.bar.finish_and_clear();
        Ok(window_start)
    }

    /// The analysis of the averaged field.
    pub fn analyse(&self) -> Result<DrumAnalysis, RunError> {
        let sampler = self.sim.world.resource::<DrumSampler>();
        analyse_full(
            &sampler.field,
            self.drum.omega_z(),
            self.drum.radius(),
            self.config.particles.mean_diameter(),
        )
        .map_err(|e| RunError::Output(format!("analysis of the sampled field failed: {e}")))
    }
}

/// A drum settled and turning at full speed, read from the state file `path` if it was made
/// from the same resolved config; `None` when there is no such state.
pub fn cached_rotating_state(
    config: &SceneConfig,
    path: &Path,
) -> Result<Option<Simulation>, RunError> {
    let cached = scree_engine::state::read_particles(path, &config.to_toml())
        .map_err(|e| RunError::Output(format!("cannot read {}: {e}", path.display())))?;
    let Some(particles) = cached else {
        return Ok(None);
    };
    let mut run = DrumRun::new(config, false)?;
    *run.sim.particles_mut() = particles;
    run.set_rotation(run.drum.omega_z());
    Ok(Some(run.sim))
}

/// A drum settled and turning at full speed: the cached state of `path` (see
/// [`cached_rotating_state`]), else filled, settled and spun up now and stored there. Contact
/// history is not stored: a cached state starts with fresh contacts.
pub fn rotating_state(config: &SceneConfig, path: &Path) -> Result<Simulation, RunError> {
    if let Some(sim) = cached_rotating_state(config, path)? {
        return Ok(sim);
    }
    let mut run = DrumRun::new(config, false)?;
    run.settle_and_spin_up()?;
    scree_engine::state::write_particles(path, &config.to_toml(), run.sim.particles())
        .map_err(io_error(path))?;
    Ok(run.sim)
}

fn drum_of(config: &SceneConfig) -> Result<&DrumScene, RunError> {
    config
        .scene
        .as_any()
        .downcast_ref::<DrumScene>()
        .ok_or_else(|| {
            RunError::Config(scree_core::ConfigError::Invalid {
                key: "scene.type".into(),
                message: format!(
                    "this command runs drums (`type = \"drum\"`), got `{}`",
                    config.scene_type()
                ),
            })
        })
}

fn io_error(path: &Path) -> impl Fn(std::io::Error) -> RunError + '_ {
    move |e| RunError::Output(format!("cannot write {}: {e}", path.display()))
}

/// Runs a drum scene through all its phases and writes `summary.json`, `field.csv`,
/// `profile.csv`, `field.png` and `profile.png` to `options.out_dir`.
pub fn run_drum(config: &SceneConfig, options: &RunOptions) -> Result<DrumSummary, RunError> {
    let drum = drum_of(config)?;
    let mut run = DrumRun::new(config, options.progress)?;
    run.write_snapshots_to(&options.out_dir.join("snapshots"));
    let phases = run
        .settle_and_spin_up()
        .and_then(|settled| Ok((settled, run.approach_and_sample()?)))
        .and_then(|phases| Ok((phases, run.analyse()?)));
    let (((settled_solid_fraction, settled_fill_level), window_start), analysis) = match phases {
        Ok(done) => done,
        Err(e) => {
            run.bar.abandon();
            write_failure(&options.out_dir, &e, &run)?;
            return Err(e);
        }
    };
    let sampler = run.sim.world.resource::<DrumSampler>();
    let steady_state = SteadyState::assess(&sampler.series, window_start, drum.period());
    let clock = run.sim.clock();
    let particles = run.sim.particles().len();
    let omega = drum.omega();
    let m = &analysis.metrics;
    let rayleigh = rayleigh_time(config, run.sim.particles().min_radius());
    let summary = DrumSummary {
        dynamic_angle_of_repose_deg: m.dynamic_angle_of_repose_deg,
        surface_slope: m.surface_slope,
        surface_intercept_m: m.surface_intercept_m,
        flowing_layer_thickness_m: m.flowing_layer_thickness_m,
        flowing_layer_thickness_over_d: m.flowing_layer_thickness_diameters,
        max_surface_velocity_m_s: m.max_surface_velocity_m_s,
        surface_velocity_over_wall_speed: m.max_surface_velocity_m_s / (omega * drum.radius()),
        froude_number: drum.froude_number(),
        rotation_rad_s: omega,
        particles,
        dt_s: clock.dt,
        rayleigh_time_s: rayleigh,
        dt_over_rayleigh: rayleigh.map(|t| clock.dt / t),
        steps: clock.step,
        simulated_time_s: clock.time,
        wall_time_s: run.wall_time,
        particle_steps_per_s: particles as Real * clock.step as Real / run.wall_time,
        backend: "cpu",
        threads: rayon::current_num_threads(),
        steady_state,
        settled_solid_fraction,
        settled_fill_level,
        flux_downslope_m2_s: m.flux_downslope,
        flux_upslope_m2_s: m.flux_upslope,
        flux_balance_rel: m.flux_balance_rel,
        passive_solid_body_error: m.passive_solid_body_error,
        snapshots: m.snapshots,
        scree_version: env!("CARGO_PKG_VERSION"),
        config: serde_json::to_value(config).unwrap_or(serde_json::Value::Null),
    };
    write_outputs(&options.out_dir, &summary, &analysis, &sampler.field, drum)?;
    Ok(summary)
}

/// What a failed run leaves behind: `failure.json` with the diagnosis and the flow-state series
/// recorded so far, and `failure.vtp`, the last particle state, for inspection in ParaView.
fn write_failure(dir: &Path, error: &RunError, run: &DrumRun) -> Result<(), RunError> {
    std::fs::create_dir_all(dir).map_err(io_error(dir))?;
    let clock = run.sim.clock();
    let report = serde_json::json!({
        "error": error.to_string(),
        "step": clock.step,
        "simulated_time_s": clock.time,
        "flow_state": run.sim.world.resource::<DrumSampler>().series,
    });
    let path = dir.join("failure.json");
    let text =
        serde_json::to_string_pretty(&report).map_err(|e| RunError::Output(e.to_string()))?;
    scree_analysis::write_atomic(&path, text.as_bytes()).map_err(io_error(&path))?;
    let path = dir.join("failure.vtp");
    scree_analysis::write_particles_vtp(&path, run.sim.particles()).map_err(io_error(&path))
}

fn write_outputs(
    dir: &Path,
    summary: &DrumSummary,
    analysis: &DrumAnalysis,
    field: &FieldGrid,
    drum: &DrumScene,
) -> Result<(), RunError> {
    std::fs::create_dir_all(dir).map_err(io_error(dir))?;
    let omega_z = drum.omega_z();
    let path = dir.join("summary.json");
    let json =
        serde_json::to_string_pretty(summary).map_err(|e| RunError::Output(e.to_string()))?;
    scree_analysis::write_atomic(&path, json.as_bytes()).map_err(io_error(&path))?;
    let path = dir.join("field.csv");
    scree_analysis::write_field_csv(&path, field, omega_z, drum.radius())
        .map_err(io_error(&path))?;
    let path = dir.join("profile.csv");
    scree_analysis::write_profile_csv(&path, &analysis.profile).map_err(io_error(&path))?;
    let path = dir.join("field.png");
    scree_analysis::plot_field_png(
        &path,
        field,
        &analysis.fit,
        &analysis.line,
        drum.radius(),
        omega_z,
    )
    .map_err(io_error(&path))?;
    let path = dir.join("profile.png");
    scree_analysis::plot_profile_png(&path, &analysis.profile).map_err(io_error(&path))?;
    Ok(())
}
