//! Health checks of a running simulation: what stops a run that blows up, and what it says.
//!
//! A scene's runner calls [`Simulation::check_health`] between chunks of steps (the drum and the
//! box 200 times per phase). It fails on the first of these, in this order, naming the particle
//! (or the pair), the step and the cause:
//! - a position, velocity or spin that is not finite (NaN or infinite);
//! - a speed above the scene's limit ([`HealthLimits::max_speed_m_s`]);
//! - an overlap, sphere–sphere or sphere–wall, above [`OVERLAP_LIMIT_FACTOR`] times the Hertz
//!   overlap at the scene's impact speed ([`hertz_overlap`]);
//! - a jump in kinetic energy: above [`KINETIC_ENERGY_JUMP`] times its value at the previous
//!   check plus the energy of every free sphere moving at the impact speed (which a bed that
//!   starts at rest, or a drum spinning up, never exceeds).
//!
//! A particle outside the domain is the scene's own check (the drum's spheres must stay inside
//! it). Each passed check updates the [`HealthRecord`], part of the checkpointed state, so that
//! the summary reports the peak overlap and kinetic energy of a run, resumed or not.

use bevy_ecs::prelude::Resource;
use scree_broadphase::NeighborList;
use scree_config::SceneConfig;
use scree_core::{Particles, Real, format_number, format_vector};
use serde::{Deserialize, Serialize};

use crate::{RunError, Simulation};

/// An overlap above this many Hertz overlaps at the impact speed stops a run, dimensionless: a
/// collision about seven times faster than the fastest the scene expects (δ ∝ v^(4/5)), or a
/// contact crushed far beyond it. Healthy runs stay below three: the small drum's flowing layer,
/// where spheres meet at up to 2.5 ωR (above the drum's impact speed), reaches 2.0 to 2.3
/// (`docs/speed-accuracy.md`); three is the stability criterion of the extremes study, five the
/// point where a run is stopped.
pub const OVERLAP_LIMIT_FACTOR: Real = 5.0;

/// Growth of the kinetic energy between two checks that stops a run, dimensionless (beyond the
/// floor of every free sphere at the impact speed).
pub const KINETIC_ENERGY_JUMP: Real = 10.0;

/// The Hertz collision time over the maximum overlap divided by the impact speed, t_c·v/δ_max,
/// dimensionless: 2 ∫₀¹ dx/√(1 − x^(5/2)) = 2.9432 for Hertz (Johnson 1985, §11.4); π for a
/// linear spring, whose overlap this overstates by 7 %.
const HERTZ_TIME_OVER_OVERLAP: Real = 2.9432;

/// Largest overlap, m, of a Hertz collision of the largest spheres of `config` at `speed` (m/s):
/// the larger of a sphere–sphere and a sphere–wall impact, from the contact law's collision time.
pub fn hertz_overlap(config: &SceneConfig, speed: Real) -> Real {
    let d = config.particles.max_diameter();
    let m = config.particles.density * std::f64::consts::PI / 6.0 * d.powi(3);
    let pair = config.contact.collision_time(0.5 * m, 0.25 * d, speed);
    let wall = config.contact.collision_time(m, 0.5 * d, speed);
    speed * pair.max(wall) / HERTZ_TIME_OVER_OVERLAP
}

/// The bounds a healthy run stays within.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HealthLimits {
    /// Fastest speed a sphere may have, m/s.
    pub max_speed_m_s: Real,
    /// Hertz overlap at the scene's impact speed, m ([`hertz_overlap`]).
    pub hertz_overlap_m: Real,
    /// Kinetic energy of every free sphere moving at the impact speed, J: the floor of the
    /// kinetic-energy jump.
    pub kinetic_energy_floor_j: Real,
}

impl HealthLimits {
    /// The limits of `config`'s scene for the spheres of `particles`, with `max_speed` (m/s) the
    /// scene's speed limit.
    pub fn new(config: &SceneConfig, particles: &Particles, max_speed: Real) -> Self {
        let speed = config.scene.impact_speed(config);
        let mass: Real = particles
            .velocity
            .iter()
            .filter(|v| v.w != 0.0)
            .map(|v| 1.0 / v.w)
            .sum();
        Self {
            max_speed_m_s: max_speed,
            hertz_overlap_m: hertz_overlap(config, speed),
            kinetic_energy_floor_j: 0.5 * mass * speed * speed,
        }
    }

