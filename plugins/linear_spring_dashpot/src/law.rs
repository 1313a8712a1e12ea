use scree_contact::{InstalledLaw, LawParts, OwnSpinCap, check_friction};
use scree_core::{ConfigError, ConfigResult, PI, Real};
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
    example: include_str!("../example.toml"),
    impl ContactLaw for LinearSpringDashpot {
    fn validate(&self) -> ConfigResult<Vec<String>> {
        ConfigError::check_positive("contact.normal_stiffness", self.normal_stiffness, "N/m")?;
        if let Some(kt) = self.tangential_stiffness {
            ConfigError::check_positive("contact.tangential_stiffness", kt, "N/m")?;
        }
        ConfigError::check_range(
            "contact.restitution",
            self.restitution,
            Some((0.0, true)),
            Some((1.0, false)),
            "dimensionless",
        )?;
        check_friction(self.sliding_friction, self.rolling_friction)?;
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
