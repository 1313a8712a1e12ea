//! Driving a drum run: fill → settle → spin-up → approach to steady state → sampling window,
//! then the analysis and the output files.
//!
//! The drum's speed ramps linearly from rest over `run.spin_up_revolutions`, then turns at ω for
//! `run.revolutions` before the fields are averaged over `run.sample_revolutions`. From the start
//! of full speed a sample system ([`sample_drum`], in the sample set) records the kinetic energy
//! and the instantaneous surface angle `run.snapshots_per_revolution` times per revolution; during
//! the sampling window it also accumulates the time-averaged field. The state is checked 200 times
//! per phase; a run that blows up stops with a diagnosis, and writes it with the last state.
//!
//! The run's progress ([`DrumProgress`]: phase, steps done in it, what earlier phases measured)
//! is a resource of the world like the rest of the state, so a checkpoint taken after any step
//! resumes the run exactly where it was ([`resume_drum`]). Checkpoints go to
//! `<out>/checkpoint` at the end of each phase, every `output.checkpoint_wall_interval` seconds
//! of wall time, and when a signal stops the run.

use std::path::{Path, PathBuf};
use std::time::Instant;

use bevy_ecs::prelude::*;
use indicatif::{ProgressBar, ProgressStyle};
use scree_analysis::{
    AnalysisSettings, DrumAnalysis, FieldGrid, Kernel, LagBin, Stat, analyse_full,
};
use scree_checkpoint::Checkpoint;
use scree_config::SceneConfig;
use scree_core::{Particles, Real, SimClock, Vec3, format_number, format_vector};
use scree_engine::{
    BackendReport, CHECKPOINT_FILE, FAILURE_FILES, HealthLimits, HealthReport, RunControl,
    RunError, RunOptions, RunOutcome, SceneQuantity, SceneRunner, Simulation, check_output_dir,
    io_error, rayleigh_time,
};
use serde::{Deserialize, Serialize};

use crate::{AxialEnds, DrumScene, ShellKind};

/// One record of the flow-state series.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FlowSample {
    /// Simulated time, s.
    pub time: Real,
    /// Total kinetic energy, J.
    pub kinetic_energy: Real,
    /// Instantaneous dynamic angle of repose, degrees (None when no surface was found).
    pub angle_deg: Option<Real>,
}

/// The sample set's state: the flow-state series and the time-averaged field, whole and in the
/// sub-windows (blocks) that give the metrics' standard errors.
#[derive(Resource, Debug, Clone, Serialize, Deserialize)]
pub struct DrumSampler {
    /// Time-averaged cross-section field (filled during the sampling window only).
    pub field: FieldGrid,
    /// The same field over consecutive sub-windows of the sampling window, of equal duration;
    /// empty in states saved before blocks were kept.
    #[serde(default)]
    pub blocks: Vec<FieldGrid>,
    /// When the sampling window opened and how long each of its blocks lasts, s (None before it
    /// opens).
    #[serde(default)]
    pub block_timing: Option<(Real, Real)>,
    /// Axial slab that is averaged.
    pub slab: AxialSlab,
    /// Whether snapshots go into `field`.
    pub averaging: bool,
    /// Kinetic energy and surface angle per snapshot, from full speed on.
    pub series: Vec<FlowSample>,
    /// The free spheres at the shell, over the sampling window.
    #[serde(default)]
    pub wall_layer: WallLayer,
}

/// The free spheres touching the shell (smooth) or its glued layer (rough), summed over the
/// snapshots of the sampling window: how fast they move along the shell against the shell.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct WallLayer {
    /// A free sphere is in the layer when its outer edge reaches beyond this distance from the
    /// axis, m: the shell's inner surface (the glued layer's inner side for a rough shell), less
    /// 5 % of the mean diameter.
    pub reach: Real,
    /// Σ u_θ over the layer's spheres, m/s, with u_θ the velocity along the shell's motion.
    pub speed_sum: Real,
    /// Σ |ω|·ρ over the same spheres, m/s: the shell's speed at each sphere's distance ρ from
    /// the axis.
    pub shell_speed_sum: Real,
    /// Sphere-snapshots summed.
    pub samples: u64,
}

impl WallLayer {
    /// Adds one snapshot of the free spheres of `particles` in `slab`, the drum turning at
    /// `omega_z` (rad/s about +z).
    fn add(&mut self, particles: &Particles, slab: AxialSlab, omega_z: Real) {
        let sense = omega_z.signum();
        for (x, v) in particles.position.iter().zip(&particles.velocity) {
            let rho = x.x.hypot(x.y);
            let z = x.z;
            let inside = slab.periodic || (z >= slab.z_range.0 && z < slab.z_range.1);
            if v.w == 0.0 || !inside || rho + x.w < self.reach || rho <= 0.0 {
                continue;
            }
            // Counter-clockwise tangential velocity (x v_y − y v_x)/ρ, signed with the shell's sense.
            self.speed_sum += sense * (x.x * v.y - x.y * v.x) / rho;
            self.shell_speed_sum += omega_z.abs() * rho;
            self.samples += 1;
        }
    }

    /// Mean speed of the layer along the shell over the shell's own, dimensionless (1: carried
    /// without slip); `None` before any sample.
    pub fn speed_ratio(&self) -> Option<Real> {
        (self.samples > 0 && self.shell_speed_sum > 0.0)
            .then(|| self.speed_sum / self.shell_speed_sum)
    }
}

