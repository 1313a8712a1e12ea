//! Hostile input never panics: every shipped scene file under `configs/`, mutated (values
//! replaced by other types and extreme numbers, tables renamed, swapped or deleted, keys
//! duplicated, bytes inserted, text truncated) and given mutated `--set` overrides, is either
//! loaded or refused with an `Err`, through `SceneConfig::from_toml` and the file loader
//! `scree_config::load`. A scene that loads and is small builds its simulation without panicking.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::Path;

// Scene kinds and contact laws register through inventory: name their crates so none is dropped.
use scree_plugins as _;
use scree_tests as _;

use proptest::prelude::*;
use scree_config::SceneConfig;

/// Largest scene whose simulation the test builds, particles (filling is cheap below this).
const MAX_BUILT_PARTICLES: usize = 3000;

/// Values put in place of others, as TOML text: other types, extreme and non-finite numbers.
const HOSTILE: &[&str] = &[
    "\"wide\"",
    "\"\"",
    "-1",
    "0",
    "-0.0",
    "1e-300",
    "-1e300",
    "1e300",
    "1e10",
    "9223372036854775807",
    "-9223372036854775808",
    "nan",
    "inf",
    "-inf",
    "true",
    "[]",
    "[1.0, 2.0, 3.0]",
    "[nan, inf, -inf]",
    "[\"x\", 1]",
    "{}",
    "{ a = 1 }",
    "{ type = \"drum\" }",
    "1979-05-27T07:32:00Z",
];

/// The shipped scene files' texts (study files left out: they are no scenes).
fn shipped() -> Vec<String> {
    let files = scree_tests::scene_files();
    assert!(files.len() >= 10, "configs/ holds {} files", files.len());
    files
        .iter()
        .map(|f| std::fs::read_to_string(f).expect("readable config"))
        .collect()
}

/// The dotted paths of every key of `table` (tables included), depth first.
fn key_paths(table: &toml::Table, prefix: &str, out: &mut Vec<String>) {
    for (k, v) in table {
        let path = if prefix.is_empty() {
            k.clone()
        } else {
            format!("{prefix}.{k}")
        };
        out.push(path.clone());
        if let toml::Value::Table(t) = v {
            key_paths(t, &path, out);
        }
    }
}

/// The table holding the last key of `path`, and that key.
fn parent<'t>(table: &'t mut toml::Table, path: &str) -> Option<(&'t mut toml::Table, String)> {
    let mut keys: Vec<&str> = path.split('.').collect();
    let last = keys.pop()?.to_string();
    let mut node = table;
    for k in keys {
        node = node.get_mut(k)?.as_table_mut()?;
    }
    Some((node, last))
}

/// One TOML value from [`HOSTILE`].
fn hostile(index: usize) -> toml::Value {
    let text = format!("v = {}", HOSTILE[index % HOSTILE.len()]);
    text.parse::<toml::Table>()
        .expect("hostile values are TOML")["v"]
        .clone()
}

/// One change to a scene file.
#[derive(Debug, Clone)]
enum Mutation {
    /// Key number `a` (of all key paths) takes hostile value `b`.
    Replace(usize, usize),
    /// Key number `a` is deleted.
    Delete(usize),
    /// Key number `a` is renamed to key number `b`'s last name (or `b` is appended).
    Rename(usize, usize),
    /// Keys number `a` and `b` swap their values.
    Swap(usize, usize),
    /// Line `a` of the text is written twice (a duplicated key or table).
    DuplicateLine(usize),
    /// Bytes inserted at `a` (a fraction of the text, per mille).
    Insert(usize, Vec<u8>),
    /// The text cut at `a` per mille of its length.
    Truncate(usize),
}

/// `text` with `mutations` applied: the table changes first, then the text changes.
fn mutate(text: &str, mutations: &[Mutation]) -> String {
    let mut table: toml::Table = text.parse().expect("shipped configs parse");
    for m in mutations {
        let mut paths = Vec::new();
        key_paths(&table, "", &mut paths);
        let path = |i: usize| paths[i % paths.len()].clone();
        match *m {
            Mutation::Replace(a, b) => {
                if let Some((t, k)) = parent(&mut table, &path(a)) {
                    t.insert(k, hostile(b));
                }
            }
            Mutation::Delete(a) => {
                if let Some((t, k)) = parent(&mut table, &path(a)) {
                    t.remove(&k);
                }
            }
            Mutation::Rename(a, b) => {
                let new = path(b).rsplit('.').next().unwrap_or("x").to_string();
                if let Some((t, k)) = parent(&mut table, &path(a))
                    && let Some(v) = t.remove(&k)
                {
                    let name = if new == k { format!("{k}{b}") } else { new };
                    t.insert(name, v);
                }
            }
            Mutation::Swap(a, b) => {
                let (pa, pb) = (path(a), path(b));
                if pa.starts_with(&pb) || pb.starts_with(&pa) {
                    continue;
                }
                let va = parent(&mut table, &pa).and_then(|(t, k)| t.get(&k).cloned());
                let vb = parent(&mut table, &pb).and_then(|(t, k)| t.get(&k).cloned());
                if let (Some(va), Some(vb)) = (va, vb) {
                    if let Some((t, k)) = parent(&mut table, &pa) {
                        t.insert(k, vb);
                    }
                    if let Some((t, k)) = parent(&mut table, &pb) {
                        t.insert(k, va);
                    }
                }
            }
            _ => {}
        }
    }
    let mut text = toml::to_string(&table).expect("tables serialise");
    for m in mutations {
        match m {
            Mutation::DuplicateLine(a) => {
                let mut lines: Vec<&str> = text.lines().collect();
                if !lines.is_empty() {
                    let i = a % lines.len();
                    lines.insert(i, lines[i]);
                }
                text = lines.join("\n");
            }
            Mutation::Insert(a, bytes) => {
                let at = floor_char_boundary(&text, a * text.len() / 1000);
                let inserted = String::from_utf8_lossy(bytes);
                text.insert_str(at, &inserted);
            }
            Mutation::Truncate(a) => {
                let at = floor_char_boundary(&text, a * text.len() / 1000);
                text.truncate(at);
            }
            _ => {}
        }
    }
    text
}

