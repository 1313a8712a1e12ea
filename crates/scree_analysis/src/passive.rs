//! Check that the passive region of the bed rotates rigidly with the drum.

use glam::DVec2;
use scree_core::Real;
use serde::Serialize;

use crate::{FieldCell, FieldGrid, SurfaceFit};

/// Result of [`solid_body_check`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SolidBodyCheck {
    /// Count-weighted mean of |u − ω×r| / (|ω|·|r|) over the cells used (dimensionless).
    pub mean_relative_error: Real,
    /// Number of cells used.
    pub cells: usize,
    /// Particles per snapshot in the cells used, summed (dimensionless).
    pub particles: Real,
}

/// The passive bed's lag behind the drum at one depth below the shell.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, serde::Deserialize)]
pub struct LagBin {
    /// Depth of the bin's middle below the shell, in particle diameters.
    pub depth_over_d: Real,
    /// Count-weighted mean of u_θ/(ω r) over the bin's cells, dimensionless: 1 when the bed
    /// turns with the drum, below 1 when it lags.
    pub speed_ratio: Real,
    /// Cells in the bin.
    pub cells: usize,
}

/// The passive bed's rotation against the drum's: count-weighted mean of u_θ/(ω r) over every
/// passive cell (more than `min_depth` below the fitted surface `fit`, at least `min_count`
/// particles per snapshot), the wall layers included, and the same in bins one diameter `d`
/// (m) deep from the shell of `radius` (m) inwards. u_θ is the cell's velocity along the rigid
/// rotation's direction, r the mean radius of its particles. `None` when no cell qualifies.
pub fn passive_rotation(
    field: &FieldGrid,
    fit: &SurfaceFit,
    omega_z: Real,
    radius: Real,
    min_depth: Real,
    min_count: Real,
    d: Real,
) -> Option<(Real, Vec<LagBin>)> {
    if omega_z == 0.0 || !omega_z.is_finite() || d <= 0.0 {
        return None;
    }
    let (mut sum, mut weight) = (0.0, 0.0);
    let mut bins: Vec<(Real, Real, usize)> = Vec::new();
    for (cell, r) in passive_cells(field, fit, min_depth, min_count) {
        let rigid = omega_z * r.perp();
        let ratio = DVec2::new(cell.u, cell.v).dot(rigid) / rigid.length_squared();
        sum += cell.count * ratio;
        weight += cell.count;
        let k = ((radius - r.length()) / d).floor().max(0.0) as usize;
        if bins.len() <= k {
            bins.resize(k + 1, (0.0, 0.0, 0));
        }
        bins[k].0 += cell.count * ratio;
        bins[k].1 += cell.count;
        bins[k].2 += 1;
    }
    let profile = bins
        .iter()
        .enumerate()
        .filter(|(_, b)| b.2 > 0)
        .map(|(k, b)| LagBin {
            depth_over_d: k as Real + 0.5,
            speed_ratio: b.0 / b.1,
            cells: b.2,
        })
        .collect();
    (weight > 0.0).then(|| (sum / weight, profile))
}

/// Cells closer to the drum wall than this many cell sizes are left out of the solid-body check:
/// spheres there roll along the smooth shell, so they lag its rigid rotation by a boundary slip
/// that is not part of the passive bed's flow.
pub const PASSIVE_WALL_MARGIN_CELLS: Real = 2.0;

/// Compares the time-averaged velocity of cells deep in the passive region with the rigid
/// rotation ω×r of the drum (`omega_z`, rad/s, about +z).
///
/// A cell is used when its mean count per snapshot is at least `min_count`, its centre lies more
/// than `min_depth` (m) below the fitted surface `fit`, and at least
/// [`PASSIVE_WALL_MARGIN_CELLS`] cell sizes
/// inside the wall of the drum of `radius` (m). r is the mean position of the particles binned
/// in the cell (so a partly filled cell is compared where its particles are). Returns `None`
/// when no cell qualifies or ω = 0.
pub fn solid_body_check(
    field: &FieldGrid,
    fit: &SurfaceFit,
    omega_z: Real,
    radius: Real,
    min_depth: Real,
    min_count: Real,
) -> Option<SolidBodyCheck> {
    if omega_z == 0.0 || !omega_z.is_finite() {
        return None;
    }
    let c = field.cell_size();
    let (mut sum, mut weight, mut cells) = (0.0, 0.0, 0usize);
    for (cell, r) in passive_cells(field, fit, min_depth, min_count) {
        if DVec2::new(cell.x, cell.y).length() > radius - PASSIVE_WALL_MARGIN_CELLS * c {
            continue;
        }
        let rl = r.length();
        let rigid = omega_z * r.perp();
        let err = (DVec2::new(cell.u, cell.v) - rigid).length() / (omega_z.abs() * rl);
        sum += cell.count * err;
        weight += cell.count;
        cells += 1;
    }
    (cells > 0).then(|| SolidBodyCheck {
        mean_relative_error: sum / weight,
        cells,
        particles: weight,
    })
}

/// The passive bed's cells of `field`: holding at least `min_count` particles per snapshot, with
/// their centre more than `min_depth` (m) below the fitted surface `fit`; each with the mean
/// position r of its particles (m, never the axis itself).
fn passive_cells<'a>(
    field: &'a FieldGrid,
    fit: &'a SurfaceFit,
    min_depth: Real,
    min_count: Real,
) -> impl Iterator<Item = (FieldCell, DVec2)> + 'a {
    field.cells().filter_map(move |cell| {
        let r = DVec2::new(cell.mean_x, cell.mean_y);
        (cell.count > 0.0
            && cell.count >= min_count
            && fit.depth_below(DVec2::new(cell.x, cell.y)) > min_depth
            && r.length() > 0.0)
            .then_some((cell, r))
    })
}