impl DrumSampler {
    /// An empty sampler for `drum`: grid cell `sampling.cell_size` (default one mean diameter),
    /// the kernel of `sampling.kernel`; axial slab leaving out `sampling.end_margin` next to each
    /// end plate (default one mean diameter), or the whole period with periodic ends.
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
            field: FieldGrid::with_kernel(drum.radius(), cell, sampling_kernel(config)),
            blocks: Vec::new(),
            block_timing: None,
            slab,
            averaging: false,
            series: Vec::new(),
            wall_layer: WallLayer {
                reach: drum.radius() - drum.shell.thickness() - 0.05 * d,
                ..WallLayer::default()
            },
        }
    }
}

/// The part of the drum's length whose particles are sampled.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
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

impl DrumSampler {
    /// Opens the sampling window at simulated time `start` (s), `duration` long (s), split into
    /// `blocks` sub-windows of equal duration.
    pub fn open_window(&mut self, start: Real, duration: Real, blocks: usize) {
        self.averaging = true;
        let blocks = blocks.max(1);
        self.blocks = (0..blocks).map(|_| self.field.empty_like()).collect();
        self.block_timing = Some((start, duration / blocks as Real));
    }

    /// Records one snapshot of `particles` at simulated time `time` (s), the drum turning at
    /// `omega_z` (rad/s about +z): the kinetic energy and the instantaneous surface angle, and in
    /// the sampling window the field, its current block and the wall layer. The run's sample
    /// system and `scree analyse` of saved snapshots both come through here.
    pub fn record(
        &mut self,
        particles: &Particles,
        time: Real,
        omega_z: Real,
        settings: &AnalysisSettings,
    ) {
        let mut snapshot = self.field.empty_like();
        let slab = self.slab;
        slab.add(&mut snapshot, particles);
        let angle_deg = settings
            .fit_surface(&snapshot)
            .ok()
            .map(|f| f.dynamic_angle_of_repose_deg);
        self.series.push(FlowSample {
            time,
            kinetic_energy: particles.kinetic_energy(),
            angle_deg,
        });
        if self.averaging {
            if let Some((start, length)) = self.block_timing {
                // A snapshot on a block boundary closes the block before it.
                let k = ((time - start) / length).ceil() as usize;
                let last = self.blocks.len().saturating_sub(1);
                if let Some(grid) = self.blocks.get_mut(k.saturating_sub(1).min(last)) {
                    grid.merge(&snapshot);
                }
            }
            self.field.merge(&snapshot);
            self.wall_layer.add(particles, slab, omega_z);
        }
    }
}

/// The kernel of `sampling.kernel` and `sampling.kernel_width` (default: a Gaussian of half the
/// mean particle diameter).
pub fn sampling_kernel(config: &SceneConfig) -> Kernel {
    let d = config.particles.mean_diameter();
    match config.sampling.kernel.unwrap_or_default() {
        scree_config::SamplingKernel::Bin => Kernel::Bin,
        scree_config::SamplingKernel::Gaussian => Kernel::Gaussian {
            width: config.sampling.kernel_width.unwrap_or(0.5 * d),
        },
    }
}

/// The analysis choices of `[sampling]`, defaults filled in.
#[derive(Resource, Debug, Clone, Copy, PartialEq)]
pub struct DrumAnalysisSettings(pub AnalysisSettings);

impl DrumAnalysisSettings {
    /// The settings of `config`'s `[sampling]` table.
    pub fn of(config: &SceneConfig) -> Self {
        let s = &config.sampling;
        let defaults = AnalysisSettings::defaults_for(config.particles.mean_diameter());
        Self(AnalysisSettings {
            chord_fraction: s.chord_fraction.unwrap_or(defaults.chord_fraction),
            surface_threshold: s.surface_threshold.unwrap_or(defaults.surface_threshold),
            profile_band: s.profile_band.unwrap_or(defaults.profile_band),
        })
    }
}

/// Sample system: records the flow state and, in the sampling window, accumulates the field.
pub fn sample_drum(
    particles: Res<Particles>,
    clock: Res<SimClock>,
    walls: Res<scree_walls::Walls>,
    settings: Res<DrumAnalysisSettings>,
    mut sampler: ResMut<DrumSampler>,
) {
    // The shell is the drum's first wall.
    let omega_z = walls.walls[0].motion.angular_velocity.z;
    sampler.record(&particles, clock.time, omega_z, &settings.0);
}

/// The stationarity check: the last revolution of the run against the revolution before it
/// (absent values: the run has no such revolution, or no surface angle in it).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SteadyState {
    /// True when both criteria hold.
    pub steady: bool,
    /// Mean kinetic energy over the last revolution, J.
    pub kinetic_energy_j: Option<Real>,
    /// Mean kinetic energy over the revolution before it, J.
    pub kinetic_energy_before_j: Option<Real>,
    /// Relative change of the two, dimensionless (criterion: < [`STEADY_KE_TOLERANCE`]).
    pub kinetic_energy_rel_change: Option<Real>,
    /// Mean instantaneous surface angle over the last revolution, degrees.
    pub angle_deg: Option<Real>,
    /// Mean instantaneous surface angle over the revolution before it, degrees.
    pub angle_before_deg: Option<Real>,
    /// Change between the two, degrees (criterion: < [`STEADY_ANGLE_TOLERANCE_DEG`]).
    pub angle_change_deg: Option<Real>,
}

/// Largest relative change of the mean kinetic energy between two consecutive revolutions of a
/// steady flow.
pub const STEADY_KE_TOLERANCE: Real = 0.02;
/// Largest change of the mean surface angle between two consecutive revolutions of a steady
/// flow, degrees.
pub const STEADY_ANGLE_TOLERANCE_DEG: Real = 0.5;

