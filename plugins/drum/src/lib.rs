//! The horizontal rotating drum of Qi et al. (2015), `[scene] type = "drum"`.
//!
//! The drum's axis is z, through the origin; gravity points along −y; the drum turns clockwise
//! seen from +z (ω_z = −ω), as in the paper's Fig. 1. Its shell is the inner surface of a
//! cylinder of radius D/2; with `axial = "walls"` two flat end plates at z = ±L/2 turn with it,
//! with `axial = "periodic"` the z axis wraps around instead. Both map onto themselves as the
//! drum turns, so the schedule has no wall-motion system: only the wall velocity ω × r at the
//! contact point changes, which the driver ramps up during spin-up.
//!
//! The particle count is given (`particles`) or follows from the bulk fill fraction:
//! N = round(fill_level · packing_fraction · πR²L / V̄), with V̄ the mean sphere volume.
//! [`fill`] places them without overlap; [`run`](mod@run) drives the phases and the sampling.

pub mod analyse;
pub mod fill;
pub mod run;
pub mod shell;

pub use shell::{EndPlates, Shell, ShellKind};

use bevy_ecs::world::World;
use scree_broadphase::PeriodicBox;
use scree_config::{ParticleCount, Scene, SceneConfig, SceneRegistration, SceneSetup};
use scree_core::{
    ConfigError, ConfigResult, PI, Particles, Real, StepSchedule, StepSystems, Vec3, format_number,
};
use scree_walls::{Wall, WallMotion, WallShape};
use serde::{Deserialize, Serialize};

/// How the drum ends along its axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AxialEnds {
    /// Flat end plates turning with the drum.
    #[default]
    Walls,
    /// Periodic along the axis: no end plates.
    Periodic,
}

/// `[scene] type = "drum"`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DrumScene {
    /// Inner diameter D, m.
    pub diameter: Real,
    /// Inner length L, m.
    pub length: Real,
    /// Rotation speed, revolutions per minute (give this or `froude`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rpm: Option<Real>,
    /// Froude number Fr = ω²R/g, dimensionless (give this or `rpm`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub froude: Option<Real>,
    /// Bulk volume of the bed as a fraction of the drum volume (give this or `particles`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fill_level: Option<Real>,
    /// Number of particles (give this or `fill_level`); `2e4` reads as 20000.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "scree_config::count::optional"
    )]
    pub particles: Option<usize>,
    /// Solid fraction that turns `fill_level` into a particle count, dimensionless.
    #[serde(default = "default_packing_fraction")]
    pub packing_fraction: Real,
    /// End plates or a periodic axis.
    #[serde(default)]
    pub axial: AxialEnds,
    /// Magnitude of gravity, m/s², along −y.
    #[serde(default = "default_gravity")]
    pub gravity: Real,
    /// The shell's inner surface, smooth or rough, and its contact parameters (`[scene.shell]`).
    #[serde(default, skip_serializing_if = "is_default")]
    pub shell: Shell,
    /// The end plates' contact parameters (`[scene.plates]`).
    #[serde(default, skip_serializing_if = "is_default")]
    pub plates: EndPlates,
}

fn is_default<T: Default + PartialEq>(value: &T) -> bool {
    *value == T::default()
}

fn default_packing_fraction() -> Real {
    0.65
}

fn default_gravity() -> Real {
    9.81
}

inventory::submit! {
    SceneRegistration { name: "drum", summary: "horizontal rotating drum in the rolling regime (Qi et al. 2015)" }
}

impl DrumScene {
    /// Drum radius R, m.
    pub fn radius(&self) -> Real {
        0.5 * self.diameter
    }

    /// Angular speed ω, rad/s (from `rpm`, or from `froude` as √(Fr·g/R)).
    pub fn omega(&self) -> Real {
        match (self.rpm, self.froude) {
            (Some(rpm), _) => rpm * 2.0 * PI / 60.0,
            (None, Some(fr)) => (fr * self.gravity / self.radius()).sqrt(),
            (None, None) => 0.0,
        }
    }

    /// Signed angular velocity about +z, rad/s: −ω, the drum turning clockwise seen from +z.
    pub fn omega_z(&self) -> Real {
        -self.omega()
    }

    /// Fastest speed a sphere may reach in this drum before the health checks stop the run,
    /// m/s: 50 times the wall speed plus 10 times √(gD), far above anything a turning bed does.
    pub fn speed_limit(&self) -> Real {
        50.0 * self.omega() * self.radius() + 10.0 * (self.gravity * self.diameter).sqrt()
    }

