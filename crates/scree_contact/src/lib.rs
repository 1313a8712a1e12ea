//! The contact stage: how a contact law plugs into scree, and the systems that run it.
//!
//! A contact law is two things:
//!
//! 1. A **config type** implementing [`ContactLaw`], a `#[typetag::serde]` trait object chosen at
//!    run time by the `[contact] model = "..."` key. It validates its parameters, says whether the
//!    scene needs tangential and rolling parts, and [`ContactLaw::build`]s a [`LawBundle`].
//! 2. A **kernel type** implementing [`PairKernel`]: a plain `Copy` struct of mixed parameters
//!    with one pure function, [`PairKernel::force`], from a [`ContactPoint`] and the contact's
//!    history to a [`ContactForce`].
//!
//! [`LawBundle::install`] adds *monomorphised* systems for the kernel type to the step schedule
//! ([`compute_pair_loads`], [`compute_wall_forces`], and the history
//! carriers), so the per-contact loop calls the kernel directly, never through a vtable. Walls
//! may have contact parameters of their own: the law builds one wall kernel per wall material
//! ([`wall`]), picked per contact by the wall's material index. A law
//! registers itself with [`inventory::submit!`] of a [`LawRegistration`], which drives
//! `scree laws`, the "did you mean" message for a misspelt model, and the conformance tests that
//! run for every registered law. See `docs/adding-a-contact-law.md`.

pub mod elastic;
pub mod gpu;
mod kernel;
pub mod keys;
pub mod lanes;
mod law;
pub mod rolling;
mod systems;
pub mod wall;
mod wall_neighbors;

#[doc(hidden)]
pub use inventory as __inventory;
pub use kernel::{ContactForce, ContactHistory, ContactPoint, NormalForce, NormalOnly, PairKernel};
pub use keys::{LawKey, check_keys, describe};
pub use law::{
    ContactLaw, ContactParts, ContactProbe, HasNormal, InstalledLaw, KernelOutputs, LawBundle,
    LawParts, LawRegistration, registered_keys, registered_laws,
};
pub use rolling::{NoRolling, OwnSpinCap, RelativeSpin, RollingContact, RollingResistance};
pub use wall::{WallContactTable, WallMaterials, check_wall_table};

/// Registers a contact law, naming it once: the `model` name of its `[contact]` table (the
/// typetag name), its one-line summary, its equations, its key table and a complete example
/// table, for `scree laws`, the "did you mean" message and the conformance suite.
///
/// ```ignore
/// scree_contact::register_law! {
///     name: "my_law",
///     summary: "what it is, in one line",
///     equations: "F_n = k·δ ...",
///     keys: KEYS,
///     example: include_str!("../example.toml"),
///     impl ContactLaw for MyLaw {
///         // validate, sliding_friction, rolling_friction, collision_time,
///         // elastic_properties, build
///     }
/// }
/// ```
///
/// The plugin crate depends on `typetag` (its attribute expands to paths of that crate).
#[macro_export]
macro_rules! register_law {
    (
        name: $name:tt,
        summary: $summary:expr,
        equations: $equations:expr,
        keys: $keys:expr,
        example: $example:expr,
        impl ContactLaw for $law:ty { $($body:tt)* }
    ) => {
        #[typetag::serde(name = $name)]
        impl $crate::ContactLaw for $law {
            $($body)*
        }

        $crate::__inventory::submit! {
            $crate::LawRegistration {
                name: $name,
                summary: $summary,
                equations: $equations,
                keys: $keys,
                example: $example,
            }
        }
    };
}

pub use systems::{
    PairHistory, PairLoad, PairLoads, WallHistory, carry_pair_history, compute_pair_loads,
    compute_wall_forces, permute_wall_history,
};
pub use wall_neighbors::{WallNeighbors, update_wall_neighbors};