impl SteadyState {
    /// Compares the last revolution (of `period`, s) of `series` with the one before it. A
    /// revolution is as many samples as their mean spacing fits into a period, so that the
    /// split does not hang on the rounding of sample times.
    pub fn assess(series: &[FlowSample], period: Real) -> Self {
        let spacing = match (series.first(), series.last()) {
            (Some(a), Some(b)) if series.len() > 1 => {
                (b.time - a.time) / (series.len() - 1) as Real
            }
            _ => period,
        };
        let per_revolution = ((period / spacing).round() as usize).max(1);
        let n = series.len();
        // The revolution before: as much of it as was sampled (a sample short when the samples'
        // steps do not line up with the start of full speed).
        let last = &series[n.saturating_sub(per_revolution)..];
        let before =
            &series[n.saturating_sub(2 * per_revolution)..n.saturating_sub(per_revolution)];
        let mean = |values: Vec<Real>| Stat::of(values).map(|s| s.mean);
        let ke = |s: &[FlowSample]| mean(s.iter().map(|s| s.kinetic_energy).collect());
        let angle = |s: &[FlowSample]| mean(s.iter().filter_map(|s| s.angle_deg).collect());
        let (ke_last, ke_before) = (ke(last), ke(before));
        let (angle_last, angle_before) = (angle(last), angle(before));
        let ke_change = ke_last.zip(ke_before).map(|(a, b)| ((a - b) / b).abs());
        let angle_change = angle_last.zip(angle_before).map(|(a, b)| (a - b).abs());
        Self {
            steady: ke_change.is_some_and(|c| c < STEADY_KE_TOLERANCE)
                && angle_change.is_some_and(|c| c < STEADY_ANGLE_TOLERANCE_DEG),
            kinetic_energy_j: ke_last,
            kinetic_energy_before_j: ke_before,
            kinetic_energy_rel_change: ke_change,
            angle_deg: angle_last,
            angle_before_deg: angle_before,
            angle_change_deg: angle_change,
        }
    }
}

/// Standard errors of the summary's flow metrics by block averaging (the angle, thickness,
/// surface velocity, flux balance and passive-bed error; the others describe the setup or the
/// whole window): the window's sub-windows analysed one by one, the sample standard deviation
/// of their metrics over √(blocks). Consecutive blocks of one run are correlated, so these
/// understate the seed-to-seed spread.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct BlockErrors {
    /// Sub-windows of the sampling window.
    pub blocks: usize,
    /// Sub-windows whose field could be analysed (the errors need at least two).
    pub analysed: usize,
    /// Standard error of the dynamic angle of repose, degrees.
    pub angle_deg: Option<Real>,
    /// Standard error of the flowing-layer thickness, mean diameters.
    pub thickness_d: Option<Real>,
    /// Standard error of the surface velocity, in ωR.
    pub surface_velocity_wr: Option<Real>,
    /// Standard error of the flux balance's relative difference, dimensionless.
    #[serde(default)]
    pub flux_balance_rel: Option<Real>,
    /// Standard error of the passive bed's mean deviation from rigid rotation, dimensionless.
    #[serde(default)]
    pub passive_solid_body_error: Option<Real>,
}

impl BlockErrors {
    /// Analyses each of `blocks` with `settings` (drum `omega_z` rad/s, `radius` m, mean
    /// diameter `d` m).
    pub fn of(
        blocks: &[FieldGrid],
        omega_z: Real,
        radius: Real,
        d: Real,
        settings: &AnalysisSettings,
    ) -> Self {
        let metrics: Vec<_> = blocks
            .iter()
            .filter(|b| b.snapshots() > 0)
            .filter_map(|b| scree_analysis::analyse(b, omega_z, radius, d, settings).ok())
            .collect();
        let n = metrics.len();
        // Every analysed block's value, or none: the sample standard deviation over √n.
        let error = |f: &dyn Fn(&scree_analysis::DrumMetrics) -> Option<Real>| {
            let values: Option<Vec<Real>> = metrics.iter().map(f).collect();
            Some(Stat::of(values?)?.sd? / (n as Real).sqrt())
        };
        let wall_speed = omega_z.abs() * radius;
        Self {
            blocks: blocks.len(),
            analysed: n,
            angle_deg: error(&|m| Some(m.dynamic_angle_of_repose_deg)),
            thickness_d: error(&|m| Some(m.flowing_layer_thickness_diameters)),
            surface_velocity_wr: error(&|m| Some(m.max_surface_velocity_m_s / wall_speed)),
            flux_balance_rel: error(&|m| Some(m.flux_balance_rel)),
            passive_solid_body_error: error(&|m| m.passive_solid_body_error),
        }
    }
}

/// What a drum's sampled flow gives, from a run's in-situ sampling or from saved snapshots
/// (`scree analyse`): the metrics, their errors and the state of the flow.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct FlowSummary {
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
    /// Number of free particles (the bed).
    pub particles: usize,
    /// How well the shell carries the bed.
    pub shell: ShellGrip,
    /// Stationarity: the last revolution against the one before.
    pub steady_state: SteadyState,
    /// Standard errors of the angle, thickness and surface velocity from the sampling window's
    /// sub-windows (absent in summaries written before they were kept).
    #[serde(default)]
    pub standard_errors: BlockErrors,
    /// The passive bed's streamwise velocity over rigid rotation, u/(ωr), against depth along
    /// the centre line.
    #[serde(default)]
    pub centre_line_passive: Vec<scree_analysis::PassivePoint>,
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
    /// The sampling window (start, end), s of simulated time: averaged are the snapshots after
    /// its start up to its end (absent in summaries written before it was kept).
    #[serde(default)]
    pub window_s: Option<(Real, Real)>,
}