    /// Slot of the first sphere of `particles` more than `margin` (m) outside the drum: beyond
    /// the shell, or beyond an end plate where the drum has them.
    pub fn sphere_outside(&self, particles: &Particles, margin: Real) -> Option<usize> {
        let (r, h) = (self.radius(), 0.5 * self.length);
        let plates = self.axial == AxialEnds::Walls;
        particles
            .position
            .iter()
            .position(|x| x.x.hypot(x.y) > r + margin || (plates && x.z.abs() > h + margin))
    }

    /// Froude number ω²R/g, dimensionless.
    pub fn froude_number(&self) -> Real {
        self.omega().powi(2) * self.radius() / self.gravity
    }

    /// Time of one revolution, s.
    pub fn period(&self) -> Real {
        2.0 * PI / self.omega()
    }

    /// Drum volume πR²L, m³.
    pub fn volume(&self) -> Real {
        PI * self.radius().powi(2) * self.length
    }

    /// Number of particles: `particles`, or round(fill_level · packing_fraction · πR²L / V̄).
    pub fn particle_count(&self, config: &SceneConfig) -> usize {
        self.particles.unwrap_or_else(|| {
            let fill = self.fill_level.unwrap_or(0.0);
            (fill * self.packing_fraction * self.volume() / config.particles.mean_volume()).round()
                as usize
        })
    }

    /// The walls: the shell, and the end plates when the ends are walls, all at rest.
    pub fn walls(&self) -> Vec<Wall> {
        let still = WallMotion::default();
        let mut walls = vec![Wall {
            name: "shell".into(),
            shape: WallShape::Cylinder {
                point: Vec3::ZERO,
                axis: Vec3::Z,
                radius: self.radius(),
            },
            motion: still,
            contact: self.shell.contact.clone(),
        }];
        if self.axial == AxialEnds::Walls {
            let h = 0.5 * self.length;
            walls.push(Wall {
                name: "end_back".into(),
                shape: WallShape::Plane {
                    point: Vec3::new(0.0, 0.0, -h),
                    normal: Vec3::Z,
                },
                motion: still,
                contact: self.plates.contact.clone(),
            });
            walls.push(Wall {
                name: "end_front".into(),
                shape: WallShape::Plane {
                    point: Vec3::new(0.0, 0.0, h),
                    normal: -Vec3::Z,
                },
                motion: still,
                contact: self.plates.contact.clone(),
            });
        }
        walls
    }
}

fn exactly_one(key_a: &str, a: bool, key_b: &str, b: bool) -> ConfigResult<()> {
    if a == b {
        return Err(ConfigError::Invalid {
            key: format!("{key_a}, {key_b}"),
            message: format!(
                "give exactly one of `{key_a}` and `{key_b}` ({})",
                if a { "both given" } else { "neither given" }
            ),
        });
    }
    Ok(())
}

