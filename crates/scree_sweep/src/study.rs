//! The study file: a base scene and the axes along which its cases differ from a reference.
//!
//! A study file is told from a scene file by its top-level `[study]` table ([`is_study_file`]).
//! [`Study::load`] reads and checks it (every name a folder name, one reference value per axis,
//! at least three reference seeds, no axis overriding another's keys); [`Study::cases`] expands
//! its axes into [`Case`]s, one axis at a time or as a grid. See `docs/studies.md` for the format.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use scree_config::RunFlags;
use serde::Deserialize;

use crate::SweepError;

/// Fewest seeds the reference runs with: their spread is the noise floor of every difference.
pub const MIN_REFERENCE_SEEDS: usize = 3;

/// Name of the reference case (and of its folder).
pub const REFERENCE: &str = "reference";

/// True when `text` is a study file (it has a top-level `[study]` table), not a scene file.
pub fn is_study_file(text: &str) -> bool {
    text.parse::<toml::Table>()
        .is_ok_and(|t| t.get("study").is_some_and(toml::Value::is_table))
}

/// How the axes combine into cases.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    /// The reference, and each other value of each axis with every other axis at its reference
    /// value.
    #[default]
    OneAtATime,
    /// Every combination of the axes' values.
    Grid,
}

/// One value of an axis: overrides of the base scene and run flags.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxisValue {
    /// Name of the value, part of the case's folder name (letters, digits, `.`, `+`, `-`, `_`).
    pub name: String,
    /// Overrides, each as `--set` takes it (`key.path=value`; a whole table as
    /// `time={dt_over_rayleigh=0.01}`).
    #[serde(default)]
    pub set: Vec<String>,
    /// Run above the time-step guard with a warning, as `--force` does.
    #[serde(default)]
    pub force: bool,
    /// Seeds of the cases with this value (default: the study's `seeds`).
    #[serde(default)]
    pub seeds: Option<Vec<u64>>,
}

/// An axis: a knob and the values it takes.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Axis {
    /// Name of the axis, part of case names and a column of `sweep.csv`.
    pub name: String,
    /// Name of the value the reference takes (default: the first).
    #[serde(default)]
    pub reference: Option<String>,
    /// The values, at least two.
    pub value: Vec<AxisValue>,
}

impl Axis {
    /// Index of the reference value.
    fn reference_index(&self) -> usize {
        self.reference
            .as_ref()
            .and_then(|r| self.value.iter().position(|v| &v.name == r))
            .unwrap_or(0)
    }
}

/// The `[study]` table as written.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct StudyTable {
    scene: PathBuf,
    #[serde(default)]
    description: Option<String>,
    #[serde(default)]
    mode: Mode,
    #[serde(default)]
    seeds: Option<Vec<u64>>,
    #[serde(default)]
    reference_seeds: Option<Vec<u64>>,
    #[serde(default)]
    set: Vec<String>,
}

/// A study file as written.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct StudyFile {
    study: StudyTable,
    #[serde(default)]
    axis: Vec<Axis>,
}

/// A checked study.
#[derive(Debug, Clone)]
pub struct Study {
    /// The study file.
    pub path: PathBuf,
    /// The study's name: the file's stem.
    pub name: String,
    /// What the study asks, in words (`study.description`).
    pub description: Option<String>,
    /// The base scene file (`study.scene`, relative to the study file).
    pub scene: PathBuf,
    /// The base scene's text.
    pub scene_text: String,
    /// How the axes combine.
    pub mode: Mode,
    /// Seeds of a case whose value names none.
    pub seeds: Vec<u64>,
    /// Seeds of the reference, at least [`MIN_REFERENCE_SEEDS`].
    pub reference_seeds: Vec<u64>,
    /// Overrides of every case, before the axes' own.
    pub set: Vec<String>,
    /// The axes.
    pub axes: Vec<Axis>,
}