impl FlowSummary {
    /// Analyses what `sampler` holds for `drum` (of `config`, analysis choices `settings`),
    /// turning at `omega_z` (rad/s about +z), with `particles` free spheres.
    pub fn of(
        drum: &DrumScene,
        config: &SceneConfig,
        sampler: &DrumSampler,
        settings: &AnalysisSettings,
        omega_z: Real,
        particles: usize,
    ) -> Result<(Self, DrumAnalysis), RunError> {
        let d = config.particles.mean_diameter();
        let analysis = analyse_full(&sampler.field, omega_z, drum.radius(), d, settings)
            .map_err(|e| RunError::Output(format!("analysis of the sampled field failed: {e}")))?;
        let steady_state = SteadyState::assess(&sampler.series, drum.period());
        let standard_errors = BlockErrors::of(&sampler.blocks, omega_z, drum.radius(), d, settings);
        let omega = drum.omega();
        let wall_layer_speed_ratio = sampler.wall_layer.speed_ratio();
        let bed_slips = wall_layer_speed_ratio.is_some_and(|r| 1.0 - r > SLIP_THRESHOLD);
        if bed_slips {
            tracing::warn!(
                "bed slips along the shell: the spheres at the shell move at {:.2} of its speed; the surface angle is not a rolling-regime angle (a rough shell, `[scene.shell] kind = \"rough\"`, or more wall friction carries the bed)",
                wall_layer_speed_ratio.unwrap_or(Real::NAN)
            );
        }
        let m = &analysis.metrics;
        let flow = Self {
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
            shell: ShellGrip {
                kind: drum.shell.kind,
                wall_layer_speed_ratio,
                passive_speed_ratio: m.passive_speed_ratio,
                passive_profile: analysis.passive_profile.clone(),
                slip_threshold: SLIP_THRESHOLD,
                bed_slips,
            },
            steady_state,
            standard_errors,
            centre_line_passive: analysis.centre_line_passive.clone(),
            flux_downslope_m2_s: m.flux_downslope,
            flux_upslope_m2_s: m.flux_upslope,
            flux_balance_rel: m.flux_balance_rel,
            passive_solid_body_error: m.passive_solid_body_error,
            snapshots: m.snapshots,
            window_s: sampler
                .block_timing
                .map(|(start, length)| (start, start + length * sampler.blocks.len() as Real)),
        };
        Ok((flow, analysis))
    }
}

/// `summary.json` of a drum run (it reads back: `serde_json::from_str::<DrumSummary>`): the
/// flow's summary and what the run cost.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct DrumSummary {
    /// The metrics of the sampled flow.
    #[serde(flatten)]
    pub flow: FlowSummary,
    /// Number of kinematic spheres glued on the shell (0 for a smooth shell).
    pub glued_particles: usize,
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
    /// (free + glued particles) × steps / wall time, 1/s: the cost of every sphere simulated.
    pub particle_steps_per_s: Real,
    /// Backend that ran the steps (`backend`, and `adapter` on the GPU).
    #[serde(flatten)]
    pub backend: BackendReport,
    /// Worker threads of the CPU.
    pub threads: usize,
    /// Bulk solid fraction of the settled bed before rotation (median over filled cells).
    pub settled_solid_fraction: Real,
    /// Bulk volume of the settled bed as a fraction of the drum volume.
    pub settled_fill_level: Real,
    /// What the health checks saw: the peak overlap against the Hertz overlap at the impact
    /// speed, and the peak kinetic energy (absent in summaries written before they were kept).
    #[serde(default)]
    pub health: Option<HealthReport>,
    /// Version of scree that ran.
    pub scree_version: String,
    /// The resolved config.
    pub config: serde_json::Value,
}

/// Largest slip of the free spheres at the shell, 1 − u_θ/(ω ρ), of a bed the shell carries:
/// beyond it the run reports that the bed slips along the shell, and its surface angle is not a
/// rolling-regime angle.
pub const SLIP_THRESHOLD: Real = 0.25;

/// How well the shell carries the bed: the slip at the shell and the passive bed's rotation
/// against the drum's, over the sampling window.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ShellGrip {
    /// `"smooth"` or `"rough"`.
    pub kind: ShellKind,
    /// Mean u_θ/(ω ρ) of the free spheres touching the shell (or its glued layer),
    /// dimensionless: 1 when the shell carries them without slip.
    pub wall_layer_speed_ratio: Option<Real>,
    /// Count-weighted mean u_θ/(ω r) over the passive bed's cells, the layers at the shell
    /// included, dimensionless.
    pub passive_speed_ratio: Option<Real>,
    /// The passive bed's u_θ/(ω r) against depth below the shell, one diameter per bin.
    pub passive_profile: Vec<LagBin>,
    /// The slip beyond which the bed is said to slip ([`SLIP_THRESHOLD`]).
    pub slip_threshold: Real,
    /// True when 1 − `wall_layer_speed_ratio` exceeds `slip_threshold`: the bed slips along the
    /// shell instead of turning with it.
    pub bed_slips: bool,
}

