//! The centre line (through the drum axis, perpendicular to the free surface), the velocity
//! profile sampled along it, and the flux balance across it.

use glam::DVec2;
use scree_core::Real;
use serde::Serialize;

use crate::{AnalysisError, FieldGrid, SurfaceFit};

/// The straight line through the drum centre perpendicular to the fitted free surface.
///
/// A point at depth `d` (m) below the surface is `surface_point + d·into_bed`; the streamwise
/// direction is `downslope`, the unit vector along the fitted surface pointing down the slope,
/// so the flowing layer has u_s > 0 and the rigidly rotating bed below it u_s < 0.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CentreLine {
    /// Where the line crosses the fitted free surface (x, y), m.
    pub surface_point: DVec2,
    /// Unit vector along the line, pointing into the bed (dimensionless).
    pub into_bed: DVec2,
    /// Unit vector along the fitted surface, pointing down the slope (dimensionless).
    pub downslope: DVec2,
}

/// One sample of the field on the centre line (bilinear between the four nearest cell centres,
/// averaged across the profile band; velocities are count-weighted).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ProfilePoint {
    /// Depth below the free surface along the line, m: 0 at the surface, positive into the bed,
    /// negative above it.
    pub depth: Real,
    /// Sample position x, m.
    pub x: Real,
    /// Sample position y, m.
    pub y: Real,
    /// Mean particles per snapshot at the sample (interpolated, dimensionless).
    pub count: Real,
    /// Streamwise velocity u·downslope, m/s (0 where count is 0).
    pub u_s: Real,
    /// Velocity component along the line into the bed, m/s.
    pub u_n: Real,
    /// Solid fraction (dimensionless).
    pub solid_fraction: Real,
    /// Streamwise solid volume flux density φ·u_s (solid-volume weighted), m/s.
    pub flux_density: Real,
}

/// The field sampled along a [`CentreLine`], one cell size apart, across the whole grid; the
/// sample at depth 0 lies on the fitted surface.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CentreLineProfile {
    /// The line sampled.
    pub line: CentreLine,
    /// Sample spacing along the line (the grid's cell size unless chosen), m.
    pub step: Real,
    /// Cell size of the grid sampled, m.
    pub cell: Real,
    /// Samples by increasing depth, empty ones (count 0) included.
    pub points: Vec<ProfilePoint>,
}

/// Streamwise flux across the centre line, split at the zero-velocity depth.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FluxBalance {
    /// Downslope flux ∫ φ·u_s dℓ above the zero-velocity depth (solid fraction × velocity ×
    /// length), m²/s, ≥ 0 in rolling flow.
    pub downslope: Real,
    /// Upslope flux −∫ φ·u_s dℓ below the zero-velocity depth, m²/s, ≥ 0 in rolling flow.
    pub upslope: Real,
    /// |downslope − upslope| / max(downslope, upslope) (dimensionless; 0 = balanced).
    pub relative_difference: Real,
    /// Depth where u_s turns from downslope to upslope, m.
    pub zero_velocity_depth: Real,
}

impl CentreLine {
    /// The centre line of the fitted surface `fit`.
    pub fn from_fit(fit: &SurfaceFit) -> Self {
        let into_bed = fit.into_bed();
        Self {
            surface_point: -fit.depth_below(DVec2::ZERO) * into_bed,
            into_bed,
            downslope: fit.downslope(),
        }
    }

    /// The point at depth `depth` (m) below the surface on the line, m.
    pub fn point_at_depth(&self, depth: Real) -> DVec2 {
        self.surface_point + depth * self.into_bed
    }

    /// Depth (m) of the drum centre below the surface (negative when the surface lies below the
    /// centre, the usual case for fills under 50 %).
    pub fn centre_depth(&self) -> Real {
        -self.surface_point.dot(self.into_bed)
    }

    /// Samples `field` along the line, one cell size apart, wherever the line runs over the grid,
    /// each sample averaged across a band of width `band` (m, ≥ 0; 0: on the line) centred on
    /// the line, parallel to the surface.
    pub fn profile(&self, field: &FieldGrid, band: Real) -> CentreLineProfile {
        self.profile_in_band(field, field.cell_size(), band)
    }

    /// Samples `field` on the line itself every `step` (m, > 0; one sample at depth 0),
    /// wherever the line runs over the grid. Panics unless `step` is positive.
    pub fn profile_with_step(&self, field: &FieldGrid, step: Real) -> CentreLineProfile {
        self.profile_in_band(field, step, 0.0)
    }

    /// Samples `field` along the line every `step` (m, > 0), each sample the mean of bilinear
    /// samples half a cell apart across a band of width `band` (m, ≥ 0) parallel to the surface.
    /// Panics unless `step` is positive and `band` is not negative.
    pub fn profile_in_band(&self, field: &FieldGrid, step: Real, band: Real) -> CentreLineProfile {
        assert!(step > 0.0, "profile step must be positive (m), got {step}");
        assert!(
            band >= 0.0,
            "profile band must not be negative (m), got {band}"
        );
        let across = (band / (0.5 * field.cell_size())).ceil() as usize + 1;
        let offsets: Vec<Real> = (0..across)
            .map(|k| {
                if across == 1 {
                    0.0
                } else {
                    band * (k as Real / (across - 1) as Real - 0.5)
                }
            })
            .collect();
        // Half-diagonal of the grid, m: the line leaves the grid within it of the centre.
        let reach =
            field.cells_per_side() as Real * field.cell_size() * 0.5 * std::f64::consts::SQRT_2;
        // Line coordinate ρ from the centre along into_bed: depth = ρ + centre_depth.
        let c0 = self.centre_depth();
        let k_lo = ((-reach + c0) / step).ceil() as i64;
        let k_hi = ((reach + c0) / step).floor() as i64;
        let points = (k_lo..=k_hi)
            .map(|k| {
                let depth = k as Real * step;
                let p = self.point_at_depth(depth);
                let s = field.sample_mean(offsets.iter().map(|&t| p + t * self.downslope));
                let vel = s.velocity();
                ProfilePoint {
                    depth,
                    x: p.x,
                    y: p.y,
                    count: s.count,
                    u_s: vel.dot(self.downslope),
                    u_n: vel.dot(self.into_bed),
                    solid_fraction: s.phi,
                    flux_density: s.flux.dot(self.downslope),
                }
            })
            .collect();
        CentreLineProfile {
            line: *self,
            step,
            cell: field.cell_size(),
            points,
        }
    }
}

