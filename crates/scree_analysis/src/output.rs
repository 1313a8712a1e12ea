//! CSV and JSON output, written atomically.

use std::fmt::Write as _;
use std::io;
use std::path::Path;

use scree_core::{Real, write_atomic};

use crate::{CentreLineProfile, DrumMetrics, FieldGrid};

/// Writes the cells of `field` that hold particles (count > 0) as CSV with the header
/// `x,y,u,v,speed,count,solid_fraction,x_over_r,y_over_r,u_over_wr,v_over_wr`: cell centre (m),
/// mean velocity and speed (m/s), mean particles per snapshot, solid fraction, the centre over
/// the drum `radius` (m), and the velocity over |`omega_z`|·radius (rad/s × m; NaN when ω = 0).
/// Written atomically (see [`scree_core::write_atomic`]).
pub fn write_field_csv(
    path: impl AsRef<Path>,
    field: &FieldGrid,
    omega_z: Real,
    radius: Real,
) -> io::Result<()> {
    let wr = omega_z.abs() * radius;
    let mut s =
        String::from("x,y,u,v,speed,count,solid_fraction,x_over_r,y_over_r,u_over_wr,v_over_wr\n");
    for c in field.cells().filter(|c| c.count > 0.0) {
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{},{},{},{}",
            c.x,
            c.y,
            c.u,
            c.v,
            c.speed,
            c.count,
            c.solid_fraction,
            c.x / radius,
            c.y / radius,
            c.u / wr,
            c.v / wr
        );
    }
    write_atomic(path, s.as_bytes())
}

/// Writes the filled samples (count > 0) of `profile` as CSV with the header
/// `depth_m,u_s_m_s,solid_fraction`: depth below the free surface (m, positive into the bed),
/// streamwise velocity (m/s, positive downslope) and solid fraction. Written atomically.
pub fn write_profile_csv(path: impl AsRef<Path>, profile: &CentreLineProfile) -> io::Result<()> {
    let mut s = String::from("depth_m,u_s_m_s,solid_fraction\n");
    for p in profile.filled() {
        let _ = writeln!(s, "{},{},{}", p.depth, p.u_s, p.solid_fraction);
    }
    write_atomic(path, s.as_bytes())
}

/// Writes `metrics` as pretty-printed JSON, atomically.
pub fn write_metrics_json(path: impl AsRef<Path>, metrics: &DrumMetrics) -> io::Result<()> {
    let mut text = serde_json::to_string_pretty(metrics).map_err(io::Error::other)?;
    text.push('\n');
    write_atomic(path, text.as_bytes())
}
