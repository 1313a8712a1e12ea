//! Post-processing of a horizontal rotating drum in the rolling regime.
//!
//! The drum's axis is z, its centre the origin, gravity −y; it turns at a signed `omega_z`
//! (rad/s) about +z. All functions are pure and work on slices of [`scree_core::Particles`] or
//! on the averaged grid, so a scene calls them from its own sample system. SI units throughout.
//!
//! - [`FieldGrid`]: time-averaged cross-section field (count, mean velocity, solid fraction)
//!   over a z slab, one [`FieldGrid::accumulate`] per snapshot.
//! - [`FreeSurface`], [`fit_surface`] → [`SurfaceFit`]: the bed's free surface from the solid
//!   fraction, a least-squares line over the central part of its chord, and the dynamic angle
//!   of repose.
//! - [`CentreLine`] → [`CentreLineProfile`]: the line through the centre perpendicular to the
//!   surface, with depth and streamwise velocity u_s (positive downslope) along it; flowing-layer
//!   thickness and surface velocity.
//! - [`flux_balance`] → [`FluxBalance`]: downslope flux above the zero-velocity depth against
//!   the upslope flux below it (equal in steady rolling flow).
//! - [`solid_body_check`]: how far the deep passive bed is from rigid rotation ω×r.
//! - [`analyse`] → [`DrumMetrics`]: all of the above in one call; [`AnalysisError`] says what
//!   failed.
//! - [`write_particles_vtp`]: particle snapshots for ParaView; [`read_particles_vtp`] and
//!   [`DumpReader`] (LAMMPS/LIGGGHTS text dumps) read snapshots back, in the drum's frame
//!   ([`FrameAxes`]), for `scree analyse`.
//! - [`Stat`]: the mean and sample standard deviation of a metric over seeds or blocks.
//! - Output: [`write_field_csv`] (and [`read_field_csv`], its reader), [`write_profile_csv`],
//!   [`write_metrics_json`] (atomic writes), [`plot_field_png`], [`plot_profile_png`] (plotters
//!   bitmap backend; text in DejaVu Sans, embedded, so no system font is needed; other PNGs draw
//!   through [`render_atomic`] with the same font).

mod error;
mod field;
mod metrics;
mod output;
mod passive;
mod plot;
mod profile;
mod reader;
mod snapshot;
mod stat;
mod surface;

pub use error::AnalysisError;
pub use field::{FieldCell, FieldGrid, GAUSSIAN_CUTOFF_WIDTHS, Kernel};
pub use metrics::{
    AnalysisSettings, DEFAULT_CHORD_FRACTION, DrumAnalysis, DrumMetrics, PASSIVE_DEPTH_OVER_LAYER,
    PassivePoint, analyse, analyse_full,
};
pub use output::{
    FieldCsvCell, read_field_csv, write_field_csv, write_metrics_json, write_profile_csv,
};
pub use passive::{
    LagBin, PASSIVE_WALL_MARGIN_CELLS, SolidBodyCheck, passive_rotation, solid_body_check,
};
pub use plot::{
    FIELD_PNG_SIZE, FONT, PROFILE_PNG_SIZE, PlotResult, plot_field_png, plot_profile_png,
    render_atomic, speed_colour,
};
pub use profile::{
    CentreLine, CentreLineProfile, FLUX_SUBSTEP, FluxBalance, ProfilePoint, flux_balance,
};
pub use reader::{
    Axis, DumpReader, FrameAxes, FrameSource, dump_steps, read_particles_vtp, vtp_step,
};
pub use snapshot::write_particles_vtp;
pub use stat::{Stat, median};
pub use surface::{DEFAULT_SURFACE_THRESHOLD, FreeSurface, SurfaceFit, fit_surface};
