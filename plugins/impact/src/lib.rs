//! One binary collision, for verifying contact laws against theory.
//!
//! The plane of incidence is x–y and the contact normal is +y. With `target = "wall"` a sphere
//! at `y = R + gap` hits the plane `y = 0`; with `target = "sphere"` two identical spheres, the
//! second the point mirror of the first, meet at the origin with relative speed `speed`. The
//! approach velocity makes the angle `angle_deg` with the normal; `spin` (rad/s, about +z) is the
//! first sphere's initial spin, and the second sphere spins the opposite way, so that at normal
//! incidence the two contact points move together (Chung & Ooi 2011, test 7).

use scree_checkpoint::Checkpoint;
use scree_config::{ParticleCount, Scene, SceneConfig, SceneRegistration, SceneSetup};
use scree_core::{ConfigError, ConfigResult, ParticleInit, Particles, Real, Vec3, format_number};
use scree_engine::{RunError, RunOptions, RunOutcome, SceneRunner, Simulation, check_output_dir};
use scree_walls::{Wall, WallShape};
use serde::{Deserialize, Serialize};

/// Steps per Hertz collision time of the default time step of an impact.
pub const DEFAULT_STEPS_PER_COLLISION: Real = 2000.0;

/// What the sphere hits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ImpactTarget {
    /// The plane y = 0, fixed.
    Wall,
    /// An identical sphere moving the other way.
    Sphere,
}

/// `[scene] type = "impact"`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ImpactScene {
    /// What the sphere hits.
    pub target: ImpactTarget,
    /// Relative approach speed of the centres, m/s.
    pub speed: Real,
    /// Angle between the approach velocity and the contact normal, degrees, 0 ≤ angle < 90.
    #[serde(default)]
    pub angle_deg: Real,
    /// Initial spin of the first sphere about the axis normal to the plane of incidence, rad/s.
    #[serde(default)]
    pub spin: Real,
}

inventory::submit! {
    SceneRegistration { name: "impact", summary: "one binary collision, sphere-wall or sphere-sphere (contact-law verification)" }
}

impl ImpactScene {
    fn radius(config: &SceneConfig) -> Real {
        0.5 * config.particles.mean_diameter()
    }
}

#[typetag::serde(name = "impact")]
impl Scene for ImpactScene {
    fn validate(&self, config: &SceneConfig) -> ConfigResult<Vec<String>> {
        if config.particles.diameter.is_none() {
            return Err(ConfigError::Invalid {
                key: "particles.diameter".into(),
                message:
                    "an impact is between equal spheres: give `diameter`, not a size distribution"
                        .into(),
            });
        }
        ConfigError::check_positive("scene.speed", self.speed, "m/s")?;
        ConfigError::check_range(
            "scene.angle_deg",
            self.angle_deg,
            Some((0.0, false)),
            Some((90.0, true)),
            "degrees",
        )?;
        ConfigError::check_range("scene.spin", self.spin, None, None, "rad/s")?;
        Ok(Vec::new())
    }

    fn setup(&self, config: &SceneConfig) -> ConfigResult<SceneSetup> {
        let r = Self::radius(config);
        let angle = self.angle_deg.to_radians();
        let dir = Vec3::new(angle.sin(), -angle.cos(), 0.0);
        // Contact starts a few steps after t = 0, mid-step: a gap of a whole number of steps
        // would put the first contact exactly at zero overlap, where rounding alone decides
        // whether a dashpot acts for one more step.
        let gap = 3.5 * self.speed * angle.cos() * scree_engine::resolve_dt(config)?;
        let sphere = |position: Vec3, velocity: Vec3, spin: Real| ParticleInit {
            position,
            velocity,
            angular_velocity: Vec3::new(0.0, 0.0, spin),
            radius: r,
            density: config.particles.density,
        };
        let mut particles = Particles::default();
        let mut walls = Vec::new();
        match self.target {
            ImpactTarget::Wall => {
                particles.push(sphere(
                    Vec3::new(0.0, r + gap, 0.0),
                    self.speed * dir,
                    self.spin,
                ));
                walls.push(Wall::fixed(
                    "target",
                    WallShape::Plane {
                        point: Vec3::ZERO,
                        normal: Vec3::Y,
                    },
                ));
            }
            ImpactTarget::Sphere => {
                let half = Vec3::new(0.0, r + 0.5 * gap, 0.0);
                particles.push(sphere(half, 0.5 * self.speed * dir, self.spin));
                particles.push(sphere(-half, -0.5 * self.speed * dir, -self.spin));
            }
        }
        Ok(SceneSetup {
            particles,
            walls,
            gravity: Vec3::ZERO,
            periodic: Default::default(),
            glued: Default::default(),
        })
    }