/// One case of a study: every axis at one of its values.
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    /// The case's name and folder: `reference`, or `axis-value` for each axis off its
    /// reference, joined by `_`.
    pub name: String,
    /// True for the reference case.
    pub reference: bool,
    /// The value of each axis, in the order of the axes.
    pub values: Vec<String>,
    /// The axes' overrides, in the order of the axes (the study's `set` comes before them).
    pub overrides: Vec<String>,
    /// Run flags: `force` when any of its values has it.
    pub flags: RunFlags,
    /// Seeds the case runs with, one run each.
    pub seeds: Vec<u64>,
}

/// Whether `name` may name a folder: letters, digits, `.`, `+`, `-`, `_`, not starting with `.`.
fn is_folder_name(name: &str) -> bool {
    !name.is_empty()
        && !name.starts_with('.')
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "._+-".contains(c))
}

/// `path` with each `dir/..` pair and each `.` removed, as written, without touching the disk.
fn normalise(path: &Path) -> PathBuf {
    use std::path::Component;
    let mut out = PathBuf::new();
    for c in path.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir
                if matches!(out.components().next_back(), Some(Component::Normal(_))) =>
            {
                out.pop();
            }
            other => out.push(other),
        }
    }
    if out.as_os_str().is_empty() {
        out.push(".");
    }
    out
}

/// The key an override sets: what comes before `=`, trimmed.
fn override_key(o: &str) -> &str {
    o.split_once('=').map_or(o, |(k, _)| k).trim()
}

/// Whether two override keys touch the same value: equal, or one a table holding the other.
fn keys_overlap(a: &str, b: &str) -> bool {
    let under = |x: &str, t: &str| x.strip_prefix(t).is_some_and(|r| r.starts_with('.'));
    a == b || under(a, b) || under(b, a)
}

/// Seeds written as `key`: non-empty and distinct.
fn check_seeds(key: &str, seeds: &[u64], at_least: usize) -> Result<(), String> {
    let distinct: BTreeSet<_> = seeds.iter().collect();
    if distinct.len() != seeds.len() || seeds.len() < at_least {
        return Err(format!(
            "`{key}` = {seeds:?}: give at least {at_least} distinct seed{}",
            if at_least == 1 { "" } else { "s" }
        ));
    }
    Ok(())
}

impl Study {
    /// Reads and checks the study file at `path` and its base scene file (which is checked
    /// case by case when the sweep plans its runs).
    pub fn load(path: &Path) -> Result<Self, SweepError> {
        let refuse = |message: String| SweepError::Study {
            path: path.to_path_buf(),
            message,
        };
        let text =
            std::fs::read_to_string(path).map_err(|e| refuse(format!("cannot read: {e}")))?;
        let file: StudyFile = toml::from_str(&text).map_err(|e| {
            let hint = if is_study_file(&text) {
                ""
            } else {
                " (a study file has a top-level [study] table; is this a scene file?)"
            };
            refuse(format!("{}{hint}", e.to_string().trim_end()))
        })?;
        let scene = normalise(
            &path
                .parent()
                .unwrap_or(Path::new("."))
                .join(&file.study.scene),
        );
        let scene_text = std::fs::read_to_string(&scene).map_err(|e| {
            refuse(format!(
                "`study.scene` = {:?}: cannot read {}: {e}",
                file.study.scene.display().to_string(),
                scene.display()
            ))
        })?;
        let base_seed = scene_text
            .parse::<toml::Table>()
            .ok()
            .and_then(|t| t.get("seed").and_then(toml::Value::as_integer))
            .map_or(1, |s| s as u64);
        let seeds = file.study.seeds.clone().unwrap_or(vec![base_seed]);
        let reference_seeds = file.study.reference_seeds.clone().unwrap_or_else(|| {
            (0..MIN_REFERENCE_SEEDS as u64)
                .map(|k| base_seed + k)
                .collect()
        });
        let study = Study {
            path: path.to_path_buf(),
            name: path
                .file_stem()
                .map_or("study".into(), |s| s.to_string_lossy().into_owned()),
            description: file.study.description,
            scene,
            scene_text,
            mode: file.study.mode,
            seeds,
            reference_seeds,
            set: file.study.set,
            axes: file.axis,
        };
        study.check().map_err(refuse)?;
        Ok(study)
    }

