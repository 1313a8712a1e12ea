//! The summary metrics of a rolling drum and the one call that computes them.

use glam::DVec2;
use scree_core::Real;
use serde::{Deserialize, Serialize};

use crate::{
    AnalysisError, CentreLine, CentreLineProfile, DEFAULT_SURFACE_THRESHOLD, FieldGrid,
    FluxBalance, FreeSurface, LagBin, SurfaceFit, flux_balance, passive_rotation, solid_body_check,
};

/// Default chord fraction of the free-surface fit: the central half.
pub const DEFAULT_CHORD_FRACTION: Real = 0.5;

/// The choices of the analysis of a time-averaged field (`[sampling]` keys of the same names;
/// `docs/analysis.md` says what each changes).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AnalysisSettings {
    /// Central fraction of the free surface's chord that the line is fitted to, in (0, 1].
    pub chord_fraction: Real,
    /// Solid fraction that counts as bed at the free surface, as a fraction of the median solid
    /// fraction of the filled cells, > 0.
    pub surface_threshold: Real,
    /// Width of the band about the centre line, parallel to the surface, that each point of the
    /// centre-line profile averages over, m (0: on the line).
    pub profile_band: Real,
}

impl AnalysisSettings {
    /// The defaults for particles of mean diameter `d` (m): the central half of the chord, half
    /// the median solid fraction, a band of one diameter.
    pub fn defaults_for(d: Real) -> Self {
        Self {
            chord_fraction: DEFAULT_CHORD_FRACTION,
            surface_threshold: DEFAULT_SURFACE_THRESHOLD,
            profile_band: d,
        }
    }

    /// Detects and fits the free surface of `field` with these settings.
    pub fn fit_surface(&self, field: &FieldGrid) -> Result<SurfaceFit, AnalysisError> {
        let median = field
            .median_filled_solid_fraction()
            .filter(|m| *m > 0.0)
            .ok_or(AnalysisError::NoFreeSurface {
                threshold: Real::NAN,
            })?;
        FreeSurface::detect(field, Some(self.surface_threshold * median))?.fit(self.chord_fraction)
    }
}

/// One point of the passive bed on the centre line, below the depth where the streamwise
/// velocity changes sign.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PassivePoint {
    /// Depth below the free surface, m.
    pub depth_m: Real,
    /// Distance from the drum axis, m.
    pub radius_m: Real,
    /// Streamwise velocity over that of rigid rotation with the drum, ω×r, at the point
    /// (dimensionless; 1: turning with the drum).
    pub u_over_omega_r: Real,
}

/// Cells deeper than this many flowing-layer thicknesses below the surface count as the
/// passive bed in [`analyse`]'s solid-body check.
pub const PASSIVE_DEPTH_OVER_LAYER: Real = 1.5;

/// What [`analyse`] yields for one time-averaged drum field.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DrumMetrics {
    /// Dynamic angle of repose of the fitted free surface, degrees.
    pub dynamic_angle_of_repose_deg: Real,
    /// Slope dy/dx of the fitted free surface (dimensionless).
    pub surface_slope: Real,
    /// Intercept of the fitted free surface at x = 0, m.
    pub surface_intercept_m: Real,
    /// Flowing-layer thickness on the centre line (depth of zero streamwise velocity), m.
    pub flowing_layer_thickness_m: Real,
    /// Flowing-layer thickness in particle diameters (dimensionless).
    pub flowing_layer_thickness_diameters: Real,
    /// Largest downslope velocity in the flowing layer on the centre line, m/s.
    pub max_surface_velocity_m_s: Real,
    /// Downslope flux ∫ φ·u_s dℓ above the zero-velocity depth, m²/s.
    pub flux_downslope: Real,
    /// Upslope flux −∫ φ·u_s dℓ below the zero-velocity depth, m²/s.
    pub flux_upslope: Real,
    /// |down − up| / max(down, up) (dimensionless; 0 = balanced, as in steady rolling flow).
    pub flux_balance_rel: Real,
    /// Count-weighted mean |u − ω×r|/(|ω| r) in the deep passive region (dimensionless), `None`
    /// when no cell qualifies or ω = 0.
    pub passive_solid_body_error: Option<Real>,
    /// Cells used for `passive_solid_body_error`.
    pub passive_cells: usize,
    /// Count-weighted mean u_θ/(ω r) over the whole passive bed, the layers at the shell
    /// included (dimensionless; 1 = turning with the drum), `None` when no cell qualifies.
    pub passive_speed_ratio: Option<Real>,
    /// Drum angular velocity about +z, rad/s.
    pub omega_z: Real,
    /// Drum radius, m.
    pub radius_m: Real,
    /// Particle diameter, m.
    pub particle_diameter_m: Real,
    /// Grid cell size, m.
    pub cell_m: Real,
    /// Snapshots averaged.
    pub snapshots: usize,
}