impl CentreLineProfile {
    /// Samples holding particles (count > 0), by increasing depth.
    pub fn filled(&self) -> impl Iterator<Item = &ProfilePoint> + '_ {
        self.points.iter().filter(|p| p.count > 0.0)
    }

    /// Index range of the flowing layer in `points` (first downslope sample, first upslope
    /// sample after it) and the interpolated zero-velocity depth, m.
    fn layer(&self) -> Result<(usize, usize, Real), AnalysisError> {
        let filled: Vec<usize> = (0..self.points.len())
            .filter(|&i| self.points[i].count > 0.0 && self.points[i].depth >= -1.5 * self.cell)
            .collect();
        // The layer must start at the surface: within two cells below it.
        let start = filled
            .iter()
            .copied()
            .take_while(|&i| self.points[i].depth <= 2.0 * self.cell + 1e-12)
            .find(|&i| self.points[i].u_s > 0.0);
        let Some(start) = start else {
            let surface_velocity = filled
                .iter()
                .map(|&i| self.points[i])
                .min_by(|a, b| a.depth.abs().total_cmp(&b.depth.abs()))
                .map_or(Real::NAN, |p| p.u_s);
            return Err(AnalysisError::NoFlowingLayer { surface_velocity });
        };
        let mut prev = start;
        for &i in filled.iter().filter(|&&i| i > start) {
            let (a, b) = (self.points[prev], self.points[i]);
            if b.u_s <= 0.0 {
                let t = a.u_s / (a.u_s - b.u_s);
                return Ok((start, i, a.depth + t * (b.depth - a.depth)));
            }
            prev = i;
        }
        Err(AnalysisError::NoZeroCrossing)
    }

    /// Flowing-layer thickness, m: the depth below the fitted surface where u_s first changes
    /// sign from downslope (+) to upslope (−) going down from the surface, interpolated linearly
    /// between the two samples around the change.
    pub fn flowing_layer_thickness(&self) -> Result<Real, AnalysisError> {
        self.layer().map(|(_, _, d)| d)
    }

    /// Largest downslope velocity u_s in the flowing layer, m/s.
    pub fn max_surface_velocity(&self) -> Result<Real, AnalysisError> {
        let (start, end, _) = self.layer()?;
        Ok(self.points[start..end]
            .iter()
            .filter(|p| p.count > 0.0)
            .map(|p| p.u_s)
            .fold(Real::NEG_INFINITY, Real::max))
    }

    /// Streamwise flux across the line: trapezoidal ∫ φ·u_s dℓ over every sample (empty ones
    /// contribute 0), split at the zero-velocity depth.
    pub fn flux_balance(&self) -> Result<FluxBalance, AnalysisError> {
        let (_, _, h) = self.layer()?;
        // Flux density at h, interpolated between its neighbours (u_s changes sign there).
        let at = |d: Real| -> Real {
            let j = self.points.partition_point(|p| p.depth < d);
            match (j.checked_sub(1).map(|i| self.points[i]), self.points.get(j)) {
                (Some(a), Some(b)) if b.depth > a.depth => {
                    let t = (d - a.depth) / (b.depth - a.depth);
                    a.flux_density + t * (b.flux_density - a.flux_density)
                }
                (_, Some(b)) => b.flux_density,
                (Some(a), None) => a.flux_density,
                (None, None) => 0.0,
            }
        };
        let mut pts: Vec<(Real, Real)> = self
            .points
            .iter()
            .map(|p| (p.depth, p.flux_density))
            .collect();
        let j = pts.partition_point(|&(d, _)| d < h);
        pts.insert(j, (h, at(h)));
        let (mut down, mut up) = (0.0, 0.0);
        for w in pts.windows(2) {
            let ((d0, q0), (d1, q1)) = (w[0], w[1]);
            let area = 0.5 * (q0 + q1) * (d1 - d0);
            if d1 <= h {
                down += area;
            } else {
                up -= area;
            }
        }
        let big = down.abs().max(up.abs());
        Ok(FluxBalance {
            downslope: down,
            upslope: up,
            relative_difference: if big > 0.0 {
                (down - up).abs() / big
            } else {
                0.0
            },
            zero_velocity_depth: h,
        })
    }
}

/// Sub-sample spacing of [`flux_balance`], in cell sizes: the bilinear field varies within a
/// cell, and the flux integral over it converges only with samples finer than the cells.
pub const FLUX_SUBSTEP: Real = 0.25;

/// Flux balance across the centre line `line` of `field`: samples the field every
/// [`FLUX_SUBSTEP`] cells along the line and integrates φ·u_s above and below the
/// zero-velocity depth (see [`CentreLineProfile::flux_balance`]).
pub fn flux_balance(field: &FieldGrid, line: &CentreLine) -> Result<FluxBalance, AnalysisError> {
    line.profile_with_step(field, FLUX_SUBSTEP * field.cell_size())
        .flux_balance()
}