    fn impact_speed(&self, _config: &SceneConfig) -> Real {
        self.speed
    }

    fn default_dt(&self, config: &SceneConfig) -> Real {
        let m = config.particles.mass();
        let r = Self::radius(config);
        let (m_eff, r_eff) = match self.target {
            ImpactTarget::Wall => (m, r),
            ImpactTarget::Sphere => (0.5 * m, 0.5 * r),
        };
        config.contact.collision_time(m_eff, r_eff, self.speed) / DEFAULT_STEPS_PER_COLLISION
    }

    fn particle_count(&self, _config: &SceneConfig) -> ParticleCount {
        ParticleCount {
            particles: match self.target {
                ImpactTarget::Wall => 1,
                ImpactTarget::Sphere => 2,
            },
            key: "scene.target",
        }
    }

    fn planned_duration(&self, _config: &SceneConfig) -> Option<Real> {
        None
    }
}

/// What an impact measured (its `summary.json`). Velocities are of the first sphere, relative to the target.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ImpactReport {
    /// Largest normal overlap during the contact, m.
    pub max_overlap_m: Real,
    /// Time the spheres overlapped, s.
    pub contact_duration_s: Real,
    /// Largest normal contact force, N.
    pub max_normal_force_n: Real,
    /// −v′n/vn of the relative centre velocity, dimensionless.
    pub restitution_normal: Real,
    /// Tangential centre velocity after / before, dimensionless (null at normal incidence).
    pub restitution_tangential: Option<Real>,
    /// Spin of the first sphere after the impact, rad/s (about +z).
    pub rebound_angular_velocity_rad_s: Real,
    /// Angle of the contact point's velocity after the impact from the normal, degrees
    /// (Chung & Ooi's convention: positive in the direction of the incoming tangential velocity).
    pub rebound_angle_deg: Real,
    /// Steps simulated.
    pub steps: u64,
}

/// Relative centre velocity, spins and normal overlap of the first sphere against its target.
struct Kinematics {
    normal: Vec3,
    velocity: Vec3,
    spin_sum: Vec3,
    overlap: Real,
    spin: Vec3,
}

fn kinematics(p: &Particles, target: ImpactTarget) -> Kinematics {
    let slot = p.slot_of_id();
    let a = slot[0] as usize;
    let (xa, va, wa) = (
        p.position[a],
        p.velocity[a].truncate(),
        p.angular_velocity[a].truncate(),
    );
    match target {
        ImpactTarget::Wall => Kinematics {
            normal: Vec3::Y,
            velocity: va,
            spin_sum: xa.w * wa,
            overlap: xa.w - xa.y,
            spin: wa,
        },
        ImpactTarget::Sphere => {
            let b = slot[1] as usize;
            let xb = p.position[b];
            let d = xa.truncate() - xb.truncate();
            Kinematics {
                normal: d.normalize(),
                overlap: xa.w + xb.w - d.length(),
                velocity: va - p.velocity[b].truncate(),
                spin_sum: xa.w * wa + xb.w * p.angular_velocity[b].truncate(),
                spin: wa,
            }
        }
    }
}

