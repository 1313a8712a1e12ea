use scree_contact::elastic::{effective_modulus, effective_shear_modulus, hertz_collision_time_of};
use scree_contact::{
    ContactParts, InstalledLaw, LawKey, LawParts, OwnSpinCap, WallMaterials, check_keys,
};
use scree_core::{ConfigResult, Real, format_number};
use serde::{Deserialize, Serialize};

use crate::kernel::{ZhouKernel, ZhouNormalKernel};

/// `[contact]` table of `model = "zhou_hertz_mindlin"` (see the crate documentation).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ZhouHertzMindlin {
    /// Young's modulus Y of the particles, Pa.
    pub young_modulus: Real,
    /// Poisson's ratio σ of the particles, dimensionless, −1 < σ < 1.
    pub poisson_ratio: Real,
    /// Sliding friction coefficient μ, dimensionless.
    pub sliding_friction: Real,
    /// Rolling friction coefficient μr, dimensionless.
    pub rolling_friction: Real,
    /// Normal damping coefficient η_n, s.
    pub normal_damping: Real,
    /// Clamp the normal force at zero (default); `false` follows eq. (3) literally.
    #[serde(default = "yes")]
    pub clamp_normal_force: bool,
    /// `[contact.wall]`: the parameters of particle–wall contacts (`young_modulus`, Pa,
    /// `poisson_ratio`, `sliding_friction`, `rolling_friction`, `normal_damping`, s), each the
    /// particles' where absent; a wall's own `contact` table overrides it.
    #[serde(default, skip_serializing_if = "toml::Table::is_empty")]
    pub wall: toml::Table,
}

fn yes() -> bool {
    true
}

/// The parameters of one kind of contact: the particles' own for pairs, and for a wall
/// material what [`WallMaterials::resolve`] reads (SI units, as the keys of `KEYS`).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
struct Material {
    /// Young's modulus of the other body, Pa.
    young_modulus: Real,
    /// Poisson's ratio of the other body, dimensionless.
    poisson_ratio: Real,
    /// μ, dimensionless.
    sliding_friction: Real,
    /// μr, dimensionless.
    rolling_friction: Real,
    /// η_n, s.
    normal_damping: Real,
}

