//! `scree analyse`: the drum's metrics, fields and plots from saved particle snapshots, scree's
//! own `.vtp` series or LAMMPS/LIGGGHTS text dumps, through the same sampler
//! ([`DrumSampler::record`]) and summary ([`FlowSummary::of`]) as a run's in-situ sampling.

use std::path::{Path, PathBuf};

use scree_analysis::{DumpReader, FrameAxes, FrameSource, read_particles_vtp};
use scree_config::SceneConfig;
use scree_core::{Particles, Real, format_number};
use scree_engine::{RunError, io_error};
use serde::{Deserialize, Serialize};

use crate::DrumScene;
use crate::run::{DrumAnalysisSettings, DrumSampler, FlowSummary, write_outputs};

/// The file format of the snapshots.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SnapshotFormat {
    /// scree's `particles_<step>.vtp` files, one frame each.
    Vtp,
    /// LAMMPS/LIGGGHTS `dump custom` text files, any number of frames each.
    Lammps,
}

/// The sense in which the drum turns, seen from +axis, as detected from the bed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RotationSense {
    /// The bed rises on the −x side (the drum's x = up × axis): ω about +axis is negative.
    Clockwise,
    /// The bed rises on the +x side: ω about +axis is positive.
    CounterClockwise,
}

/// What to analyse and how.
#[derive(Debug, Clone)]
pub struct AnalyseRequest {
    /// The snapshot files, frames in increasing time over the files in this order.
    pub files: Vec<PathBuf>,
    /// Their format.
    pub format: SnapshotFormat,
    /// The snapshots' frame: the drum's axis and the up direction in it.
    pub axes: FrameAxes,
    /// Seconds per step of the files' step numbers; the scene's time step when absent (needed
    /// for dumps, whose time step the scene need not know).
    pub dt: Option<Real>,
    /// The frames averaged: those after the first time up to the second, s; all frames when
    /// absent.
    pub window: Option<(Real, Real)>,
    /// Where the summary, fields and plots go.
    pub out_dir: PathBuf,
}

/// `summary.json` of `scree analyse`: the flow's summary and where it came from.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SnapshotSummary {
    /// The metrics of the sampled flow (the same keys as a run's `summary.json`).
    #[serde(flatten)]
    pub flow: FlowSummary,
    /// The rotation sense detected from the bed's surface in the first averaged frame.
    pub rotation_sense: RotationSense,
    /// Format of the snapshots.
    pub format: SnapshotFormat,
    /// Frames read (up to the window's end).
    pub frames: usize,
    /// Version of scree that analysed them.
    pub scree_version: String,
    /// The resolved scene config that gave the geometry, speed and particles.
    pub config: serde_json::Value,
}

/// One frame to read: where it is and its time, s.
struct PlannedFrame {
    source: FrameSource,
    time: Real,
}

fn input_error(message: String) -> RunError {
    RunError::Output(message)
}

/// The frames of `request`'s files with their times, checked to increase.
fn plan(request: &AnalyseRequest, config: &SceneConfig) -> Result<Vec<PlannedFrame>, RunError> {
    let dt = match (request.dt, request.format) {
        (Some(dt), _) if dt.is_finite() && dt > 0.0 => dt,
        (Some(dt), _) => {
            return Err(input_error(format!(
                "`--dt` = {dt} is out of range: allowed 0 < value (s per step of the snapshots)"
            )));
        }
        (None, SnapshotFormat::Vtp) => scree_engine::resolve_dt(config)?,
        (None, SnapshotFormat::Lammps) => {
            return Err(input_error(
                "`--dt` is required for LAMMPS dumps: the seconds per step of their TIMESTEP (the input's `timestep`)".into(),
            ));
        }
    };
    let mut frames = Vec::new();
    for path in &request.files {
        let steps = match request.format {
            SnapshotFormat::Vtp => vec![scree_analysis::vtp_step(path).map_err(io_error(path))?],
            SnapshotFormat::Lammps => scree_analysis::dump_steps(path).map_err(io_error(path))?,
        };
        for step in steps {
            frames.push(PlannedFrame {
                source: FrameSource {
                    path: path.clone(),
                    step,
                },
                time: step as Real * dt,
            });
        }
    }
    for pair in frames.windows(2) {
        if pair[1].time <= pair[0].time {
            return Err(input_error(format!(
                "snapshots out of time order: step {} of {} after step {} of {}; list the files in time order",
                pair[1].source.step,
                pair[1].source.path.display(),
                pair[0].source.step,
                pair[0].source.path.display()
            )));
        }
    }
    if frames.is_empty() {
        return Err(input_error("no snapshot given".into()));
    }
    Ok(frames)
}

/// Reads the frames of a plan in order: a `.vtp` file each, or the next frame of the dump being
/// read (each dump is read once, front to back).
struct FrameReader<'a> {
    request: &'a AnalyseRequest,
    config: &'a SceneConfig,
    dump: Option<DumpReader>,
}

impl FrameReader<'_> {
    /// The spheres of `frame`, the next frame of the plan.
    fn read(&mut self, frame: &PlannedFrame) -> Result<Particles, RunError> {
        let path = &frame.source.path;
        let (axes, density) = (self.request.axes, self.config.particles.density);
        match self.request.format {
            SnapshotFormat::Vtp => read_particles_vtp(path, axes, density).map_err(io_error(path)),
            SnapshotFormat::Lammps => {
                if self.dump.as_ref().is_none_or(|d| d.path() != path) {
                    self.dump = Some(DumpReader::open(path).map_err(io_error(path))?);
                }
                let dump = self.dump.as_mut().expect("opened above");
                let radius = 0.5 * self.config.particles.mean_diameter();
                match dump
                    .next_frame(axes, radius, density)
                    .map_err(io_error(path))?
                {
                    Some((step, particles)) if step == frame.source.step => Ok(particles),
                    _ => Err(input_error(format!(
                        "{}: the frame of step {} changed since the file was first read",
                        path.display(),
                        frame.source.step
                    ))),
                }
            }
        }
    }
}