impl ImpactScene {
    /// Simulates the impact of `config` (whose scene this is) until the bodies separate.
    pub fn simulate(&self, config: &SceneConfig) -> ConfigResult<ImpactReport> {
        let mut sim = Simulation::new(config)?;
        let dt = sim.clock().dt;
        let before = kinematics(sim.particles(), self.target);
        let budget = (20.0 * DEFAULT_STEPS_PER_COLLISION)
            .max(20.0 * scree_engine::collision_time(config) / dt) as u64
            + 100;
        let (mut max_overlap, mut max_force, mut touching_steps) = (0.0 as Real, 0.0 as Real, 0u64);
        let mut touched = false;
        loop {
            let k = kinematics(sim.particles(), self.target);
            let slot_a = sim.particles().slot_of_id()[0] as usize;
            if k.overlap > 0.0 {
                touched = true;
                touching_steps += 1;
                max_overlap = max_overlap.max(k.overlap);
            } else if touched {
                break;
            }
            if sim.clock().step > budget {
                return Err(ConfigError::Invalid {
                    key: "scene".into(),
                    message: format!(
                        "the bodies did not {} within {budget} steps",
                        if touched { "separate" } else { "meet" }
                    ),
                });
            }
            sim.step();
            // On the GPU backend, the particles the loop reads come back every step.
            sim.sync().map_err(|e| ConfigError::Invalid {
                key: "scene".into(),
                message: e.to_string(),
            })?;
            max_force = max_force.max(sim.loads().force[slot_a].truncate().dot(k.normal));
        }
        let after = kinematics(sim.particles(), self.target);
        let tangential_before = before.velocity.x;
        let contact_point_after = after.velocity - after.spin_sum.cross(Vec3::Y);
        Ok(ImpactReport {
            max_overlap_m: max_overlap,
            contact_duration_s: touching_steps as Real * dt,
            max_normal_force_n: max_force,
            restitution_normal: -after.velocity.y / before.velocity.y,
            restitution_tangential: (tangential_before != 0.0)
                .then(|| after.velocity.x / tangential_before),
            rebound_angular_velocity_rad_s: after.spin.z,
            rebound_angle_deg: contact_point_after
                .x
                .atan2(contact_point_after.y)
                .to_degrees(),
            steps: sim.clock().step,
        })
    }
}

impl std::fmt::Display for ImpactReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let tangential = self
            .restitution_tangential
            .map_or("-".into(), format_number);
        writeln!(
            f,
            "max overlap            {} m",
            format_number(self.max_overlap_m)
        )?;
        writeln!(
            f,
            "contact duration       {} s",
            format_number(self.contact_duration_s)
        )?;
        writeln!(
            f,
            "max normal force       {} N",
            format_number(self.max_normal_force_n)
        )?;
        writeln!(
            f,
            "restitution, normal    {}",
            format_number(self.restitution_normal)
        )?;
        writeln!(f, "restitution, tangent   {tangential}")?;
        writeln!(
            f,
            "rebound spin           {} rad/s",
            format_number(self.rebound_angular_velocity_rad_s)
        )?;
        writeln!(
            f,
            "rebound angle          {} deg",
            format_number(self.rebound_angle_deg)
        )?;
        writeln!(f, "steps                  {}", self.steps)
    }
}

#[typetag::serde(name = "impact")]
impl SceneRunner for ImpactScene {
    /// Simulates the impact and returns its report as the summary. An impact lasts a few
    /// thousand steps: it has no phases and writes no checkpoint.
    fn run(
        &self,
        config: &SceneConfig,
        checkpoint: Option<&Checkpoint>,
        options: &RunOptions,
    ) -> Result<RunOutcome, RunError> {
        if checkpoint.is_some() {
            return Err(RunError::Output(
                "an impact writes no checkpoint to resume from; run its scene file".into(),
            ));
        }
        check_output_dir(&options.out_dir)?;
        let report = self.simulate(config)?;
        Ok(RunOutcome::Finished {
            summary: serde_json::to_value(report).map_err(|e| RunError::Output(e.to_string()))?,
            headline: report.to_string(),
        })
    }
}
