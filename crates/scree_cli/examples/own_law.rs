//! A plugin author's own `scree`: the built-in laws and scenes plus a law of their own, here a
//! frictionless linear spring `model = "example_spring"` (normal force k·δ, N, with k in N/m).
//! In the author's crate the law lives in its own library and `main.rs` is the three lines at the
//! bottom, with `use their_law as _;`.
//!
//! Run it with `cargo run --release -p scree_cli --example own_law -- laws`.

use scree_contact::{
    ContactForce, ContactPoint, InstalledLaw, LawBundle, LawKey, NoRolling, PairKernel,
    WallMaterials,
};
use scree_core::{ConfigResult, Real};

/// The keys of `[contact]`: validation and `scree laws --describe` read them.
const KEYS: &[LawKey] = &[LawKey::positive(
    "stiffness",
    "N/m",
    "required",
    "spring stiffness k",
)];

/// `[contact]` of `model = "example_spring"`.
#[derive(Debug, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExampleSpring {
    /// Normal stiffness k, N/m.
    pub stiffness: Real,
}

/// F_n = k·δ, no history, no tangential force.
#[derive(Debug, Clone, Copy)]
pub struct SpringKernel {
    /// Normal stiffness k, N/m.
    pub stiffness: Real,
}

impl PairKernel for SpringKernel {
    type History = ();
    const HAS_TANGENTIAL: bool = false;
    fn force(&self, c: &ContactPoint, _: &mut (), _dt: Real) -> ContactForce {
        ContactForce {
            normal: self.stiffness * c.overlap,
            ..Default::default()
        }
    }
}

scree_contact::register_law! {
    name: "example_spring",
    summary: "frictionless linear spring k·δ (an out-of-tree example law)",
    equations: "F_n = k·δn, no tangential force, no rolling resistance",
    keys: KEYS,
    example: "model = \"example_spring\"\nstiffness = 1.0e4\n",
    impl ContactLaw for ExampleSpring {
        fn validate(&self) -> ConfigResult<Vec<String>> {
            scree_contact::check_keys(self, KEYS)?;
            Ok(Vec::new())
        }
        fn sliding_friction(&self) -> Real {
            0.0
        }
        fn rolling_friction(&self) -> Real {
            0.0
        }
        fn collision_time(&self, effective_mass: Real, _radius: Real, _speed: Real) -> Real {
            std::f64::consts::PI * (effective_mass / self.stiffness).sqrt()
        }
        fn elastic_properties(&self) -> Option<(Real, Real)> {
            None
        }
        fn build(&self, walls: &WallMaterials) -> ConfigResult<Box<dyn InstalledLaw>> {
            let k = SpringKernel { stiffness: self.stiffness };
            Ok(Box::new(LawBundle { pair: k, pair_rolling: NoRolling, walls: walls.map(|_| (k, NoRolling)) }))
        }
    }
}

fn main() -> std::process::ExitCode {
    scree_cli::main()
}
