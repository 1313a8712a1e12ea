use std::fmt;

use bevy_ecs::prelude::World;
use scree_core::{
    ConfigResult, Real, StepSchedule, StepSystems, register_state, register_state_check,
    short_type_name,
};
use scree_walls::Walls;

use crate::gpu::{GpuLaw, GpuMaterial, GpuRolling, HistoryCodec, HistoryVectors, KernelWgsl};
use crate::kernel::{ContactForce, ContactPoint, NormalForce, NormalOnly, PairKernel};
use crate::lanes::{ContactLanes, LANES, Touching, lane_vecs};
use crate::rolling::{NoRolling, RollingResistance};
use crate::systems::{
    Kernels, PairHistory, PairLoads, WallHistory, WallKernels, carry_pair_history,
    compute_pair_loads, compute_wall_forces, permute_wall_history,
};
use crate::wall::WallMaterials;
use crate::wall_neighbors::{WallNeighbors, update_wall_neighbors};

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

    /// Sliding (Coulomb) friction coefficient μ of particle–particle contacts, dimensionless
    /// (walls have their own, from `[contact.wall]` and each wall's `contact` table). For
    /// messages and the conformance suite: what is installed follows from the parts
    /// [`ContactLaw::build`] returns ([`LawParts::boxed`]).
    fn sliding_friction(&self) -> Real;

    /// Rolling friction coefficient μr of particle–particle contacts, dimensionless (for
    /// messages and the conformance suite, as [`ContactLaw::sliding_friction`]).
    fn rolling_friction(&self) -> Real;

    /// Duration of a normal collision, s, for a pair of effective mass `effective_mass` (kg) and
    /// effective radius `effective_radius` (m) meeting at `speed` (m/s). Used for the default time
    /// step and by `scree check`.
    fn collision_time(&self, effective_mass: Real, effective_radius: Real, speed: Real) -> Real;

    /// Young's modulus (Pa) and Poisson's ratio of the particle material, for laws that have
    /// them (the Rayleigh time needs both); `None` for purely phenomenological laws.
    fn elastic_properties(&self) -> Option<(Real, Real)>;

    /// Mixes the parameters once for a scene whose walls have the materials `walls` (each
    /// wall's own `contact` table, checked against the law's wall keys) and returns the kernels
    /// ready to install: one particle–particle kernel, and one wall kernel and rolling model per
    /// wall material, its parameters read by [`WallMaterials::resolve`].
    fn build(&self, walls: &WallMaterials) -> ConfigResult<Box<dyn InstalledLaw>>;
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

/// The key table of the registered law `name` (empty when no law of that name is registered).
pub fn registered_keys(name: &str) -> &'static [crate::LawKey] {
    inventory::iter::<LawRegistration>
        .into_iter()
        .find(|l| l.name == name)
        .map_or(&[], |l| l.keys)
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
    /// Inserts the law's resources and adds its monomorphised systems (the wall systems only
    /// when the scene has walls); returns what they produce (also inserted into the world as a
    /// resource).
    fn install(self: Box<Self>, builder: &mut StepSchedule, world: &mut World) -> KernelOutputs;

    /// A probe evaluating the particle–particle kernel with its own history (tests and tools;
    /// not the hot path).
    fn pair_probe(&self) -> Box<dyn ContactProbe>;

    /// A probe evaluating the kernel of wall `wall` (the scene's order of walls) with its own
    /// history; `None` when there is no such wall.
    fn wall_probe(&self, wall: usize) -> Option<Box<dyn ContactProbe>>;

    /// The law as the GPU backend composes it, or why it cannot run there (a kernel without
    /// WGSL, a rolling model the GPU does not have).
    fn gpu(&self) -> Result<GpuLaw, String>;

    /// Inserts and registers the law's checkpoint parts as [`InstalledLaw::install`] does,
    /// without its systems, and a [`HistoryCodec`] that moves them to and from vectors: what a
    /// backend that keeps the histories elsewhere (the GPU) needs to write checkpoints the CPU
    /// resumes, and to resume the CPU's.
    fn install_state(&self, world: &mut World);
}

/// Evaluates a law's kernel on one contact at a time, keeping that contact's history.
pub trait ContactProbe {
    /// Force of the contact for this step; `dt` in s.
    fn force(&mut self, c: &ContactPoint, dt: Real) -> ContactForce;
    /// Forces of [`LANES`] touching contacts through [`PairKernel::force_lanes`], as the pair
    /// loop evaluates them, with histories of their own (apart from [`ContactProbe::force`]'s).
    fn force_lanes(&mut self, c: &[ContactPoint; LANES], dt: Real) -> [ContactForce; LANES];
    /// Forgets the histories (the contacts opened).
    fn reset(&mut self);
}