/// The phases of a drum run, in order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DrumPhase {
    /// Settling under gravity at rest (`run.settle_time`).
    #[default]
    Settle,
    /// The speed ramps up linearly (`run.spin_up_revolutions`).
    SpinUp,
    /// Full speed, before the sampling window (`run.revolutions`).
    Approach,
    /// The sampling window (`run.sample_revolutions`).
    Sampling,
    /// Every phase is done; the analysis remains.
    Done,
}

impl DrumPhase {
    /// The phase's name in messages and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            DrumPhase::Settle => "settle",
            DrumPhase::SpinUp => "spin-up",
            DrumPhase::Approach => "approach",
            DrumPhase::Sampling => "sampling",
            DrumPhase::Done => "done",
        }
    }

    /// The phase after this one.
    fn next(self) -> Self {
        match self {
            DrumPhase::Settle => DrumPhase::SpinUp,
            DrumPhase::SpinUp => DrumPhase::Approach,
            DrumPhase::Approach => DrumPhase::Sampling,
            DrumPhase::Sampling | DrumPhase::Done => DrumPhase::Done,
        }
    }
}

/// The settled bed, measured at the end of the settle phase.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SettledBed {
    /// Bulk solid fraction (median over filled cells of one snapshot).
    pub solid_fraction: Real,
    /// Bulk volume of the bed as a fraction of the drum volume.
    pub fill_level: Real,
}

/// How far a drum run has come: part of its state, so that a checkpoint resumes it exactly.
#[derive(Resource, Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct DrumProgress {
    /// The current phase.
    pub phase: DrumPhase,
    /// Steps done in the current phase.
    pub phase_steps: u64,
    /// The settled bed (from the end of the settle phase on).
    pub settled: Option<SettledBed>,
    /// Wall-clock time spent stepping, over every session of the run, s.
    pub wall_time: Real,
}

/// A drum simulation with its phases' bookkeeping.
pub struct DrumRun<'a> {
    /// The simulation.
    pub sim: Simulation,
    drum: &'a DrumScene,
    config: &'a SceneConfig,
    bar: ProgressBar,
    /// Steps between particle snapshots (0: none on a fixed interval) and their directory, when
    /// `output.snapshot_interval` > 0 or `output.snapshots_at_samples`.
    snapshots: Option<(u64, PathBuf)>,
    control: RunControl,
    /// The bounds of the health checks.
    limits: HealthLimits,
    /// The state at the latest passed health check: written as `last-good.checkpoint` when the
    /// run diverges.
    last_good: Option<Checkpoint>,
}

impl<'a> DrumRun<'a> {
    /// The run of `drum`, the scene of `config`: filled now (the scene installs its sample
    /// system), or restored from `checkpoint`, a state of an earlier run of the same config (see
    /// [`scree_engine::checkpoint_config`]).
    pub fn new(
        drum: &'a DrumScene,
        config: &'a SceneConfig,
        checkpoint: Option<&Checkpoint>,
        progress: bool,
    ) -> Result<Self, RunError> {
        let sim = match checkpoint {
            Some(c) => Simulation::from_checkpoint(config, c)?,
            None => Simulation::new(config)?,
        };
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
        let limits = HealthLimits::new(config, sim.particles(), drum.speed_limit());
        Ok(Self {
            sim,
            drum,
            config,
            bar,
            snapshots: None,
            control: RunControl::none(),
            limits,
            last_good: None,
        })
    }

    /// Writes checkpoints and stops on signals as `control` says.
    pub fn set_control(&mut self, control: RunControl) {
        self.control = control;
    }

    /// The run's progress.
    pub fn progress(&self) -> &DrumProgress {
        self.sim.world.resource::<DrumProgress>()
    }

