use std::fmt;

use bevy_ecs::world::World;
use scree_broadphase::PeriodicBox;
use scree_core::{ConfigResult, Particles, Real, StepSchedule, Vec3};
use scree_walls::{GluedParticles, Wall};

use crate::SceneConfig;

/// A kind of scene: the `[scene]` table, chosen by its `type` key.
///
/// Implement it on a `#[serde(deny_unknown_fields)]` struct with
/// `#[typetag::serde(name = "your_scene")]` and register a [`SceneRegistration`] of the same name.
#[typetag::serde(tag = "type")]
pub trait Scene: fmt::Debug + Send + Sync {
    /// Checks the scene's keys against the rest of the config; returns warnings.
    fn validate(&self, config: &SceneConfig) -> ConfigResult<Vec<String>>;

    /// Builds the initial state: particles, walls, gravity and periodic axes.
    fn setup(&self, config: &SceneConfig) -> ConfigResult<SceneSetup>;

    /// The largest relative speed at which particles are expected to meet, m/s: sets the Hertz
    /// collision time that the time step must resolve.
    fn impact_speed(&self, config: &SceneConfig) -> Real;

    /// A finer time step than the automatic one that the scene needs when `[time] dt` is
    /// absent, s (an impact resolved for verification); by default none (infinite): the
    /// automatic step of the stability bounds.
    fn default_dt(&self, _config: &SceneConfig) -> Real {
        Real::INFINITY
    }

    /// How many particles the scene makes (known once [`Scene::validate`] has passed), and
    /// the key that sets it.
    fn particle_count(&self, config: &SceneConfig) -> ParticleCount;

    /// Simulated time a full run of the scene covers, s, when the scene runs for a set time.
    fn planned_duration(&self, config: &SceneConfig) -> Option<Real>;

    /// Adds the scene's measurement systems to [`StepSystems::Sample`](scree_core::StepSystems) and their resources to
    /// the world. Scenes that measure from outside the step add none (the default).
    fn install_samplers(
        &self,
        _config: &SceneConfig,
        _schedule: &mut StepSchedule,
        _world: &mut World,
    ) {
    }
}

/// Initial state of a scene.
#[derive(Debug, Clone, Default)]
pub struct SceneSetup {
    /// The particles, with their initial velocities.
    pub particles: Particles,
    /// The walls (validated).
    pub walls: Vec<Wall>,
    /// Gravitational acceleration, m/s².
    pub gravity: Vec3,
    /// Periodic axes.
    pub periodic: PeriodicBox,
    /// Kinematic particles glued to walls (indices into the scene's walls; none by default).
    pub glued: GluedParticles,
}

/// The number of particles of a scene and the key that sets it (for messages).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ParticleCount {
    /// Number of particles.
    pub particles: usize,
    /// Key path that sets it, e.g. `scene.particles`.
    pub key: &'static str,
}

/// One entry of the scene registry, submitted by each scene kind with `inventory::submit!`.
#[derive(Debug)]
pub struct SceneRegistration {
    /// The `type` name, snake_case, identical to the typetag name.
    pub name: &'static str,
    /// One line on what the scene is.
    pub summary: &'static str,
}

inventory::collect!(SceneRegistration);

/// Every registered scene kind, sorted by name.
pub fn registered_scenes() -> Vec<&'static SceneRegistration> {
    let mut scenes: Vec<_> = inventory::iter::<SceneRegistration>.into_iter().collect();
    scenes.sort_by_key(|s| s.name);
    scenes
}