struct Probe<K: PairKernel> {
    kernel: K,
    history: K::History,
    lane_history: [K::History; LANES],
}

impl<K: PairKernel> Probe<K> {
    fn new(kernel: K) -> Self {
        Self {
            kernel,
            history: K::History::default(),
            lane_history: [K::History::default(); LANES],
        }
    }
}

impl<K: PairKernel> ContactProbe for Probe<K> {
    fn force(&mut self, c: &ContactPoint, dt: Real) -> ContactForce {
        self.kernel.force(c, &mut self.history, dt)
    }
    fn force_lanes(&mut self, c: &[ContactPoint; LANES], dt: Real) -> [ContactForce; LANES] {
        let f = self.kernel.force_lanes(
            &ContactLanes::from_points(c),
            &Touching::all(),
            &mut self.lane_history,
            dt,
        );
        let (normal, tangential) = (f.normal.to_array(), lane_vecs(f.tangential));
        std::array::from_fn(|l| ContactForce {
            normal: normal[l],
            tangential: tangential[l],
        })
    }
    fn reset(&mut self) {
        self.history = K::History::default();
        self.lane_history = [K::History::default(); LANES];
    }
}

/// The kernels of a built law: what [`ContactLaw::build`] returns for a kernel type `K` and a
/// rolling model `R` (see [`crate::rolling`]). [`LawParts::boxed`] picks the frictionless and
/// rolling-free variants a scene needs.
#[derive(Debug, Clone)]
pub struct LawBundle<K: PairKernel, R: RollingResistance = NoRolling> {
    /// Kernel of particle–particle contacts.
    pub pair: K,
    /// Rolling resistance of particle–particle contacts.
    pub pair_rolling: R,
    /// Kernel and rolling resistance of each wall material (walls: infinite radius and mass),
    /// and the material of each wall.
    pub walls: WallMaterials<(K, R)>,
}

/// One kind of contact (particle–particle, or particle–wall of one wall material) as a law
/// builds it: its full kernel and rolling model, and the coefficients that decide which parts
/// [`LawParts::boxed`] installs.
#[derive(Debug, Clone, Copy)]
pub struct ContactParts<K, R> {
    /// Kernel with friction.
    pub kernel: K,
    /// Rolling resistance (with its coefficient; installed only when some μr > 0).
    pub rolling: R,
    /// Sliding friction μ of these contacts, dimensionless.
    pub sliding_friction: Real,
    /// Rolling friction μr of these contacts, dimensionless.
    pub rolling_friction: Real,
}

/// What a law gives [`LawParts::boxed`]: the parts of its particle–particle contacts and of
/// each wall material.
#[derive(Debug, Clone)]
pub struct LawParts<K, R> {
    /// Particle–particle contacts.
    pub pair: ContactParts<K, R>,
    /// Particle–wall contacts, one entry per wall material.
    pub walls: WallMaterials<ContactParts<K, R>>,
}

impl<K, R> LawParts<K, R>
where
    K: PairKernel + HasNormal,
    R: RollingResistance,
{
    /// The bundle the scene needs: the full kernels when some pair or wall has μ > 0, else
    /// [`NormalOnly`] of their normal parts (no history, no tangential force); the rolling
    /// models when some pair or wall has μr > 0, else [`NoRolling`]. The one place where a law's
    /// parameters choose its systems.
    pub fn boxed(self) -> Box<dyn InstalledLaw> {
        let all = || std::iter::once(&self.pair).chain(self.walls.materials());
        let friction = all().any(|p| p.sliding_friction > 0.0);
        let rolling = all().any(|p| p.rolling_friction > 0.0);
        let normal = |k: &K| NormalOnly(k.normal_part());
        match (friction, rolling) {
            (true, true) => self.bundle(|k| *k, |r| *r),
            (true, false) => self.bundle(|k| *k, |_| NoRolling),
            (false, true) => self.bundle(normal, |r| *r),
            (false, false) => self.bundle(normal, |_| NoRolling),
        }
    }

    /// The bundle of the kernels `kernel` and the rolling models `rolling` make of the parts.
    fn bundle<K2: PairKernel, R2: RollingResistance>(
        &self,
        kernel: impl Fn(&K) -> K2,
        rolling: impl Fn(&R) -> R2,
    ) -> Box<dyn InstalledLaw> {
        Box::new(LawBundle {
            pair: kernel(&self.pair.kernel),
            pair_rolling: rolling(&self.pair.rolling),
            walls: self.walls.map(|w| (kernel(&w.kernel), rolling(&w.rolling))),
        })
    }
}