    fn progress_mut(&mut self) -> Mut<'_, DrumProgress> {
        self.sim.world.resource_mut::<DrumProgress>()
    }

    /// Writes a ParaView snapshot (`particles_<step>.vtp`) to `dir` every
    /// `output.snapshot_interval` seconds of simulated time (none when it is 0), and at every
    /// sample of the flow state with `output.snapshots_at_samples`.
    pub fn write_snapshots_to(&mut self, dir: &Path) {
        let output = self.config.output;
        if output.snapshot_interval > 0.0 || output.snapshots_at_samples {
            let every = if output.snapshot_interval > 0.0 {
                self.steps_for(output.snapshot_interval).max(1)
            } else {
                0
            };
            self.snapshots = Some((every, dir.to_path_buf()));
        }
    }

    fn write_snapshot_if_due(&mut self) -> Result<(), RunError> {
        let Some((every, dir)) = &self.snapshots else {
            return Ok(());
        };
        let step = self.sim.clock().step;
        let sampled = self.config.output.snapshots_at_samples && {
            let samples = self.sim.world.resource::<scree_engine::SampleInterval>().0;
            samples > 0 && step.is_multiple_of(samples)
        };
        if !(sampled || (*every > 0 && step.is_multiple_of(*every))) {
            return Ok(());
        }
        let dir = dir.clone();
        // On the GPU backend the particles come back for the snapshot.
        self.sim.sync()?;
        std::fs::create_dir_all(&dir).map_err(io_error(&dir))?;
        let path = dir.join(format!("particles_{step:010}.vtp"));
        scree_analysis::write_particles_vtp(&path, self.sim.particles()).map_err(io_error(&path))
    }

    /// Steps of `seconds` of simulated time at the current dt.
    pub fn steps_for(&self, seconds: Real) -> u64 {
        (seconds / self.sim.clock().dt).round() as u64
    }

    /// Steps between two samples of the flow state.
    fn steps_per_snapshot(&self) -> u64 {
        let per_revolution = self.config.run.snapshots_per_revolution as Real;
        self.steps_for(self.drum.period() / per_revolution).max(1)
    }

    /// Steps of `phase`.
    pub fn phase_steps(&self, phase: DrumPhase) -> u64 {
        let run = self.config.run;
        let period = self.drum.period();
        match phase {
            DrumPhase::Settle => self.steps_for(run.settle_time),
            DrumPhase::SpinUp => self.steps_for(run.spin_up_revolutions * period),
            DrumPhase::Approach => self.steps_for(run.revolutions * period),
            DrumPhase::Sampling => self.steps_for(run.sample_revolutions * period),
            DrumPhase::Done => 0,
        }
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

    /// The progress in words, for checkpoints and messages.
    fn describe_progress(&self) -> String {
        let p = self.progress();
        match p.phase {
            DrumPhase::Done => "every phase done".into(),
            phase => format!(
                "{}, step {} of {}",
                phase.name(),
                p.phase_steps,
                self.phase_steps(phase)
            ),
        }
    }

    /// Writes a checkpoint now (when the run writes them).
    pub fn write_checkpoint(&mut self) -> Result<(), RunError> {
        if self.control.path().is_none() {
            return Ok(());
        }
        let checkpoint = self.sim.checkpoint(self.config, self.describe_progress())?;
        self.control.write(&checkpoint)
    }

    /// Runs the current phase to its end, stepping from where it stands, with health checks
    /// 200 times per phase, periodic checkpoints and stops on signals.
    fn advance_phase(&mut self) -> Result<(), RunError> {
        let phase = self.progress().phase;
        let steps = self.phase_steps(phase);
        let chunk = (steps / 200).max(1);
        let omega_z = self.drum.omega_z();
        // On the CPU, the pool's other threads poll for work between the steps' loops.
        let awake = self.sim.keep_awake();
        while self.progress().phase_steps < steps {
            let done = self.progress().phase_steps;
            // Chunks end at the same steps whether or not the run was resumed mid-chunk, so the
            // health checks see the same states.
            let n = (chunk - done % chunk).min(steps - done);
            let start = Instant::now();
            for k in done..done + n {
                if phase == DrumPhase::SpinUp {
                    self.set_rotation(omega_z * (k + 1) as Real / steps as Real);
                }
                awake.rearm();
                self.sim.step();
                self.progress_mut().phase_steps = k + 1;
                self.write_snapshot_if_due()?;
                if let Some((signal, name)) = self.control.stop_requested() {
                    self.progress_mut().wall_time += start.elapsed().as_secs_f64();
                    return Err(self.interrupted(signal, name));
                }
                if self.control.periodic_due() {
                    self.write_checkpoint()?;
                }
            }
            let seconds = start.elapsed().as_secs_f64();
            self.progress_mut().wall_time += seconds;
            self.bar.inc(n);
            self.bar.set_message(format!(
                "{}  t = {:.3} s  {:.0} steps/s",
                phase.name(),
                self.sim.clock().time,
                n as Real / seconds.max(1e-9)
            ));
            self.sim.check_health(&self.limits)?;
            self.check_contained()?;
            self.last_good = Some(self.sim.checkpoint(self.config, self.describe_progress())?);
        }
        Ok(())
    }

    /// Saves the state after a stop request and says how to resume.
    fn interrupted(&mut self, signal: usize, name: &'static str) -> RunError {
        match self.sim.checkpoint(self.config, self.describe_progress()) {
            Ok(checkpoint) => self.control.stop(&checkpoint, signal, name),
            Err(e) => e,
        }
    }

    /// What closes `phase` before the next one starts.
    fn finish_phase(&mut self, phase: DrumPhase) {
        match phase {
            DrumPhase::Settle => {
                let settled = self.settled_bed();
                self.progress_mut().settled = Some(settled);
            }
            DrumPhase::SpinUp => {
                self.set_rotation(self.drum.omega_z());
                self.sim.set_sample_interval(self.steps_per_snapshot());
            }
            DrumPhase::Approach => {
                let t = self.sim.clock().time;
                let duration = self.config.run.sample_revolutions * self.drum.period();
                let blocks = self.config.sampling.block_count();
                self.sim
                    .world
                    .resource_mut::<DrumSampler>()
                    .open_window(t, duration, blocks);
            }
            DrumPhase::Sampling | DrumPhase::Done => {}
        }
        let mut progress = self.progress_mut();
        progress.phase = phase.next();
        progress.phase_steps = 0;
    }

    /// Runs the phases from where the run stands until `last` is done (or all of them), with a
    /// checkpoint at the end of each.
    pub fn run_phases(&mut self, last: DrumPhase) -> Result<(), RunError> {
        let total: u64 = [
            DrumPhase::Settle,
            DrumPhase::SpinUp,
            DrumPhase::Approach,
            DrumPhase::Sampling,
        ]
        .into_iter()
        .filter(|&p| p <= last)
        .map(|p| self.phase_steps(p))
        .sum();
        let current = self.progress().phase;
        let done: u64 = [DrumPhase::Settle, DrumPhase::SpinUp, DrumPhase::Approach]
            .into_iter()
            .filter(|&p| p < current)
            .map(|p| self.phase_steps(p))
            .sum::<u64>()
            + self.progress().phase_steps;
        self.bar.set_length(total);
        self.bar.set_position(done.min(total));
        while self.progress().phase <= last && self.progress().phase != DrumPhase::Done {
            let phase = self.progress().phase;
            self.advance_phase()?;
            self.finish_phase(phase);
            self.write_checkpoint()?;
        }
        self.bar.finish_and_clear();
        Ok(())
    }

    /// Fails when a particle has left the drum (more than one diameter beyond a wall).
    fn check_contained(&self) -> Result<(), RunError> {
        let p = self.sim.particles();
        let out = self
            .drum
            .sphere_outside(p, self.config.particles.max_diameter());
        if let Some(slot) = out {
            let clock = self.sim.clock();
            return Err(RunError::Diverged {
                step: clock.step,
                time: clock.time,
                diagnosis: format!(
                    "particle {} left the drum at {} m; lower `time.dt` (now {} s) or stiffen the contact",
                    p.id[slot],
                    format_vector(p.position[slot].truncate()),
                    format_number(clock.dt)
                ),
            });
        }
        Ok(())
    }

    /// Bulk solid fraction of the bed (median over filled cells of one snapshot) and the fill
    /// level it occupies.
    fn settled_bed(&self) -> SettledBed {
        let sampler = self.sim.world.resource::<DrumSampler>();
        let mut grid = sampler.field.empty_like();
        let p = self.sim.particles();
        sampler.slab.add(&mut grid, p);
        let phi = grid.median_filled_solid_fraction().unwrap_or(Real::NAN);
        let solid: Real = p
            .position
            .iter()
            .zip(&p.velocity)
            .filter(|(_, v)| v.w != 0.0)
            .map(|(x, _)| 4.0 / 3.0 * scree_core::PI * x.w.powi(3))
            .sum();
        SettledBed {
            solid_fraction: phi,
            fill_level: solid / phi / self.drum.volume(),
        }
    }

    /// The summary of a finished run and its analysis.
    fn summary(&self) -> Result<(DrumSummary, DrumAnalysis), RunError> {
        let drum = self.drum;
        let progress = self.progress();
        let missing = |what: &str| RunError::Output(format!("the run has no {what} yet"));
        let settled = progress.settled.ok_or_else(|| missing("settled bed"))?;
        if !self.sim.world.resource::<DrumSampler>().averaging {
            return Err(missing("sampling window"));
        }
        let clock = self.sim.clock();
        let simulated = self.sim.particles().len();
        let particles = self.sim.particles().free_count();
        let (flow, analysis) = FlowSummary::of(
            drum,
            self.config,
            self.sim.world.resource::<DrumSampler>(),
            &self.sim.world.resource::<DrumAnalysisSettings>().0,
            drum.omega_z(),
            particles,
        )?;
        let rayleigh = rayleigh_time(self.config, self.sim.particles().min_radius());
        let summary = DrumSummary {
            flow,
            glued_particles: simulated - particles,
            dt_s: clock.dt,
            rayleigh_time_s: rayleigh,
            dt_over_rayleigh: rayleigh.map(|t| clock.dt / t),
            steps: clock.step,
            simulated_time_s: clock.time,
            wall_time_s: progress.wall_time,
            particle_steps_per_s: simulated as Real * clock.step as Real / progress.wall_time,
            backend: self.sim.backend().clone(),
            threads: rayon::current_num_threads(),
            settled_solid_fraction: settled.solid_fraction,
            settled_fill_level: settled.fill_level,
            health: Some(self.sim.health_report(&self.limits)),
            scree_version: env!("CARGO_PKG_VERSION").into(),
            config: serde_json::to_value(self.config).unwrap_or(serde_json::Value::Null),
        };
        Ok((summary, analysis))
    }
}

