use std::fmt;

use bevy_ecs::prelude::World;
use scree_core::{ConfigResult, Real, StepSchedule, StepSystems, register_state};

use crate::kernel::{ContactForce, ContactPoint, NormalForce, NormalOnly, PairKernel};
use crate::rolling::{NoRolling, RollingResistance};
use crate::systems::{
    Kernels, PairHistory, PairLoads, WallHistory, carry_pair_history, compute_pair_forces,
    compute_wall_forces, gather_pair_loads, permute_wall_history,
};

/// A contact law's configuration: the `[contact]` table of a scene, chosen by its `model` key.
///
/// Implement it on a `#[serde(deny_unknown_fields)]` struct with
/// `#[typetag::serde(name = "your_law")]`, and register a [`LawRegistration`] with the same name.
/// The engine calls [`ContactLaw::validate`] when the config is loaded and [`ContactLaw::build`]
/// when the scene's schedule is assembled.
#[typetag::serde(tag = "model")]
pub trait ContactLaw: fmt::Debug + Send + Sync {
    /// Checks every parameter; an error names the key, the value, the allowed range and the
    /// unit. Returns warnings for values that are accepted but unusual.
    fn validate(&self) -> ConfigResult<Vec<String>>;

    /// Sliding (Coulomb) friction coefficient μ, dimensionless; 0 means frictionless, and the
    /// law then keeps no tangential history.
    fn sliding_friction(&self) -> Real;

    /// Rolling friction coefficient μr, dimensionless: a torque −μr·R_i·|F_n|·ω̂_i on each
    /// particle per contact. 0 removes the rolling code from the schedule.
    fn rolling_friction(&self) -> Real;

    /// Duration of a normal collision, s, for a pair of effective mass `effective_mass` (kg) and
    /// effective radius `effective_radius` (m) meeting at `speed` (m/s). Used for the default time
    /// step and by `scree check`.
    fn collision_time(&self, effective_mass: Real, effective_radius: Real, speed: Real) -> Real;

    /// Young's modulus (Pa) and Poisson's ratio of the particle material, for laws that have
    /// them (the Rayleigh time needs both); `None` for purely phenomenological laws.
    fn elastic_properties(&self) -> Option<(Real, Real)>;

    /// Mixes the parameters once and returns the kernels ready to install.
    fn build(&self) -> ConfigResult<Box<dyn InstalledLaw>>;
}

/// One entry of the law registry, submitted by each plugin with [`inventory::submit!`].
#[derive(Debug)]
pub struct LawRegistration {
    /// The `model` name, snake_case, identical to the typetag name.
    pub name: &'static str,
    /// One line on what the law is.
    pub summary: &'static str,
    /// The law's equations in plain text, for `scree laws --describe`.
    pub equations: &'static str,
    /// The keys of its `[contact]` table, with units and ranges (see [`crate::LawKey`]).
    pub keys: &'static [crate::LawKey],
    /// A complete `[contact]` table in TOML that deserializes to the law.
    pub example: &'static str,
}

inventory::collect!(LawRegistration);

/// Every registered law, sorted by name (inventory's own order is unspecified).
pub fn registered_laws() -> Vec<&'static LawRegistration> {
    let mut laws: Vec<_> = inventory::iter::<LawRegistration>.into_iter().collect();
    laws.sort_by_key(|l| l.name);
    laws
}

/// What the scene contains, which decides which systems a law installs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SceneNeeds {
    /// Number of walls; 0 installs no wall system.
    pub walls: usize,
}

/// What the installed kernels produce, which decides what the integrator integrates: the one
/// source of truth for it, read off the kernel and rolling types rather than declared.
#[derive(bevy_ecs::prelude::Resource, Debug, Clone, Copy, PartialEq, Eq)]
pub struct KernelOutputs {
    /// The kernels make contact torques (tangential forces or pair rolling torques): spins are
    /// integrated.
    pub torques: bool,
    /// The rolling model gives magnitudes against each sphere's own spin, which the integrator
    /// applies and caps.
    pub spin_capped_rolling: bool,
    /// The rolling model gives a torque per contact, opposite on the two spheres.
    pub pair_rolling_torque: bool,
}

/// A built law, ready to add its systems to the schedule.
pub trait InstalledLaw: Send + Sync {
    /// Inserts the law's resources and adds its monomorphised systems; returns what they
    /// produce (also inserted into the world as a resource).
    fn install(
        self: Box<Self>,
        builder: &mut StepSchedule,
        world: &mut World,
        needs: SceneNeeds,
    ) -> KernelOutputs;

    /// A probe evaluating the particle–particle kernel with its own history (tests and tools;
    /// not the hot path).
    fn pair_probe(&self) -> Box<dyn ContactProbe>;

    /// A probe evaluating the particle–wall kernel with its own history.
    fn wall_probe(&self) -> Box<dyn ContactProbe>;
}

/// Evaluates a law's kernel on one contact at a time, keeping that contact's history.
pub trait ContactProbe {
    /// Force of the contact for this step; `dt` in s.
    fn force(&mut self, c: &ContactPoint, dt: Real) -> ContactForce;
    /// Forgets the history (the contact opened).
    fn reset(&mut self);
}

struct Probe<K: PairKernel> {
    kernel: K,
    history: K::History,
}

