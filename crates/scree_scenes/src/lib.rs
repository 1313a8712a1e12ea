//! The scene kinds of scree, each registered under its `[scene] type` name.
//!
//! - [`impact`] (`type = "impact"`): one binary collision, sphere–wall or sphere–sphere, at a given
//!   speed, angle and spin; `scree impact` reports what theory predicts (overlap, force, duration,
//!   restitution, rebound spin and angle). The verification scene of the contact laws.
//! - [`drum`] (`type = "drum"`): the horizontal rotating drum of Qi et al. (2015), scree's main
//!   job; `scree run` fills, settles, spins it up, samples the time-averaged velocity field and
//!   writes the flow metrics and plots.
//! - [`settling_box`] (`type = "box"`): spheres settling under gravity in a box with walls or
//!   periodic sides; the throughput and determinism scene.

pub mod drum;
pub mod impact;
pub mod settling_box;

pub use drum::{
    DrumScene,
    run::{DrumOutcome, DrumPhase, DrumSummary, RunOptions, resume_drum, run_drum},
};
pub use impact::{ImpactReport, ImpactScene, ImpactTarget, run_impact};
pub use settling_box::SettlingBox;
