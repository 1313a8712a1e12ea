//! The linear spring–dashpot contact law (Cundall & Strack 1979): `model = "linear_spring_dashpot"`.
//!
//! - normal: F_n = k_n·δn − c_n·(v·n̂), with c_n = 2ζ√(k_n m*) and the damping ratio
//!   ζ = −ln e/√(π² + ln² e), which gives the configured restitution e *exactly* for every pair
//!   and impact speed (the force follows the linear law to zero overlap, brief attraction
//!   included, as the closed form assumes);
//! - tangential: a linear spring k_t (default 2/7·k_n, which makes the tangential period equal to
//!   the normal one for solid spheres) on the accumulated slip δs, capped at the Coulomb limit
//!   μ|F_n| (the stored δs is truncated to μ|F_n|/k_t while sliding); δs is turned into the
//!   current tangent plane every step and forgotten when the contact opens;
//! - rolling friction: the torque −μr·R_i·|F_n|·ω̂_i shared with the other laws.
//!
//! Walls use the same constants with m* = m_i, except those `[contact.wall]` or the wall's own
//! `contact` table gives: `normal_stiffness`, `tangential_stiffness` (the particles' if given,
//! else 2/7 of the wall's k_n), `restitution`, `sliding_friction` and `rolling_friction`.
//!
//! ```
//! use scree_law_linear_spring_dashpot::LinearSpringDashpot;
//! let law: LinearSpringDashpot = toml::from_str(r#"
//!     normal_stiffness = 1000.0
//!     restitution = 0.9
//!     sliding_friction = 0.5
//!     rolling_friction = 0.0
//! "#).unwrap();
//! assert_eq!(law.tangential_stiffness, None);
//! ```

mod kernel;
mod law;

pub use kernel::{LinearKernel, LinearNormalKernel};
pub use law::LinearSpringDashpot;
