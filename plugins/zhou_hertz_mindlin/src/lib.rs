//! The contact law of Zhou, Wright, Yang, Xu & Yu (1999, Physica A 269:536), as used by
//! Qi et al. (2015, Particuology 22:119) for rotating drums: `model = "zhou_hertz_mindlin"`.
//!
//! With E = Y/(1−σ²), R̄ = R_i R_j/(R_i+R_j), overlap δn and n̂ from j to i:
//!
//! - normal (Hertz with viscous damping, eq. 3):
//!   F_n = [ (2/3)·E·√R̄·δn^{3/2} − η_n·E·√R̄·√δn·(v_ij·n̂) ] n̂;
//! - tangential (Mindlin, eqs. 4–5): F_s = −μ|F_n|·[1 − (1 − min(|δs|, δs,max)/δs,max)^{3/2}]·δ̂s
//!   with δs,max = μ·(2−σ)/(2(1−σ))·δn;
//! - rolling friction (eq. 2): a torque −μr·R_i·|F_n|·ω̂_i on each particle of a contact.
//!
//! δs is accumulated from the contact-point slip velocity, turned into the current tangent plane
//! every step (so rigid rotation of a touching pair creates no force), truncated at δs,max during
//! gross sliding (|F_s| = μ|F_n| there), and forgotten when the contact opens.
//!
//! **Normal-force clamp.** Eq. (3) read literally turns attractive at the end of a collision, when
//! the damping term outweighs the elastic one. By default scree clamps F_n ≥ 0: the force stays
//! zero from the instant it first vanishes until the spheres separate (the convention of the
//! Schwager–Pöschel restitution theory; the tangential history is kept until separation); `clamp_normal_force = false` follows eq. (3) literally. At the paper's η_n = 1e-6 s
//! the two differ in restitution by about 1e-5.
//!
//! **Walls** are bodies of infinite radius and mass (R̄ = R_i, m* = m_i) with the particles'
//! parameters, except those `[contact.wall]` or the wall's own `contact` table gives:
//! `young_modulus` and `poisson_ratio` of the wall's material, and `sliding_friction`,
//! `rolling_friction` and `normal_damping` of particle–wall contacts. For dissimilar
//! materials E is replaced by 2E* with 1/E* = (1−σ₁²)/Y₁ + (1−σ₂²)/Y₂, and (2−σ)/(2(1−σ)) by
//! E*/(4G*) with 1/G* = (2−σ₁)/G₁ + (2−σ₂)/G₂ (Mindlin 1949), which reduce to the above for
//! identical materials.
//!
//! **Poisson's ratio** is accepted in −1 < σ < 1 (the paper explores up to 0.9, outside the
//! isotropic-elastic range −1 < σ ≤ 0.5); values above 0.5 give a warning.
//!
//! ```
//! use scree_law_zhou_hertz_mindlin::ZhouHertzMindlin;
//! let law: ZhouHertzMindlin = toml::from_str(r#"
//!     young_modulus = 1.0e7
//!     poisson_ratio = 0.5
//!     sliding_friction = 0.5
//!     rolling_friction = 0.002
//!     normal_damping = 1.0e-6
//! "#).unwrap();
//! assert!(law.clamp_normal_force);
//! ```

mod kernel;
mod law;

pub use kernel::{TangentialDisplacement, ZhouKernel, ZhouNormalKernel};
pub use law::ZhouHertzMindlin;
