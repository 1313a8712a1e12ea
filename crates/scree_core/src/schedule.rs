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
    /// Measurements; runs only on output steps.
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

/// The step: one bevy [`Schedule`] per [`StepSystems`] set, run in set order, built from the
/// scene. Each crate adds only the systems the scene needs, and a [`ScheduleManifest`] records
/// exactly what was added. Keeping the sets apart lets the driver run the sample set only on
/// output steps and time each set on its own.
pub struct StepSchedule {
    sets: [Schedule; 5],
    manifest: ScheduleManifest,
    counts: [usize; 5],
}

impl Default for StepSchedule {
    fn default() -> Self {
        Self::new()
    }
}

/// Wall-clock seconds spent per set, for `scree bench`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SetTimes {
    /// Seconds per set, indexed by `StepSystems as usize`.
    pub seconds: [f64; 5],
}

impl StepSchedule {
    /// Empty schedules, one per set.
    pub fn new() -> Self {
        Self {
            sets: std::array::from_fn(|_| Schedule::default()),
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
        let schedule = &mut self.sets[set as usize];
        let configs: ScheduleConfigs<ScheduleSystem> =
            system.into_configs().in_set(set).in_set(Slot(set, k));
        if k > 0 {
            schedule.configure_sets(Slot(set, k - 1).before(Slot(set, k)));
        }
        schedule.add_systems(configs);
        self.counts[set as usize] += 1;
        self.manifest.systems.push((set, name));
        self
    }

    /// The systems added so far, per set.
    pub fn manifest(&self) -> &ScheduleManifest {
        &self.manifest
    }

    /// Runs one step: every set in order, the sample set only when `sample` is true. With
    /// `times`, adds each set's wall-clock time to it.
    pub fn run(&mut self, world: &mut World, sample: bool, mut times: Option<&mut SetTimes>) {
        for set in StepSystems::ALL {
            if set == StepSystems::Sample && !sample {
                continue;
            }
            let start = times.as_ref().map(|_| std::time::Instant::now());
            self.sets[set as usize].run(world);
            if let (Some(t), Some(start)) = (times.as_deref_mut(), start) {
                t.seconds[set as usize] += start.elapsed().as_secs_f64();
            }
        }
    }
}

/// The type name of `T` without module paths (`compute_pair_loads<ZhouKernel>`): how systems
/// are named in the [`ScheduleManifest`].
pub fn short_type_name<T>() -> String {
    disqualified::ShortName(std::any::type_name::<T>()).to_string()
}
