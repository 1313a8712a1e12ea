// scree's GPU step: the buffers, the shared structs and the geometry helpers every kernel and
// every contact law sees. Composed first (see crates/scree_gpu/src/compose.rs). SI units; lengths
// in kernels are metres (f32) except positions, which are fixed-point integers of `P.unit` m.

struct Params {
    // Grid origin, fixed-point units (w unused).
    grid_origin: vec4<i32>,
    // Cells along x, y, z, and their product.
    grid_dims: vec4<u32>,
    // Gravity, m/s² (xyz); the time step, s (w).
    gravity_dt: vec4<f32>,
    // Number of particles.
    n: u32,
    // Edge of a cell, fixed-point units (at least the largest diameter).
    cell_size: i32,
    // Number of walls.
    walls: u32,
    // Contact-history slots per particle.
    slots: u32,
    // Metres per fixed-point unit (a power of two).
    unit: f32,
    // Fixed-point units per metre.
    inv_unit: f32,
    pad0: u32,
    pad1: u32,
};

// One kind of contact: the law's parameters and the spin-capped rolling coefficient (rolling.x).
struct Material {
    law: array<vec4<f32>, 2>,
    rolling: vec4<f32>,
};

// A wall: point.w is the shape (see the WALL_ constants); dir is the plane's normal or the
// cylinder's axis, dir.w the cylinder's radius, m; axis.x the coordinate axis (0, 1, 2) a plane's
// normal or a cylinder's axis lies along, for the exact shapes, axis.y the cylinder's radius in
// fixed-point units; the wall's material moves with velocity + angular_velocity × (x − center).
struct Wall {
    point: vec4<i32>,
    center: vec4<i32>,
    axis: vec4<i32>,
    dir: vec4<f32>,
    velocity: vec4<f32>,
    angular_velocity: vec4<f32>,
};

// A plane of any orientation (f32 gap).
const WALL_PLANE: i32 = 0;
// The inner surface of a cylinder of any orientation (f32 distance).
const WALL_CYLINDER: i32 = 1;
// A plane normal to a coordinate axis: the gap is exact in fixed point.
const WALL_AXIS_PLANE: i32 = 2;
// A cylinder along a coordinate axis: the overlap is exact in fixed point up to one rounding.
const WALL_AXIS_CYLINDER: i32 = 3;

// One contact as a law sees it (scree_contact::ContactPoint in f32).
struct Contact {
    // Unit normal from j towards i.
    normal: vec3<f32>,
    // Normal overlap, m.
    overlap: f32,
    // Velocity of i's contact point relative to j's, m/s.
    velocity: vec3<f32>,
    // Effective radius, m.
    effective_radius: f32,
    // Effective mass, kg.
    effective_mass: f32,
};

@group(0) @binding(0) var<uniform> P: Params;
// Centre in fixed-point units (xyz) and the stable particle id (w).
@group(0) @binding(1) var<storage, read_write> pos: array<vec4<i32>>;
// Velocity, m/s (half step), and 1/mass, 1/kg.
@group(0) @binding(2) var<storage, read_write> vel: array<vec4<f32>>;
// Angular velocity, rad/s (half step), and 1/moment of inertia, 1/(kg·m²).
@group(0) @binding(3) var<storage, read_write> omega: array<vec4<f32>>;
// Radius, fixed-point units (radius_m gives metres).
@group(0) @binding(4) var<storage, read_write> radius: array<i32>;
// Contact force, N.
@group(0) @binding(5) var<storage, read_write> force: array<vec4<f32>>;
// Contact torque, N·m (xyz), and the rolling resistance against the own spin, N·m (w).
@group(0) @binding(6) var<storage, read_write> torque: array<vec4<f32>>;
@group(0) @binding(7) var<storage, read_write> cell_of: array<u32>;
@group(0) @binding(8) var<storage, read_write> cell_count: array<atomic<u32>>;
@group(0) @binding(9) var<storage, read_write> cell_start: array<u32>;
@group(0) @binding(10) var<storage, read_write> cell_end: array<atomic<u32>>;
// Particle indices in cell order, by id within a cell.
@group(0) @binding(11) var<storage, read_write> sorted: array<u32>;
// Tangential history of the last step and of this one: `slots` per particle, δs (m, the bits
// of three f32, xyz) and the partner's id (w; NO_PARTNER ends a row).
@group(0) @binding(12) var<storage, read_write> history_old: array<vec4<u32>>;
@group(0) @binding(13) var<storage, read_write> history_new: array<vec4<u32>>;
// Tangential history of each particle against each wall, m.
@group(0) @binding(14) var<storage, read_write> wall_history: array<vec4<f32>>;
// [0] most contacts of a particle, [1] its id, [2] non-finite velocities, [3] smallest such id.
@group(0) @binding(15) var<storage, read_write> status: array<atomic<u32>, 4>;
// Materials: [0] particle–particle, [1 + w] wall w.
@group(0) @binding(16) var<storage, read_write> materials: array<Material>;
@group(0) @binding(17) var<storage, read_write> walls: array<Wall>;
// The part of each centre below one fixed-point unit, in units, in [−½, ½] (xyz): the
// integrator carries it, so that rounding to whole units never accumulates along a trajectory,
// and contacts add it to the integer difference to first order.
@group(0) @binding(18) var<storage, read_write> pos_frac: array<vec4<f32>>;

