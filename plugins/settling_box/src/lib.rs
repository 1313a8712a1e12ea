//! A box of spheres settling under gravity: the throughput and determinism scene.
//!
//! `particles` spheres start on a jittered cubic lattice (spacing 1.1 × the largest diameter d,
//! seeded jitter of 0.04 d; diameters drawn from `[particles]`) filling the box from the floor up, at rest, and fall under gravity onto the floor.
//! Every axis has two walls, except the axes named in `periodic`. `scree run` lets them settle for
//! `duration` seconds and writes what the bed came to ([`run`](mod@run)).

pub mod run;

use bevy_ecs::world::World;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use scree_broadphase::PeriodicBox;
use scree_config::{ParticleCount, Scene, SceneConfig, SceneRegistration, SceneSetup};
use scree_core::{ConfigError, ConfigResult, ParticleInit, Particles, Real, StepSchedule, Vec3};
use scree_walls::{Wall, WallShape};
use serde::{Deserialize, Serialize};

/// `[scene] type = "box"`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SettlingBox {
    /// Inner size of the box along x, y, z, m; it spans [0, size] on each axis.
    pub size: [Real; 3],
    /// Number of spheres; `2e4` reads as 20000.
    #[serde(deserialize_with = "scree_config::count::deserialize")]
    pub particles: usize,
    /// Axes without walls that wrap around instead (`"x"`, `"y"`, `"z"`).
    #[serde(default)]
    pub periodic: Vec<String>,
    /// Gravitational acceleration, m/s².
    #[serde(default = "default_gravity")]
    pub gravity: [Real; 3],
    /// Simulated time that `scree run` covers, s (benchmarks and schedules need none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub duration: Option<Real>,
}

fn default_gravity() -> [Real; 3] {
    [0.0, -9.81, 0.0]
}

inventory::submit! {
    SceneRegistration { name: "box", summary: "spheres settling under gravity in a box (throughput, determinism)" }
}

impl SettlingBox {
    fn periodic_axes(&self) -> ConfigResult<[bool; 3]> {
        let mut axes = [false; 3];
        for name in &self.periodic {
            let k = ["x", "y", "z"]
                .iter()
                .position(|a| a == name)
                .ok_or_else(|| ConfigError::Invalid {
                    key: "scene.periodic".into(),
                    message: format!("unknown axis `{name}`; use \"x\", \"y\" or \"z\""),
                })?;
            axes[k] = true;
        }
        Ok(axes)
    }

    /// Lattice sites per axis for spacing `s`, m.
    fn sites(&self, s: Real) -> [usize; 3] {
        self.size.map(|l| (l / s).floor().max(0.0) as usize)
    }
}

#[typetag::serde(name = "box")]
impl Scene for SettlingBox {
    fn validate(&self, config: &SceneConfig) -> ConfigResult<Vec<String>> {
        for (k, l) in self.size.iter().enumerate() {
            ConfigError::check_positive(&format!("scene.size[{k}]"), *l, "m")?;
        }
        self.periodic_axes()?;
        if let Some(t) = self.duration {
            ConfigError::check_positive("scene.duration", t, "s")?;
        }
        let sites = self.sites(1.1 * config.particles.max_diameter());
        let capacity = sites
            .iter()
            .try_fold(1usize, |a, &b| a.checked_mul(b))
            .unwrap_or(usize::MAX);
        if self.particles == 0 || self.particles > capacity {
            return Err(ConfigError::OutOfRange {
                key: "scene.particles".into(),
                value: self.particles as Real,
                allowed: format!(
                    "1 ≤ value ≤ {capacity} (lattice sites of spacing 1.1 d in the box)"
                ),
                unit: "particles".into(),
            });
        }
        Ok(Vec::new())
    }

    fn setup(&self, config: &SceneConfig) -> ConfigResult<SceneSetup> {
        let d = config.particles.max_diameter();
        let s = 1.1 * d;
        let [nx, _, nz] = self.sites(s);
        let mut rng = Pcg64::seed_from_u64(config.seed);
        let mut particles = Particles::default();
        for k in 0..self.particles {
            let (ix, iz, iy) = (k % nx, (k / nx) % nz, k / (nx * nz));
            let jitter = Vec3::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            );
            let site = Vec3::new(ix as Real + 0.5, iy as Real + 0.5, iz as Real + 0.5) * s;
            particles.push(ParticleInit {
                position: site + 0.04 * d * jitter,
                velocity: Vec3::ZERO,
                angular_velocity: Vec3::ZERO,
                radius: 0.5 * config.particles.sample_diameter(&mut rng),
                density: config.particles.density,
            });
        }
        let periodic = self.periodic_axes()?;
        let mut walls = Vec::new();
        let mut periodic_box = PeriodicBox::NONE;
        for (k, name) in ["x", "y", "z"].iter().enumerate() {
            if periodic[k] {
                let key = ["scene.size[0]", "scene.size[1]", "scene.size[2]"][k];
                periodic_box = periodic_box.with_axis(k, 0.0, self.size[k], key);
                continue;
            }
            let normal = Vec3::AXES[k];
            for (side, point, n) in [
                ("low", Vec3::ZERO, normal),
                ("high", normal * self.size[k], -normal),
            ] {
                walls.push(Wall::fixed(
                    &format!("{name}_{side}"),
                    WallShape::Plane { point, normal: n },
                ));
            }
        }
        Ok(SceneSetup {
            particles,
            walls,
            gravity: Vec3::from(self.gravity),
            periodic: periodic_box,
            glued: Default::default(),
        })
    }

    fn impact_speed(&self, config: &SceneConfig) -> Real {
        // Free fall from the top of the box.
        let h = self.sites(1.1 * config.particles.max_diameter())[1] as Real
            * 1.1
            * config.particles.max_diameter();
        (2.0 * Vec3::from(self.gravity).length() * h.min(self.size[1]))
            .sqrt()
            .max(0.01)
    }

    fn particle_count(&self, _config: &SceneConfig) -> ParticleCount {
        ParticleCount {
            particles: self.particles,
            key: "scene.particles",
        }
    }

    fn planned_duration(&self, _config: &SceneConfig) -> Option<Real> {
        self.duration
    }

    fn install_samplers(
        &self,
        _config: &SceneConfig,
        _schedule: &mut StepSchedule,
        world: &mut World,
    ) {
        world.insert_resource(run::BoxProgress::default());
        scree_core::register_state::<run::BoxProgress>(world, "box.progress");
    }
}