    /// The checks of [`Study::load`] that need the whole file.
    fn check(&self) -> Result<(), String> {
        check_seeds("study.seeds", &self.seeds, 1)?;
        check_seeds(
            "study.reference_seeds",
            &self.reference_seeds,
            MIN_REFERENCE_SEEDS,
        )
        .map_err(|e| format!("{e} (the reference's seed-to-seed spread is the noise floor)"))?;
        if self.axes.is_empty() {
            return Err("no `[[axis]]`: a study varies at least one knob".into());
        }
        let mut axis_names = BTreeSet::new();
        let all_sets =
            self.set
                .iter()
                .map(|o| ("study.set".to_string(), o))
                .chain(self.axes.iter().flat_map(|a| {
                    a.value.iter().flat_map(move |v| {
                        v.set
                            .iter()
                            .map(move |o| (format!("axis `{}`, value `{}`", a.name, v.name), o))
                    })
                }));
        for (place, o) in all_sets {
            if override_key(o) == "seed" {
                return Err(format!(
                    "{place}: `{o}` sets the seed; give `seeds` (of the study or of a value) instead"
                ));
            }
        }
        for axis in &self.axes {
            if !is_folder_name(&axis.name) {
                return Err(format!(
                    "axis name `{}`: use letters, digits, `.`, `+`, `-` and `_` (it names folders)",
                    axis.name
                ));
            }
            if !axis_names.insert(axis.name.as_str()) {
                return Err(format!("axis `{}` is given twice", axis.name));
            }
            if axis.value.len() < 2 {
                return Err(format!(
                    "axis `{}` has {} value(s): give the reference and at least one other",
                    axis.name,
                    axis.value.len()
                ));
            }
            let mut names = BTreeSet::new();
            for v in &axis.value {
                if !is_folder_name(&v.name) {
                    return Err(format!(
                        "axis `{}`, value name `{}`: use letters, digits, `.`, `+`, `-` and `_` (it names folders)",
                        axis.name, v.name
                    ));
                }
                if !names.insert(v.name.as_str()) {
                    return Err(format!(
                        "axis `{}`: value `{}` is given twice",
                        axis.name, v.name
                    ));
                }
                if let Some(seeds) = &v.seeds {
                    check_seeds(
                        &format!("axis `{}`, value `{}`: seeds", axis.name, v.name),
                        seeds,
                        1,
                    )?;
                }
            }
            if let Some(r) = &axis.reference
                && !names.contains(r.as_str())
            {
                return Err(format!(
                    "axis `{}`: `reference` = \"{r}\" is none of its values ({})",
                    axis.name,
                    names.into_iter().collect::<Vec<_>>().join(", ")
                ));
            }
        }
        for case in self.cases() {
            self.check_overlaps(&case)?;
        }
        Ok(())
    }

    /// Fails when two axes of `case` override the same key (or one a table holding the other's
    /// key): the later would silently win.
    fn check_overlaps(&self, case: &Case) -> Result<(), String> {
        let chosen: Vec<(&Axis, &AxisValue)> = self
            .axes
            .iter()
            .zip(&case.values)
            .map(|(a, name)| {
                (
                    a,
                    a.value.iter().find(|v| &v.name == name).expect("a value"),
                )
            })
            .collect();
        for (i, (a, va)) in chosen.iter().enumerate() {
            for (b, vb) in &chosen[i + 1..] {
                for oa in &va.set {
                    for ob in &vb.set {
                        if keys_overlap(override_key(oa), override_key(ob)) {
                            return Err(format!(
                                "case `{}`: axis `{}` (value `{}`) sets `{}` and axis `{}` (value `{}`) sets `{}`; two axes may not override the same key",
                                case.name,
                                a.name,
                                va.name,
                                override_key(oa),
                                b.name,
                                vb.name,
                                override_key(ob)
                            ));
                        }
                    }
                }
            }
        }
        Ok(())
    }

