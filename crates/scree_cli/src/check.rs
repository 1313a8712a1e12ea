//! `scree check`: validates a scene without running it and prints what it implies.

use std::fmt;
use std::time::Instant;

use scree_config::SceneConfig;

use scree_core::{Real, format_number};
use scree_engine::{
    DtSource, MIN_STEPS_PER_COLLISION, RunError, SceneQuantity, Simulation, TimeStep, scene_runner,
    time_step,
};
use serde::Serialize;

/// Steps of the calibration run that estimates the wall time.
pub const CALIBRATION_STEPS: u64 = 200;

/// The derived quantities of a scene.
#[derive(Debug, Clone, Serialize)]
pub struct CheckReport {
    /// Number of free particles.
    pub particles: usize,
    /// Number of kinematic particles (glued to walls: a rough shell), simulated besides.
    pub kinematic_particles: usize,
    /// The scene kind's own derived quantities (a drum's rotation and Froude number).
    pub scene: Vec<SceneQuantity>,
    /// The time step, how it was chosen, the stability bound and what `"auto"` picks.
    #[serde(flatten)]
    pub time_step: TimeStep,
    /// dt / Hertz time.
    pub dt_over_hertz: Real,
    /// Steps of a full run (null for scenes without a set duration).
    pub steps: Option<u64>,
    /// Wall time of a full run estimated from a short calibration run on this machine, s.
    pub estimated_wall_time_s: Option<Real>,
    /// What the calibration ran on: `"initial placement"`, before the bed has formed its
    /// contacts, which makes the estimate a lower bound (a settled drum costs about three times
    /// more per step; `scree bench --from` times a settled state).
    pub calibrated_on: Option<&'static str>,
    /// Warnings (accepted but unusual values, a forced time step).
    pub warnings: Vec<String>,
}

impl fmt::Display for CheckReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let num = |v: Option<Real>, unit: &str| {
            v.map_or("-".to_string(), |v| {
                format!("{} {unit}", format_number(v))
                    .trim_end()
                    .to_string()
            })
        };
        writeln!(f, "particles              {}", self.particles)?;
        if self.kinematic_particles > 0 {
            writeln!(
                f,
                "kinematic particles    {} (glued to walls)",
                self.kinematic_particles
            )?;
        }
        for q in &self.scene {
            writeln!(f, "{:<22} {}", q.label, num(Some(q.value), q.unit))?;
        }
        let t = &self.time_step;
        writeln!(f, "Rayleigh time          {}", num(t.rayleigh_time_s, "s"))?;
        writeln!(
            f,
            "Hertz time             {} s at {} m/s",
            format_number(t.hertz_time_s),
            format_number(t.impact_speed_m_s)
        )?;
        writeln!(
            f,
            "dt                     {} s ({})",
            format_number(t.dt_s),
            match t.dt_source {
                DtSource::Dt => "time.dt",
                DtSource::DtOverRayleigh => "time.dt_over_rayleigh",
                DtSource::Auto => "auto",
            }
        )?;
        writeln!(f, "dt / Rayleigh          {}", num(t.dt_over_rayleigh, ""))?;
        writeln!(
            f,
            "dt / Hertz             {}",
            format_number(self.dt_over_hertz)
        )?;
        writeln!(
            f,
            "dt bound               {} s ({MIN_STEPS_PER_COLLISION} steps per collision)",
            format_number(t.dt_limit_s)
        )?;
        writeln!(
            f,
            "auto dt                {} s ({} of the smaller of the Rayleigh time and the bound)",
            format_number(t.auto_dt_s),
            format_number(t.auto_dt_safety)
        )?;
        writeln!(
            f,
            "steps                  {}",
            self.steps.map_or("-".into(), |v| v.to_string())
        )?;
        writeln!(
            f,
            "estimated wall time    {}{}",
            self.estimated_wall_time_s
                .map_or("-".to_string(), format_duration),
            self.calibrated_on
                .map_or(String::new(), |c| format!(" (calibrated on the {c})"))
        )?;
        for w in &self.warnings {
            writeln!(f, "warning: {w}")?;
        }
        Ok(())
    }
}

/// A duration of `seconds` (s) as a person reads a clock: `2 h 03 min`, `4 min 10 s`,
/// `12.3 s` (3 significant figures below a minute).
fn format_duration(seconds: Real) -> String {
    if !(seconds.is_finite() && seconds >= 59.5) {
        return format!("{} s", format_number(seconds));
    }
    if seconds >= 3570.0 {
        let minutes = (seconds / 60.0).round() as u64;
        format!("{} h {:02} min", minutes / 60, minutes % 60)
    } else {
        let total = seconds.round() as u64;
        format!("{} min {:02} s", total / 60, total % 60)
    }
}

/// Checks `config` and derives its quantities; `calibrate` runs [`CALIBRATION_STEPS`] steps
/// from the initial placement to estimate the wall time.
pub fn check(
    config: &SceneConfig,
    warnings: Vec<String>,
    calibrate: bool,
) -> Result<CheckReport, RunError> {
    let time_step = time_step(config)?;
    let dt = time_step.dt_s;
    let scene = scene_runner(config)?.check_quantities(config);
    let mut sim = Simulation::new(config)?;
    let particles = sim.particles().free_count();
    let kinematic_particles = sim.particles().len() - particles;
    let steps = config
        .scene
        .planned_duration(config)
        .map(|t| (t / dt).round() as u64);
    let (estimated_wall_time_s, calibrated_on) = match (steps, calibrate) {
        (Some(steps), true) => {
            sim.step();
            let start = Instant::now();
            sim.run(CALIBRATION_STEPS);
            (
                Some(start.elapsed().as_secs_f64() / CALIBRATION_STEPS as Real * steps as Real),
                Some("initial placement"),
            )
        }
        _ => (None, None),
    };
    let mut warnings = warnings;
    warnings.extend(time_step.warning.clone());
    Ok(CheckReport {
        particles,
        kinematic_particles,
        scene,
        dt_over_hertz: dt / time_step.hertz_time_s,
        time_step,
        steps,
        estimated_wall_time_s,
        calibrated_on,
        warnings,
    })
}

#[cfg(test)]
mod tests {
    use super::format_duration;

    #[test]
    fn durations_read_as_on_a_clock() {
        for (s, text) in [
            (7375.5, "2 h 03 min"),
            (7199.0, "2 h 00 min"),
            (3569.0, "59 min 29 s"),
            (3599.0, "1 h 00 min"),
            (250.0, "4 min 10 s"),
            (60.0, "1 min 00 s"),
            (12.34, "12.3 s"),
            (5e-3, "5e-3 s"),
        ] {
            assert_eq!(format_duration(s), text, "{s} s");
        }
    }
}