impl<K: PairKernel> ContactProbe for Probe<K> {
    fn force(&mut self, c: &ContactPoint, dt: Real) -> ContactForce {
        self.kernel.force(c, &mut self.history, dt)
    }
    fn reset(&mut self) {
        self.history = K::History::default();
    }
}

/// The kernels of a built law: what [`ContactLaw::build`] returns for a kernel type `K` and a
/// rolling model `R` (see [`crate::rolling`]). [`LawBundle::boxed`] picks the frictionless and
/// rolling-free variants a scene needs.
#[derive(Debug, Clone, Copy)]
pub struct LawBundle<K: PairKernel, R: RollingResistance = NoRolling> {
    /// Kernel of particle–particle contacts.
    pub pair: K,
    /// Kernel of particle–wall contacts (wall: infinite radius and mass).
    pub wall: K,
    /// Rolling resistance of particle–particle contacts.
    pub pair_rolling: R,
    /// Rolling resistance of particle–wall contacts.
    pub wall_rolling: R,
}

/// What a law gives [`LawBundle::boxed`]: its full kernels, and its rolling model for pairs and
/// walls (`None` for μr = 0).
#[derive(Debug, Clone, Copy)]
pub struct LawParts<K, R> {
    /// Kernel of particle–particle contacts, with friction.
    pub pair: K,
    /// Kernel of particle–wall contacts, with friction.
    pub wall: K,
    /// Whether the kernels' sliding friction is nonzero for pairs or walls; `false` installs
    /// the frictionless [`NormalOnly`] kernels of their normal parts.
    pub friction: bool,
    /// Rolling resistance of pairs and walls; `None` installs no rolling code.
    pub rolling: Option<(R, R)>,
}

impl<K, R> LawParts<K, R>
where
    K: PairKernel + HasNormal,
    R: RollingResistance,
{
    /// The bundle the scene needs: the full kernels with friction, else [`NormalOnly`] of their
    /// normal parts (no history, no tangential force); the rolling model when there is one,
    /// else [`NoRolling`]. The one place where a law's parameters choose its systems.
    pub fn boxed(self) -> Box<dyn InstalledLaw> {
        match (self.friction, self.rolling) {
            (true, Some((pr, wr))) => Box::new(LawBundle {
                pair: self.pair,
                wall: self.wall,
                pair_rolling: pr,
                wall_rolling: wr,
            }),
            (true, None) => Box::new(LawBundle {
                pair: self.pair,
                wall: self.wall,
                pair_rolling: NoRolling,
                wall_rolling: NoRolling,
            }),
            (false, Some((pr, wr))) => Box::new(LawBundle {
                pair: NormalOnly(self.pair.normal_part()),
                wall: NormalOnly(self.wall.normal_part()),
                pair_rolling: pr,
                wall_rolling: wr,
            }),
            (false, None) => Box::new(LawBundle {
                pair: NormalOnly(self.pair.normal_part()),
                wall: NormalOnly(self.wall.normal_part()),
                pair_rolling: NoRolling,
                wall_rolling: NoRolling,
            }),
        }
    }
}

/// A full kernel whose normal force can run on its own (as [`NormalOnly`]).
pub trait HasNormal {
    /// The normal-force part.
    type Normal: NormalForce;
    /// The kernel's normal part.
    fn normal_part(&self) -> Self::Normal;
}

impl<K: PairKernel, R: RollingResistance> InstalledLaw for LawBundle<K, R> {
    fn install(
        self: Box<Self>,
        builder: &mut StepSchedule,
        world: &mut World,
        needs: SceneNeeds,
    ) -> KernelOutputs {
        let keeps_history = std::mem::size_of::<K::History>() > 0;
        world.insert_resource(Kernels::<K, R> {
            pair: self.pair,
            wall: self.wall,
            pair_rolling: self.pair_rolling,
            wall_rolling: self.wall_rolling,
        });
        world.insert_resource(PairLoads::default());
        world.insert_resource(PairHistory::<K>::default());
        register_state::<PairLoads>(world, "contact.pair_loads");
        if keeps_history {
            register_state::<PairHistory<K>>(world, "contact.pair_history");
            builder.add(StepSystems::Broadphase, carry_pair_history::<K>);
        }
        builder.add(StepSystems::Contact, compute_pair_forces::<K, R>);
        builder.add(StepSystems::Contact, gather_pair_loads::<K, R>);
        if needs.walls > 0 {
            world.insert_resource(WallHistory::<K>::default());
            if keeps_history {
                register_state::<WallHistory<K>>(world, "contact.wall_history");
                builder.add(StepSystems::Broadphase, permute_wall_history::<K>);
            }
            builder.add(StepSystems::Wall, compute_wall_forces::<K, R>);
        }
        let outputs = KernelOutputs {
            torques: K::HAS_TANGENTIAL || R::PAIR_TORQUE,
            spin_capped_rolling: R::SPIN_CAP,
            pair_rolling_torque: R::PAIR_TORQUE,
        };
        world.insert_resource(outputs);
        outputs
    }

    fn pair_probe(&self) -> Box<dyn ContactProbe> {
        Box::new(Probe {
            kernel: self.pair,
            history: K::History::default(),
        })
    }

    fn wall_probe(&self) -> Box<dyn ContactProbe> {
        Box::new(Probe {
            kernel: self.wall,
            history: K::History::default(),
        })
    }
}
