use bevy_ecs::prelude::Resource;

use crate::{Real, Vec3};

/// Simulation clock: the time step and how far the run has come.
#[derive(Resource, Debug, Clone, Copy, PartialEq)]
pub struct SimClock {
    /// Time step, s.
    pub dt: Real,
    /// Number of completed steps.
    pub step: u64,
    /// Simulated time, s (`step · dt`, kept as a product to avoid drift).
    pub time: Real,
}

impl SimClock {
    /// A clock at t = 0 with time step `dt` (s).
    pub fn new(dt: Real) -> Self {
        Self {
            dt,
            step: 0,
            time: 0.0,
        }
    }

    /// Advances the clock by one step.
    pub fn advance(&mut self) {
        self.step += 1;
        self.time = self.step as Real * self.dt;
    }
}

/// Gravitational acceleration applied to every particle, m/s².
#[derive(Resource, Debug, Clone, Copy, PartialEq)]
pub struct Gravity(pub Vec3);
