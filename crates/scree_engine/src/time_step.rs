//! The time step of a scene: given in seconds (`time.dt`), as a fraction of the Rayleigh time
//! (`time.dt_over_rayleigh`) or chosen automatically (`time.dt = "auto"`, or neither key), and
//! the stability guard it must pass.
//!
//! The guard refuses a time step above [`MIN_STEPS_PER_COLLISION`] steps per particle–particle
//! collision at the scene's impact speed, and says what to use instead: the automatic step. A run
//! flagged `force` (`--force`) goes on above the bound and records a warning. The automatic step
//! is [`AUTO_DT_SAFETY`] of the smaller of the two stability bounds: the Rayleigh time of the
//! smallest sphere, and the guard's Hertz bound at the impact speed; a scene may ask for a finer
//! one ([`Scene::default_dt`](scree_config::Scene::default_dt), e.g. an impact resolved for
//! verification).

use scree_config::{DtSetting, SceneConfig};
use scree_core::{ConfigError, ConfigResult, Real, format_number};
use serde::{Deserialize, Serialize};

use crate::{collision_time, rayleigh_time};

/// Fewest steps per collision that the time step may give (a stability bound).
pub const MIN_STEPS_PER_COLLISION: Real = 10.0;

/// Fraction of each stability bound that the automatic time step takes, dimensionless: dt =
/// min(T_R, T_H/10)/2, with T_R the Rayleigh time and T_H the Hertz collision time at the impact
/// speed (so 20 steps per collision where the Hertz bound governs). Chosen from the reduced
/// speed-accuracy study (`docs/speed-accuracy.md`): every metric of the small drum stayed within
/// the noise floor up to 0.74 of the Hertz bound (20 % of T_R), over four seeds; half the bound
/// keeps a margin of 1.5 below that.
pub const AUTO_DT_SAFETY: Real = 0.5;

/// Where the time step of a run came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DtSource {
    /// `time.dt` in seconds.
    Dt,
    /// `time.dt_over_rayleigh`.
    DtOverRayleigh,
    /// `time.dt = "auto"`, or no time step given.
    Auto,
}

/// The time step of a scene and the quantities it was chosen against: what `scree check`
/// prints and every summary records under `time_step`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TimeStep {
    /// The time step, s.
    pub dt_s: Real,
    /// Which key set it.
    pub dt_source: DtSource,
    /// Rayleigh time of the smallest sphere the particles may have, s (null for laws without
    /// elastic constants).
    pub rayleigh_time_s: Option<Real>,
    /// dt / Rayleigh time, dimensionless.
    pub dt_over_rayleigh: Option<Real>,
    /// Hertz collision time of two mean spheres at the impact speed, s.
    pub hertz_time_s: Real,
    /// Impact speed that sets `hertz_time_s`, m/s.
    pub impact_speed_m_s: Real,
    /// The stability bound: `hertz_time_s` / [`MIN_STEPS_PER_COLLISION`], s.
    pub dt_limit_s: Real,
    /// What `time.dt = "auto"` picks, the recommended time step, s.
    pub auto_dt_s: Real,
    /// [`AUTO_DT_SAFETY`], dimensionless.
    pub auto_dt_safety: Real,
    /// Set when the run goes on above the bound because it was forced.
    pub warning: Option<String>,
}

/// The time step of `config`, checked against the stability bound (see the module
/// documentation). Above it, a forced config (`config.flags.force`) gets a warning; any other is
/// refused with the recommended time step.
pub fn time_step(config: &SceneConfig) -> ConfigResult<TimeStep> {
    let rayleigh = rayleigh_time(config, 0.5 * config.particles.min_diameter());
    let hertz = collision_time(config);
    let limit = hertz / MIN_STEPS_PER_COLLISION;
    let auto = auto_dt(config, rayleigh, hertz);
    let (dt, source) = match (config.time.dt, config.time.dt_over_rayleigh) {
        (Some(DtSetting::Seconds(dt)), _) => (dt, DtSource::Dt),
        (_, Some(fraction)) => {
            let t_r = rayleigh.ok_or_else(|| ConfigError::Invalid {
                key: "time.dt_over_rayleigh".into(),
                message: format!(
                    "the contact law `{}` has no elastic constants, so no Rayleigh time; give `time.dt` (s) instead",
                    config.contact_model()
                ),
            })?;
            (fraction * t_r, DtSource::DtOverRayleigh)
        }
        (Some(DtSetting::Auto) | None, None) => (auto, DtSource::Auto),
    };
    let speed = config.scene.impact_speed(config);
    let mut step = TimeStep {
        dt_s: dt,
        dt_source: source,
        rayleigh_time_s: rayleigh,
        dt_over_rayleigh: rayleigh.map(|t| dt / t),
        hertz_time_s: hertz,
        impact_speed_m_s: speed,
        dt_limit_s: limit,
        auto_dt_s: auto,
        auto_dt_safety: AUTO_DT_SAFETY,
        warning: None,
    };
    if dt <= limit {
        return Ok(step);
    }
    let bound = format!(
        "at least {MIN_STEPS_PER_COLLISION} steps per particle-particle collision at {} m/s",
        format_number(speed)
    );
    if config.flags.force {
        step.warning = Some(format!(
            "the time step {} s is above the stability bound {} s ({bound}), accepted because the run is forced: the contacts are not resolved and the results may be unstable",
            format_number(dt),
            format_number(limit)
        ));
        return Ok(step);
    }
    let refusal = match (source, rayleigh) {
        (DtSource::DtOverRayleigh, Some(t_r)) => ConfigError::OutOfRange {
            key: "time.dt_over_rayleigh".into(),
            value: dt / t_r,
            allowed: format!("0 < value ≤ {}, i.e. {bound}", format_number(limit / t_r)),
            unit: format!(
                "dimensionless, a fraction of the Rayleigh time {} s",
                format_number(t_r)
            ),
        },
        _ => ConfigError::OutOfRange {
            key: "time.dt".into(),
            value: dt,
            allowed: format!("0 < value ≤ {}, i.e. {bound}", format_number(limit)),
            unit: "s".into(),
        },
    };
    Err(ConfigError::Advised {
        error: Box::new(refusal),
        advice: format!(
            "the recommended time step is {} s{}, what `time.dt = \"auto\"` picks; `--force` runs above the bound anyway",
            format_number(auto),
            rayleigh.map_or(String::new(), |t| format!(
                " ({} % of the Rayleigh time)",
                format_number(100.0 * auto / t)
            ))
        ),
    })
}

/// The time step of a config in seconds: [`time_step`]'s `dt_s`.
pub fn resolve_dt(config: &SceneConfig) -> ConfigResult<Real> {
    time_step(config).map(|t| t.dt_s)
}

/// The automatic time step, s: [`AUTO_DT_SAFETY`] of the smaller of the Rayleigh time `rayleigh`
/// (s, where the law has one) and the Hertz bound `hertz` / [`MIN_STEPS_PER_COLLISION`] (s), or
/// the scene's own step where that is finer.
fn auto_dt(config: &SceneConfig, rayleigh: Option<Real>, hertz: Real) -> Real {
    let by_hertz = AUTO_DT_SAFETY * hertz / MIN_STEPS_PER_COLLISION;
    let by_rayleigh = rayleigh.map_or(Real::INFINITY, |t| AUTO_DT_SAFETY * t);
    by_hertz
        .min(by_rayleigh)
        .min(config.scene.default_dt(config))
}