/// Inserts the pair loads and histories of kernel `K` (the wall history with `walls`) and
/// registers the ones that evolve as checkpoint parts: one place for both backends, so their
/// checkpoints have the same parts.
fn register_parts<K: PairKernel>(world: &mut World, walls: bool) {
    let keeps_history = std::mem::size_of::<K::History>() > 0;
    world.insert_resource(PairLoads::default());
    world.insert_resource(PairHistory::<K>::default());
    register_state::<PairLoads>(world, "contact.pair_loads");
    if keeps_history {
        register_state::<PairHistory<K>>(world, "contact.pair_history");
    }
    if walls {
        world.insert_resource(WallHistory::<K>::default());
        if keeps_history {
            register_state::<WallHistory<K>>(world, "contact.wall_history");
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
    fn install(self: Box<Self>, builder: &mut StepSchedule, world: &mut World) -> KernelOutputs {
        let keeps_history = std::mem::size_of::<K::History>() > 0;
        let LawBundle {
            pair,
            pair_rolling,
            walls,
        } = *self;
        register_parts::<K>(world, walls.walls() > 0);
        world.insert_resource(Kernels::<K, R> { pair, pair_rolling });
        if keeps_history {
            builder.add(StepSystems::Broadphase, carry_pair_history::<K>);
        }
        builder.add(StepSystems::Contact, compute_pair_loads::<K, R>);
        if walls.walls() > 0 {
            world.insert_resource(WallKernels::<K, R>(walls));
            if keeps_history {
                builder.add(StepSystems::Broadphase, permute_wall_history::<K>);
            }
            world.insert_resource(WallNeighbors::default());
            builder.add(StepSystems::Broadphase, update_wall_neighbors::<K>);
            register_state_check(world, "walls", |w| {
                let (walls, materials) = (
                    w.resource::<Walls>().walls.len(),
                    w.resource::<WallKernels<K, R>>().0.walls(),
                );
                if walls == materials {
                    Ok(())
                } else {
                    Err(format!("{walls} walls, the config has {materials}"))
                }
            });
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
        Box::new(Probe::new(self.pair))
    }

    fn wall_probe(&self, wall: usize) -> Option<Box<dyn ContactProbe>> {
        let &(kernel, _) = self.walls.of(wall)?;
        Some(Box::new(Probe::new(kernel)))
    }

    fn install_state(&self, world: &mut World) {
        register_parts::<K>(world, self.walls.walls() > 0);
        world.insert_resource(HistoryCodec {
            keeps_history: std::mem::size_of::<K::History>() > 0,
            export: |world| HistoryVectors {
                pairs: world
                    .resource::<PairHistory<K>>()
                    .history
                    .iter()
                    .map(K::history_vector)
                    .collect(),
                walls: world
                    .get_resource::<WallHistory<K>>()
                    .map_or_else(Vec::new, |w| {
                        w.history.iter().map(K::history_vector).collect()
                    }),
            },
            import: |world, vectors| {
                world.resource_mut::<PairHistory<K>>().history = vectors
                    .pairs
                    .into_iter()
                    .map(K::history_from_vector)
                    .collect();
                if let Some(mut walls) = world.get_resource_mut::<WallHistory<K>>() {
                    walls.history = vectors
                        .walls
                        .into_iter()
                        .map(K::history_from_vector)
                        .collect();
                }
            },
        });
    }

    fn gpu(&self) -> Result<GpuLaw, String> {
        let material = |kernel: &K, rolling: &R| -> Result<(KernelWgsl, GpuMaterial), String> {
            let wgsl = kernel.wgsl().ok_or_else(|| {
                format!(
                    "its kernel {} has no WGSL (a law runs on the GPU when its kernel implements \
                     `PairKernel::wgsl`)",
                    short_type_name::<K>()
                )
            })?;
            let rolling_friction = match rolling.gpu() {
                GpuRolling::None => 0.0,
                GpuRolling::OwnSpinCap(mu) => mu as f32,
                GpuRolling::Unsupported(name) => {
                    return Err(format!("the GPU backend has no rolling model {name}"));
                }
            };
            let params = wgsl.params;
            Ok((
                wgsl,
                GpuMaterial {
                    law: params,
                    rolling_friction,
                },
            ))
        };
        let (wgsl, pair) = material(&self.pair, &self.pair_rolling)?;
        let walls = (0..self.walls.walls())
            .map(|w| {
                let (kernel, rolling) = self.walls.of(w).expect("wall index in range");
                material(kernel, rolling).map(|(_, m)| m)
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(GpuLaw {
            source: wgsl.source,
            tangential: K::HAS_TANGENTIAL,
            rolling: R::SPIN_CAP,
            pair,
            walls,
        })
    }
}
