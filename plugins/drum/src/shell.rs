//! The drum's shell surface, `[scene.shell]`: smooth (the cylinder wall alone) or rough (a layer
//! of spheres glued on the inner surface, turning with the drum).
//!
//! The rough layer's sites form a hexagonal cover of the cylinder of radius R − r_g on which the
//! glued centres lie (one glued radius r_g inside the shell): rings of equally spaced sites
//! around the axis, every other ring turned by half a spacing, rings as close as the glued
//! spheres allow. The spacing leaves 10⁻⁶·d_g between neighbours, so glued spheres never press
//! on one another. `coverage` keeps that fraction of the sites, picked by a shuffle seeded from
//! the scene's seed.

use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_pcg::Pcg64;
use scree_core::{ConfigError, ConfigResult, PI, ParticleInit, Particles, Real, Vec3};
use scree_walls::{GluedParticles, NOT_GLUED};
use serde::{Deserialize, Serialize};

use crate::{AxialEnds, DrumScene};

/// Most spheres a rough shell may glue (a hostile diameter is refused before placing any).
const MAX_GLUED: Real = 5.0e7;

/// What the shell's inner surface is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ShellKind {
    /// The cylinder wall: spheres touch it with the wall's contact parameters.
    #[default]
    Smooth,
    /// A layer of glued spheres on the wall, touched as particles.
    Rough,
}

/// `[scene.shell]`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Shell {
    /// Smooth or rough.
    #[serde(default)]
    pub kind: ShellKind,
    /// Diameter of the glued spheres of a rough shell, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sphere_diameter: Option<Real>,
    /// Fraction of a dense hexagonal cover the glued spheres take, 0 < c ≤ 1 (default 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub coverage: Option<Real>,
    /// The shell wall's own contact parameters, the keys of `[contact.wall]` (its sliding and
    /// rolling friction, restitution or damping, elastic constants), merged over that table.
    #[serde(default, skip_serializing_if = "toml::Table::is_empty")]
    pub contact: toml::Table,
}

/// `[scene.plates]`: the end plates of a drum with `axial = "walls"`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EndPlates {
    /// The plates' own contact parameters, the keys of `[contact.wall]`, merged over that table.
    #[serde(default, skip_serializing_if = "toml::Table::is_empty")]
    pub contact: toml::Table,
}

/// Gap left between neighbouring glued spheres, in glued diameters.
const GLUED_GAP: Real = 1e-6;

/// Offset of the glued layer's random stream from the fill's, so that the two draw
/// independent numbers from the same seed.
const GLUE_STREAM: u64 = 0x0073_6865_6c6c;

impl Shell {
    /// Thickness of the layer on the shell that free spheres cannot enter, m: the glued
    /// diameter of a rough shell, 0 for a smooth one.
    pub fn thickness(&self) -> Real {
        match self.kind {
            ShellKind::Smooth => 0.0,
            ShellKind::Rough => self.sphere_diameter.unwrap_or(0.0),
        }
    }

    /// Checks the keys against `drum`.
    pub fn validate(&self, drum: &DrumScene) -> ConfigResult<()> {
        let radius = drum.radius();
        match self.kind {
            ShellKind::Smooth => {
                for (key, given) in [
                    (
                        "scene.shell.sphere_diameter",
                        self.sphere_diameter.is_some(),
                    ),
                    ("scene.shell.coverage", self.coverage.is_some()),
                ] {
                    if given {
                        return Err(ConfigError::Invalid {
                            key: key.into(),
                            message: "only a rough shell (`kind = \"rough\"`) has glued spheres"
                                .into(),
                        });
                    }
                }
            }
            ShellKind::Rough => {
                let d = self.sphere_diameter.ok_or_else(|| ConfigError::Invalid {
                    key: "scene.shell.sphere_diameter".into(),
                    message: "a rough shell needs the diameter of its glued spheres, in m".into(),
                })?;
                ConfigError::check_range(
                    "scene.shell.sphere_diameter",
                    d,
                    Some((0.0, true)),
                    Some((0.1 * radius, false)),
                    "m (at most a tenth of the drum radius)",
                )?;
                if let Some(c) = self.coverage {
                    ConfigError::check_range(
                        "scene.shell.coverage",
                        c,
                        Some((0.0, true)),
                        Some((1.0, false)),
                        "fraction of a dense hexagonal cover",
                    )?;
                }
                let rings = Rings::of(drum, d);
                // Counted before any is placed: a hostile diameter must not exhaust memory.
                let glued = (drum.length / rings.min_gap + 2.0) * rings.per_ring as Real;
                if glued.is_nan() || glued > MAX_GLUED {
                    return Err(ConfigError::Invalid {
                        key: "scene.shell.sphere_diameter".into(),
                        message: format!(
                            "{} m gives about {} glued spheres, more than the {} allowed: glue \
                             larger spheres (a few particle diameters is usual)",
                            scree_core::format_number(d),
                            scree_core::format_number(glued),
                            scree_core::format_number(MAX_GLUED)
                        ),
                    });
                }
                if drum.axial == AxialEnds::Periodic && drum.length < 2.0 * rings.min_gap {
                    return Err(ConfigError::OutOfRange {
                        key: "scene.length".into(),
                        value: drum.length,
                        allowed: format!(
                            "value ≥ {} (two rings of glued spheres across the period)",
                            scree_core::format_number(2.0 * rings.min_gap)
                        ),
                        unit: "m".into(),
                    });
                }
            }
        }
        Ok(())
    }

