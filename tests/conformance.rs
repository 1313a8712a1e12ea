//! Conformance of EVERY registered contact law (`scree_contact::registered_laws()`): the checks
//! of `scree_conformance` run on each, so a new plugin is covered without a line of test code
//! (once it is listed in `plugins/all`). The registry itself must be non-empty, hold the built-in
//! laws, and match its snapshot.

// Every in-tree law is linked through scree_tests (which names scree_plugins).
use scree_tests as _;

use scree_contact::registered_laws;
use serde::Serialize;

#[derive(Serialize)]
struct Entry {
    name: &'static str,
    summary: &'static str,
}

#[test]
fn registry_holds_the_built_in_laws() {
    let laws = registered_laws();
    assert!(!laws.is_empty(), "no contact law registered");
    let names: Vec<&str> = laws.iter().map(|l| l.name).collect();
    for builtin in ["linear_spring_dashpot", "zhou_hertz_mindlin"] {
        assert!(names.contains(&builtin), "{builtin} missing from {names:?}");
    }
    let mut sorted = names.clone();
    sorted.sort_unstable();
    sorted.dedup();
    assert_eq!(sorted, names, "sorted by name, no duplicates");
    let entries: Vec<Entry> = laws
        .iter()
        .map(|l| Entry {
            name: l.name,
            summary: l.summary,
        })
        .collect();
    insta::assert_yaml_snapshot!("registered_laws", entries);
}

#[test]
fn every_registered_law_conforms() {
    for law in registered_laws() {
        scree_conformance::check_law(law.name);
    }
}
