//! Walls: rigid bodies of infinite mass and radius that particles touch.
//!
//! A [`Wall`] is a [`WallShape`] (a plane, or the inner surface of a cylinder) with an optional
//! [`WallMotion`]: a translation velocity and an angular velocity about an axis through a point.
//! The contact stage asks a wall for the contact with a sphere ([`Wall::contact`]) and for the
//! wall's velocity at the contact point ([`Wall::velocity_at`]), which enters the slip velocity
//! and the tangential history. A wall may carry its own contact parameters ([`Wall::contact`]),
//! which the contact law merges over its `[contact.wall]` table. When some wall's motion changes its geometry (a translating plane,
//! a plane tilting about an axis), the engine installs [`advance_walls`] in
//! [`StepSystems::Wall`](scree_core::StepSystems); a drum spinning about its own axis, whose shell
//! and end plates map onto themselves, needs none.

use bevy_ecs::prelude::*;
use scree_core::tagged::{refuse_keys, required};
use scree_core::{ConfigError, ConfigResult, Real, SimClock, Vec3};
use serde::{Deserialize, Serialize};

/// Geometry of a wall.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "shape", rename_all = "snake_case", deny_unknown_fields)]
pub enum WallShape {
    /// An infinite plane; particles live on the side `normal` points to.
    Plane {
        /// A point of the plane, m.
        point: Vec3,
        /// Unit normal pointing into the particles' side (normalised on validation).
        normal: Vec3,
    },
    /// The inner surface of an infinite circular cylinder; particles live inside.
    Cylinder {
        /// A point on the axis, m.
        point: Vec3,
        /// Direction of the axis (normalised on validation).
        axis: Vec3,
        /// Inner radius, m.
        radius: Real,
    },
}

/// Rigid motion of a wall: velocity of `center` plus rotation about an axis through it.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WallMotion {
    /// Translation velocity, m/s.
    pub velocity: Vec3,
    /// Angular velocity, rad/s (direction = axis, right-handed).
    pub angular_velocity: Vec3,
    /// A point on the rotation axis at t = 0, m.
    pub center: Vec3,
}

/// One wall of the scene.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "WallTable")]
pub struct Wall {
    /// Name used in messages and outputs.
    pub name: String,
    /// Geometry: as configured at t = 0, then where [`advance_walls`] has moved it.
    #[serde(flatten)]
    pub shape: WallShape,
    /// Motion; none by default.
    #[serde(default)]
    pub motion: WallMotion,
    /// The wall's own contact parameters: keys of the law's `[contact.wall]` table, in its units,
    /// merged over that table by the law (`scree_contact::WallMaterials`); empty (the default):
    /// the `[contact.wall]` parameters. Config, not state: it never changes during a run.
    #[serde(default, skip_serializing_if = "toml::Table::is_empty")]
    pub contact: toml::Table,
}

/// A `[[walls]]` table as written: the keys of every shape, read as a plain struct so that
/// unknown keys are refused by name and a refused value keeps its key path (see
/// [`scree_core::tagged`]; serde also allows no `deny_unknown_fields` next to a flattened enum).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct WallTable {
    name: String,
    shape: ShapeKind,
    point: Vec3,
    normal: Option<Vec3>,
    axis: Option<Vec3>,
    radius: Option<Real>,
    #[serde(default)]
    motion: WallMotion,
    #[serde(default)]
    contact: toml::Table,
}

/// The `shape` of a [`WallTable`].
#[derive(Deserialize)]
#[serde(rename_all = "snake_case")]
enum ShapeKind {
    Plane,
    Cylinder,
}

impl TryFrom<WallTable> for Wall {
    type Error = String;

    fn try_from(t: WallTable) -> Result<Self, String> {
        let point = t.point;
        let shape = match t.shape {
            ShapeKind::Plane => {
                refuse_keys(
                    "shape",
                    "plane",
                    &[("axis", t.axis.is_some()), ("radius", t.radius.is_some())],
                )?;
                WallShape::Plane {
                    point,
                    normal: required(t.normal, "normal")?,
                }
            }
            ShapeKind::Cylinder => {
                refuse_keys("shape", "cylinder", &[("normal", t.normal.is_some())])?;
                WallShape::Cylinder {
                    point,
                    axis: required(t.axis, "axis")?,
                    radius: required(t.radius, "radius")?,
                }
            }
        };
        Ok(Wall {
            name: t.name,
            shape,
            motion: t.motion,
            contact: t.contact,
        })
    }
}

