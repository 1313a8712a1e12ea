//! The scene file.
//!
//! A scene is one TOML file ([`SceneConfig`]): `seed`, `[scene]` (its `type` picks a registered
//! [`Scene`] kind), `[particles]`, `[contact]` (its `model` picks a registered contact law),
//! `[time]`, `[broadphase]`, optional extra `[[walls]]`, `[output]`. Every table denies unknown
//! keys. [`load`] reads a file, applies `--set key.path=value` overrides to the TOML tree
//! before it is checked (so an override is checked exactly like the file), reports an unknown
//! scene type or contact model with the registered names and the closest one, and validates
//! every value with a message that names the key, the value, the allowed range and the unit.

pub mod count;
mod memory;
mod overrides;
mod particles;
mod scene;
mod schema;

use std::path::Path;

use scree_broadphase::BroadphaseSettings;
use scree_contact::{ContactLaw, check_wall_table, registered_keys, registered_laws};
use scree_core::{ConfigError, ConfigResult, Real, format_number};
use scree_walls::Wall;
use serde::{Deserialize, Serialize};

pub use memory::{
    BYTES_PER_PAIR, BYTES_PER_PARTICLE, PAIRS_PER_PARTICLE, available_memory, check_memory,
    memory_estimate,
};
pub use overrides::apply_override;
pub use particles::{ParticlesConfig, SizeDistribution};
pub use scene::{ParticleCount, Scene, SceneRegistration, SceneSetup, registered_scenes};

/// A whole scene file.
#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneConfig {
    /// Seed of every random choice (placement, size draws); same seed, same run.
    #[serde(default = "default_seed")]
    pub seed: u64,
    /// What to simulate; `type` picks the scene kind.
    pub scene: Box<dyn Scene>,
    /// The particles.
    pub particles: ParticlesConfig,
    /// The contact law; `model` picks it.
    pub contact: Box<dyn ContactLaw>,
    /// Time stepping.
    #[serde(default)]
    pub time: TimeConfig,
    /// Neighbour search.
    #[serde(default)]
    pub broadphase: BroadphaseSettings,
    /// Walls added to the scene's own.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub walls: Vec<Wall>,
    /// Run phases of scenes that run in phases (the drum).
    #[serde(default)]
    pub run: RunConfig,
    /// Time-averaged field sampling.
    #[serde(default)]
    pub sampling: SamplingConfig,
    /// Files written besides the results.
    #[serde(default)]
    pub output: OutputConfig,
    /// Run flags from the command line (`--force`); not part of the file.
    #[serde(skip)]
    pub flags: RunFlags,
}

/// `[run]`: the phases of a drum run, after filling.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RunConfig {
    /// Settling under gravity before rotation starts, s.
    pub settle_time: Real,
    /// Revolutions over which the drum's speed ramps up linearly from rest.
    pub spin_up_revolutions: Real,
    /// Revolutions at full speed before sampling starts (the approach to steady state).
    pub revolutions: Real,
    /// Revolutions over which the fields are time-averaged.
    pub sample_revolutions: Real,
    /// Snapshots of the field per revolution while sampling.
    pub snapshots_per_revolution: u32,
}

impl Default for RunConfig {
    fn default() -> Self {
        Self {
            settle_time: 0.5,
            spin_up_revolutions: 0.25,
            revolutions: 3.0,
            sample_revolutions: 1.0,
            snapshots_per_revolution: 200,
        }
    }
}

impl RunConfig {
    /// Checks every phase length.
    pub fn validate(&self) -> ConfigResult<()> {
        ConfigError::check_non_negative("run.settle_time", self.settle_time, "s")?;
        ConfigError::check_non_negative(
            "run.spin_up_revolutions",
            self.spin_up_revolutions,
            "revolutions",
        )?;
        ConfigError::check_non_negative("run.revolutions", self.revolutions, "revolutions")?;
        ConfigError::check_positive(
            "run.sample_revolutions",
            self.sample_revolutions,
            "revolutions",
        )?;
        ConfigError::check_range(
            "run.snapshots_per_revolution",
            self.snapshots_per_revolution as Real,
            Some((1.0, false)),
            None,
            "snapshots",
        )?;
        Ok(())
    }
}

