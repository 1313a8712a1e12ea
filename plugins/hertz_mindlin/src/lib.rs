//! The Hertz–Mindlin contact law as LIGGGHTS users run it (`pair_style gran model hertz
//! tangential history rolling_friction cdt`): `model = "hertz_mindlin"`.
//!
//! With E* and G* of the pair (1/E* = Σ(1−σ²)/Y, 1/G* = Σ(2−σ)/G, G = Y/(2(1+σ))), R* and m*
//! its effective radius and mass (R_i and m_i against a wall), overlap δn, n̂ from j to i and
//! a = √(R*δn) the contact radius:
//!
//! - normal (Hertz 1882, with damping after Tsuji, Tanaka & Ishida 1992):
//!   F_n = k_n·δn − γ_n·(v_ij·n̂), k_n = (4/3)E*·a, γ_n = d·√(S_n·m*), S_n = 2E*·a;
//! - tangential (Mindlin 1949, linearised, with history): ξ accumulates the contact-point slip
//!   v_s·Δt, F_t = −S_t·ξ − γ_t·v_s with S_t = 8G*·a and γ_t = d·√(S_t·m*) (the γ_t term only
//!   with `tangential_damping = true`, the default, as in LIGGGHTS), and |F_t| ≤ μ|F_n|: where
//!   S_t·|ξ| exceeds μ|F_n| the contact slides, ξ is truncated to μ|F_n|/S_t and F_t = −S_t·ξ;
//! - rolling friction: see below.
//!
//! ξ is turned into the current tangent plane every step (its length kept), so rigid rotation
//! of a touching pair creates no force, and is forgotten when the contact opens. All forces in
//! N, lengths in m, moduli in Pa; d, μ and μr are dimensionless.
//!
//! **Restitution mapping.** Because γ_n ∝ √(m*·k_n(δ)), the restitution e of a normal impact
//! does not depend on the impact speed or the material: one dimensionless constant d sets it
//! (see [`restitution`], which integrates the scaled contact equation).
//!
//! - `restitution_mapping = "exact"` (default): d is found once at set-up, by integrating the
//!   contact equation and bisecting, so that a normal impact rebounds with exactly the
//!   configured e, with the same clamp convention as the law (below).
//! - `restitution_mapping = "liggghts"`: LIGGGHTS' d = −2√(5/6)·β, β = ln e/√(ln²e + π²). For
//!   the unclamped force it is exact (the integrator agrees to 1e-6); with the clamp the spheres
//!   rebound faster than configured: e = 0.9 gives 0.9020 and e = 0.5 gives 0.5503. The two
//!   mappings agree as e → 1 (1 − e = −πβ to first order).
//!
//! **Normal-force clamp.** By default F_n ≥ 0: the force stays zero from the instant it first
//! vanishes until the spheres separate (the tangential history is kept until separation);
//! `clamp_normal_force = false` lets the damping pull at the end of a contact, as LIGGGHTS does
//! without `limitForce`. Without the clamp a strong damping holds the spheres together (the
//! viscous pull outlasts the spring as δ → 0): d = 1 still gives e = 0.128, d = 3 gives e = 0.
//!
//! **Walls** are bodies of infinite radius and mass of the particles' material and
//! coefficients, except those `[contact.wall]` or the wall's own `contact` table gives, each
//! optional: `young_modulus` and `poisson_ratio` of the wall's material, and `restitution`,
//! `sliding_friction` and `rolling_friction` of particle–wall contacts.
//!
//! **Rolling friction.** LIGGGHTS' `rolling_friction cdt` is a constant directional torque
//! μr·R*·|F_n| opposing the relative spin ω_i − ω_j (torsion about n̂ removed), equal and
//! opposite on the pair; this law installs it as scree's `RelativeSpin` rolling model (against a
//! wall, ω_j is the wall's spin and R* = R_i; `[contact.wall] rolling_friction` may differ from
//! the particles'). LIGGGHTS takes the elastic part of F_n for its magnitude; scree takes the
//! whole normal force the kernel returns (elastic plus damping, clamped at zero unless
//! `clamp_normal_force = false`), which differs from it only while the pair approaches or
//! separates fast. The torque is capped at what would stop the relative rolling in one step, so
//! it fades to zero with the relative spin instead of flipping sign every step.
//!
//! ```
//! use scree_law_hertz_mindlin::{HertzMindlin, RestitutionMapping};
//! let law: HertzMindlin = toml::from_str(r#"
//!     young_modulus = 4.8e10
//!     poisson_ratio = 0.2
//!     restitution = 0.9
//!     sliding_friction = 0.3
//!     rolling_friction = 0.01
//! "#).unwrap();
//! assert!(law.clamp_normal_force && law.tangential_damping);
//! assert_eq!(law.restitution_mapping, RestitutionMapping::Exact);
//! ```

mod kernel;
mod law;
pub mod restitution;

pub use kernel::{HertzMindlinKernel, HertzNormalKernel, TangentialDisplacement};
pub use law::{HertzMindlin, RestitutionMapping};
