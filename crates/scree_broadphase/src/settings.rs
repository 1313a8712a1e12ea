//! User settings, the periodic box and the resolved configuration resource.

use bevy_ecs::prelude::Resource;
use scree_core::{ConfigError, ConfigResult, Real, Vec3, format_number};

/// Fraction of the largest particle diameter used as the Verlet skin when
/// [`BroadphaseSettings::skin`] is not given (dimensionless).
pub const DEFAULT_SKIN_FRACTION: Real = 0.2;

/// Default of [`BroadphaseSettings::sort_every`]: re-sort every 20 rebuilds.
pub const DEFAULT_SORT_EVERY: u32 = 20;

/// Relative safety margin added to the cell size so that rounding in the cell-index computation
/// can never put two candidate particles more than one cell apart (dimensionless).
pub(crate) const CELL_MARGIN: Real = 1e-12;

/// User settings of the neighbour search: the `[broadphase]` table of a scene file.
///
/// Missing keys take their defaults; unknown keys are rejected.
#[derive(Debug, Clone, Copy, PartialEq, serde::Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct BroadphaseSettings {
    /// Verlet skin, m (> 0): pairs are listed while their surface gap is below the skin, and the
    /// list is rebuilt once some particle has moved more than half of it. `None` means
    /// [`DEFAULT_SKIN_FRACTION`] × the largest particle diameter (see
    /// [`BroadphaseSettings::resolved_skin`]).
    pub skin: Option<Real>,
    /// Re-sort the particle storage in cell order every this many rebuilds (count of rebuilds;
    /// 0 = never). The first rebuild always sorts unless this is 0.
    pub sort_every: u32,
}

impl Default for BroadphaseSettings {
    fn default() -> Self {
        Self {
            skin: None,
            sort_every: DEFAULT_SORT_EVERY,
        }
    }
}

impl BroadphaseSettings {
    /// Checks the settings: `broadphase.skin` must be finite and > 0 m when given.
    /// (`broadphase.sort_every` accepts every value: 0 disables re-sorting.)
    pub fn validate(&self) -> ConfigResult<()> {
        if let Some(skin) = self.skin {
            ConfigError::check_positive("broadphase.skin", skin, "m")?;
        }
        Ok(())
    }

    /// The skin to use, m: the given one, or [`DEFAULT_SKIN_FRACTION`] × `2 · max_radius` when
    /// none is given (`max_radius` in m).
    pub fn resolved_skin(&self, max_radius: Real) -> Real {
        self.skin
            .unwrap_or(DEFAULT_SKIN_FRACTION * 2.0 * max_radius)
    }
}

/// Which axes are periodic, and over which interval.
///
/// `axes[a] = Some((lo, hi))` (m) makes axis `a` (0 = x, 1 = y, 2 = z) periodic with period
/// `hi - lo`; positions on that axis are wrapped into `[lo, hi)` at every rebuild. `None` leaves
/// the axis open.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct PeriodicBox {
    /// Per axis: `Some((lo, hi))` in m for a periodic axis, `None` for an open one.
    pub axes: [Option<(Real, Real)>; 3],
}

impl PeriodicBox {
    /// No periodic axis.
    pub const NONE: PeriodicBox = PeriodicBox { axes: [None; 3] };

    /// True when at least one axis is periodic.
    pub fn is_periodic(&self) -> bool {
        self.axes.iter().any(Option::is_some)
    }

    /// Period of axis `axis` (0 = x, 1 = y, 2 = z), m; `None` for an open axis.
    pub fn period(&self, axis: usize) -> Option<Real> {
        self.axes[axis].map(|(lo, hi)| hi - lo)
    }

    /// `x` (m) with every periodic coordinate wrapped into `[lo, hi)`; open axes are unchanged.
    pub fn wrap(&self, x: Vec3) -> Vec3 {
        let mut out = x.to_array();
        for (v, axis) in out.iter_mut().zip(self.axes) {
            if let Some((lo, hi)) = axis {
                if *v >= lo && *v < hi {
                    continue;
                }
                let w = lo + (*v - lo).rem_euclid(hi - lo);
                // rem_euclid may round up to exactly the period.
                *v = if w >= hi { lo } else { w };
            }
        }
        Vec3::from_array(out)
    }

    /// Checks every periodic axis: `lo < hi`, both finite, and the period holds at least 3 cells
    /// of `cell_size` (m; the broadphase cell is 2 × largest radius + skin). Errors name the key
    /// `scene.periodic`.
    pub fn validate(&self, cell_size: Real) -> ConfigResult<()> {
        for (a, axis) in self.axes.iter().enumerate() {
            let Some((lo, hi)) = *axis else { continue };
            let name = ["x", "y", "z"][a];
            if !(lo.is_finite() && hi.is_finite() && hi > lo) {
                return Err(ConfigError::Invalid {
                    key: "scene.periodic".to_string(),
                    message: format!(
                        "periodic axis {name} needs finite bounds with lo < hi, got lo = {} m, \
                         hi = {} m",
                        format_number(lo),
                        format_number(hi)
                    ),
                });
            }
            let length = hi - lo;
            let cell = cell_size * (1.0 + CELL_MARGIN);
            let cells = (length / cell).floor();
            if cells.is_nan() || cells < 3.0 {
                return Err(ConfigError::Invalid {
                    key: "scene.periodic".to_string(),
                    message: format!(
                        "periodic axis {name} has length {} m, which holds fewer than 3 \
                         broadphase cells of {} m (2 × largest radius + skin); make the \
                         periodic length at least {} m or use smaller particles or skin",
                        format_number(length),
                        format_number(cell_size),
                        format_number(3.0 * cell)
                    ),
                });
            }
        }
        Ok(())
    }
}

/// Resolved neighbour-search configuration: the resource read by
/// [`update_neighbor_list`](crate::update_neighbor_list).
#[derive(Resource, Debug, Clone, Copy, PartialEq)]
pub struct BroadphaseConfig {
    /// Verlet skin, m (> 0).
    pub skin: Real,
    /// Re-sort the particle storage in cell order every this many rebuilds (0 = never).
    pub sort_every: u32,
    /// Periodic axes.
    pub periodic: PeriodicBox,
}

impl BroadphaseConfig {
    /// Resolves and checks `settings` against the particles' largest radius `max_radius` (m) and
    /// the periodic box. The skin defaults to [`DEFAULT_SKIN_FRACTION`] × largest diameter and
    /// must be positive; every periodic axis must hold at least 3 cells of
    /// [`BroadphaseConfig::cell_size`] (error key `scene.periodic`).
    pub fn resolve(
        settings: &BroadphaseSettings,
        periodic: PeriodicBox,
        max_radius: Real,
    ) -> ConfigResult<Self> {
        settings.validate()?;
        let skin = ConfigError::check_positive(
            "broadphase.skin",
            settings.resolved_skin(max_radius),
            "m",
        )?;
        let config = Self {
            skin,
            sort_every: settings.sort_every,
            periodic,
        };
        periodic.validate(config.cell_size(max_radius))?;
        Ok(config)
    }

    /// Smallest cell edge for particles of largest radius `max_radius` (m): `2 · max_radius +
    /// skin`, m.
    pub fn cell_size(&self, max_radius: Real) -> Real {
        2.0 * max_radius + self.skin
    }
}
