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
            None => locate(document, e.path()),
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

/// Line and column in `document` of the value at `path`, or of its deepest ancestor written
/// there (a missing key: its table).
fn locate(document: &str, path: &Path) -> Location {
    let mut start = 0;
    if let Ok(root) = DeTable::parse(document) {
        let root = DeValue::Table(root.into_inner());
        let mut node = &root;
        for segment in path.iter() {
            let child = match (segment, node) {
                (Segment::Map { key }, DeValue::Table(t)) => {
                    t.iter().find(|(k, _)| k.get_ref() == key).map(|(_, v)| v)
                }
                (Segment::Seq { index }, DeValue::Array(a)) => a.get(*index),
                _ => None,
            };
            let Some(child) = child else { break };
            start = child.span().start;
            node = child.get_ref();
        }
    }
    let before = document.get(..start).unwrap_or("");
    Location::File {
        line: before.matches('\n').count() + 1,
        column: before.rsplit('\n').next().unwrap_or("").chars().count() + 1,
    }
}