    /// Glues the rough layer of `drum` onto its shell (wall 0) behind the `particles` already
    /// placed, of density `density` (kg/m³; kinematic spheres carry no mass, it only marks the
    /// material), seeded by `seed`. A smooth shell glues nothing.
    pub fn glue(
        &self,
        drum: &DrumScene,
        particles: &mut Particles,
        density: Real,
        seed: u64,
    ) -> GluedParticles {
        let (ShellKind::Rough, Some(d)) = (self.kind, self.sphere_diameter) else {
            return GluedParticles::default();
        };
        let free = particles.len();
        let mut sites = self.sites(drum, d);
        let keep = (self.coverage.unwrap_or(1.0) * sites.len() as Real).round() as usize;
        let mut rng = Pcg64::seed_from_u64(seed ^ GLUE_STREAM);
        sites.shuffle(&mut rng);
        sites.truncate(keep);
        sites.sort_by(|a, b| a.z.total_cmp(&b.z).then(a.y.total_cmp(&b.y)));
        for &position in &sites {
            particles.push_kinematic(ParticleInit {
                position,
                velocity: Vec3::ZERO,
                angular_velocity: Vec3::ZERO,
                radius: 0.5 * d,
                density,
            });
        }
        let mut wall_of_id = vec![NOT_GLUED; free];
        wall_of_id.resize(free + sites.len(), 0);
        GluedParticles { wall_of_id }
    }

    /// The sites of a dense hexagonal cover of glued spheres of diameter `d` (m).
    fn sites(&self, drum: &DrumScene, d: Real) -> Vec<Vec3> {
        let Rings {
            radius: rc,
            per_ring,
            step,
            min_gap,
        } = Rings::of(drum, d);
        let half = 0.5 * drum.length;
        let rings: Vec<Real> = match drum.axial {
            AxialEnds::Walls => {
                let span = drum.length - d;
                let n = (span / min_gap.max(1e-300)).floor() as usize + 1;
                let gap = if n > 1 { span / (n - 1) as Real } else { 0.0 };
                (0..n).map(|k| -half + 0.5 * d + k as Real * gap).collect()
            }
            AxialEnds::Periodic => {
                // An even number of rings, so that the turned rings alternate across the period.
                let n = ((drum.length / min_gap.max(1e-300)).floor() as usize / 2 * 2).max(2);
                let gap = drum.length / n as Real;
                (0..n).map(|k| -half + (k as Real + 0.5) * gap).collect()
            }
        };
        let mut sites = Vec::with_capacity(rings.len() * per_ring);
        for (k, &z) in rings.iter().enumerate() {
            let turn = if k % 2 == 1 { 0.5 * step } else { 0.0 };
            for j in 0..per_ring {
                let angle = j as Real * step + turn;
                sites.push(Vec3::new(rc * angle.cos(), rc * angle.sin(), z));
            }
        }
        sites
    }
}

/// The rings of a dense cover of glued spheres on the shell.
struct Rings {
    /// Radius of the glued centres, m.
    radius: Real,
    /// Sites per ring.
    per_ring: usize,
    /// Angle between neighbours on a ring, rad.
    step: Real,
    /// Smallest axial distance between rings, m.
    min_gap: Real,
}

impl Rings {
    /// The rings of glued spheres of diameter `d` (m) in `drum`.
    fn of(drum: &DrumScene, d: Real) -> Self {
        let spacing = d * (1.0 + GLUED_GAP);
        let radius = drum.radius() - 0.5 * d;
        // The chord between neighbours on a ring is at least `spacing`.
        let per_ring = (PI / (0.5 * spacing / radius).min(1.0).asin())
            .floor()
            .max(1.0) as usize;
        let step = 2.0 * PI / per_ring as Real;
        // The next ring is turned by half a step: the chord across half a step, then the axial
        // gap that makes the distance to that ring's nearest sites `spacing`.
        let half_chord = 2.0 * radius * (0.25 * step).sin();
        // At least half a spacing: every second ring repeats the angles of the first, so two
        // rings apart are a spacing apart (and a ring count stays bounded by length / (d/2)).
        let min_gap = (spacing * spacing - half_chord * half_chord)
            .max(0.0)
            .sqrt()
            .max(0.5 * spacing);
        Self {
            radius,
            per_ring,
            step,
            min_gap,
        }
    }
}