/// `[sampling]`: the grid of the time-averaged cross-section fields and the choices of their
/// analysis (`docs/analysis.md`).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SamplingConfig {
    /// Cell edge of the field grid, m; one mean particle diameter when absent.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cell_size: Option<Real>,
    /// Distance next to each end plate left out of the axial average, m; one mean particle
    /// diameter when absent. Periodic ends average over the whole period.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub end_margin: Option<Real>,
    /// How a particle spreads over the cells: `"gaussian"` (coarse-graining, the default) or
    /// `"bin"` (the cell of its centre).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub kernel: Option<SamplingKernel>,
    /// Standard deviation of the Gaussian kernel, m; half the mean particle diameter when absent
    /// (cut off at three).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub kernel_width: Option<Real>,
    /// Central fraction of the free surface's chord the surface line is fitted to, in (0, 1];
    /// 0.5 when absent.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub chord_fraction: Option<Real>,
    /// Solid fraction that counts as bed at the free surface, as a fraction of the median solid
    /// fraction of the filled cells, in (0, 1); 0.5 when absent.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub surface_threshold: Option<Real>,
    /// Width of the band about the centre line that the velocity profile averages across, m;
    /// one mean particle diameter when absent (0: on the line).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub profile_band: Option<Real>,
    /// Sub-windows of the sampling window whose metrics give the standard errors, at least 2;
    /// 4 when absent.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub blocks: Option<u32>,
}

/// `sampling.kernel`: how a particle spreads over the cells of the field grid.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SamplingKernel {
    /// Coarse-graining with a Gaussian of standard deviation `sampling.kernel_width`.
    #[default]
    Gaussian,
    /// The whole particle in the cell of its centre.
    Bin,
}

/// Default of `sampling.blocks`.
pub const DEFAULT_SAMPLING_BLOCKS: u32 = 4;

impl SamplingConfig {
    /// Checks the grid and analysis settings.
    pub fn validate(&self) -> ConfigResult<()> {
        if let Some(c) = self.cell_size {
            ConfigError::check_positive("sampling.cell_size", c, "m")?;
        }
        if let Some(m) = self.end_margin {
            ConfigError::check_non_negative("sampling.end_margin", m, "m")?;
        }
        if let Some(w) = self.kernel_width {
            ConfigError::check_positive("sampling.kernel_width", w, "m")?;
        }
        if let Some(f) = self.chord_fraction {
            ConfigError::check_range(
                "sampling.chord_fraction",
                f,
                Some((0.0, true)),
                Some((1.0, false)),
                "dimensionless",
            )?;
        }
        if let Some(t) = self.surface_threshold {
            ConfigError::check_range(
                "sampling.surface_threshold",
                t,
                Some((0.0, true)),
                Some((1.0, true)),
                "dimensionless",
            )?;
        }
        if let Some(b) = self.profile_band {
            ConfigError::check_non_negative("sampling.profile_band", b, "m")?;
        }
        if let Some(b) = self.blocks {
            ConfigError::check_range(
                "sampling.blocks",
                b as Real,
                Some((2.0, false)),
                Some((100.0, false)),
                "sub-windows",
            )?;
        }
        Ok(())
    }

    /// Sub-windows of the sampling window (`blocks`, default [`DEFAULT_SAMPLING_BLOCKS`]).
    pub fn block_count(&self) -> usize {
        self.blocks.unwrap_or(DEFAULT_SAMPLING_BLOCKS) as usize
    }
}

/// `[output]`: optional files and checkpoints. These keys may change when a run is resumed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OutputConfig {
    /// Interval between particle snapshots for ParaView (`.vtp`), s; 0 (default) writes none.
    pub snapshot_interval: Real,
    /// A particle snapshot at every sample of the flow state as well (the in-situ sampling's
    /// cadence, from full speed on), so that `scree analyse` of them reproduces the run's own
    /// analysis; false by default.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub snapshots_at_samples: bool,
    /// Wall-clock interval between checkpoints of a run, s (default
    /// [`DEFAULT_CHECKPOINT_WALL_INTERVAL`]); 0 writes them only at the end of each phase and
    /// when the run is stopped by a signal.
    pub checkpoint_wall_interval: Real,
}

/// Default of `output.checkpoint_wall_interval`: ten minutes, s.
pub const DEFAULT_CHECKPOINT_WALL_INTERVAL: Real = 600.0;

impl Default for OutputConfig {
    fn default() -> Self {
        Self {
            snapshot_interval: 0.0,
            snapshots_at_samples: false,
            checkpoint_wall_interval: DEFAULT_CHECKPOINT_WALL_INTERVAL,
        }
    }
}

fn default_seed() -> u64 {
    1
}

/// `[time]`: the time step, given in seconds (`dt`), as a fraction of the Rayleigh time
/// (`dt_over_rayleigh`), or chosen by the engine (`dt = "auto"`, or neither key).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimeConfig {
    /// Time step: seconds, or `"auto"`; absent means `"auto"` unless `dt_over_rayleigh` is
    /// given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dt: Option<DtSetting>,
    /// Time step as a fraction of the Rayleigh time of the smallest sphere, dimensionless
    /// (give this or `dt`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dt_over_rayleigh: Option<Real>,
}