/// The keys of the `[contact]` table, with their units and ranges: what validation checks and
/// `scree laws --describe` prints.
pub const KEYS: &[LawKey] = &[
    LawKey::positive(
        "young_modulus",
        "Pa",
        "required",
        "Young's modulus Y of the particles",
    ),
    LawKey::between(
        "poisson_ratio",
        "dimensionless",
        Some((-1.0, true)),
        Some((1.0, true)),
        "required",
        "Poisson's ratio σ (a warning above 0.5)",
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
    LawKey::non_negative("normal_damping", "s", "required", "η_n of eq. 3"),
    LawKey::word(
        "clamp_normal_force",
        "true",
        "clamp F_n ≥ 0 (false: eq. 3 literally)",
    ),
    LawKey::positive(
        "wall.young_modulus",
        "Pa",
        "particles'",
        "Young's modulus of the walls",
    ),
    LawKey::between(
        "wall.poisson_ratio",
        "dimensionless",
        Some((-1.0, true)),
        Some((1.0, true)),
        "particles'",
        "Poisson's ratio of the walls",
    ),
    LawKey::WALL_SLIDING_FRICTION,
    LawKey::WALL_ROLLING_FRICTION,
    LawKey::non_negative(
        "wall.normal_damping",
        "s",
        "particles'",
        "η_n of particle–wall contacts",
    ),
];

/// The law's equations, for `scree laws --describe`.
const EQUATIONS: &str = "\
E = Y/(1−σ²), R̄ = R_i R_j/(R_i+R_j), overlap δn, n̂ from j to i
normal (eq. 3):   F_n = [(2/3)·E·√R̄·δn^{3/2} − η_n·E·√R̄·√δn·(v_ij·n̂)] n̂ (clamped at 0)
tangential (4–5): F_s = −μ|F_n|·[1 − (1 − min(|δs|, δs,max)/δs,max)^{3/2}]·δ̂s,
                  δs,max = μ·(2−σ)/(2(1−σ))·δn
rolling (eq. 2):  −μr·R_i·|F_n|·ω̂_i on each sphere of a contact, capped so it never reverses a spin
walls: R̄ = R_i, m* = m_i; E → 2E*, (2−σ)/(2(1−σ)) → E*/(4G*) for another wall material;
       μ, μr, η_n of [contact.wall] or of the wall's own contact table";

/// The warning for a Poisson's ratio above the isotropic-elastic bound of 0.5.
fn poisson_warning(key: &str, poisson: Real) -> Option<String> {
    (poisson > 0.5).then(|| {
        format!(
            "{key} = {} is above 0.5, outside the range of isotropic elastic solids (accepted, as explored by Qi et al. 2015)",
            format_number(poisson)
        )
    })
}

impl ZhouHertzMindlin {
    /// Kernel against a body of material (`young`, `poisson`) with normal damping `damping`
    /// (s) and sliding friction `mu`: Zhou's E = 2E* and E*/(4G*).
    fn kernel_against(&self, young: Real, poisson: Real, damping: Real, mu: Real) -> ZhouKernel {
        let (y1, s1) = (self.young_modulus, self.poisson_ratio);
        let e_star = effective_modulus(y1, s1, young, poisson);
        let g_star = effective_shear_modulus(y1, s1, young, poisson);
        ZhouKernel {
            normal: ZhouNormalKernel {
                modulus: 2.0 * e_star,
                normal_damping: damping,
                clamp: self.clamp_normal_force,
            },
            sliding_friction: mu,
            slip_ratio: e_star / (4.0 * g_star),
        }
    }

    /// The parts of contacts with the parameters `m`.
    fn parts(&self, m: &Material) -> ContactParts<ZhouKernel, OwnSpinCap> {
        ContactParts {
            kernel: self.kernel_against(
                m.young_modulus,
                m.poisson_ratio,
                m.normal_damping,
                m.sliding_friction,
            ),
            rolling: OwnSpinCap {
                coefficient: m.rolling_friction,
            },
            sliding_friction: m.sliding_friction,
            rolling_friction: m.rolling_friction,
        }
    }
}

scree_contact::register_law! {
    name: "zhou_hertz_mindlin",
    summary: "Zhou et al. (1999): Hertz + viscous damping, Mindlin tangential, rolling friction (Qi et al. 2015)",
    equations: EQUATIONS,
    keys: KEYS,
    example: include_str!("../example.toml"),
    impl ContactLaw for ZhouHertzMindlin {
    fn validate(&self) -> ConfigResult<Vec<String>> {
        check_keys(self, KEYS)?;
        Ok([
            poisson_warning("contact.poisson_ratio", self.poisson_ratio),
            self.wall
                .get("poisson_ratio")
                .and_then(toml::Value::as_float)
                .and_then(|p| poisson_warning("contact.wall.poisson_ratio", p)),
        ]
        .into_iter()
        .flatten()
        .collect())
    }

    fn sliding_friction(&self) -> Real {
        self.sliding_friction
    }

    fn rolling_friction(&self) -> Real {
        self.rolling_friction
    }

    fn collision_time(&self, effective_mass: Real, effective_radius: Real, speed: Real) -> Real {
        hertz_collision_time_of(
            self.young_modulus,
            self.poisson_ratio,
            effective_mass,
            effective_radius,
            speed,
        )
    }

    fn elastic_properties(&self) -> Option<(Real, Real)> {
        Some((self.young_modulus, self.poisson_ratio))
    }

    fn build(&self, walls: &WallMaterials) -> ConfigResult<Box<dyn InstalledLaw>> {
        let pair = Material {
            young_modulus: self.young_modulus,
            poisson_ratio: self.poisson_ratio,
            sliding_friction: self.sliding_friction,
            rolling_friction: self.rolling_friction,
            normal_damping: self.normal_damping,
        };
        Ok(LawParts {
            pair: self.parts(&pair),
            walls: walls.resolve(self, KEYS)?.map(|m| self.parts(m)),
        }
        .boxed())
    }
}
}

#[cfg(test)]
mod tests {
    use super::*;
    use scree_contact::ContactLaw;

    fn law(poisson: Real) -> ZhouHertzMindlin {
        toml::from_str(
            &include_str!("../example.toml").replace("model = \"zhou_hertz_mindlin\"\n", ""),
        )
        .map(|l: ZhouHertzMindlin| ZhouHertzMindlin {
            poisson_ratio: poisson,
            ..l
        })
        .unwrap()
    }

    #[test]
    fn identical_materials_reduce_to_zhou() {
        let l = law(0.3);
        let k = l.kernel_against(l.young_modulus, l.poisson_ratio, 0.0, 0.5);
        let e = 1.0e7 / (1.0 - 0.09);
        assert!((k.normal.modulus - e).abs() < 1e-9 * e);
        assert!((k.slip_ratio - 1.7 / 1.4).abs() < 1e-12);
    }

    /// The mixing and the collision time are the formulas the law has always used, bit for bit
    /// (its results must not move when shared helpers change).
    #[test]
    fn mixing_and_collision_time_are_bit_for_bit_the_zhou_formulas() {
        let plane = |y: Real, s: Real| y / (1.0 - s * s);
        let shear = |y: Real, s: Real| y / (2.0 * (1.0 + s));
        for (y, s) in [
            (1.0e7, 0.45),
            (1.0e9, 0.3),
            (4.8e10, 0.2),
            (1.0e7, 0.5),
            (3.3e8, 0.9),
        ] {
            for (yw, sw) in [(y, s), (7.0e10, 0.3)] {
                let l = ZhouHertzMindlin {
                    young_modulus: y,
                    poisson_ratio: s,
                    ..law(0.3)
                };
                let k = l.kernel_against(yw, sw, 1e-6, 0.5);
                let e_star = 1.0 / (1.0 / plane(y, s) + 1.0 / plane(yw, sw));
                let g_star = 1.0 / ((2.0 - s) / shear(y, s) + (2.0 - sw) / shear(yw, sw));
                assert_eq!(k.normal.modulus.to_bits(), (2.0 * e_star).to_bits());
                assert_eq!(k.slip_ratio.to_bits(), (e_star / (4.0 * g_star)).to_bits());
            }
            let l = ZhouHertzMindlin {
                young_modulus: y,
                poisson_ratio: s,
                ..law(0.3)
            };
            let (m, r, v): (Real, Real, Real) = (1.7e-5, 7.5e-4, 0.384);
            let k = 2.0 / 3.0 * plane(y, s) * r.sqrt();
            let t = 2.943_275 * (5.0 * m * v * v / (4.0 * k)).powf(0.4) / v;
            assert_eq!(l.collision_time(m, r, v).to_bits(), t.to_bits());
        }
    }

    #[test]
    fn poisson_ratio_range() {
        assert!(law(0.5).validate().unwrap().is_empty());
        assert_eq!(law(0.9).validate().unwrap().len(), 1, "warns above 0.5");
        let err = law(1.0).validate().unwrap_err().to_string();
        assert!(
            err.contains("contact.poisson_ratio") && err.contains("-1 < value < 1"),
            "{err}"
        );
        assert!(law(-1.0).validate().is_err());
    }

    #[test]
    fn unknown_keys_are_rejected() {
        let e = toml::from_str::<ZhouHertzMindlin>("young_modulus = 1.0\npoisson_ratio = 0.2\nsliding_friction = 0.1\nrolling_friction = 0.0\nnormal_damping = 0.0\nyoungs_modulus = 2.0").unwrap_err();
        assert!(e.to_string().contains("youngs_modulus"), "{e}");
    }
}
