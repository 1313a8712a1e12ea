use scree_contact::elastic::{effective_modulus, effective_shear_modulus, hertz_collision_time_of};
use scree_contact::{
    ContactParts, InstalledLaw, LawKey, LawParts, RelativeSpin, WallMaterials, check_keys,
};
use scree_core::{ConfigResult, Real};
use serde::{Deserialize, Serialize};

use crate::kernel::{HertzMindlinKernel, HertzNormalKernel};
use crate::restitution::{damping_for_restitution, liggghts_damping};

/// `[contact]` table of `model = "hertz_mindlin"` (see the crate documentation).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HertzMindlin {
    /// Young's modulus Y of the particles, Pa.
    pub young_modulus: Real,
    /// Poisson's ratio σ of the particles, dimensionless, −1 < σ ≤ 0.5.
    pub poisson_ratio: Real,
    /// Normal coefficient of restitution e of particle–particle contacts, dimensionless,
    /// 0 < e ≤ 1.
    pub restitution: Real,
    /// Sliding friction coefficient μ, dimensionless.
    pub sliding_friction: Real,
    /// Rolling friction coefficient μr, dimensionless.
    pub rolling_friction: Real,
    /// Clamp the normal force at zero (default); `false` lets the damping pull at the end of a
    /// contact.
    #[serde(default = "yes")]
    pub clamp_normal_force: bool,
    /// How e becomes the damping constant: `exact` (default) or `liggghts`.
    #[serde(default)]
    pub restitution_mapping: RestitutionMapping,
    /// Damp the tangential spring too (default, as LIGGGHTS does).
    #[serde(default = "yes")]
    pub tangential_damping: bool,
    /// `[contact.wall]`: the walls' material and the coefficients of particle–wall contacts
    /// (`young_modulus`, Pa, `poisson_ratio`, `restitution`, `sliding_friction`,
    /// `rolling_friction`), each the particles' where absent; a wall's own `contact` table
    /// overrides it.
    #[serde(default, skip_serializing_if = "toml::Table::is_empty")]
    pub wall: toml::Table,
}

fn yes() -> bool {
    true
}

/// How the configured restitution e sets the damping constant d of γ = d·√(S·m*).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RestitutionMapping {
    /// d such that a normal impact rebounds with exactly e (the contact equation, integrated).
    #[default]
    Exact,
    /// LIGGGHTS' d = −2√(5/6)·ln e/√(ln²e + π²), exact only for a linear spring.
    Liggghts,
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
        Some((0.5, false)),
        "required",
        "Poisson's ratio σ",
    ),
    LawKey::between(
        "restitution",
        "dimensionless",
        Some((0.0, true)),
        Some((1.0, false)),
        "required",
        "normal restitution e of particle pairs",
    ),
    LawKey::non_negative(
        "sliding_friction",
        "dimensionless",
        "required",
        "μ; 0 (with the walls') keeps no tangential history",
    ),
    LawKey::non_negative(
        "rolling_friction",
        "dimensionless",
        "required",
        "μr of the torque μr·R*·|F_n| on the relative spin",
    ),
    LawKey::word(
        "restitution_mapping",
        "\"exact\"",
        "\"exact\" (damping gives e) or \"liggghts\" (β = ln e/√(ln²e + π²))",
    ),
    LawKey::word(
        "tangential_damping",
        "true",
        "damp the tangential spring as LIGGGHTS does",
    ),
    LawKey::word("clamp_normal_force", "true", "clamp F_n ≥ 0"),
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
        Some((0.5, false)),
        "particles'",
        "Poisson's ratio of the walls",
    ),
    LawKey::between(
        "wall.restitution",
        "dimensionless",
        Some((0.0, true)),
        Some((1.0, false)),
        "particles'",
        "restitution against walls",
    ),
    LawKey::WALL_SLIDING_FRICTION,
    LawKey::WALL_ROLLING_FRICTION,
];