    /// Largest overlap allowed, m.
    pub fn max_overlap_m(&self) -> Real {
        OVERLAP_LIMIT_FACTOR * self.hertz_overlap_m
    }
}

/// What the checks of a run have seen so far: part of the checkpointed state.
#[derive(Resource, Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct HealthRecord {
    /// Checks passed.
    pub checks: u64,
    /// Largest overlap seen at a check, m.
    pub peak_overlap_m: Real,
    /// Step of that check.
    pub peak_overlap_step: u64,
    /// Simulated time of that check, s.
    pub peak_overlap_time_s: Real,
    /// Largest kinetic energy of the free spheres seen at a check, J.
    pub peak_kinetic_energy_j: Real,
    /// Kinetic energy at the latest check, J (none before the first).
    pub last_kinetic_energy_j: Option<Real>,
}

/// The health of a finished run, as its summary reports it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HealthReport {
    /// Checks passed.
    pub checks: u64,
    /// Hertz overlap at the scene's impact speed, m.
    pub hertz_overlap_m: Real,
    /// Largest overlap allowed, m ([`OVERLAP_LIMIT_FACTOR`] × `hertz_overlap_m`).
    pub overlap_limit_m: Real,
    /// Largest overlap seen at a check, m.
    pub peak_overlap_m: Real,
    /// `peak_overlap_m` / `hertz_overlap_m`, dimensionless.
    pub peak_overlap_over_hertz: Real,
    /// Simulated time of the check that saw `peak_overlap_m`, s.
    pub peak_overlap_time_s: Real,
    /// Largest kinetic energy of the free spheres seen at a check, J.
    pub peak_kinetic_energy_j: Real,
}

/// The largest overlap in a state, m, and what it is between.
struct PeakOverlap {
    overlap: Real,
    /// Slot of the sphere, and the slot of its partner (`None` for a wall, then `wall`).
    slot: usize,
    partner: Option<usize>,
    wall: usize,
}

/// The largest sphere–sphere (over the neighbour list's candidate pairs) and sphere–wall overlap
/// of the state; the first in slot order among equals.
fn peak_overlap(sim: &Simulation) -> PeakOverlap {
    let p = sim.particles();
    let mut peak = PeakOverlap {
        overlap: 0.0,
        slot: 0,
        partner: None,
        wall: 0,
    };
    if let Some(list) = sim.world.get_resource::<NeighborList>() {
        for k in 0..list.len() {
            let (i, j) = (list.i[k] as usize, list.j[k] as usize);
            let (xi, xj) = (p.position[i], p.position[j]);
            let gap = (xi.truncate() - xj.truncate() - list.shift_of(k)).length();
            let overlap = xi.w + xj.w - gap;
            if overlap > peak.overlap {
                peak = PeakOverlap {
                    overlap,
                    slot: i,
                    partner: Some(j),
                    wall: 0,
                };
            }
        }
    }
    for (w, wall) in sim.walls().walls.iter().enumerate() {
        for (slot, x) in p.position.iter().enumerate() {
            if p.is_kinematic(slot) {
                continue;
            }
            if let Some(c) = wall.contact(x.truncate(), x.w)
                && c.overlap > peak.overlap
            {
                peak = PeakOverlap {
                    overlap: c.overlap,
                    slot,
                    partner: None,
                    wall: w,
                };
            }
        }
    }
    peak
}

