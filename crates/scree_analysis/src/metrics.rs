//! The summary metrics of a rolling drum and the one call that computes them.

use scree_core::Real;
use serde::Serialize;

use crate::{
    AnalysisError, CentreLine, CentreLineProfile, FieldGrid, FluxBalance, LagBin, SurfaceFit,
    fit_surface, flux_balance, passive_rotation, solid_body_check,
};

/// Chord fraction used by [`analyse`] for the free-surface fit: the central half.
pub const DEFAULT_CHORD_FRACTION: Real = 0.5;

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
}

/// Analyses a time-averaged drum field: fits the free surface (central half of the chord),
/// samples the centre line, measures the flowing layer and the flux balance, and checks solid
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
) -> Result<DrumMetrics, AnalysisError> {
    analyse_full(field, omega_z, radius, particle_diameter).map(|a| a.metrics)
}

/// [`analyse`], also returning the fit, centre line, profile and flux balance.
pub fn analyse_full(
    field: &FieldGrid,
    omega_z: Real,
    radius: Real,
    particle_diameter: Real,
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
    let fit = fit_surface(field, DEFAULT_CHORD_FRACTION)?;
    let line = CentreLine::from_fit(&fit);
    let profile = line.profile(field);
    let thickness = profile.flowing_layer_thickness()?;
    let max_u = profile.max_surface_velocity()?;
    let flux = flux_balance(field, &line)?;
    let min_count = 0.5 * field.median_filled_count().unwrap_or(0.0);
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
    })
}
