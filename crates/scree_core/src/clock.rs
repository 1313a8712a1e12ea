use bevy_ecs::prelude::Resource;

use crate::{Real, Vec3};

/// Simulation clock: the time step and how far the run has come.
#[derive(Resource, Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SimClock {
    /// Time step, s.
    pub dt: Real,
    /// Number of completed steps.
    pub step: u64,
    /// Simulated time, s: `origin_time + (step − origin_step) · dt`, kept as a product to avoid
    /// drift.
    pub time: Real,
    /// Step at which the current `dt` took effect (0 unless [`SimClock::set_dt`] changed it).
    origin_step: u64,
    /// Simulated time at `origin_step`, s.
    origin_time: Real,
}

impl SimClock {
    /// A clock at t = 0 with time step `dt` (s).
    pub fn new(dt: Real) -> Self {
        Self {
            dt,
            step: 0,
            time: 0.0,
            origin_step: 0,
            origin_time: 0.0,
        }
    }

    /// Advances the clock by one step.
    pub fn advance(&mut self) {
        self.step += 1;
        self.time = self.origin_time + (self.step - self.origin_step) as Real * self.dt;
    }

    /// Changes the time step to `dt` (s) from now on, keeping the step count and the time.
    pub fn set_dt(&mut self, dt: Real) {
        self.origin_step = self.step;
        self.origin_time = self.time;
        self.dt = dt;
    }
}

/// Gravitational acceleration applied to every particle, m/s².
#[derive(Resource, Debug, Clone, Copy, PartialEq)]
pub struct Gravity(pub Vec3);