impl Simulation {
    /// Checks that the state is physical (see the [module](self) documentation) and records the
    /// check in the [`HealthRecord`]. On failure, names the particle, the step and the cause,
    /// and suggests what to change.
    pub fn check_health(&mut self, limits: &HealthLimits) -> Result<(), RunError> {
        self.sync()?;
        let clock = self.clock();
        let dt = format_number(clock.dt);
        let diverged = |diagnosis: String| RunError::Diverged {
            step: clock.step,
            time: clock.time,
            diagnosis,
        };
        let p = self.particles();
        let speed = |v: &scree_core::Vec4| v.truncate().length();
        let not_finite = (0..p.len()).find(|&s| {
            !(p.position[s].truncate().is_finite()
                && p.velocity[s].truncate().is_finite()
                && p.angular_velocity[s].truncate().is_finite())
        });
        if let Some(s) = not_finite {
            return Err(diverged(format!(
                "particle {} is not finite (position {} m, velocity {} m/s, spin {} rad/s): NaN or overflow; the time step dt = {dt} s is probably too large for the contact stiffness: lower `time.dt`",
                p.id[s],
                format_vector(p.position[s].truncate()),
                format_vector(p.velocity[s].truncate()),
                format_vector(p.angular_velocity[s].truncate())
            )));
        }
        if let Some(s) = (0..p.len()).find(|&s| speed(&p.velocity[s]) > limits.max_speed_m_s) {
            return Err(diverged(format!(
                "particle {} at {} m moves at {} m/s, above the scene's limit of {} m/s; the time step dt = {dt} s is probably too large for the contact stiffness: lower `time.dt`",
                p.id[s],
                format_vector(p.position[s].truncate()),
                format_number(speed(&p.velocity[s])),
                format_number(limits.max_speed_m_s)
            )));
        }
        let peak = peak_overlap(self);
        if peak.overlap > limits.max_overlap_m() {
            let with = match peak.partner {
                Some(j) => format!("particle {}", p.id[j]),
                None => format!("wall {}", self.walls().walls[peak.wall].name),
            };
            return Err(diverged(format!(
                "particle {} overlaps {with} by {} m, {:.1} times the Hertz overlap at the scene's impact speed ({} m; the limit is {OVERLAP_LIMIT_FACTOR} times): the contact is too soft for the impacts, or dt = {dt} s too large; stiffen the contact or lower `time.dt`",
                p.id[peak.slot],
                format_number(peak.overlap),
                peak.overlap / limits.hertz_overlap_m,
                format_number(limits.hertz_overlap_m)
            )));
        }
        let energy = p.kinetic_energy();
        let record = self.world.resource::<HealthRecord>();
        if let Some(before) = record.last_kinetic_energy_j {
            let bound = KINETIC_ENERGY_JUMP * before + limits.kinetic_energy_floor_j;
            if energy > bound {
                let fastest = (0..p.len())
                    .filter(|&s| !p.is_kinematic(s))
                    .max_by(|&a, &b| speed(&p.velocity[a]).total_cmp(&speed(&p.velocity[b])))
                    .unwrap_or(0);
                return Err(diverged(format!(
                    "the kinetic energy jumped from {} J to {} J since the previous check (the bound is {KINETIC_ENERGY_JUMP} times it plus {} J, every sphere at the impact speed); the fastest is particle {} at {} m/s; the time step dt = {dt} s is probably too large: lower `time.dt`",
                    format_number(before),
                    format_number(energy),
                    format_number(limits.kinetic_energy_floor_j),
                    p.id[fastest],
                    format_number(speed(&p.velocity[fastest]))
                )));
            }
        }
        let mut record = self.world.resource_mut::<HealthRecord>();
        record.checks += 1;
        if peak.overlap > record.peak_overlap_m {
            record.peak_overlap_m = peak.overlap;
            record.peak_overlap_step = clock.step;
            record.peak_overlap_time_s = clock.time;
        }
        record.peak_kinetic_energy_j = record.peak_kinetic_energy_j.max(energy);
        record.last_kinetic_energy_j = Some(energy);
        Ok(())
    }

    /// The health of the run so far, against `limits`.
    pub fn health_report(&self, limits: &HealthLimits) -> HealthReport {
        let record = self.world.resource::<HealthRecord>();
        HealthReport {
            checks: record.checks,
            hertz_overlap_m: limits.hertz_overlap_m,
            overlap_limit_m: limits.max_overlap_m(),
            peak_overlap_m: record.peak_overlap_m,
            peak_overlap_over_hertz: record.peak_overlap_m / limits.hertz_overlap_m,
            peak_overlap_time_s: record.peak_overlap_time_s,
            peak_kinetic_energy_j: record.peak_kinetic_energy_j,
        }
    }
}