/// Contact between a sphere and a wall.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallContact {
    /// Unit normal from the wall towards the sphere's centre.
    pub normal: Vec3,
    /// Overlap, m (> 0).
    pub overlap: Real,
}

impl Wall {
    /// Checks the geometry and normalises the direction vectors. `key` is the config path of the
    /// wall, used in messages.
    pub fn validated(mut self, key: &str) -> ConfigResult<Self> {
        let unit = |v: Vec3, field: &str| -> ConfigResult<Vec3> {
            let l = v.length();
            if !(l.is_finite() && l > 0.0) {
                return Err(ConfigError::Invalid {
                    key: format!("{key}.{field}"),
                    message: format!("must be a non-zero finite vector, got {v:?}"),
                });
            }
            Ok(v / l)
        };
        self.shape = match self.shape {
            WallShape::Plane { point, normal } => WallShape::Plane {
                point,
                normal: unit(normal, "normal")?,
            },
            WallShape::Cylinder {
                point,
                axis,
                radius,
            } => {
                ConfigError::check_positive(&format!("{key}.radius"), radius, "m")?;
                WallShape::Cylinder {
                    point,
                    axis: unit(axis, "axis")?,
                    radius,
                }
            }
        };
        Ok(self)
    }

    /// A wall named `name` of shape `shape` (unit normal or axis), at rest, with the
    /// `[contact.wall]` parameters: for scenes built in code.
    pub fn fixed(name: &str, shape: WallShape) -> Self {
        Self {
            name: name.into(),
            shape,
            motion: WallMotion::default(),
            contact: toml::Table::new(),
        }
    }

    /// True when the motion moves the surface itself, so [`advance_walls`] must update it.
    pub fn geometry_moves(&self) -> bool {
        let m = &self.motion;
        if m.velocity != Vec3::ZERO {
            return true;
        }
        if m.angular_velocity == Vec3::ZERO {
            return false;
        }
        let w = m.angular_velocity.normalize();
        match self.shape {
            // A plane maps onto itself under a rotation about an axis along its normal.
            WallShape::Plane { normal, .. } => w.cross(normal).length() > 1e-12,
            // A cylinder maps onto itself under a rotation about its own axis.
            WallShape::Cylinder { point, axis, .. } => {
                w.cross(axis).length() > 1e-12 || (m.center - point).cross(axis).length() > 1e-12
            }
        }
    }

    /// The contact with a sphere of centre `x` (m) and radius `r` (m), if they overlap.
    #[inline]
    pub fn contact(&self, x: Vec3, r: Real) -> Option<WallContact> {
        match self.shape {
            WallShape::Plane { point, normal } => {
                let gap = (x - point).dot(normal);
                let overlap = r - gap;
                (overlap > 0.0).then_some(WallContact { normal, overlap })
            }
            WallShape::Cylinder {
                point,
                axis,
                radius,
            } => {
                let radial = radial_offset(x, point, axis);
                let dist2 = radial.length_squared();
                // Most spheres are well inside: reject them before the square root.
                let inner = radius - r;
                if inner > 0.0 && dist2 <= inner * inner {
                    return None;
                }
                let dist = dist2.sqrt();
                let overlap = dist + r - radius;
                if overlap <= 0.0 || dist == 0.0 {
                    return None;
                }
                Some(WallContact {
                    normal: -radial / dist,
                    overlap,
                })
            }
        }
    }

    /// Whether a sphere of centre `x` (m) and radius `r` (m) is within `margin` (m) of touching
    /// the wall: true wherever [`Wall::contact`] finds a contact, and for gaps below `margin`.
    /// The wall neighbour list keeps the spheres that may touch before they move `margin`.
    #[inline]
    pub fn may_touch(&self, x: Vec3, r: Real, margin: Real) -> bool {
        match self.shape {
            WallShape::Plane { point, normal } => (x - point).dot(normal) < r + margin,
            WallShape::Cylinder {
                point,
                axis,
                radius,
            } => {
                let inner = radius - r - margin;
                inner <= 0.0 || radial_offset(x, point, axis).length_squared() > inner * inner
            }
        }
    }

    /// Velocity of the wall's material at `point`, m/s.
    #[inline]
    pub fn velocity_at(&self, point: Vec3) -> Vec3 {
        self.motion.velocity
            + self
                .motion
                .angular_velocity
                .cross(point - self.motion.center)
    }

