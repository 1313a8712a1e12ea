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
    let mut s = format!("{FIELD_CSV_HEADER}\n");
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

/// Header of the CSV that [`write_field_csv`] writes and [`read_field_csv`] reads.
const FIELD_CSV_HEADER: &str =
    "x,y,u,v,speed,count,solid_fraction,x_over_r,y_over_r,u_over_wr,v_over_wr";

/// One row of a `field.csv`, in the drum's own scales: what another run's field is compared
/// with.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FieldCsvCell {
    /// Cell centre over the drum radius, dimensionless.
    pub x_over_r: Real,
    /// Cell centre over the drum radius, dimensionless.
    pub y_over_r: Real,
    /// Mean velocity over the wall speed ωR, dimensionless.
    pub u_over_wr: Real,
    /// Mean velocity over the wall speed ωR, dimensionless.
    pub v_over_wr: Real,
    /// Mean particles per snapshot in the cell.
    pub count: Real,
    /// Solid fraction of the cell, dimensionless.
    pub solid_fraction: Real,
}

/// Reads a `field.csv` written by [`write_field_csv`]; the error says which line is wrong.
pub fn read_field_csv(path: impl AsRef<Path>) -> io::Result<Vec<FieldCsvCell>> {
    let path = path.as_ref();
    let text = std::fs::read_to_string(path)?;
    let bad = |line: usize, what: &str| {
        io::Error::new(
            io::ErrorKind::InvalidData,
            format!("{} line {line}: {what}", path.display()),
        )
    };
    let mut lines = text.lines();
    if lines.next() != Some(FIELD_CSV_HEADER) {
        return Err(bad(1, &format!("the header is not `{FIELD_CSV_HEADER}`")));
    }
    lines
        .enumerate()
        .map(|(k, line)| {
            let v: Vec<Real> = line
                .split(',')
                .map(str::parse)
                .collect::<Result<_, _>>()
                .map_err(|e| bad(k + 2, &format!("not a number: {e}")))?;
            if v.len() != 11 {
                return Err(bad(k + 2, &format!("{} columns, not 11", v.len())));
            }
            Ok(FieldCsvCell {
                x_over_r: v[7],
                y_over_r: v[8],
                u_over_wr: v[9],
                v_over_wr: v[10],
                count: v[5],
                solid_fraction: v[6],
            })
        })
        .collect()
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