const NO_PARTNER: u32 = 0xffffffffu;

// Difference of two fixed-point points, m: exact in integers, then one rounding to f32.
fn fixed_difference(a: vec3<i32>, b: vec3<i32>) -> vec3<f32> {
    return vec3<f32>(a - b) * P.unit;
}

// Radius of particle i, m.
fn radius_m(i: u32) -> f32 {
    return f32(radius[i]) * P.unit;
}

// Unsigned 64-bit integers as (low, high) words: enough to square fixed-point distances exactly
// (WGSL has no 64-bit integers on every GPU).
fn mul_wide(a: u32, b: u32) -> vec2<u32> {
    let a0 = a & 0xffffu;
    let a1 = a >> 16u;
    let b0 = b & 0xffffu;
    let b1 = b >> 16u;
    let p00 = a0 * b0;
    let p01 = a0 * b1;
    let p10 = a1 * b0;
    let mid = p01 + p10;
    let mid_carry = select(0u, 0x10000u, mid < p01);
    let lo = p00 + (mid << 16u);
    let lo_carry = select(0u, 1u, lo < p00);
    return vec2<u32>(lo, a1 * b1 + (mid >> 16u) + mid_carry + lo_carry);
}

fn add_wide(a: vec2<u32>, b: vec2<u32>) -> vec2<u32> {
    let lo = a.x + b.x;
    return vec2<u32>(lo, a.y + b.y + select(0u, 1u, lo < a.x));
}

// a − b in two's complement.
fn sub_wide(a: vec2<u32>, b: vec2<u32>) -> vec2<u32> {
    return vec2<u32>(a.x - b.x, a.y - b.y - select(0u, 1u, a.x < b.x));
}

fn unsigned_wide_to_f32(a: vec2<u32>) -> f32 {
    return f32(a.y) * 4294967296.0 + f32(a.x);
}

fn signed_wide_to_f32(a: vec2<u32>) -> f32 {
    if ((a.y & 0x80000000u) != 0u) {
        return -unsigned_wide_to_f32(sub_wide(vec2<u32>(0u), a));
    }
    return unsigned_wide_to_f32(a);
}

fn square_wide(v: i32) -> vec2<u32> {
    let a = u32(abs(v));
    return mul_wide(a, a);
}

// (s − q²) / (√s + q) in metres: the amount by which the distance √s exceeds q (fixed-point
// units; s a squared distance, exact), with s − q² exact and one rounding after it, so that an
// overlap of 1e-7 of a radius keeps f32's relative precision.
fn excess_over(s: vec2<u32>, q: i32) -> f32 {
    let difference = sub_wide(s, mul_wide(u32(q), u32(q)));
    return signed_wide_to_f32(difference) / (sqrt(unsigned_wide_to_f32(s)) + f32(q)) * P.unit;
}

// Normal component of the relative velocity, m/s (negative while approaching).
fn normal_velocity(c: Contact) -> f32 {
    return dot(c.velocity, c.normal);
}

// Tangential (slip) part of the relative contact-point velocity, m/s.
fn slip_velocity(c: Contact) -> vec3<f32> {
    return c.velocity - normal_velocity(c) * c.normal;
}

// A stored tangential displacement (m) turned into the contact's tangent plane, length kept.
fn turn_into_tangent_plane(c: Contact, d: vec3<f32>) -> vec3<f32> {
    let in_plane = d - dot(d, c.normal) * c.normal;
    let l2 = dot(in_plane, in_plane);
    if (l2 > 0.0) {
        return in_plane * sqrt(dot(d, d) / l2);
    }
    return vec3<f32>(0.0);
}