    /// Moves the wall rigidly by one step of `dt` seconds.
    pub fn advance(&mut self, dt: Real) {
        let m = self.motion;
        let rotation = glam::DQuat::from_scaled_axis(m.angular_velocity * dt);
        let shift = m.velocity * dt;
        let move_point = |p: Vec3| m.carry(p, dt);
        self.shape = match self.shape {
            WallShape::Plane { point, normal } => WallShape::Plane {
                point: move_point(point),
                normal: (rotation * normal).normalize(),
            },
            WallShape::Cylinder {
                point,
                axis,
                radius,
            } => WallShape::Cylinder {
                point: move_point(point),
                axis: (rotation * axis).normalize(),
                radius,
            },
        };
        self.motion.center += shift;
    }
}

/// The walls of the scene, indexed as in the config.
#[derive(Resource, Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Walls {
    /// Walls in config order.
    pub walls: Vec<Wall>,
}

/// Kinematic spheres glued to walls (a rough shell, a rough plate): each moves rigidly with
/// its wall — position, velocity ω × (x − c) + v and spin ω — instead of being integrated.
/// They take part in particle contacts (with infinite mass, see
/// [`Particles::push_kinematic`](scree_core::Particles::push_kinematic)) and walls do not touch
/// them. Fixed by the scene's set-up, so not part of a checkpoint's state.
#[derive(Resource, Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct GluedParticles {
    /// Per particle id: the index in [`Walls`] of the wall it is glued to, or [`NOT_GLUED`].
    pub wall_of_id: Vec<u32>,
}

/// [`GluedParticles::wall_of_id`] of a free particle.
pub const NOT_GLUED: u32 = u32::MAX;

impl GluedParticles {
    /// True when no particle is glued (the engine then installs no system for them).
    pub fn is_empty(&self) -> bool {
        self.wall_of_id.iter().all(|&w| w == NOT_GLUED)
    }

    /// Checks that every glued particle is kinematic and names a wall among `walls`; returns
    /// what disagrees.
    pub fn check(&self, particles: &scree_core::Particles, walls: usize) -> Result<(), String> {
        if self.is_empty() {
            return Ok(());
        }
        if self.wall_of_id.len() != particles.len() {
            return Err(format!(
                "{} glued entries for {} particles",
                self.wall_of_id.len(),
                particles.len()
            ));
        }
        for (slot, &id) in particles.id.iter().enumerate() {
            let wall = self.wall_of_id[id as usize];
            if wall != NOT_GLUED && (wall as usize >= walls || !particles.is_kinematic(slot)) {
                return Err(format!(
                    "particle {id} is glued to wall {wall} of {walls}, and must be kinematic"
                ));
            }
        }
        Ok(())
    }
}

/// The part of `x − point` (m) perpendicular to the unit `axis`: a point's offset from a
/// cylinder's axis, m.
#[inline]
fn radial_offset(x: Vec3, point: Vec3, axis: Vec3) -> Vec3 {
    let rel = x - point;
    rel - rel.dot(axis) * axis
}

impl WallMotion {
    /// Where the rigid motion carries `point` (m) in `dt` seconds:
    /// x′ = c + v·dt + R(ω·dt)(x − c).
    pub fn carry(&self, point: Vec3, dt: Real) -> Vec3 {
        let rotation = glam::DQuat::from_scaled_axis(self.angular_velocity * dt);
        self.center + self.velocity * dt + rotation * (point - self.center)
    }
}

/// Gives every glued particle the velocity that carries it with its wall over the coming step:
/// the chord (x′ − x)/dt of the wall's rigid motion, which is the leap-frog half-step velocity,
/// and the wall's spin. Runs just before the drift of the integrator, which then moves the
/// particle to x′ (kinematic particles feel no gravity). Installed only when there are some.
pub fn move_glued_particles(
    mut particles: ResMut<scree_core::Particles>,
    glued: Res<GluedParticles>,
    walls: Res<Walls>,
    clock: Res<SimClock>,
) {
    let scree_core::Particles {
        id,
        position,
        velocity,
        angular_velocity,
    } = &mut *particles;
    let dt = clock.dt;
    for (slot, &i) in id.iter().enumerate() {
        let wall = glued.wall_of_id[i as usize];
        if wall == NOT_GLUED {
            continue;
        }
        let motion = walls.walls[wall as usize].motion;
        let x = position[slot].truncate();
        velocity[slot] = ((motion.carry(x, dt) - x) / dt).extend(0.0);
        angular_velocity[slot] = motion.angular_velocity.extend(0.0);
    }
}

