//! Free surface of the bed from the solid-fraction field, and its straight-line fit.

use glam::DVec2;
use scree_core::Real;
use serde::Serialize;

use crate::{AnalysisError, FieldGrid};

/// The free surface of the bed: for each grid column (x) the highest y (m) where the
/// time-averaged solid fraction reaches `threshold`, interpolated linearly between the centre of
/// that cell and the centre of the cell above.
///
/// Columns whose surface point lies within one cell of the drum wall (radius = the grid's
/// [`FieldGrid::radius`]) are left out: there the top of the bed is the wall, not a free surface.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FreeSurface {
    /// Solid-fraction threshold used (dimensionless).
    pub threshold: Real,
    /// Surface points (x, y), m, by increasing x, one per column that has one.
    pub points: Vec<DVec2>,
}

/// Least-squares line y = intercept + slope·x through the central part of the free surface.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SurfaceFit {
    /// Slope b = dy/dx of the fitted line (dimensionless).
    pub slope: Real,
    /// Intercept a: y of the fitted line at x = 0, m.
    pub intercept: Real,
    /// Dynamic angle of repose atan(|b|), degrees.
    pub dynamic_angle_of_repose_deg: Real,
    /// Surface point at the low-x end of the chord (x, y), m.
    pub chord_start: DVec2,
    /// Surface point at the high-x end of the chord (x, y), m.
    pub chord_end: DVec2,
    /// x range (m) of the points used in the fit (the central `chord_fraction` of the chord).
    pub fit_x_range: (Real, Real),
    /// Number of surface points used in the fit.
    pub points_used: usize,
    /// Solid-fraction threshold that defined the surface (dimensionless).
    pub threshold: Real,
}

impl FreeSurface {
    /// Detects the surface of `field`. `threshold` is the solid fraction (dimensionless) that
    /// counts as bed; `None` takes [`DEFAULT_SURFACE_THRESHOLD`] of the median solid fraction of
    /// the cells holding any particle. Errors when no column reaches the threshold inside the drum.
    pub fn detect(field: &FieldGrid, threshold: Option<Real>) -> Result<Self, AnalysisError> {
        if field.snapshots() == 0 {
            return Err(AnalysisError::NoSnapshots);
        }
        let threshold = match threshold {
            Some(t) if !(t.is_finite() && t > 0.0) => {
                return Err(AnalysisError::InvalidInput {
                    what: "free-surface solid-fraction threshold (dimensionless, > 0)",
                    value: t,
                });
            }
            Some(t) => t,
            None => match field.median_filled_solid_fraction() {
                Some(m) if m > 0.0 => DEFAULT_SURFACE_THRESHOLD * m,
                _ => {
                    return Err(AnalysisError::NoFreeSurface {
                        threshold: Real::NAN,
                    });
                }
            },
        };
        let n = field.cells_per_side();
        let c = field.cell_size();
        let wall = field.radius() - c;
        let mut points = Vec::new();
        for ix in 0..n {
            let Some(iy) = (0..n)
                .rev()
                .find(|&iy| field.cell(ix, iy).solid_fraction >= threshold)
            else {
                continue;
            };
            let here = field.cell(ix, iy);
            let mut y = here.y;
            if iy + 1 < n {
                let above = field.cell(ix, iy + 1).solid_fraction;
                let drop = here.solid_fraction - above;
                if drop > 0.0 {
                    y += (here.solid_fraction - threshold) / drop * c;
                }
            }
            let p = DVec2::new(here.x, y);
            if p.length() <= wall {
                points.push(p);
            }
        }
        if points.is_empty() {
            return Err(AnalysisError::NoFreeSurface { threshold });
        }
        Ok(Self { threshold, points })
    }

