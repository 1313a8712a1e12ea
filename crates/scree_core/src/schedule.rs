use std::fmt;

use bevy_ecs::prelude::*;
use bevy_ecs::schedule::{ScheduleConfigs, SystemSet};
use bevy_ecs::system::ScheduleSystem;

/// The phases of one time step, in order. Every system of a step belongs to exactly one.
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum StepSystems {
    /// Neighbour search: cell list, Verlet skin check, re-sorting for locality.
    Broadphase,
    /// Particle–particle contact forces and torques.
    Contact,
    /// Wall motion and particle–wall contact forces.
    Wall,
    /// Time integration (leap-frog) and gravity.
    Integrate,
    /// Measurements; runs only on output steps (see [`SampleSystems`]).
    Sample,
}

impl StepSystems {
    /// All sets in execution order.
    pub const ALL: [StepSystems; 5] = [
        StepSystems::Broadphase,
        StepSystems::Contact,
        StepSystems::Wall,
        StepSystems::Integrate,
        StepSystems::Sample,
    ];
}

/// When the [`StepSystems::Sample`] set runs: every `every_steps` steps (0 = never).
#[derive(Resource, Debug, Clone, Copy, PartialEq, Eq)]
pub struct SampleSystems {
    /// Output interval in steps; 0 disables sampling.
    pub every_steps: u64,
}

/// A strict position in the step: systems run in the order they were added within their set.
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash)]
struct Slot(StepSystems, usize);

/// The systems a scene installed, per set, in execution order: what `scree schedule` prints.
#[derive(Resource, Debug, Clone, Default, PartialEq, Eq)]
pub struct ScheduleManifest {
    /// (set, short system name) in execution order.
    pub systems: Vec<(StepSystems, String)>,
}

impl fmt::Display for ScheduleManifest {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for set in StepSystems::ALL {
            writeln!(f, "{set:?}:")?;
            let mut any = false;
            for (_, name) in self.systems.iter().filter(|(s, _)| *s == set) {
                writeln!(f, "  {name}")?;
                any = true;
            }
            if !any {
                writeln!(f, "  (none)")?;
            }
        }
        Ok(())
    }
}

/// Builds the step [`Schedule`] from the scene: each crate adds only the systems the scene needs,
/// and the builder keeps a [`ScheduleManifest`] of exactly what was added.
pub struct ScheduleBuilder {
    schedule: Schedule,
    manifest: ScheduleManifest,
    counts: [usize; 5],
}

impl Default for ScheduleBuilder {
    fn default() -> Self {
        Self::new()
    }
}

impl ScheduleBuilder {
    /// An empty step schedule with the five sets chained in order; the sample set runs only on
    /// output steps.
    pub fn new() -> Self {
        let mut schedule = Schedule::default();
        schedule.configure_sets(
            (
                StepSystems::Broadphase,
                StepSystems::Contact,
                StepSystems::Wall,
                StepSystems::Integrate,
                StepSystems::Sample.run_if(sample_due),
            )
                .chain(),
        );
        Self {
            schedule,
            manifest: ScheduleManifest::default(),
            counts: [0; 5],
        }
    }

    /// Adds `system` to `set`, after every system added to that set before it.
    pub fn add<S, M>(&mut self, set: StepSystems, system: S) -> &mut Self
    where
        S: IntoScheduleConfigs<ScheduleSystem, M>,
    {
        let name = short_type_name::<S>();
        let k = self.counts[set as usize];
        let configs: ScheduleConfigs<ScheduleSystem> =
            system.into_configs().in_set(set).in_set(Slot(set, k));
        if k > 0 {
            self.schedule
                .configure_sets(Slot(set, k - 1).before(Slot(set, k)));
        }
        self.schedule.add_systems(configs);
        self.counts[set as usize] += 1;
        self.manifest.systems.push((set, name));
        self
    }

    /// The systems added so far.
    pub fn manifest(&self) -> &ScheduleManifest {
        &self.manifest
    }

    /// The finished schedule and its manifest.
    pub fn finish(self) -> (Schedule, ScheduleManifest) {
        (self.schedule, self.manifest)
    }
}

/// The type name of `T` without module paths (`compute_pair_forces<ZhouKernel>`): how systems
/// are named in the [`ScheduleManifest`].
pub fn short_type_name<T>() -> String {
    disqualified::ShortName(std::any::type_name::<T>()).to_string()
}

/// Run condition of the sample set: true on steps that are multiples of the output interval.
fn sample_due(clock: Res<crate::SimClock>, sampling: Option<Res<SampleSystems>>) -> bool {
    sampling.is_some_and(|s| s.every_steps > 0 && clock.step.is_multiple_of(s.every_steps))
}