/// The value of `time.dt`: a time step in seconds, or `"auto"` (the engine picks it from the
/// Rayleigh and Hertz times at the scene's impact speed).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DtSetting {
    /// `dt = "auto"`.
    Auto,
    /// A time step, s.
    Seconds(Real),
}

impl Serialize for DtSetting {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        match self {
            DtSetting::Auto => serializer.serialize_str("auto"),
            DtSetting::Seconds(dt) => serializer.serialize_f64(*dt),
        }
    }
}

impl<'de> Deserialize<'de> for DtSetting {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Visitor;
        impl serde::de::Visitor<'_> for Visitor {
            type Value = DtSetting;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a time step in s or \"auto\"")
            }
            fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<DtSetting, E> {
                Ok(DtSetting::Seconds(v))
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<DtSetting, E> {
                Ok(DtSetting::Seconds(v as Real))
            }
            fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<DtSetting, E> {
                Ok(DtSetting::Seconds(v as Real))
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<DtSetting, E> {
                match v {
                    "auto" => Ok(DtSetting::Auto),
                    _ => Err(E::invalid_value(serde::de::Unexpected::Str(v), &self)),
                }
            }
        }
        deserializer.deserialize_any(Visitor)
    }
}

/// How a run treats the checks it may be told to skip: set by the command line (`--force`) or a
/// study's run flags, never read from a scene file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct RunFlags {
    /// Run with a time step above the stability bound of 10 steps per collision, recording a
    /// warning instead of refusing (`--force`).
    pub force: bool,
    /// Where the step runs (`--backend`).
    pub backend: Backend,
}

/// Where a simulation's step runs: a run flag, so a checkpoint never ties a run to a backend.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Backend {
    /// The CPU, on the configured threads (f64): the reference.
    #[default]
    Cpu,
    /// The GPU through wgpu (f32 arithmetic, fixed-point positions); an error if there is none.
    Gpu,
    /// A hardware GPU if one is found, else the CPU (the choice is logged).
    Auto,
}

impl TimeConfig {
    /// Checks that at most one of `dt` and `dt_over_rayleigh` is given, and that the one given
    /// is positive; the stability bound needs the whole scene (`scree_engine::time_step`).
    pub fn validate(&self) -> ConfigResult<()> {
        if let Some(DtSetting::Seconds(dt)) = self.dt {
            ConfigError::check_positive("time.dt", dt, "s")?;
        }
        if let Some(f) = self.dt_over_rayleigh {
            if self.dt.is_some() {
                return Err(ConfigError::Invalid {
                    key: "time.dt, time.dt_over_rayleigh".into(),
                    message: format!(
                        "give one of `time.dt` and `time.dt_over_rayleigh`, not both; to replace a file's `dt` from the command line, set the whole table: --set 'time={{dt_over_rayleigh={}}}'",
                        format_number(f)
                    ),
                });
            }
            ConfigError::check_positive(
                "time.dt_over_rayleigh",
                f,
                "dimensionless, a fraction of the Rayleigh time",
            )?;
        }
        Ok(())
    }
}

impl SceneConfig {
    /// Parses TOML text, applies `overrides` (`key.path=value`) and validates everything.
    /// Returns the config and the warnings (values accepted but unusual).
    pub fn from_toml(text: &str, overrides: &[String]) -> ConfigResult<(Self, Vec<String>)> {
        let mut table: toml::Table = text
            .parse()
            .map_err(|e: toml::de::Error| ConfigError::Parse(e.to_string()))?;
        for o in overrides {
            apply_override(&mut table, o)?;
        }
        check_registered_name(&table, "scene", "type", "scene type", &scene_names())?;
        let laws: Vec<&str> = registered_laws().iter().map(|l| l.name).collect();
        check_registered_name(&table, "contact", "model", "contact model", &laws)?;
        let config: SceneConfig = schema::deserialize(table, text, overrides)?;
        let warnings = config.validate().map_err(|e| {
            let key = match &e {
                ConfigError::OutOfRange { key, .. } | ConfigError::Invalid { key, .. } => key,
                _ => return e,
            };
            match schema::locate_key(text, overrides, key) {
                Some(at) => ConfigError::Located {
                    error: Box::new(e),
                    at,
                },
                None => e,
            }
        })?;
        Ok((config, warnings))
    }

