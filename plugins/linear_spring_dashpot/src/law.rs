use scree_contact::{InstalledLaw, LawKey, LawParts, OwnSpinCap, check_keys};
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
];

/// The law's equations, for `scree laws --describe`.
const EQUATIONS: &str = "\
normal:     F_n = k_n·δn − 2ζ·√(m*·k_n)·(v_ij·n̂), ζ = −ln e/√(π² + ln² e)
tangential: F_t = −k_t·δs, |F_t| ≤ μ|F_n| (δs truncated there), δs turned into the tangent plane
rolling:    −μr·R_i·|F_n|·ω̂_i on each sphere of a contact, capped so it never reverses a spin";

impl LinearSpringDashpot {
    /// Damping ratio ζ = −ln e/√(π² + ln² e) that gives restitution e, dimensionless.
    pub fn damping_ratio(&self) -> Real {
        let l = self.restitution.ln();
        -l / (PI * PI + l * l).sqrt()
    }

    fn normal_kernel(&self) -> LinearNormalKernel {
        LinearNormalKernel {
            stiffness: self.normal_stiffness,
            damping_ratio: self.damping_ratio(),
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

    fn build(&self) -> ConfigResult<Box<dyn InstalledLaw>> {
        let k = LinearKernel {
            normal: self.normal_kernel(),
            tangential_stiffness: self
                .tangential_stiffness
                .unwrap_or(2.0 / 7.0 * self.normal_stiffness),
            sliding_friction: self.sliding_friction,
        };
        let rolling = OwnSpinCap {
            coefficient: self.rolling_friction,
        };
        Ok(LawParts {
            pair: k,
            wall: k,
            friction: self.sliding_friction > 0.0,
            rolling: (self.rolling_friction > 0.0).then_some((rolling, rolling)),
        }
        .boxed())
    }
}
}
