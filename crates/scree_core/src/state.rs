//! The registry of a simulation's state: what a checkpoint holds.
//!
//! Every crate that inserts a resource carrying state that evolves during a run (particles,
//! clock, walls, neighbour list, contact history, samplers, a scene's run progress) registers
//! it here with [`register_state`] under a stable name. [`capture_state`] encodes each
//! registered resource in a portable binary encoding (MessagePack with named fields: big-endian
//! IEEE floats kept bit for bit, independent of the platform and of the backend that ran the
//! steps, and self-describing, so tagged and flattened config types such as walls encode as they
//! are and a field is found by its name) and
//! [`restore_state`] decodes them back
//! into a world built from the same config. Resources that the config alone determines (kernels,
//! broadphase settings, gravity) are rebuilt from the config and not stored. Because a scene
//! registers what it installs, a checkpoint holds exactly the state the scene's schedule has.

use bevy_ecs::prelude::*;
use serde::Serialize;
use serde::de::DeserializeOwned;

/// Encodes one registered resource of a world.
type SaveFn = fn(&World) -> Result<Vec<u8>, StateError>;
/// Decodes one registered resource into a world.
type LoadFn = fn(&mut World, &[u8]) -> Result<(), StateError>;

/// One registered piece of state.
struct StatePart {
    name: String,
    save: SaveFn,
    load: LoadFn,
}

/// Checks that restored parts agree with each other (lengths, indices in range).
type CheckFn = fn(&World) -> Result<(), String>;

/// The registered state of a world, in registration order (see [`register_state`]).
#[derive(Resource, Default)]
pub struct StateRegistry {
    parts: Vec<StatePart>,
    checks: Vec<(String, CheckFn)>,
}

/// Why state could not be captured or restored.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StateError {
    /// A part could not be encoded or decoded.
    #[error("state part `{part}`: {message}")]
    Encoding {
        /// The part's name.
        part: String,
        /// What went wrong.
        message: String,
    },
    /// A registered part is missing from the stored state.
    #[error("the stored state has no part `{0}`, which this scene's schedule needs")]
    Missing(String),
    /// The stored state holds a part this scene's schedule does not have.
    #[error("the stored state has a part `{0}` that this scene's schedule does not have")]
    Unexpected(String),
    /// Restored parts disagree with each other.
    #[error("state part `{part}` is inconsistent: {message}")]
    Inconsistent {
        /// The part's name.
        part: String,
        /// What disagrees.
        message: String,
    },
}

fn save_resource<R: Resource + Serialize>(world: &World) -> Result<Vec<u8>, StateError> {
    let resource = world
        .get_resource::<R>()
        .ok_or_else(|| StateError::Encoding {
            part: std::any::type_name::<R>().into(),
            message: "the resource is not in the world".into(),
        })?;
    rmp_serde::to_vec_named(resource).map_err(|e| StateError::Encoding {
        part: std::any::type_name::<R>().into(),
        message: e.to_string(),
    })
}

fn load_resource<R: Resource + DeserializeOwned>(
    world: &mut World,
    bytes: &[u8],
) -> Result<(), StateError> {
    let value: R = rmp_serde::from_slice(bytes).map_err(|e| StateError::Encoding {
        part: std::any::type_name::<R>().into(),
        message: e.to_string(),
    })?;
    world.insert_resource(value);
    Ok(())
}

/// Registers resource `R` of `world` as part of the simulation's state, under `name` (stable
/// across versions of the format: it names the part in checkpoints and error messages).
/// Registering the same name twice keeps the first registration.
pub fn register_state<R: Resource + Serialize + DeserializeOwned>(world: &mut World, name: &str) {
    let mut registry = world.get_resource_or_insert_with(StateRegistry::default);
    if registry.parts.iter().any(|p| p.name == name) {
        return;
    }
    registry.parts.push(StatePart {
        name: name.to_owned(),
        save: save_resource::<R>,
        load: load_resource::<R>,
    });
}

/// Registers a consistency check of part `name`, run by [`restore_state`] once every part is
/// restored: it returns what disagrees (a length, an index out of range), so that a damaged state
/// is refused instead of indexing out of bounds in the first step.
pub fn register_state_check(world: &mut World, name: &str, check: CheckFn) {
    let mut registry = world.get_resource_or_insert_with(StateRegistry::default);
    if !registry.checks.iter().any(|(n, _)| n == name) {
        registry.checks.push((name.to_owned(), check));
    }
}

