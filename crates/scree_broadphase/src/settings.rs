//! User settings, the periodic box and the resolved configuration resource.

use bevy_ecs::prelude::Resource;
use scree_core::{ConfigError, ConfigResult, Real, Vec3, format_lower_bound, format_number};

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
    /// list is rebuilt once some particle has moved more than half of it. Given, it is fixed.
    /// `None` (the default) makes it adaptive: it starts at [`DEFAULT_SKIN_FRACTION`] × the
    /// largest particle diameter and is re-chosen at each rebuild between a fortieth of that and
    /// that, where rebuilds and the listed pairs apart cost a step the least (see
    /// [`BroadphaseSettings::resolved_skin`] and [`BroadphaseConfig::adaptive_skin`]).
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

/// Relative tolerance of the shortest-period check (dimensionless): it absorbs the rounding of
/// decimal inputs, so that the shortest length an error message shows is accepted as given.
const PERIOD_TOLERANCE: Real = 1e-9;

/// Which axes are periodic, over which interval, and which config key sets each period.
///
/// An axis made periodic over `[lo, hi)` (m) with [`PeriodicBox::with_axis`] has period
/// `hi - lo`; positions on it are wrapped into `[lo, hi)` at every rebuild. The other axes are
/// open.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PeriodicBox {
    /// Per axis (0 = x, 1 = y, 2 = z): `Some((lo, hi))` in m for a periodic axis, `None` for an
    /// open one.
    axes: [Option<(Real, Real)>; 3],
    /// Per axis: the config key that sets the period, named in errors (e.g. `scene.length`).
    keys: [&'static str; 3],
}

impl PeriodicBox {
    /// No periodic axis.
    pub const NONE: PeriodicBox = PeriodicBox {
        axes: [None; 3],
        keys: [""; 3],
    };

    /// This box with axis `axis` (0 = x, 1 = y, 2 = z) periodic over `[lo, hi)` (m); `key` is
    /// the config key that sets its length, named when [`PeriodicBox::validate`] refuses it.
    pub const fn with_axis(mut self, axis: usize, lo: Real, hi: Real, key: &'static str) -> Self {
        self.axes[axis] = Some((lo, hi));
        self.keys[axis] = key;
        self
    }

    /// True when at least one axis is periodic.
    pub fn is_periodic(&self) -> bool {
        self.axes.iter().any(Option::is_some)
    }

    /// Interval `(lo, hi)` of axis `axis` (0 = x, 1 = y, 2 = z), m; `None` for an open axis.
    pub fn bounds(&self, axis: usize) -> Option<(Real, Real)> {
        self.axes[axis]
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

    /// Shortest period allowed for the pair cut-off `cutoff` (m; 2 × largest radius + skin):
    /// `2 · cutoff`, m. From there on a particle sees at most one image of another within the
    /// cut-off, so each pair is listed once, with its minimum image.
    pub fn shortest_period(cutoff: Real) -> Real {
        2.0 * cutoff
    }

    /// Checks every periodic axis: `lo < hi`, both finite, and a period of at least
    /// [`PeriodicBox::shortest_period`] for the cut-off `cutoff` (m). Errors name the axis's key
    /// and, for a short period, the shortest length allowed (m).
    pub fn validate(&self, cutoff: Real) -> ConfigResult<()> {
        for (a, axis) in self.axes.iter().enumerate() {
            let Some((lo, hi)) = *axis else { continue };
            let name = ["x", "y", "z"][a];
            let key = self.keys[a].to_string();
            if !(lo.is_finite() && hi.is_finite() && hi > lo) {
                return Err(ConfigError::Invalid {
                    key,
                    message: format!(
                        "periodic axis {name} needs finite bounds with lo < hi, got lo = {} m, \
                         hi = {} m",
                        format_number(lo),
                        format_number(hi)
                    ),
                });
            }
            let length = hi - lo;
            let shortest = Self::shortest_period(cutoff) * (1.0 - PERIOD_TOLERANCE);
            if length < shortest {
                return Err(ConfigError::OutOfRange {
                    key,
                    value: length,
                    allowed: format!(
                        "value ≥ {} on periodic axis {name}: twice the broadphase cut-off, \
                         2 × largest radius + skin = {} m; smaller particles or a smaller \
                         broadphase.skin lower it",
                        format_lower_bound(shortest),
                        format_number(cutoff)
                    ),
                    unit: "m".to_string(),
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
    /// Verlet skin, m (> 0): the fixed one, or the largest and first adaptive one.
    pub skin: Real,
    /// Whether the skin adapts at each rebuild (no `broadphase.skin` given): see
    /// [`NeighborList::update`](crate::NeighborList::update).
    pub adaptive_skin: bool,
    /// Re-sort the particle storage in cell order every this many rebuilds (0 = never).
    pub sort_every: u32,
    /// Periodic axes.
    pub periodic: PeriodicBox,
}

impl BroadphaseConfig {
    /// Resolves and checks `settings` against the particles' largest radius `max_radius` (m) and
    /// the periodic box. The skin defaults to [`DEFAULT_SKIN_FRACTION`] × largest diameter and
    /// must be positive; every periodic axis must be at least
    /// [`PeriodicBox::shortest_period`] of the cut-off [`BroadphaseConfig::cell_size`] long
    /// (the error names the axis's key, see [`PeriodicBox::validate`]).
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
            adaptive_skin: settings.skin.is_none(),
            sort_every: settings.sort_every,
            periodic,
        };
        periodic.validate(config.cell_size(max_radius))?;
        Ok(config)
    }

    /// Pair cut-off and smallest cell edge for particles of largest radius `max_radius` (m):
    /// `2 · max_radius + skin`, m.
    pub fn cell_size(&self, max_radius: Real) -> Real {
        2.0 * max_radius + self.skin
    }
}
