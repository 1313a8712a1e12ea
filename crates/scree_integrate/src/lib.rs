//! Leap-frog integration, the [`StepSystems::Integrate`] set.
//!
//! Velocities live at half steps: with the loads of step n (computed from x_n and v_{n−½}),
//!
//! v_{n+½} = v_{n−½} + Δt·(F_n/m + g),  x_{n+1} = x_n + Δt·v_{n+½},
//!
//! and likewise ω_{n+½} = ω_{n−½} + Δt·T_n/I for spheres (I = 2/5·m·R²; no orientation is kept,
//! since a sphere's contact geometry does not depend on it). Rotation is integrated only when the
//! law produces torques. The rolling-resistance torque (magnitude `Loads::torque.w`) is applied
//! after the other torques, against the spin ω* = ω_{n−½} + Δt·T_n/I that they give, and may at
//! most bring ω* to zero: rolling friction never reverses a spin within a step, and a sphere
//! whose contact torques stay below the rolling resistance keeps ω = 0 (no chatter as ω → 0).
//! Taking the direction from ω_{n−½} instead would switch the resistance off whenever it had
//! just stopped the spin, and the spin would alternate between 0 and Δt·T/I step by step.

use bevy_ecs::prelude::*;
use rayon::prelude::*;
use scree_core::{
    Gravity, Loads, Particles, Real, SimClock, StepSchedule, StepSystems, Vec3, Vec4,
    items_per_task,
};

/// Integration runs as one task below this many particles.
const PARALLEL_PARTICLES: usize = 4096;
/// The most particles per rayon task of a parallel integration loop.
const PARTICLES_PER_TASK: usize = 2048;

/// Which integration systems a scene needs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct IntegrateNeeds {
    /// The law produces contact torques (tangential forces or rolling friction).
    pub rotation: bool,
    /// Rolling friction is active.
    pub rolling: bool,
}

/// Adds the integration system the scene needs to [`StepSystems::Integrate`]: translation
/// alone, or translation and rotation in one pass over the particles.
pub fn install(builder: &mut StepSchedule, needs: IntegrateNeeds) {
    match (needs.rotation || needs.rolling, needs.rolling) {
        (true, true) => builder.add(StepSystems::Integrate, integrate_motion::<true>),
        (true, false) => builder.add(StepSystems::Integrate, integrate_motion::<false>),
        _ => builder.add(StepSystems::Integrate, integrate_translation),
    };
}

/// Kick and drift of one centre: v += Δt·(F/m + g), x += Δt·v (a kinematic particle, 1/m = 0,
/// only drifts with the velocity its motion prescribes). `x` holds the radius in w, `v` the
/// inverse mass, 1/kg.
#[inline(always)]
fn translate(x: &mut Vec4, v: &mut Vec4, f: Vec4, g: Vec3, dt: Real) {
    let inv_mass = v.w;
    let g = if inv_mass == 0.0 { Vec3::ZERO } else { g };
    let vn = v.truncate() + dt * (f.truncate() * inv_mass + g);
    *v = vn.extend(inv_mass);
    *x = (x.truncate() + dt * vn).extend(x.w);
}

/// Kick of one spin: ω += Δt·T/I, then (with `ROLLING`) the rolling resistance `t.w` (N·m)
/// against the resulting spin, capped so that it never reverses it. `w` holds 1/I in w,
/// 1/(kg·m²).
#[inline(always)]
fn rotate<const ROLLING: bool>(w: &mut Vec4, t: Vec4, dt: Real) {
    let inv_inertia = w.w;
    let mut new = w.truncate() + dt * inv_inertia * t.truncate();
    if ROLLING && t.w > 0.0 {
        let speed = new.length();
        if speed > 0.0 {
            new -= (dt * inv_inertia * t.w).min(speed) / speed * new;
        }
    }
    *w = new.extend(inv_inertia);
}

/// The gravity of the scene (zero without one), m/s².
fn gravity_of(gravity: Option<Res<Gravity>>) -> Vec3 {
    gravity.map_or(Vec3::ZERO, |g| g.0)
}

/// Kick and drift of the centres, for laws without torques (see [`translate`]).
pub fn integrate_translation(
    mut particles: ResMut<Particles>,
    loads: Res<Loads>,
    gravity: Option<Res<Gravity>>,
    clock: Res<SimClock>,
) {
    let (g, dt) = (gravity_of(gravity), clock.dt);
    let Particles {
        position, velocity, ..
    } = &mut *particles;
    let task = items_per_task(position.len(), PARALLEL_PARTICLES, PARTICLES_PER_TASK);
    position
        .par_iter_mut()
        .zip(velocity.par_iter_mut())
        .zip(loads.force.par_iter())
        .with_min_len(task)
        .with_max_len(task)
        .for_each(|((x, v), f)| translate(x, v, *f, g, dt));
}

/// Kick and drift of the centres and kick of the spins (with `ROLLING`, the rolling resistance
/// after the other torques), in one pass over the particles.
pub fn integrate_motion<const ROLLING: bool>(
    mut particles: ResMut<Particles>,
    loads: Res<Loads>,
    gravity: Option<Res<Gravity>>,
    clock: Res<SimClock>,
) {
    let (g, dt) = (gravity_of(gravity), clock.dt);
    let Particles {
        position,
        velocity,
        angular_velocity,
        ..
    } = &mut *particles;
    let task = items_per_task(position.len(), PARALLEL_PARTICLES, PARTICLES_PER_TASK);
    position
        .par_chunks_mut(task)
        .zip(velocity.par_chunks_mut(task))
        .zip(angular_velocity.par_chunks_mut(task))
        .zip(
            loads
                .force
                .par_chunks(task)
                .zip(loads.torque.par_chunks(task)),
        )
        .with_max_len(1)
        .for_each(|(((x, v), w), (f, t))| {
            for ((x, v), f) in x.iter_mut().zip(v.iter_mut()).zip(f) {
                translate(x, v, *f, g, dt);
            }
            for (w, t) in w.iter_mut().zip(t) {
                rotate::<ROLLING>(w, *t, dt);
            }
        });
}
