//! `scree analyse`: the drum metrics of a series of particle snapshots, scree's or another
//! code's.

use std::path::{Path, PathBuf};

use scree_analysis::{Axis, FrameAxes};
use scree_config::SceneConfig;
use scree_core::Real;
use scree_engine::RunError;

use crate::invalid;
use scree_scene_drum::DrumScene;
use scree_scene_drum::analyse::{AnalyseRequest, SnapshotFormat, SnapshotSummary, vtp_series};

/// `--format`: the snapshots' file format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum FormatArg {
    /// scree's `particles_<step>.vtp` series (a folder stands for all its snapshots).
    Vtp,
    /// LAMMPS/LIGGGHTS `dump custom` text files with `ITEM: ATOMS id x y z vx vy vz`.
    Lammps,
}

/// `--axis`, `--up`: an axis of the snapshots' frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum AxisArg {
    /// x.
    X,
    /// y.
    Y,
    /// z.
    Z,
}

impl From<AxisArg> for Axis {
    fn from(a: AxisArg) -> Self {
        match a {
            AxisArg::X => Axis::X,
            AxisArg::Y => Axis::Y,
            AxisArg::Z => Axis::Z,
        }
    }
}

/// The arguments of `scree analyse`, as the command line gives them.
pub(crate) struct AnalyseArgs<'a> {
    pub format: FormatArg,
    pub axis: AxisArg,
    pub up: AxisArg,
    pub dt: Option<Real>,
    pub window: Option<&'a str>,
    pub out: &'a Path,
    pub snapshots: &'a [PathBuf],
}

/// `START:END` in seconds.
fn parse_window(text: &str) -> Result<(Real, Real), RunError> {
    let bad = || {
        invalid(
            "--window",
            format!("`{text}` is not START:END in seconds of simulated time, e.g. 3.5:5.5"),
        )
    };
    let (a, b) = text.split_once(':').ok_or_else(bad)?;
    Ok((
        a.trim().parse().map_err(|_| bad())?,
        b.trim().parse().map_err(|_| bad())?,
    ))
}

/// Analyses the snapshots as frames of the drum of `config`.
pub(crate) fn run(config: &SceneConfig, args: AnalyseArgs) -> Result<SnapshotSummary, RunError> {
    let drum: DrumScene = config.scene_as("drum").map_err(|_| {
        invalid(
            "scene.type",
            "`scree analyse` analyses drums: the scene file must be a drum (`type = \"drum\"`)"
                .into(),
        )
    })?;
    let axes =
        FrameAxes::new(args.axis.into(), args.up.into()).map_err(|m| invalid("--axis, --up", m))?;
    let format = match args.format {
        FormatArg::Vtp => SnapshotFormat::Vtp,
        FormatArg::Lammps => SnapshotFormat::Lammps,
    };
    let mut files = Vec::new();
    for path in args.snapshots {
        if format == SnapshotFormat::Vtp && path.is_dir() {
            files.extend(vtp_series(path)?);
        } else {
            files.push(path.clone());
        }
    }
    let request = AnalyseRequest {
        files,
        format,
        axes,
        dt: args.dt,
        window: args.window.map(parse_window).transpose()?,
        out_dir: args.out.to_path_buf(),
    };
    scree_scene_drum::analyse::analyse_snapshots(&drum, config, &request)
}
