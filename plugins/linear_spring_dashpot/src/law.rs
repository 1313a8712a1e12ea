use scree_contact::{
    ContactParts, InstalledLaw, LawKey, LawParts, OwnSpinCap, WallMaterials, check_keys,
};
use scree_core::{ConfigResult, PI, Real};
use serde::{Deserialize, Serialize};

use crate::kernel::{LinearKernel, LinearNormalKernel};

/// `[contact]` table of `model = "linear_spring_dashpot"` (see the crate documentation).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinearSpringDashpot {
    /// Normal stiffness k_n, N/m.
    pub normal_stiffness: Real,
    /// Tangential stiffness k_t, N/m; 2/7 of `normal_stiffness` when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tangential_stiffness: Option<Real>,
    /// Normal coefficient of restitution e, dimensionless, 0 < e ≤ 1.
    pub restitution: Real,
    /// Sliding friction coefficient μ, dimensionless.
    pub sliding_friction: Real,
    /// Rolling friction coefficient μr, dimensionless.
    pub rolling_friction: Real,
    /// `[contact.wall]`: the parameters of particle–wall contacts (`normal_stiffness`, N/m,
    /// `tangential_stiffness`, N/m, `restitution`, `sliding_friction`, `rolling_friction`), each
    /// the particles' where absent (k_t: the particles' if given, else 2/7 of the wall's k_n); a
    /// wall's own `contact` table overrides it.
    #[serde(default, skip_serializing_if = "toml::Table::is_empty")]
    pub wall: toml::Table,
}

/// The parameters of one kind of contact: the particles' own for pairs, and for a wall
/// material what [`WallMaterials::resolve`] reads (SI units, as the keys of `KEYS`).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
struct Material {
    /// k_n, N/m.
    normal_stiffness: Real,
    /// k_t, N/m; 2/7 of k_n when absent.
    tangential_stiffness: Option<Real>,
    /// Normal restitution e, dimensionless.
    restitution: Real,
    /// μ, dimensionless.
    sliding_friction: Real,
    /// μr, dimensionless.
    rolling_friction: Real,
}

/// The keys of the `[contact]` table, with their units and ranges: what validation checks and
/// `scree laws --describe` prints.
pub const KEYS: &[LawKey] = &[
    LawKey::positive("normal_stiffness", "N/m", "required", "k_n"),
    LawKey::positive("tangential_stiffness", "N/m", "2/7 of k_n", "k_t"),
    LawKey::between(
        "restitution",
        "dimensionless",
        Some((0.0, true)),
        Some((1.0, false)),
        "required",
        "normal restitution e, mapped exactly to the damping ratio",
    ),
    LawKey::non_negative(
        "sliding_friction",
        "dimensionless",
        "required",
        "μ; 0 keeps no tangential history",
    ),
    LawKey::non_negative(
        "rolling_friction",
        "dimensionless",
        "required",
        "μr of −μr·R_i·|F_n|·ω̂_i; 0 runs no rolling code",
    ),
    LawKey::positive(
        "wall.normal_stiffness",
        "N/m",
        "particles'",
        "k_n of particle–wall contacts",
    ),
    LawKey::positive(
        "wall.tangential_stiffness",
        "N/m",
        "particles'",
        "k_t of particle–wall contacts (2/7 of the wall's k_n if the particles have none)",
    ),
    LawKey::between(
        "wall.restitution",
        "dimensionless",
        Some((0.0, true)),
        Some((1.0, false)),
        "particles'",
        "e of particle–wall contacts",
    ),
    LawKey::WALL_SLIDING_FRICTION,
    LawKey::WALL_ROLLING_FRICTION,
];

/// The law's equations, for `scree laws --describe`.
const EQUATIONS: &str = "\
normal:     F_n = k_n·δn − 2ζ·√(m*·k_n)·(v_ij·n̂), ζ = −ln e/√(π² + ln² e)
tangential: F_t = −k_t·δs, |F_t| ≤ μ|F_n| (δs truncated there), δs turned into the tangent plane
rolling:    −μr·R_i·|F_n|·ω̂_i on each sphere of a contact, capped so it never reverses a spin
walls:      m* = m_i; k_n, k_t, e, μ, μr of [contact.wall] or of the wall's own contact table";

/// Damping ratio ζ = −ln e/√(π² + ln² e) that gives restitution `e`, dimensionless.
fn damping_ratio_for(e: Real) -> Real {
    let l = e.ln();
    -l / (PI * PI + l * l).sqrt()
}

impl LinearSpringDashpot {
    /// Damping ratio ζ = −ln e/√(π² + ln² e) of particle–particle contacts, dimensionless.
    pub fn damping_ratio(&self) -> Real {
        damping_ratio_for(self.restitution)
    }

    /// The parts of contacts with the parameters `m`.
    fn parts(&self, m: &Material) -> ContactParts<LinearKernel, OwnSpinCap> {
        ContactParts {
            kernel: LinearKernel {
                normal: LinearNormalKernel {
                    stiffness: m.normal_stiffness,
                    damping_ratio: damping_ratio_for(m.restitution),
                },
                tangential_stiffness: m
                    .tangential_stiffness
                    .unwrap_or(2.0 / 7.0 * m.normal_stiffness),
                sliding_friction: m.sliding_friction,
            },
            rolling: OwnSpinCap {
                coefficient: m.rolling_friction,
            },
            sliding_friction: m.sliding_friction,
            rolling_friction: m.rolling_friction,
        }
    }
}

scree_contact::register_law! {
    name: "linear_spring_dashpot",
    summary: "linear spring-dashpot (Cundall & Strack 1979), restitution mapped exactly to damping, Coulomb-capped tangential spring",
    equations: EQUATIONS,
    keys: KEYS,
    example: include_str!("../example.toml"),
    impl ContactLaw for LinearSpringDashpot {
    fn validate(&self) -> ConfigResult<Vec<String>> {
        check_keys(self, KEYS)?;
        Ok(Vec::new())
    }

    fn sliding_friction(&self) -> Real {
        self.sliding_friction
    }

    fn rolling_friction(&self) -> Real {
        self.rolling_friction
    }

    fn collision_time(&self, effective_mass: Real, _effective_radius: Real, _speed: Real) -> Real {
        let z = self.damping_ratio();
        PI / ((self.normal_stiffness / effective_mass).sqrt() * (1.0 - z * z).sqrt())
    }

    fn elastic_properties(&self) -> Option<(Real, Real)> {
        None
    }

    fn build(&self, walls: &WallMaterials) -> ConfigResult<Box<dyn InstalledLaw>> {
        let pair = Material {
            normal_stiffness: self.normal_stiffness,
            tangential_stiffness: self.tangential_stiffness,
            restitution: self.restitution,
            sliding_friction: self.sliding_friction,
            rolling_friction: self.rolling_friction,
        };
        Ok(LawParts {
            pair: self.parts(&pair),
            walls: walls.resolve(self, KEYS)?.map(|m| self.parts(m)),
        }
        .boxed())
    }
}
}