    /// Fits y = a + b·x by least squares to the surface points whose x lies in the central
    /// `chord_fraction` (0 < f ≤ 1, dimensionless) of the chord, the x-extent over which the
    /// surface exists inside the drum. Needs at least 3 points there.
    pub fn fit(&self, chord_fraction: Real) -> Result<SurfaceFit, AnalysisError> {
        if !(chord_fraction > 0.0 && chord_fraction <= 1.0) {
            return Err(AnalysisError::InvalidInput {
                what: "chord fraction (dimensionless, in (0, 1])",
                value: chord_fraction,
            });
        }
        let (Some(&first), Some(&last)) = (self.points.first(), self.points.last()) else {
            return Err(AnalysisError::NoFreeSurface {
                threshold: self.threshold,
            });
        };
        let mid = 0.5 * (first.x + last.x);
        let half = 0.5 * chord_fraction * (last.x - first.x);
        let (lo, hi) = (mid - half, mid + half);
        let used: Vec<DVec2> = self
            .points
            .iter()
            .copied()
            .filter(|p| p.x >= lo - 1e-12 && p.x <= hi + 1e-12)
            .collect();
        let m = used.len();
        if m < 3 {
            return Err(AnalysisError::TooFewSurfacePoints { found: m });
        }
        let mean = used.iter().copied().sum::<DVec2>() / m as Real;
        let (sxx, sxy) = used.iter().fold((0.0, 0.0), |(sxx, sxy), p| {
            let d = *p - mean;
            (sxx + d.x * d.x, sxy + d.x * d.y)
        });
        if sxx <= 0.0 {
            return Err(AnalysisError::TooFewSurfacePoints { found: 1 });
        }
        let slope = sxy / sxx;
        let intercept = mean.y - slope * mean.x;
        Ok(SurfaceFit {
            slope,
            intercept,
            dynamic_angle_of_repose_deg: slope.abs().atan().to_degrees(),
            chord_start: first,
            chord_end: last,
            fit_x_range: (lo, hi),
            points_used: m,
            threshold: self.threshold,
        })
    }
}

/// Default free-surface threshold: half the median solid fraction of the filled cells.
pub const DEFAULT_SURFACE_THRESHOLD: Real = 0.5;

/// Detects the free surface of `field` with the default threshold (half the median solid
/// fraction of filled cells) and fits a line to the central `chord_fraction` of its chord
/// (dimensionless, usually 0.5). See [`FreeSurface::detect`] and [`FreeSurface::fit`].
pub fn fit_surface(field: &FieldGrid, chord_fraction: Real) -> Result<SurfaceFit, AnalysisError> {
    FreeSurface::detect(field, None)?.fit(chord_fraction)
}

impl SurfaceFit {
    /// √(1 + b²), the length factor of the line's normal form (dimensionless).
    fn norm(&self) -> Real {
        (1.0 + self.slope * self.slope).sqrt()
    }

    /// Signed distance (m) of point `p` (m) below the fitted line, measured perpendicular to it:
    /// positive inside the bed, negative above the surface.
    pub fn depth_below(&self, p: DVec2) -> Real {
        (self.intercept + self.slope * p.x - p.y) / self.norm()
    }

    /// Unit vector along the fitted line pointing down the slope (negative y component); for a
    /// level line (b = 0) it is +x.
    pub fn downslope(&self) -> DVec2 {
        let along = DVec2::new(1.0, self.slope) / self.norm();
        if self.slope > 0.0 { -along } else { along }
    }

    /// Unit normal of the fitted line pointing into the bed (negative y component).
    pub fn into_bed(&self) -> DVec2 {
        DVec2::new(self.slope, -1.0) / self.norm()
    }

    /// Where the fitted line meets the circle of `radius` (m) about the drum axis, by increasing
    /// x (m); `None` when the line misses the circle.
    pub fn circle_intersections(&self, radius: Real) -> Option<[DVec2; 2]> {
        let foot = -self.depth_below(DVec2::ZERO) * self.into_bed();
        let dist = foot.length();
        if dist > radius {
            return None;
        }
        let half = (radius * radius - dist * dist).sqrt();
        let along = DVec2::new(1.0, self.slope) / self.norm();
        Some([foot - half * along, foot + half * along])
    }
}