/// Moves every wall whose geometry changes by one step (installed only when one does).
pub fn advance_walls(mut walls: ResMut<Walls>, clock: Res<SimClock>) {
    for wall in walls.walls.iter_mut().filter(|w| w.geometry_moves()) {
        wall.advance(clock.dt);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cylinder(omega: Vec3) -> Wall {
        Wall {
            name: "drum".into(),
            shape: WallShape::Cylinder {
                point: Vec3::ZERO,
                axis: Vec3::Z,
                radius: 0.075,
            },
            motion: WallMotion {
                angular_velocity: omega,
                ..Default::default()
            },
            contact: Default::default(),
        }
    }

    #[test]
    fn cylinder_contact_points_inward() {
        let c = cylinder(Vec3::ZERO)
            .contact(Vec3::new(0.074, 0.0, 0.3), 0.0015)
            .unwrap();
        assert!((c.overlap - 0.0005).abs() < 1e-15);
        assert!((c.normal - Vec3::new(-1.0, 0.0, 0.0)).length() < 1e-15);
        assert!(
            cylinder(Vec3::ZERO)
                .contact(Vec3::new(0.07, 0.0, 0.0), 0.0015)
                .is_none()
        );
    }

    #[test]
    fn may_touch_holds_every_contact_and_the_gaps_below_the_margin() {
        let plane = Wall::fixed(
            "floor",
            WallShape::Plane {
                point: Vec3::ZERO,
                normal: Vec3::Y,
            },
        );
        let (r, margin) = (0.0015, 1e-4);
        for wall in [plane, cylinder(Vec3::ZERO)] {
            let mut apart = 0;
            // Centres along the wall's normal, from overlapping by the whole radius to 2.5 mm
            // apart: `may_touch` switches where the gap to the surface is `margin`.
            let surface_gap = |x: Vec3| match wall.shape {
                WallShape::Plane { .. } => x.y - r,
                WallShape::Cylinder { radius, .. } => radius - x.x - r,
            };
            for k in 0..=400 {
                let offset = 4e-3 * k as Real / 400.0;
                let x = match wall.shape {
                    WallShape::Plane { .. } => Vec3::new(0.3, offset, -0.2),
                    WallShape::Cylinder { radius, .. } => Vec3::new(radius - offset, 0.0, 0.3),
                };
                let gap = surface_gap(x);
                let near = wall.may_touch(x, r, margin);
                if wall.contact(x, r).is_some() {
                    assert!(near, "{}: a contact at {x} not kept", wall.name);
                }
                if (gap - margin).abs() > 1e-12 {
                    assert_eq!(
                        near,
                        gap < margin,
                        "{}: gap {gap} m, margin {margin} m",
                        wall.name
                    );
                }
                apart += usize::from(gap > margin);
            }
            assert!(apart > 100, "{}: only {apart} centres apart", wall.name);
        }
        // A sphere wider than the cylinder's inner radius less the margin is near everywhere.
        assert!(cylinder(Vec3::ZERO).may_touch(Vec3::ZERO, 0.07, 0.01));
    }

    #[test]
    fn spinning_drum_has_surface_speed_omega_r_and_fixed_geometry() {
        let w = cylinder(Vec3::new(0.0, 0.0, 3.42));
        let v = w.velocity_at(Vec3::new(0.075, 0.0, 0.01));
        assert!((v - Vec3::new(0.0, 3.42 * 0.075, 0.0)).length() < 1e-15);
        assert!(!w.geometry_moves());
    }

    #[test]
    fn translating_plane_moves() {
        let mut w = Wall {
            name: "piston".into(),
            shape: WallShape::Plane {
                point: Vec3::ZERO,
                normal: Vec3::Y,
            },
            motion: WallMotion {
                velocity: Vec3::new(0.0, 0.5, 0.0),
                ..Default::default()
            },
            contact: Default::default(),
        };
        assert!(w.geometry_moves());
        for _ in 0..10 {
            w.advance(0.1);
        }
        let WallShape::Plane { point, .. } = w.shape else {
            unreachable!()
        };
        assert!((point.y - 0.5).abs() < 1e-12);
    }

    #[test]
    fn plane_rotating_about_an_inplane_axis_tilts() {
        let mut w = Wall {
            name: "tilt".into(),
            shape: WallShape::Plane {
                point: Vec3::ZERO,
                normal: Vec3::Y,
            },
            motion: WallMotion {
                angular_velocity: Vec3::new(0.0, 0.0, std::f64::consts::FRAC_PI_2),
                ..Default::default()
            },
            contact: Default::default(),
        };
        assert!(w.geometry_moves());
        for _ in 0..1000 {
            w.advance(1e-3);
        }
        let WallShape::Plane { normal, .. } = w.shape else {
            unreachable!()
        };
        assert!(
            (normal - Vec3::new(-1.0, 0.0, 0.0)).length() < 1e-9,
            "{normal:?}"
        );
    }
}