/// A drum settled and turning at full speed: filled, settled and spun up now (for benchmarks
/// of a scene without a saved state; `scree bench --from` times from a checkpoint instead).
pub fn rotating_state(drum: &DrumScene, config: &SceneConfig) -> Result<Simulation, RunError> {
    let mut run = DrumRun::new(drum, config, None, false)?;
    run.run_phases(DrumPhase::SpinUp)?;
    Ok(run.sim)
}

/// The phases `--stop-after` may name.
const STOP_PHASES: [DrumPhase; 3] = [DrumPhase::Settle, DrumPhase::SpinUp, DrumPhase::Approach];

#[typetag::serde(name = "drum")]
impl SceneRunner for DrumScene {
    /// Runs the drum through all its phases (or up to `options.stop_after`), writes
    /// `field.csv`, `profile.csv`, `field.png` and `profile.png` to `options.out_dir` and returns
    /// its [`DrumSummary`], with checkpoints in `<out_dir>/checkpoint`. From a checkpoint, the run
    /// goes on as it would have without the stop: the same state after every step, the same
    /// outputs.
    fn run(
        &self,
        config: &SceneConfig,
        checkpoint: Option<&Checkpoint>,
        options: &RunOptions,
    ) -> Result<RunOutcome, RunError> {
        let last = match &options.stop_after {
            None => DrumPhase::Sampling,
            Some(name) => STOP_PHASES
                .into_iter()
                .find(|p| p.name() == name)
                .ok_or_else(|| {
                    RunError::Output(format!(
                        "`{name}` is not a phase to stop after: settle, spin-up or approach"
                    ))
                })?,
        };
        let run = DrumRun::new(self, config, checkpoint, options.progress)?;
        drive(run, options, last)
    }