    /// Checks every table, and that the scene's particles fit in the memory available
    /// ([`check_memory`]); returns the warnings.
    pub fn validate(&self) -> ConfigResult<Vec<String>> {
        self.particles.validate()?;
        self.time.validate()?;
        self.broadphase.validate()?;
        self.run.validate()?;
        self.sampling.validate()?;
        ConfigError::check_non_negative(
            "output.snapshot_interval",
            self.output.snapshot_interval,
            "s",
        )?;
        ConfigError::check_non_negative(
            "output.checkpoint_wall_interval",
            self.output.checkpoint_wall_interval,
            "s",
        )?;
        for (k, w) in self.walls.iter().enumerate() {
            w.clone().validated(&format!("walls[{k}]"))?;
            self.check_wall_contact(&format!("walls[{k}].contact"), &w.contact)?;
        }
        let mut warnings = self.contact.validate()?;
        warnings.extend(self.scene.validate(self)?);
        let count = self.scene.particle_count(self);
        check_memory(count.key, count.particles, available_memory())?;
        Ok(warnings)
    }

    /// The config as TOML text (the resolved config written next to results).
    pub fn to_toml(&self) -> String {
        toml::to_string(self).unwrap_or_else(|e| format!("# not serialisable: {e}"))
    }

    /// Name of the scene kind (`[scene] type`).
    pub fn scene_type(&self) -> &'static str {
        self.scene.typetag_name()
    }

    /// Checks a wall's own contact table, given at `key` (e.g. `walls[1].contact`), against the
    /// wall keys of the contact law: what a scene calls in [`Scene::validate`] on the `contact`
    /// tables it gives its own walls, so that an error names the key where it was written.
    pub fn check_wall_contact(&self, key: &str, table: &toml::Table) -> ConfigResult<()> {
        check_wall_table(registered_keys(self.contact_model()), key, table)
    }

    /// Name of the contact model (`[contact] model`).
    pub fn contact_model(&self) -> &'static str {
        self.contact.typetag_name()
    }

    /// The `[scene]` table, `type` key included, as the scene serialises (after the checks of
    /// loading): what another registry of scene kinds (the runners of `scree_engine`) reads.
    pub fn scene_table(&self) -> ConfigResult<toml::Table> {
        toml::Table::try_from(&self.scene).map_err(|e| ConfigError::Invalid {
            key: "scene".into(),
            message: format!("the [scene] table cannot be re-read: {e}"),
        })
    }

    /// The `[scene]` table read as the scene kind `T` of type name `kind`: for code that builds
    /// a scene of one kind and needs its own type (tests, the conformance suite's impacts).
    /// Fails naming `scene.type` when the config's scene is of another kind.
    pub fn scene_as<T: serde::de::DeserializeOwned>(&self, kind: &str) -> ConfigResult<T> {
        let mut table = self.scene_table()?;
        let found = table.remove("type");
        let wrong_kind = |detail: String| ConfigError::Invalid {
            key: "scene.type".into(),
            message: format!(
                "expected a `{kind}` scene, got `{}`{detail}",
                self.scene_type()
            ),
        };
        if found.as_ref().and_then(toml::Value::as_str) != Some(kind) {
            return Err(wrong_kind(String::new()));
        }
        table
            .try_into()
            .map_err(|e: toml::de::Error| wrong_kind(format!(": {}", e.message())))
    }
}

/// Reads and checks a scene file, with `--set` overrides.
pub fn load(path: &Path, overrides: &[String]) -> ConfigResult<(SceneConfig, Vec<String>)> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| ConfigError::Parse(format!("cannot read {}: {e}", path.display())))?;
    SceneConfig::from_toml(&text, overrides).map_err(|e| match e {
        ConfigError::Parse(m) => ConfigError::Parse(format!("{}: {m}", path.display())),
        other => other,
    })
}

fn scene_names() -> Vec<&'static str> {
    registered_scenes().iter().map(|s| s.name).collect()
}

/// Fails with the registered names when `[table] key` names nothing registered.
fn check_registered_name(
    table: &toml::Table,
    section: &str,
    key: &str,
    what: &str,
    names: &[&str],
) -> ConfigResult<()> {
    let value = table.get(section).and_then(|t| t.get(key));
    match value {
        None => Err(ConfigError::Invalid {
            key: format!("{section}.{key}"),
            message: format!("missing; one of: {}", names.join(", ")),
        }),
        Some(toml::Value::String(name)) if names.contains(&name.as_str()) => Ok(()),
        Some(toml::Value::String(name)) => Err(ConfigError::unknown_name(what, name, names)),
        Some(other) => Err(ConfigError::Invalid {
            key: format!("{section}.{key}"),
            message: format!("must be a string naming the {what}, got {other}"),
        }),
    }
}
