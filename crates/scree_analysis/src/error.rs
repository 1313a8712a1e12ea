//! The error of the analysis steps.

use scree_core::Real;

/// What failed in an analysis step, worded for the person reading a run's log.
#[derive(Debug, Clone, PartialEq)]
pub enum AnalysisError {
    /// An argument is out of range: `what` names it (with its unit), `value` is what was given.
    InvalidInput {
        /// Argument name, unit and the allowed range.
        what: &'static str,
        /// The value given.
        value: Real,
    },
    /// The grid holds no snapshot yet.
    NoSnapshots,
    /// No column of the grid reaches the solid-fraction threshold inside the drum.
    NoFreeSurface {
        /// Solid-fraction threshold used (dimensionless; NaN when no cell is filled at all).
        threshold: Real,
    },
    /// The central part of the surface chord has too few surface points for a line fit.
    TooFewSurfacePoints {
        /// Points in the fitted part of the chord.
        found: usize,
    },
    /// Along the centre line, the streamwise velocity is not downslope (> 0) at the surface.
    NoFlowingLayer {
        /// Streamwise velocity of the sample nearest the surface, m/s (NaN when none).
        surface_velocity: Real,
    },
    /// Along the centre line, the streamwise velocity never turns upslope below the surface.
    NoZeroCrossing,
}

impl std::fmt::Display for AnalysisError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::InvalidInput { what, value } => write!(f, "invalid input: {what}, got {value}"),
            Self::NoSnapshots => write!(
                f,
                "the field grid holds no snapshot: call FieldGrid::accumulate before analysing"
            ),
            Self::NoFreeSurface { threshold } => write!(
                f,
                "no free surface found: the bed is empty or the grid has no filled cells \
                 (solid-fraction threshold {threshold})"
            ),
            Self::TooFewSurfacePoints { found } => write!(
                f,
                "too few free-surface points to fit a line: {found} in the central part of the \
                 chord, at least 3 needed (use a finer grid or a larger chord fraction)"
            ),
            Self::NoFlowingLayer { surface_velocity } => write!(
                f,
                "no flowing layer: the streamwise velocity at the free surface on the centre line \
                 is {surface_velocity} m/s, not downslope (> 0); is the drum in the rolling regime?"
            ),
            Self::NoZeroCrossing => write!(
                f,
                "no zero-velocity depth: the streamwise velocity on the centre line never turns \
                 upslope below the flowing layer (no rigidly rotating bed)"
            ),
        }
    }
}

impl std::error::Error for AnalysisError {}
