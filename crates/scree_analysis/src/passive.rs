//! Check that the passive region of the bed rotates rigidly with the drum.

use glam::DVec2;
use scree_core::Real;
use serde::Serialize;

use crate::{FieldGrid, SurfaceFit};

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
    for cell in field.cells() {
        let centre = DVec2::new(cell.x, cell.y);
        if cell.count <= 0.0
            || cell.count < min_count
            || fit.depth_below(centre) <= min_depth
            || centre.length() > radius - PASSIVE_WALL_MARGIN_CELLS * c
        {
            continue;
        }
        let r = DVec2::new(cell.mean_x, cell.mean_y);
        let rl = r.length();
        if rl <= 0.0 {
            continue;
        }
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