    /// Every case of the study, the reference first.
    pub fn cases(&self) -> Vec<Case> {
        let reference: Vec<usize> = self.axes.iter().map(Axis::reference_index).collect();
        let mut choices = vec![reference.clone()];
        match self.mode {
            Mode::OneAtATime => {
                for (k, axis) in self.axes.iter().enumerate() {
                    for v in (0..axis.value.len()).filter(|&v| v != reference[k]) {
                        let mut choice = reference.clone();
                        choice[k] = v;
                        choices.push(choice);
                    }
                }
            }
            Mode::Grid => {
                let mut choice = vec![0; self.axes.len()];
                loop {
                    if choice != reference {
                        choices.push(choice.clone());
                    }
                    // The next combination, the last axis turning fastest.
                    let Some(k) = (0..choice.len())
                        .rev()
                        .find(|&k| choice[k] + 1 < self.axes[k].value.len())
                    else {
                        break;
                    };
                    choice[k] += 1;
                    choice[k + 1..].fill(0);
                }
            }
        }
        choices.iter().map(|c| self.case(c)).collect()
    }

    /// The case of value `choice[k]` on axis k.
    fn case(&self, choice: &[usize]) -> Case {
        let values: Vec<&AxisValue> = self
            .axes
            .iter()
            .zip(choice)
            .map(|(a, &v)| &a.value[v])
            .collect();
        let off_reference: Vec<String> = self
            .axes
            .iter()
            .zip(choice)
            .filter(|(a, v)| **v != a.reference_index())
            .map(|(a, &v)| format!("{}-{}", a.name, a.value[v].name))
            .collect();
        let reference = off_reference.is_empty();
        let mut seeds: Vec<u64> = Vec::new();
        for v in &values {
            for s in v.seeds.iter().flatten() {
                if !seeds.contains(s) {
                    seeds.push(*s);
                }
            }
        }
        Case {
            name: if reference {
                REFERENCE.into()
            } else {
                off_reference.join("_")
            },
            reference,
            values: values.iter().map(|v| v.name.clone()).collect(),
            overrides: values.iter().flat_map(|v| v.set.iter().cloned()).collect(),
            flags: RunFlags {
                force: values.iter().any(|v| v.force),
                ..RunFlags::default()
            },
            seeds: if reference {
                self.reference_seeds.clone()
            } else if seeds.is_empty() {
                self.seeds.clone()
            } else {
                seeds
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A study of `axes` (TOML text) on a scene that only needs to exist.
    fn study(head: &str, axes: &str) -> Result<Study, SweepError> {
        static NEXT: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
        let k = NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let dir = std::env::temp_dir().join(format!("scree-study-{}-{k}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("scene.toml"), "seed = 5\n").unwrap();
        let path = dir.join("s.toml");
        std::fs::write(
            &path,
            format!("[study]\nscene = \"scene.toml\"\n{head}\n{axes}"),
        )
        .unwrap();
        Study::load(&path)
    }

    const TWO_AXES: &str = r#"
[[axis]]
name = "dt"
[[axis.value]]
name = "fine"
[[axis.value]]
name = "coarse"
set = ["time.dt=3e-5"]
force = true
[[axis.value]]
name = "coarser"
set = ["time.dt=6e-5"]
seeds = [1, 2]

[[axis]]
name = "rolling"
reference = "on"
[[axis.value]]
name = "off"
set = ["contact.rolling_friction=0.0"]
[[axis.value]]
name = "on"
"#;

    #[test]
    fn one_at_a_time_varies_each_axis_from_the_reference() {
        let s = study("", TWO_AXES).unwrap();
        let cases = s.cases();
        let names: Vec<&str> = cases.iter().map(|c| c.name.as_str()).collect();
        assert_eq!(
            names,
            ["reference", "dt-coarse", "dt-coarser", "rolling-off"]
        );
        let r = &cases[0];
        assert!(r.reference && r.overrides.is_empty() && !r.flags.force);
        assert_eq!(r.values, ["fine", "on"]);
        // The base scene's seed and the next two.
        assert_eq!(r.seeds, [5, 6, 7]);
        assert_eq!(cases[1].overrides, ["time.dt=3e-5"]);
        assert!(cases[1].flags.force && !cases[2].flags.force);
        assert_eq!(
            (cases[1].seeds.clone(), cases[2].seeds.clone()),
            (vec![5], vec![1, 2])
        );
        assert_eq!(cases[3].values, ["fine", "off"]);
    }

    #[test]
    fn a_grid_holds_every_combination_once() {
        let s = study("mode = \"grid\"\nseeds = [3]", TWO_AXES).unwrap();
        let cases = s.cases();
        assert_eq!(cases.len(), 6);
        assert_eq!(cases.iter().filter(|c| c.reference).count(), 1);
        assert!(cases.iter().any(|c| c.name == "dt-coarser_rolling-off"
            && c.overrides == ["time.dt=6e-5", "contact.rolling_friction=0.0"]
            && c.seeds == [1, 2]));
        assert!(
            cases
                .iter()
                .any(|c| c.name == "dt-coarse" && c.seeds == [3])
        );
        let names: BTreeSet<_> = cases.iter().map(|c| c.name.clone()).collect();
        assert_eq!(names.len(), 6);
    }

    #[test]
    fn bad_studies_name_what_to_change() {
        let cases = [
            (
                "reference_seeds = [1, 2]",
                TWO_AXES,
                "at least 3 distinct seeds",
            ),
            (
                "reference_seeds = [1, 1, 2]",
                TWO_AXES,
                "study.reference_seeds",
            ),
            ("set = [\"seed=3\"]", TWO_AXES, "give `seeds`"),
            (
                "",
                "[[axis]]\nname = \"a\"\n[[axis.value]]\nname = \"x\"\n",
                "1 value(s)",
            ),
            (
                "",
                &TWO_AXES.replace("\"coarser\"", "\"co arser\""),
                "value name `co arser`",
            ),
            (
                "",
                &TWO_AXES.replace("\"coarser\"", "\"coarse\""),
                "given twice",
            ),
            (
                "",
                &TWO_AXES.replace("reference = \"on\"", "reference = \"maybe\""),
                "none of its values",
            ),
            (
                "mode = \"grid\"",
                &TWO_AXES.replace("contact.rolling_friction=0.0", "time={dt=1e-5}"),
                "two axes may not override the same key",
            ),
            ("", "", "no `[[axis]]`"),
            ("colour = 1", TWO_AXES, "unknown field `colour`"),
        ];
        for (head, axes, needle) in cases {
            let e = study(head, axes).unwrap_err().to_string();
            assert!(
                e.contains(needle),
                "{head} / {axes}: `{e}` lacks `{needle}`"
            );
        }
        // One axis at a time, the two overriding values never meet in a case.
        let overlapping = TWO_AXES.replace("contact.rolling_friction=0.0", "time={dt=1e-5}");
        assert!(study("", &overlapping).is_ok());
    }

    #[test]
    fn study_files_are_told_from_scene_files() {
        assert!(is_study_file("[study]\nscene = \"x.toml\"\n"));
        assert!(!is_study_file("seed = 1\n[scene]\ntype = \"drum\"\n"));
        assert!(!is_study_file("study = 3\n"));
        assert!(!is_study_file("not toml ["));
    }

    #[test]
    fn scene_paths_read_as_written() {
        assert_eq!(
            normalise(Path::new("configs/studies/../drum/small.toml")),
            Path::new("configs/drum/small.toml")
        );
        assert_eq!(
            normalise(Path::new("../a/./b.toml")),
            Path::new("../a/b.toml")
        );
        assert_eq!(normalise(Path::new("/x/../y")), Path::new("/y"));
    }

    #[test]
    fn override_keys_overlap_by_table() {
        assert!(keys_overlap("time", "time.dt"));
        assert!(keys_overlap("time.dt", "time.dt"));
        assert!(!keys_overlap("time.dt", "time.dt_over_rayleigh"));
        assert!(!keys_overlap("contact.young_modulus", "time"));
    }
}