/// The largest char boundary of `s` at or below `i`.
fn floor_char_boundary(s: &str, i: usize) -> usize {
    (0..=i.min(s.len()))
        .rev()
        .find(|&k| s.is_char_boundary(k))
        .unwrap_or(0)
}

fn mutation() -> impl Strategy<Value = Mutation> {
    let n = 0..1000usize;
    prop_oneof![
        4 => (n.clone(), n.clone()).prop_map(|(a, b)| Mutation::Replace(a, b)),
        1 => n.clone().prop_map(Mutation::Delete),
        1 => (n.clone(), n.clone()).prop_map(|(a, b)| Mutation::Rename(a, b)),
        1 => (n.clone(), n.clone()).prop_map(|(a, b)| Mutation::Swap(a, b)),
        1 => n.clone().prop_map(Mutation::DuplicateLine),
        1 => (n.clone(), proptest::collection::vec(any::<u8>(), 1..8))
            .prop_map(|(a, b)| Mutation::Insert(a, b)),
        1 => n.prop_map(Mutation::Truncate),
    ]
}

/// A `--set` override: a key of the file (or a made-up one) and a hostile or random value.
fn set_override() -> impl Strategy<Value = (usize, Option<String>, usize, Option<String>)> {
    (
        0..1000usize,
        proptest::option::weighted(0.2, "[a-z.\\[\\]0-9=]{0,12}"),
        0..1000usize,
        proptest::option::weighted(0.3, "\\PC{0,10}"),
    )
}

/// Loads `text` with `overrides` both ways; panics (failing the test) only if loading panics.
fn load_both_ways(text: &str, overrides: &[String], file: &Path) -> Option<SceneConfig> {
    let loaded = catch_unwind(AssertUnwindSafe(|| SceneConfig::from_toml(text, overrides)))
        .unwrap_or_else(|_| panic!("from_toml panicked on {overrides:?}\n{text}"));
    std::fs::write(file, text).expect("temporary file");
    let from_file = catch_unwind(AssertUnwindSafe(|| scree_config::load(file, overrides)))
        .unwrap_or_else(|_| panic!("load panicked on {overrides:?}\n{text}"));
    assert_eq!(loaded.is_ok(), from_file.is_ok(), "{overrides:?}\n{text}");
    loaded.ok().map(|(config, _)| config)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

    #[test]
    fn hostile_scene_files_and_overrides_never_panic(
        file in 0..1000usize,
        mutations in proptest::collection::vec(mutation(), 0..4),
        overrides in proptest::collection::vec(set_override(), 0..3),
    ) {
        let files = shipped();
        let original = &files[file % files.len()];
        let text = mutate(original, &mutations);
        let table: toml::Table = original.parse().expect("shipped configs parse");
        let mut paths = Vec::new();
        key_paths(&table, "", &mut paths);
        let overrides: Vec<String> = overrides
            .into_iter()
            .map(|(key, made_up, value, raw)| {
                let key = made_up.unwrap_or_else(|| paths[key % paths.len()].clone());
                let value = raw.unwrap_or_else(|| HOSTILE[value % HOSTILE.len()].to_string());
                format!("{key}={value}")
            })
            .collect();
        let tmp = std::env::temp_dir().join(format!("scree_config_fuzz_{}.toml", std::process::id()));
        if let Some(config) = load_both_ways(&text, &overrides, &tmp) {
            let count = config.scene.particle_count(&config);
            if count.particles <= MAX_BUILT_PARTICLES {
                let built = catch_unwind(AssertUnwindSafe(|| scree_engine::Simulation::new(&config).map(|_| ())));
                prop_assert!(built.is_ok(), "Simulation::new panicked on {overrides:?}\n{text}");
            }
        }
    }
}

/// The harness itself: every shipped file loads after the round trip through a table that the
/// mutations go through (so the scene kinds and laws are linked and the cases reach the checks).
#[test]
fn every_shipped_file_loads_unmutated() {
    for text in shipped() {
        let text = mutate(&text, &[]);
        if let Err(e) = SceneConfig::from_toml(&text, &[]) {
            panic!("{e}\n{text}");
        }
    }
}