    fn stop_phases(&self) -> &'static [&'static str] {
        &["settle", "spin-up", "approach"]
    }

    /// The drum settled and turning at full speed (filled, settled and spun up first).
    fn bench_state(&self, config: &SceneConfig) -> Result<Simulation, RunError> {
        tracing::info!(
            "settling and spinning up the drum first (not timed); to time from a saved state, make one with `scree run FILE --out DIR --stop-after spin-up` and run `scree bench --from DIR/checkpoint`"
        );
        rotating_state(self, config)
    }

    fn check_quantities(&self, _config: &SceneConfig) -> Vec<SceneQuantity> {
        vec![
            SceneQuantity {
                key: "rotation_rad_s",
                label: "rotation",
                value: self.omega(),
                unit: "rad/s",
            },
            SceneQuantity {
                key: "rotation_rpm",
                label: "rotation",
                value: self.omega() * 60.0 / (2.0 * scree_core::PI),
                unit: "rpm",
            },
            SceneQuantity {
                key: "froude_number",
                label: "Froude number",
                value: self.froude_number(),
                unit: "",
            },
        ]
    }
}

/// The result of a finished run in a few lines.
fn headline(summary: &DrumSummary) -> String {
    let shell = &summary.flow.shell;
    let ratio = |r: Option<Real>| r.map_or("-".into(), |r| format!("{r:.3}"));
    let grip = format!(
        "{} shell: spheres at the shell at {} of its speed, passive bed at {}",
        match shell.kind {
            ShellKind::Smooth => "smooth",
            ShellKind::Rough => "rough",
        },
        ratio(shell.wall_layer_speed_ratio),
        ratio(shell.passive_speed_ratio)
    );
    if shell.bed_slips {
        return format!(
            "bed slips along the shell ({grip}; slip above {}): no rolling-regime angle; {} particles, {} steps in {:.1} s\n",
            shell.slip_threshold, summary.flow.particles, summary.steps, summary.wall_time_s
        );
    }
    format!(
        "{grip}\nangle of repose {:.2} deg, flowing layer {:.2} d, surface velocity {:.3} wR, steady: {}; {} particles, {} steps in {:.1} s ({:.3e} particle-steps/s)\n",
        summary.flow.dynamic_angle_of_repose_deg,
        summary.flow.flowing_layer_thickness_over_d,
        summary.flow.surface_velocity_over_wall_speed,
        summary.flow.steady_state.steady,
        summary.flow.particles,
        summary.steps,
        summary.wall_time_s,
        summary.particle_steps_per_s
    )
}

/// Runs the phases of a built run (filled or restored, not yet stepped) up to `last` into
/// `options.out_dir`, once that folder is known to be writable.
fn drive(mut run: DrumRun, options: &RunOptions, last: DrumPhase) -> Result<RunOutcome, RunError> {
    check_output_dir(&options.out_dir)?;
    let config = run.config;
    run.write_snapshots_to(&options.out_dir.join("snapshots"));
    run.set_control(RunControl::new(
        Some(options.out_dir.join(CHECKPOINT_FILE)),
        config.output.checkpoint_wall_interval,
        options.stop.clone(),
    ));
    if run.progress().phase > last {
        return Err(RunError::Output(format!(
            "the run is already past the {} phase (it stands at {}); `--stop-after` names a later phase or none",
            last.name(),
            run.describe_progress()
        )));
    }
    let finished = run.run_phases(last).and_then(|()| {
        if last < DrumPhase::Sampling {
            Ok(None)
        } else {
            run.summary().map(Some)
        }
    });
    match finished {
        Ok(None) => Ok(RunOutcome::Stopped {
            phase: last.name().into(),
        }),
        Ok(Some((summary, analysis))) => {
            let sampler = run.sim.world.resource::<DrumSampler>();
            write_outputs(
                &options.out_dir,
                &analysis,
                &sampler.field,
                run.drum,
                run.drum.omega_z(),
            )?;
            Ok(RunOutcome::Finished {
                summary: serde_json::to_value(&summary)
                    .map_err(|e| RunError::Output(e.to_string()))?,
                headline: headline(&summary),
            })
        }
        Err(e @ RunError::Interrupted { .. }) => {
            run.bar.abandon();
            Err(e)
        }
        Err(e) => {
            run.bar.abandon();
            write_failure(&options.out_dir, &e, &run)?;
            Err(e)
        }
    }
}

/// What a failed run leaves behind: `failure.json` with the diagnosis and the flow-state series
/// recorded so far, `failure.vtp`, the particle state that failed, and the state at the last
/// passed health check as `last-good.checkpoint` and `last-good.vtp`, for inspection in ParaView.
fn write_failure(dir: &Path, error: &RunError, run: &DrumRun) -> Result<(), RunError> {
    let series = &run.sim.world.resource::<DrumSampler>().series;
    let record = serde_json::json!({ "flow_state": series });
    scree_engine::write_failure(dir, error, &run.sim, run.last_good.as_ref(), record)?;
    let path = dir.join(FAILURE_FILES[1]);
    scree_analysis::write_particles_vtp(&path, run.sim.particles()).map_err(io_error(&path))?;
    if let Some(good) = &run.last_good {
        let sim = Simulation::from_checkpoint(run.config, good)?;
        let path = dir.join(FAILURE_FILES[3]);
        scree_analysis::write_particles_vtp(&path, sim.particles()).map_err(io_error(&path))?;
    }
    Ok(())
}

/// The drum's outputs besides its summary: `field.csv`, `profile.csv`, `field.png`,
/// `profile.png`, of `drum` turning at `omega_z` (rad/s about +z).
pub(crate) fn write_outputs(
    dir: &Path,
    analysis: &DrumAnalysis,
    field: &FieldGrid,
    drum: &DrumScene,
    omega_z: Real,
) -> Result<(), RunError> {
    std::fs::create_dir_all(dir).map_err(io_error(dir))?;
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