#[typetag::serde(name = "drum")]
impl Scene for DrumScene {
    fn validate(&self, config: &SceneConfig) -> ConfigResult<Vec<String>> {
        ConfigError::check_positive("scene.diameter", self.diameter, "m")?;
        ConfigError::check_positive("scene.length", self.length, "m")?;
        ConfigError::check_positive("scene.gravity", self.gravity, "m/s^2")?;
        self.shell.validate(self)?;
        config.check_wall_contact("scene.shell.contact", &self.shell.contact)?;
        if !self.plates.contact.is_empty() {
            if self.axial == AxialEnds::Periodic {
                return Err(ConfigError::Invalid {
                    key: "scene.plates".into(),
                    message: "a drum with `axial = \"periodic\"` has no end plates".into(),
                });
            }
            config.check_wall_contact("scene.plates.contact", &self.plates.contact)?;
        }
        exactly_one(
            "scene.rpm",
            self.rpm.is_some(),
            "scene.froude",
            self.froude.is_some(),
        )?;
        if let Some(fr) = self.froude {
            ConfigError::check_range(
                "scene.froude",
                fr,
                Some((0.0, true)),
                Some((1.0, true)),
                "dimensionless (Fr ≥ 1 centrifuges)",
            )?;
        }
        exactly_one(
            "scene.fill_level",
            self.fill_level.is_some(),
            "scene.particles",
            self.particles.is_some(),
        )?;
        if let Some(f) = self.fill_level {
            ConfigError::check_range(
                "scene.fill_level",
                f,
                Some((0.0, true)),
                Some((1.0, true)),
                "fraction of the drum volume",
            )?;
        }
        if let Some(n) = self.particles {
            ConfigError::check_range(
                "scene.particles",
                n as Real,
                Some((1.0, false)),
                None,
                "particles",
            )?;
        }
        ConfigError::check_range(
            "scene.packing_fraction",
            self.packing_fraction,
            Some((0.0, true)),
            Some((0.74, false)),
            "dimensionless",
        )?;
        let d_max = config.particles.max_diameter();
        let key = if config.particles.diameter.is_some() {
            "particles.diameter"
        } else {
            "particles.size.max"
        };
        ConfigError::check_range(
            key,
            d_max,
            Some((0.0, true)),
            Some((0.1 * self.diameter, false)),
            "m (at most a tenth of the drum diameter)",
        )?;
        if let Some(rpm) = self.rpm {
            let limit = (self.gravity / self.radius()).sqrt() * 60.0 / (2.0 * PI);
            ConfigError::check_range(
                "scene.rpm",
                rpm,
                Some((0.0, true)),
                Some((limit, true)),
                "rev/min (Fr = ω²R/g < 1: faster centrifuges)",
            )?;
        }
        let sites = fill::site_count(self, d_max);
        if sites > fill::MAX_SITES {
            return Err(ConfigError::Invalid {
                key: key.into(),
                message: format!(
                    "{} m spheres in this drum need {} fill sites, more than the {} scree fills (use larger particles or a smaller drum)",
                    format_number(d_max),
                    format_number(sites),
                    format_number(fill::MAX_SITES)
                ),
            });
        }
        let n = self.particle_count(config);
        if n == 0 {
            return Err(ConfigError::Invalid {
                key: "scene.fill_level".into(),
                message: format!(
                    "{} gives no particle at all; raise it or give `scene.particles`",
                    format_number(self.fill_level.unwrap_or(0.0))
                ),
            });
        }
        if self.axial == AxialEnds::Walls {
            let margin = config
                .sampling
                .end_margin
                .unwrap_or_else(|| config.particles.mean_diameter());
            if 2.0 * margin >= self.length {
                return Err(ConfigError::OutOfRange {
                    key: "sampling.end_margin".into(),
                    value: margin,
                    allowed: format!(
                        "0 ≤ value < {} (half of scene.length; default one mean diameter)",
                        format_number(0.5 * self.length)
                    ),
                    unit: "m".into(),
                });
            }
        }
        let mut warnings = Vec::new();
        if self.froude_number() > 0.3 {
            warnings.push(format!(
                "Fr = {} is above the rolling regime (about 1e-4 < Fr < 0.3); expect cascading or cataracting",
                format_number(self.froude_number())
            ));
        }
        Ok(warnings)
    }

    fn setup(&self, config: &SceneConfig) -> ConfigResult<SceneSetup> {
        let mut particles = fill::fill(self, config)?;
        let glued = self
            .shell
            .glue(self, &mut particles, config.particles.density, config.seed);
        let periodic = match self.axial {
            AxialEnds::Walls => PeriodicBox::NONE,
            AxialEnds::Periodic => PeriodicBox::NONE.with_axis(
                2,
                -0.5 * self.length,
                0.5 * self.length,
                "scene.length",
            ),
        };
        Ok(SceneSetup {
            particles,
            walls: self.walls(),
            gravity: Vec3::new(0.0, -self.gravity, 0.0),
            periodic,
            glued,
        })
    }

    fn impact_speed(&self, _config: &SceneConfig) -> Real {
        // Particles meet at about the drum's wall speed in the flowing layer, and fall at about
        // that speed while the bed settles.
        (self.omega() * self.radius()).max((2.0 * self.gravity * 0.05 * self.diameter).sqrt())
    }

    fn particle_count(&self, config: &SceneConfig) -> ParticleCount {
        ParticleCount {
            particles: DrumScene::particle_count(self, config),
            key: if self.particles.is_some() {
                "scene.particles"
            } else {
                "scene.fill_level"
            },
        }
    }

    fn planned_duration(&self, config: &SceneConfig) -> Option<Real> {
        let r = &config.run;
        Some(
            r.settle_time
                + (r.spin_up_revolutions + r.revolutions + r.sample_revolutions) * self.period(),
        )
    }

    fn install_samplers(
        &self,
        config: &SceneConfig,
        schedule: &mut StepSchedule,
        world: &mut World,
    ) {
        world.insert_resource(run::DrumSampler::new(self, config));
        world.insert_resource(run::DrumAnalysisSettings::of(config));
        world.insert_resource(run::DrumProgress::default());
        scree_core::register_state::<run::DrumSampler>(world, "drum.sampler");
        scree_core::register_state_check(world, "drum.sampler", |w| {
            w.resource::<run::DrumSampler>().field.check_consistent()
        });
        scree_core::register_state::<run::DrumProgress>(world, "drum.progress");
        schedule.add(StepSystems::Sample, run::sample_drum);
    }
}