/// Everything [`analyse_full`] computes: the metrics and the intermediate results that the
/// plots and CSV files need.
#[derive(Debug, Clone, PartialEq)]
pub struct DrumAnalysis {
    /// Summary metrics.
    pub metrics: DrumMetrics,
    /// Fitted free surface.
    pub fit: SurfaceFit,
    /// Centre line of the fit.
    pub line: CentreLine,
    /// Field sampled along the centre line.
    pub profile: CentreLineProfile,
    /// Flux balance across the centre line.
    pub flux: FluxBalance,
    /// The passive bed's u_θ/(ω r) against depth below the shell, one diameter per bin.
    pub passive_profile: Vec<LagBin>,
    /// The passive bed's streamwise velocity over rigid rotation along the centre line, by
    /// depth (points holding at least half the median filled-cell count).
    pub centre_line_passive: Vec<PassivePoint>,
}

/// Analyses a time-averaged drum field with `settings`: fits the free surface, samples the
/// centre line, measures the flowing layer and the flux balance, and checks solid
/// body rotation of the passive bed (cells more than [`PASSIVE_DEPTH_OVER_LAYER`] × max(layer thickness, diameter) below
/// the surface, two cells inside the wall, at least half the median filled-cell count).
///
/// `omega_z`: drum angular velocity about +z, rad/s (signed); `radius`: drum radius, m;
/// `particle_diameter`: (mean) particle diameter, m.
pub fn analyse(
    field: &FieldGrid,
    omega_z: Real,
    radius: Real,
    particle_diameter: Real,
    settings: &AnalysisSettings,
) -> Result<DrumMetrics, AnalysisError> {
    analyse_full(field, omega_z, radius, particle_diameter, settings).map(|a| a.metrics)
}

/// [`analyse`], also returning the fit, centre line, profile and flux balance.
pub fn analyse_full(
    field: &FieldGrid,
    omega_z: Real,
    radius: Real,
    particle_diameter: Real,
    settings: &AnalysisSettings,
) -> Result<DrumAnalysis, AnalysisError> {
    if !omega_z.is_finite() {
        return Err(AnalysisError::InvalidInput {
            what: "omega_z (rad/s, finite)",
            value: omega_z,
        });
    }
    if !(radius.is_finite() && radius > 0.0) {
        return Err(AnalysisError::InvalidInput {
            what: "drum radius (m, > 0)",
            value: radius,
        });
    }
    if !(particle_diameter.is_finite() && particle_diameter > 0.0) {
        return Err(AnalysisError::InvalidInput {
            what: "particle diameter (m, > 0)",
            value: particle_diameter,
        });
    }
    if field.snapshots() == 0 {
        return Err(AnalysisError::NoSnapshots);
    }
    let fit = settings.fit_surface(field)?;
    let line = CentreLine::from_fit(&fit);
    let profile = line.profile(field, settings.profile_band);
    let thickness = profile.flowing_layer_thickness()?;
    let max_u = profile.max_surface_velocity()?;
    let flux = flux_balance(field, &line)?;
    let min_count = 0.5 * field.median_filled_count().unwrap_or(0.0);
    let centre_line_passive = profile
        .points
        .iter()
        .filter(|p| p.depth > flux.zero_velocity_depth && p.count >= min_count && p.count > 0.0)
        .filter_map(|p| {
            let rigid = omega_z * DVec2::new(-p.y, p.x).dot(line.downslope);
            (rigid != 0.0).then(|| PassivePoint {
                depth_m: p.depth,
                radius_m: p.x.hypot(p.y),
                u_over_omega_r: p.u_s / rigid,
            })
        })
        .collect();
    let passive_depth = PASSIVE_DEPTH_OVER_LAYER * thickness.max(particle_diameter);
    let passive = solid_body_check(field, &fit, omega_z, radius, passive_depth, min_count);
    let rotation = passive_rotation(
        field,
        &fit,
        omega_z,
        radius,
        passive_depth,
        min_count,
        particle_diameter,
    );
    let metrics = DrumMetrics {
        dynamic_angle_of_repose_deg: fit.dynamic_angle_of_repose_deg,
        surface_slope: fit.slope,
        surface_intercept_m: fit.intercept,
        flowing_layer_thickness_m: thickness,
        flowing_layer_thickness_diameters: thickness / particle_diameter,
        max_surface_velocity_m_s: max_u,
        flux_downslope: flux.downslope,
        flux_upslope: flux.upslope,
        flux_balance_rel: flux.relative_difference,
        passive_solid_body_error: passive.map(|p| p.mean_relative_error),
        passive_cells: passive.map_or(0, |p| p.cells),
        passive_speed_ratio: rotation.as_ref().map(|r| r.0),
        omega_z,
        radius_m: radius,
        particle_diameter_m: particle_diameter,
        cell_m: field.cell_size(),
        snapshots: field.snapshots(),
    };
    Ok(DrumAnalysis {
        metrics,
        fit,
        line,
        profile,
        flux,
        passive_profile: rotation.map_or_else(Vec::new, |r| r.1),
        centre_line_passive,
    })
}