/// Encodes every registered resource of `world`: `(name, bytes)` in registration order. Reads
/// the world only, so capturing never changes the state.
pub fn capture_state(world: &World) -> Result<Vec<(String, Vec<u8>)>, StateError> {
    let Some(registry) = world.get_resource::<StateRegistry>() else {
        return Ok(Vec::new());
    };
    registry
        .parts
        .iter()
        .map(|p| {
            (p.save)(world)
                .map(|bytes| (p.name.clone(), bytes))
                .map_err(|e| rename_part(e, &p.name))
        })
        .collect()
}

/// Replaces every registered resource of `world` by its stored value in `parts`. Every
/// registered part must be stored, and nothing else.
pub fn restore_state(world: &mut World, parts: &[(String, Vec<u8>)]) -> Result<(), StateError> {
    let loaders: Vec<(String, LoadFn)> = world
        .get_resource::<StateRegistry>()
        .map(|r| r.parts.iter().map(|p| (p.name.clone(), p.load)).collect())
        .unwrap_or_default();
    if let Some((name, _)) = parts
        .iter()
        .find(|(name, _)| !loaders.iter().any(|(n, _)| n == name))
    {
        return Err(StateError::Unexpected(name.clone()));
    }
    for (name, load) in loaders {
        let (_, bytes) = parts
            .iter()
            .find(|(n, _)| *n == name)
            .ok_or_else(|| StateError::Missing(name.clone()))?;
        load(world, bytes).map_err(|e| rename_part(e, &name))?;
    }
    let checks: Vec<(String, CheckFn)> = world
        .get_resource::<StateRegistry>()
        .map(|r| r.checks.clone())
        .unwrap_or_default();
    for (part, check) in checks {
        check(world).map_err(|message| StateError::Inconsistent { part, message })?;
    }
    Ok(())
}

/// Names an encoding error by the part's registered name rather than its Rust type.
fn rename_part(error: StateError, name: &str) -> StateError {
    match error {
        StateError::Encoding { message, .. } => StateError::Encoding {
            part: name.to_owned(),
            message,
        },
        other => other,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Resource, Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
    struct Counter(u64, f64);

    #[derive(Resource, Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
    struct Series(Vec<f64>);

    fn world() -> World {
        let mut w = World::new();
        w.insert_resource(Counter(3, 1.0 / 3.0));
        w.insert_resource(Series(vec![0.1, -2.5e-300, f64::MAX]));
        register_state::<Counter>(&mut w, "counter");
        register_state::<Series>(&mut w, "series");
        register_state::<Series>(&mut w, "series");
        w
    }

    #[test]
    fn round_trip_is_exact_and_complete() {
        let parts = capture_state(&world()).unwrap();
        assert_eq!(parts.len(), 2);
        let mut other = World::new();
        other.insert_resource(Counter(0, 0.0));
        other.insert_resource(Series(Vec::new()));
        register_state::<Counter>(&mut other, "counter");
        register_state::<Series>(&mut other, "series");
        restore_state(&mut other, &parts).unwrap();
        assert_eq!(*other.resource::<Counter>(), Counter(3, 1.0 / 3.0));
        assert_eq!(other.resource::<Series>().0, vec![0.1, -2.5e-300, f64::MAX]);
    }

    #[test]
    fn missing_extra_and_garbled_parts_are_refused() {
        let parts = capture_state(&world()).unwrap();
        let mut w = world();
        assert_eq!(
            restore_state(&mut w, &parts[..1]),
            Err(StateError::Missing("series".into()))
        );
        let mut extra = parts.clone();
        extra.push(("walls".into(), Vec::new()));
        assert_eq!(
            restore_state(&mut w, &extra),
            Err(StateError::Unexpected("walls".into()))
        );
        let garbled = vec![parts[0].clone(), ("series".into(), vec![0xff; 3])];
        match restore_state(&mut w, &garbled) {
            Err(StateError::Encoding { part, .. }) => assert_eq!(part, "series"),
            other => panic!("{other:?}"),
        }
    }
}