/// Analyses the snapshots of `request` as frames of `drum` (the scene of `config`), writes
/// `summary.json`, `field.csv`, `profile.csv` and the plots to `request.out_dir` and returns
/// the summary.
pub fn analyse_snapshots(
    drum: &DrumScene,
    config: &SceneConfig,
    request: &AnalyseRequest,
) -> Result<SnapshotSummary, RunError> {
    let frames = plan(request, config)?;
    let (first, last) = (frames[0].time, frames[frames.len() - 1].time);
    let (start, end) = match request.window {
        Some((a, b)) if a.is_finite() && b.is_finite() && b > a => (a, b),
        Some((a, b)) => {
            return Err(input_error(format!(
                "`--window` {a}:{b} is not a window: allowed start < end (s of simulated time)"
            )));
        }
        // Every frame: the window opens just before the first.
        None => (first - 1e-9 * (last - first).max(1.0), last),
    };
    let averaged = frames
        .iter()
        .filter(|f| f.time > start && f.time <= end)
        .count();
    if averaged == 0 {
        return Err(input_error(format!(
            "no snapshot in the window ({}, {}] s: the snapshots span {} to {} s",
            format_number(start),
            format_number(end),
            format_number(first),
            format_number(last)
        )));
    }
    let settings = DrumAnalysisSettings::of(config).0;
    let mut sampler = DrumSampler::new(drum, config);
    let mut reader = FrameReader {
        request,
        config,
        dump: None,
    };
    // The sampler uses the rotation only in the window; its sense is read from the first frame
    // there.
    let mut rotation: Option<(RotationSense, Real)> = None;
    let mut count = 0;
    let mut particles = 0;
    for frame in frames.iter().filter(|f| f.time <= end) {
        let p = reader.read(frame)?;
        if frame.time > start && !sampler.averaging {
            let (sense, sign) = detect_sense(&sampler, &p, &settings, frame)?;
            rotation = Some((sense, sign * drum.omega()));
            sampler.open_window(start, end - start, config.sampling.block_count());
        }
        let omega_z = rotation.map_or(0.0, |r| r.1);
        sampler.record(&p, frame.time, omega_z, &settings);
        particles = p.free_count();
        count += 1;
    }
    let (sense, omega_z) =
        rotation.ok_or_else(|| input_error("no snapshot in the window".into()))?;
    let (flow, analysis) = FlowSummary::of(drum, config, &sampler, &settings, omega_z, particles)?;
    let out = &request.out_dir;
    write_outputs(out, &analysis, &sampler.field, drum, omega_z)?;
    let summary = SnapshotSummary {
        flow,
        rotation_sense: sense,
        format: request.format,
        frames: count,
        scree_version: env!("CARGO_PKG_VERSION").into(),
        config: serde_json::to_value(config).unwrap_or(serde_json::Value::Null),
    };
    let path = out.join("summary.json");
    let text =
        serde_json::to_string_pretty(&summary).map_err(|e| RunError::Output(e.to_string()))?;
    scree_core::write_atomic(&path, format!("{text}\n").as_bytes()).map_err(io_error(&path))?;
    Ok(summary)
}

/// Smallest surface angle, degrees, from which the rotation sense is read.
const MIN_SENSE_ANGLE_DEG: Real = 5.0;

/// The rotation sense from where the bed of `particles` rises, and the sign of ω about +z.
fn detect_sense(
    sampler: &DrumSampler,
    particles: &Particles,
    settings: &scree_analysis::AnalysisSettings,
    frame: &PlannedFrame,
) -> Result<(RotationSense, Real), RunError> {
    let mut grid = sampler.field.empty_like();
    sampler.slab.add(&mut grid, particles);
    let fit = settings.fit_surface(&grid).map_err(|e| {
        input_error(format!(
            "no free surface in the snapshot at step {} of {} ({e}): is the drum's axis (`--axis`) and up direction (`--up`) right, and the drum centred on the origin?",
            frame.source.step,
            frame.source.path.display()
        ))
    })?;
    if fit.dynamic_angle_of_repose_deg < MIN_SENSE_ANGLE_DEG {
        return Err(input_error(format!(
            "the bed's surface is level ({:.1}°) at step {} of {}: the rotation sense cannot be told; pick a `--window` in the rolling state, or check the drum's axis (`--axis`) and up direction (`--up`)",
            fit.dynamic_angle_of_repose_deg,
            frame.source.step,
            frame.source.path.display()
        )));
    }
    // Higher on the −x side (slope < 0): the shell carries the bed up there, turning clockwise.
    Ok(if fit.slope < 0.0 {
        (RotationSense::Clockwise, -1.0)
    } else {
        (RotationSense::CounterClockwise, 1.0)
    })
}

/// The snapshots `dir` holds (`particles_<step>.vtp`), in step order.
pub fn vtp_series(dir: &Path) -> Result<Vec<PathBuf>, RunError> {
    let mut files: Vec<(u64, PathBuf)> = std::fs::read_dir(dir)
        .map_err(io_error(dir))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter_map(|p| scree_analysis::vtp_step(&p).ok().map(|s| (s, p)))
        .collect();
    files.sort();
    Ok(files.into_iter().map(|f| f.1).collect())
}
