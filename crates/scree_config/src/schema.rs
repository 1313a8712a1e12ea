//! Deserializing a scene with the full key path and the place of every refused value.
//!
//! serde_path_to_error records the path down to a refused value, except inside a table that is
//! buffered whole before its type is known. typetag buffers an internally tagged table unless its
//! tag comes first, and hands the rest of the table straight to the chosen type when it does; so
//! [`deserialize`] moves the tag of each of [`TAGGED_TABLES`] to the front (tables keep the
//! file's order: toml's `preserve_order`). scree's own tagged tables (`[particles.size]`,
//! `[[walls]]`) deserialize through plain structs for the same reason. The path is then looked up
//! in the spanned document for the line and column, unless a `--set` override gave the value.

use scree_core::{ConfigError, ConfigResult, Location};
use serde::de::DeserializeOwned;
use serde_path_to_error::{Path, Segment};
use toml::de::{DeTable, DeValue};

use crate::overrides::split_override;

/// The internally tagged tables of a scene file and their tags: `[scene] type`, `[contact] model`.
pub(crate) const TAGGED_TABLES: [(&str, &str); 2] = [("scene", "type"), ("contact", "model")];

/// Deserializes `table`, parsed from `document` and then changed by `overrides`; a refused value
/// is a [`ConfigError::Schema`] with its full key path and where it was given.
pub(crate) fn deserialize<T: DeserializeOwned>(
    mut table: toml::Table,
    document: &str,
    overrides: &[String],
) -> ConfigResult<T> {
    for (section, tag) in TAGGED_TABLES {
        if let Some(toml::Value::Table(t)) = table.get_mut(section) {
            tag_first(t, tag);
        }
    }
    serde_path_to_error::deserialize(toml::Value::Table(table)).map_err(|e| {
        let key = match e.path().to_string() {
            p if p == "." => "top level".to_string(),
            p => p,
        };
        let set_here = |o: &&String| {
            split_override(o).is_some_and(|(k, _)| {
                key == k || key.starts_with(&format!("{k}.")) || key.starts_with(&format!("{k}["))
            })
        };
        let at = match overrides.iter().find(set_here) {
            Some(o) => Location::Override(o.clone()),
            None => locate(document, &segments_of(e.path())),
        };
        // toml appends the key it was reading (`\n\nin `diameter``); the path says it in full.
        let message = e.into_inner().message().to_string();
        ConfigError::Schema {
            key,
            message: message.split("\n\n").next().unwrap_or_default().to_string(),
            at,
        }
    })
}

/// Moves `tag` to the front of `table`, keeping the order of the other keys.
fn tag_first(table: &mut toml::Table, tag: &str) {
    let Some(value) = table.remove(tag) else {
        return;
    };
    let rest = std::mem::take(table);
    table.insert(tag.to_string(), value);
    table.extend(rest);
}

/// One step of a key path: a table key or an array index.
enum Step {
    Key(String),
    Index(usize),
}

fn segments_of(path: &Path) -> Vec<Step> {
    path.iter()
        .filter_map(|segment| match segment {
            Segment::Map { key } => Some(Step::Key(key.clone())),
            Segment::Seq { index } => Some(Step::Index(*index)),
            _ => None,
        })
        .collect()
}

/// The steps of a dotted key as errors write it (`walls[1].radius`), `None` when it is not one
/// (several keys, words).
fn steps_of_key(key: &str) -> Option<Vec<Step>> {
    let mut steps = Vec::new();
    for part in key.split('.') {
        let (name, rest) = part.split_once('[').unwrap_or((part, ""));
        if name.is_empty() || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
            return None;
        }
        steps.push(Step::Key(name.to_string()));
        for index in rest.split('[').filter(|i| !i.is_empty()) {
            steps.push(Step::Index(index.trim_end_matches(']').parse().ok()?));
        }
    }
    Some(steps)
}

/// Where the value of a refused `key` was given: the `--set` override that set it, or its line
/// and column in `document` when the file holds it; `None` when neither does.
pub(crate) fn locate_key(document: &str, overrides: &[String], key: &str) -> Option<Location> {
    let set_here = |o: &&String| {
        split_override(o).is_some_and(|(k, _)| key == k || key.starts_with(&format!("{k}.")))
    };
    if let Some(o) = overrides.iter().find(set_here) {
        return Some(Location::Override(o.clone()));
    }
    let (start, complete) = walk(document, &steps_of_key(key)?);
    complete.then(|| position(document, start))
}

/// Line and column in `document` of the value at `steps`, or of its deepest ancestor written
/// there (a missing key: its table).
fn locate(document: &str, steps: &[Step]) -> Location {
    position(document, walk(document, steps).0)
}

/// The byte offset of the value at `steps` in `document`, or of its deepest ancestor written
/// there, and whether every step was found.
fn walk(document: &str, steps: &[Step]) -> (usize, bool) {
    let Ok(root) = DeTable::parse(document) else {
        return (0, false);
    };
    let root = DeValue::Table(root.into_inner());
    let mut node = &root;
    let mut start = 0;
    for step in steps {
        let child = match (step, node) {
            (Step::Key(key), DeValue::Table(t)) => {
                t.iter().find(|(k, _)| k.get_ref() == key).map(|(_, v)| v)
            }
            (Step::Index(i), DeValue::Array(a)) => a.get(*i),
            _ => None,
        };
        let Some(child) = child else {
            return (start, false);
        };
        start = child.span().start;
        node = child.get_ref();
    }
    (start, true)
}

/// The line and column (from 1, in characters) of byte offset `start` of `document`.
fn position(document: &str, start: usize) -> Location {
    let before = document.get(..start).unwrap_or("");
    Location::File {
        line: before.matches('\n').count() + 1,
        column: before.rsplit('\n').next().unwrap_or("").chars().count() + 1,
    }
}