/// The law's equations, for `scree laws --describe`.
const EQUATIONS: &str = "\
E* = 1/((1−σ₁²)/Y₁ + (1−σ₂²)/Y₂), G* = 1/((2−σ₁)/G₁ + (2−σ₂)/G₂), R*, m* effective, δ overlap
normal:     F_n = k_n·δ − d·√(m*·S_n)·v_n, k_n = (4/3)E*√(R*δ), S_n = 2E*√(R*δ) (clamped at 0)
            d from e: exactly (the contact ODE, solved once) or LIGGGHTS' 2√(5/6)·|β|
tangential: F_t = −k_t·δs − d·√(m*·S_t)·v_t, k_t = S_t = 8G*√(R*δ), |F_t| ≤ μ|F_n| (δs truncated)
rolling:    T_i = −min(μr·R*·|F_n|, cap)·ω̂_r = −T_j, ω_r = (ω_i − ω_j) without its torsion";

impl HertzMindlin {
    /// The damping constant d (dimensionless) of γ = d·√(S·m*) for restitution `e`, by the
    /// configured mapping (the exact one with the configured clamp).
    pub fn damping(&self, e: Real) -> Real {
        match self.restitution_mapping {
            RestitutionMapping::Exact => damping_for_restitution(e, self.clamp_normal_force),
            RestitutionMapping::Liggghts => liggghts_damping(e),
        }
    }

    /// Kernel against a body of material (`young` Pa, `poisson`), with damping constant
    /// `damping` and sliding friction `mu`.
    fn kernel_against(
        &self,
        young: Real,
        poisson: Real,
        damping: Real,
        mu: Real,
    ) -> HertzMindlinKernel {
        let (y, s) = (self.young_modulus, self.poisson_ratio);
        HertzMindlinKernel {
            normal: HertzNormalKernel {
                effective_modulus: effective_modulus(y, s, young, poisson),
                damping,
                clamp: self.clamp_normal_force,
            },
            effective_shear_modulus: effective_shear_modulus(y, s, young, poisson),
            sliding_friction: mu,
            tangential_damping: self.tangential_damping,
        }
    }

    /// The parts of contacts with the parameters `m` and the damping constant `damping`.
    fn parts(&self, m: &Material, damping: Real) -> ContactParts<HertzMindlinKernel, RelativeSpin> {
        ContactParts {
            kernel: self.kernel_against(
                m.young_modulus,
                m.poisson_ratio,
                damping,
                m.sliding_friction,
            ),
            rolling: RelativeSpin {
                coefficient: m.rolling_friction,
            },
            sliding_friction: m.sliding_friction,
            rolling_friction: m.rolling_friction,
        }
    }
}

scree_contact::register_law! {
    name: "hertz_mindlin",
    summary: "Hertz-Mindlin as in LIGGGHTS (model hertz tangential history): restitution-mapped damping, Mindlin spring with history, rolling friction",
    equations: EQUATIONS,
    keys: KEYS,
    example: include_str!("../example.toml"),
    impl ContactLaw for HertzMindlin {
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
            restitution: self.restitution,
            sliding_friction: self.sliding_friction,
            rolling_friction: self.rolling_friction,
        };
        let d_pair = self.damping(self.restitution);
        let walls = walls.resolve(self, KEYS)?.map(|m: &Material| {
            let d = if m.restitution == self.restitution {
                d_pair
            } else {
                self.damping(m.restitution)
            };
            self.parts(m, d)
        });
        Ok(LawParts {
            pair: self.parts(&pair, d_pair),
            walls,
        }
        .boxed())
    }
}
}

#[cfg(test)]
mod tests {
    use super::*;
    use scree_contact::ContactLaw;

    fn law(extra: &str) -> HertzMindlin {
        let text = include_str!("../example.toml").replace("model = \"hertz_mindlin\"\n", "");
        toml::from_str(&format!("{text}{extra}")).unwrap()
    }

