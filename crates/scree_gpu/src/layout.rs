//! The structs shared with the WGSL kernels (`#[repr(C)]`, `bytemuck::Pod`, sizes and offsets
//! checked against naga's layout by the tests), and the fixed-point frame of positions.

use bytemuck::{Pod, Zeroable};
use glam::{DVec3, IVec3};
use scree_contact::gpu::GpuMaterial;
use scree_core::Real;
use scree_walls::{Wall, WallShape};

/// The step's uniforms (`Params` in `shaders/common.wgsl`).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct StepParams {
    /// Grid origin, fixed-point units (w unused).
    pub grid_origin: [i32; 4],
    /// Cells along x, y, z and their product.
    pub grid_dims: [u32; 4],
    /// Gravity, m/s² (xyz), and the time step, s (w).
    pub gravity_dt: [f32; 4],
    /// Number of particles.
    pub n: u32,
    /// Edge of a cell, fixed-point units.
    pub cell_size: i32,
    /// Number of walls.
    pub walls: u32,
    /// Contact-history slots per particle.
    pub slots: u32,
    /// Metres per fixed-point unit.
    pub unit: f32,
    /// Fixed-point units per metre.
    pub inv_unit: f32,
    /// Padding to 16 bytes.
    pub pad: [u32; 2],
}

/// One material (`Material` in WGSL): the law's parameters and the rolling coefficient.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct MaterialBlock {
    /// The law's parameters ([`scree_contact::gpu::KernelWgsl::params`]).
    pub law: [f32; 8],
    /// Spin-capped rolling friction μr (x), dimensionless; yzw unused.
    pub rolling: [f32; 4],
}

impl From<&GpuMaterial> for MaterialBlock {
    fn from(m: &GpuMaterial) -> Self {
        Self {
            law: m.law,
            rolling: [m.rolling_friction, 0.0, 0.0, 0.0],
        }
    }
}

/// One wall (`Wall` in WGSL).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct WallBlock {
    /// A point of the plane or of the cylinder's axis, fixed-point units; w: the shape, one of
    /// [`WallBlock::PLANE`], [`WallBlock::CYLINDER`], [`WallBlock::AXIS_PLANE`],
    /// [`WallBlock::AXIS_CYLINDER`].
    pub point: [i32; 4],
    /// The centre of the wall's rotation, fixed-point units (w unused).
    pub center: [i32; 4],
    /// For the axis-aligned shapes: the coordinate axis (x), the cylinder's radius in fixed-point
    /// units (y); zw unused.
    pub axis: [i32; 4],
    /// The plane's unit normal or the cylinder's unit axis; w: the cylinder's radius, m.
    pub dir: [f32; 4],
    /// Translation velocity, m/s (w unused).
    pub velocity: [f32; 4],
    /// Angular velocity, rad/s (w unused).
    pub angular_velocity: [f32; 4],
}

/// The coordinate axis `v` lies along, if it does (one component ±1, the others 0).
fn coordinate_axis(v: DVec3) -> Option<i32> {
    let a = v.to_array();
    let k = (0..3).find(|&k| a[k].abs() == 1.0)?;
    (a.iter().filter(|c| **c != 0.0).count() == 1).then_some(k as i32)
}

impl WallBlock {
    /// A plane of any orientation (f32 gap).
    pub const PLANE: i32 = 0;
    /// A cylinder of any orientation (f32 distance).
    pub const CYLINDER: i32 = 1;
    /// A plane normal to a coordinate axis (exact gap in fixed point).
    pub const AXIS_PLANE: i32 = 2;
    /// A cylinder along a coordinate axis (exact squared distance in fixed point).
    pub const AXIS_CYLINDER: i32 = 3;

    /// The wall as the GPU sees it in `frame`.
    pub fn new(wall: &Wall, frame: &FixedFrame) -> Self {
        let (point, kind, dir, radius) = match wall.shape {
            WallShape::Plane { point, normal } => match coordinate_axis(normal) {
                Some(k) => (point, [Self::AXIS_PLANE, k, 0], normal, 0.0),
                None => (point, [Self::PLANE, 0, 0], normal, 0.0),
            },
            WallShape::Cylinder {
                point,
                axis,
                radius,
            } => match coordinate_axis(axis) {
                Some(k) => (
                    point,
                    [Self::AXIS_CYLINDER, k, frame.to_units(radius)],
                    axis,
                    radius,
                ),
                None => (point, [Self::CYLINDER, 0, 0], axis, radius),
            },
        };
        let m = wall.motion;
        Self {
            point: frame.to_fixed(point).extend(kind[0]).to_array(),
            center: frame.to_fixed(m.center).extend(0).to_array(),
            axis: [kind[1], kind[2], 0, 0],
            dir: dir.as_vec3().extend(radius as f32).to_array(),
            velocity: m.velocity.as_vec3().extend(0.0).to_array(),
            angular_velocity: m.angular_velocity.as_vec3().extend(0.0).to_array(),
        }
    }
}

/// Positions on the GPU: integers of `unit` metres from `origin`, so that the difference of two
/// positions is exact and only the difference is rounded to f32.
///
/// `unit` is a power of two, so a position converts to f64 and back without rounding, and the
/// frame spans twice the scene's extent from its centre (2³¹ units each way).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FixedFrame {
    /// The position of fixed-point zero, m.
    pub origin: DVec3,
    /// Metres per unit.
    pub unit: Real,
}

impl FixedFrame {
    /// The frame of a scene within `half_extent` metres of `origin` along every axis.
    pub fn new(origin: DVec3, half_extent: Real) -> Self {
        let needed = 2.0 * half_extent.max(1e-9) / 2f64.powi(31);
        Self {
            origin,
            unit: 2f64.powi(needed.log2().ceil() as i32),
        }
    }

    /// The nearest fixed-point position to `x` (m).
    pub fn to_fixed(&self, x: DVec3) -> IVec3 {
        self.split(x).0
    }

    /// `x` (m) as the nearest fixed-point position and the rest, in units (in [−½, ½]).
    pub fn split(&self, x: DVec3) -> (IVec3, DVec3) {
        let q = (x - self.origin) / self.unit;
        let whole = q.round();
        (
            IVec3::new(whole.x as i32, whole.y as i32, whole.z as i32),
            q - whole,
        )
    }

    /// The position of fixed-point `q` plus `fraction` units, m.
    pub fn to_metres_with(&self, q: IVec3, fraction: DVec3) -> DVec3 {
        self.to_metres(q) + fraction * self.unit
    }

    /// The nearest whole number of units to `length` (m).
    pub fn to_units(&self, length: Real) -> i32 {
        (length / self.unit).round() as i32
    }

    /// The position of fixed-point `q`, m (exact).
    pub fn to_metres(&self, q: IVec3) -> DVec3 {
        self.origin + q.as_dvec3() * self.unit
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fixed_positions_round_trip_and_resolve_the_smallest_overlaps() {
        // The paper's 150 mm drum: a frame of ±0.1 m.
        let frame = FixedFrame::new(DVec3::ZERO, 0.1);
        assert!(frame.unit <= 1.2e-10, "{}", frame.unit);
        assert_eq!(frame.unit.log2().fract(), 0.0);
        let x = DVec3::new(0.07123456789, -0.0312345678, 0.011);
        let q = frame.to_fixed(x);
        assert_eq!(frame.to_fixed(frame.to_metres(q)), q);
        assert!((frame.to_metres(q) - x).abs().max_element() <= 0.5 * frame.unit);
        // The frame reaches twice the extent.
        let far = frame.to_fixed(DVec3::splat(0.199));
        assert!(far.max_element() < i32::MAX);
    }
}