    #[test]
    fn example_is_valid_and_defaults_apply() {
        let l = law("");
        assert!(l.validate().unwrap().is_empty());
        let minimal: HertzMindlin = toml::from_str(
            "young_modulus = 1e9\npoisson_ratio = 0.3\nrestitution = 0.5\nsliding_friction = 0.1\nrolling_friction = 0.0",
        )
        .unwrap();
        assert!(minimal.clamp_normal_force && minimal.tangential_damping);
        assert_eq!(minimal.restitution_mapping, RestitutionMapping::Exact);
    }

    #[test]
    fn identical_materials_mix_to_hertz_and_mindlin() {
        let l = law("");
        let k = l.kernel_against(4.8e10, 0.2, 0.0, 0.3);
        let e_star = 4.8e10 / (2.0 * 0.96);
        let g_star = 4.8e10 / 2.4 / 3.6;
        assert!((k.normal.effective_modulus - e_star).abs() < 1e-9 * e_star);
        assert!((k.effective_shear_modulus - g_star).abs() < 1e-9 * g_star);
    }

    #[test]
    fn errors_name_key_value_range_and_unit() {
        let wall = "[wall]\nyoung_modulus = 1e9\npoisson_ratio = 0.3\n";
        let cases = [
            (
                HertzMindlin {
                    restitution: 0.0,
                    ..law("")
                },
                "`contact.restitution` = 0 is out of range: allowed 0 < value ≤ 1 (dimensionless)",
            ),
            (
                HertzMindlin {
                    poisson_ratio: 0.6,
                    ..law("")
                },
                "`contact.poisson_ratio` = 0.6 is out of range: allowed -1 < value ≤ 0.5",
            ),
            (
                law(&format!("{wall}sliding_friction = -0.1")),
                "`contact.wall.sliding_friction` = -0.1 is out of range: allowed value ≥ 0",
            ),
            (
                law(&format!("{wall}restitution = 1.5")),
                "`contact.wall.restitution` = 1.5 is out of range: allowed 0 < value ≤ 1",
            ),
            (
                law(&format!("{wall}rolling_friction = -0.02")),
                "`contact.wall.rolling_friction` = -0.02 is out of range: allowed value ≥ 0",
            ),
        ];
        for (l, expected) in cases {
            let err = l.validate().unwrap_err().to_string();
            assert!(err.contains(expected), "{err}");
        }
        assert!(
            law(&format!("{wall}rolling_friction = 0.02"))
                .validate()
                .is_ok()
        );
    }

    #[test]
    fn wall_values_default_to_the_particles() {
        let l = law("[wall]\nyoung_modulus = 1e9\npoisson_ratio = 0.3\nsliding_friction = 0.0\n");
        let m: WallMaterials<Material> = WallMaterials::plain(1).resolve(&l, KEYS).unwrap();
        assert_eq!(
            m.materials(),
            &[Material {
                young_modulus: 1e9,
                poisson_ratio: 0.3,
                restitution: 0.9,
                sliding_friction: 0.0,
                rolling_friction: 0.01,
            }]
        );
        assert_eq!(l.sliding_friction(), 0.3);
    }

    #[test]
    fn unknown_keys_are_rejected() {
        let e = toml::from_str::<HertzMindlin>(
            "young_modulus = 1.0\npoisson_ratio = 0.2\nrestitution = 0.5\nsliding_friction = 0.1\nrolling_friction = 0.0\nrestitution_map = \"exact\"",
        )
        .unwrap_err();
        assert!(e.to_string().contains("restitution_map"), "{e}");
        let e = toml::from_str::<HertzMindlin>(
            "young_modulus = 1.0\npoisson_ratio = 0.2\nrestitution = 0.5\nsliding_friction = 0.1\nrolling_friction = 0.0\nrestitution_mapping = \"tsuji\"",
        )
        .unwrap_err();
        assert!(e.to_string().contains("liggghts"), "{e}");
    }
}
