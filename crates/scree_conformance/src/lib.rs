//! The conformance suite of scree's contact laws: the properties every law must have, checked
//! on any registered law by name ([`check_law`]) or on a law given by its `[contact]` table
//! ([`check_registration`] of a [`LawRegistration`]). scree runs it on every registered law; a
//! plugin author's own test runs the same checks on theirs:
//!
//! ```ignore
//! use my_contact_law as _; // links the law's registration
//! #[test]
//! fn my_law_conforms() {
//!     scree_conformance::check_law("my_law");
//! }
//! ```
//!
//! Each check panics with a message naming the law and the property it broke, as a test
//! assertion does. The law's example TOML is parsed into the law (as the `[contact]` table of an
//! impact scene of spheres of R = 1.5 mm, 2500 kg/m³, at the speed where the pair overlap reaches
//! about 2 % of R), and the law is checked, by its probes and through the engine, for:
//! - its key table naming every key of its example, and driving its validation: each bounded key
//!   of the example set just outside its range is refused with an error naming `contact.<key>`;
//! - its example parsing into its own model;
//! - zero force at zero overlap, and a small repulsive normal force at a tiny overlap; no load at
//!   exactly touching spheres (or sphere and wall), even while approaching;
//! - Newton's third law on a pair (loads of `Simulation`): equal and opposite forces, torques
//!   (R_i − δn/2)·(F_t × n̂) on both spheres plus the law's rolling torque (equal and opposite
//!   for relative-spin models, μr·R_i·|F_n| against each sphere's spin for own-spin models), so
//!   angular momentum is conserved;
//! - i↔j symmetry: the same pair with the ids swapped feels the same forces, sphere by sphere;
//! - the Coulomb bound |F_t| ≤ μ|F_n|(1 + 1e-12) at every step of oblique impacts with spin;
//! - no energy created: KE after ≤ KE before (1 + 1e-12) over those impacts;
//! - walls with contact parameters of their own ([`walls`]): the wall keys of its key table, how
//!   a wall's own `contact` table merges and what it installs, and three walls against theory
//!   (an impact at the wall's own restitution, gross sliding at its own μ_w, and a sphere set
//!   down on a wall moving at V that rolls off at 2V/7).
//!
//! It also gives the helpers its checks are made of (impact scenes, particle state by id, the
//! loads of one particle), for tests of a law's physics.

pub mod walls;

use scree_config::{SceneConfig, SceneSetup};
use scree_contact::lanes::LANES;
use scree_contact::{
    ContactLaw, ContactPoint, KernelOutputs, LawRegistration, WallMaterials, registered_laws,
};
use scree_core::{ParticleInit, Particles, Real, Vec3};
use scree_engine::Simulation;
use scree_scene_impact::{ImpactReport, ImpactScene};
use scree_testkit::chung_ooi::{
    Material, sliding_rebound_spin, sliding_tangential_velocity_change,
};
use scree_testkit::hertz::HertzImpact;
use scree_walls::{Wall, WallMotion, WallShape};

/// Runs every check on the registered law `name`; panics naming the law and the property when
/// one fails, or when no law of that name is registered (with the registered names).
pub fn check_law(name: &str) {
    let laws = registered_laws();
    let reg = laws.iter().find(|l| l.name == name).unwrap_or_else(|| {
        panic!(
            "no contact law `{name}` is registered (registered: {}); is its crate linked?",
            laws.iter().map(|l| l.name).collect::<Vec<_>>().join(", ")
        )
    });
    check_registration(reg);
}

/// Runs every check on the law of `reg` (its example table is the law checked).
pub fn check_registration(reg: &LawRegistration) {
    the_key_table_covers_the_example_and_drives_validation(reg);
    let case = case_of(reg);
    examples_parse_into_their_own_model(&case);
    zero_force_at_zero_overlap_small_repulsion_at_tiny_overlap(&case);
    contacts_in_lanes_are_one_at_a_time_bit_for_bit(&case);
    oblique_spinning_impacts_respect_coulomb_newton_and_energy(&case);
    swapping_the_ids_of_a_pair_mirrors_the_forces(&case);
    walls::check(reg, &case);
}

/// Sphere radius (m) and density (kg/m³) of the conformance scenes.
const R: Real = 1.5e-3;
const RHO: Real = 2500.0;

/// Mass of a conformance sphere of radius `r` (m), kg.
fn mass(r: Real) -> Real {
    RHO * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3)
}

/// A registered law with the impact speed at which its pair collisions reach δ ≈ 2 % of R.
struct LawCase {
    /// The law's name.
    name: &'static str,
    /// Its example `[contact]` table.
    example: &'static str,
    /// Impact speed, m/s.
    speed: Real,
}

fn the_key_table_covers_the_example_and_drives_validation(reg: &LawRegistration) {
    let example: toml::Table = toml::from_str(reg.example)
        .unwrap_or_else(|e| panic!("{}: example does not parse: {e}", reg.name));
    let mut keys = Vec::new();
    for (k, v) in &example {
        match v {
            toml::Value::Table(t) => keys.extend(t.keys().map(|sub| format!("{k}.{sub}"))),
            _ if k == "model" => {}
            _ => keys.push(k.clone()),
        }
    }
    for k in &keys {
        assert!(
            reg.keys.iter().any(|d| d.key == k),
            "{}: key `{k}` of the example is not in the law's key table",
            reg.name
        );
    }
    for declared in reg.keys {
        let path: Vec<&str> = declared.key.split('.').collect();
        let root = toml::Value::Table(example.clone());
        let present = path
            .iter()
            .try_fold(&root, |node, part| node.get(part))
            .is_some_and(|v| v.is_float() || v.is_integer());
        if !present {
            continue;
        }
        let outside = [
            declared.lower.map(|(lo, _)| lo - 1.0 - lo.abs()),
            declared.upper.map(|(hi, _)| hi + 1.0 + hi.abs()),
        ];
        for value in outside.into_iter().flatten() {
            let mut table = toml::Value::Table(example.clone());
            let (last, parents) = path.split_last().expect("a key has a name");
            let mut node = &mut table;
            for part in parents {
                node = node.get_mut(part).expect("present above");
            }
            node.as_table_mut()
                .expect("a table holds the key")
                .insert(last.to_string(), toml::Value::Float(value));
            let law: Box<dyn ContactLaw> = table
                .try_into()
                .unwrap_or_else(|e| panic!("{}: {e}", reg.name));
            let error = law
                .validate()
                .err()
                .unwrap_or_else(|| panic!("{}: {} = {value} accepted", reg.name, declared.key))
                .to_string();
            assert!(
                error.contains(&format!("contact.{}", declared.key))
                    && error.contains(declared.unit),
                "{}: {} = {value} refused with `{error}`",
                reg.name,
                declared.key
            );
        }
    }
}

/// The case of the law registered as `reg`: its example, and the impact speed at which its pair
/// collisions reach δ ≈ 2 % of R.
fn case_of(reg: &LawRegistration) -> LawCase {
    let law: Box<dyn ContactLaw> = toml::from_str(reg.example)
        .unwrap_or_else(|e| panic!("{}: example does not parse: {e}", reg.name));
    law.validate()
        .unwrap_or_else(|e| panic!("{}: example is invalid: {e}", reg.name));
    // δmax ≈ v t_c / 3 for any law: iterate v = 0.06 R / t_c(v).
    let mut v = 1.0;
    for _ in 0..30 {
        v = 0.06 * R / law.collision_time(0.5 * mass(R), 0.5 * R, v);
    }
    assert!(v.is_finite() && v > 0.0, "{}: speed {v}", reg.name);
    LawCase {
        name: reg.name,
        example: reg.example,
        speed: v,
    }
}

impl LawCase {
    fn spec(&self, target: Target, angle_deg: Real, spin: Real) -> ImpactSpec {
        ImpactSpec {
            target,
            speed: self.speed,
            angle_deg,
            spin,
            radius: R,
            density: RHO,
            contact: self.example.to_string(),
            dt: None,
        }
    }

    fn config(&self) -> SceneConfig {
        self.spec(Target::Sphere, 0.0, 0.0).config()
    }
}

fn examples_parse_into_their_own_model(case: &LawCase) {
    let config = case.config();
    assert_eq!(config.contact_model(), case.name);
}

fn zero_force_at_zero_overlap_small_repulsion_at_tiny_overlap(case: &LawCase) {
    let config = case.config();
    let law = config.contact.build(&WallMaterials::plain(1)).unwrap();
    let (m, r) = (mass(R), R);
    for (what, mut probe, r_eff, m_eff) in [
        ("pair", law.pair_probe(), 0.5 * r, 0.5 * m),
        ("wall", law.wall_probe(0).expect("one wall"), r, m),
    ] {
        let c = |overlap: Real| ContactPoint {
            normal: Vec3::Y,
            overlap,
            velocity: Vec3::ZERO,
            effective_radius: r_eff,
            effective_mass: m_eff,
        };
        let zero = probe.force(&c(0.0), 1e-7);
        assert_eq!(zero.normal, 0.0, "{} {what}: F_n at δ = 0", case.name);
        assert_eq!(zero.tangential, Vec3::ZERO, "{} {what}", case.name);
        probe.reset();
        let tiny = probe.force(&c(1e-9 * r), 1e-7).normal;
        probe.reset();
        let typical = probe.force(&c(0.02 * r), 1e-7).normal;
        assert!(
            tiny > 0.0 && tiny < 1e-6 * typical,
            "{} {what}: F_n(1e-9 R) = {tiny} vs F_n(0.02 R) = {typical}",
            case.name
        );
    }
    // Through the engine: spheres exactly touching (and a sphere exactly touching the wall)
    // feel nothing, even while approaching.
    let v = case.speed;
    for setup in [
        two(
            [Vec3::new(0.0, r, 0.0), Vec3::new(0.0, -r, 0.0)],
            [Vec3::new(0.0, -v, 0.0), Vec3::new(0.0, v, 0.0)],
            [Vec3::Z * v / r, Vec3::X * v / r],
            [r, r],
        ),
        with_floor(sphere(
            Vec3::new(0.0, r, 0.0),
            Vec3::new(0.3 * v, -v, 0.0),
            Vec3::Z * v / r,
            r,
        )),
    ] {
        let mut sim = Simulation::from_setup(&config, setup).unwrap();
        sim.step();
        for id in 0..sim.particles().len() {
            let (f, t, w) = loads_of(&sim, id);
            assert!(
                f == Vec3::ZERO && t == Vec3::ZERO && w == 0.0,
                "{}: load at zero overlap",
                case.name
            );
        }
    }
}

/// The pair loop evaluates contacts in SIMD lanes ([`scree_contact::PairKernel::force_lanes`]),
/// walls and probes one at a time: both must give the same bits, step after step (the history
/// included), for the pair and the wall kernels, at rest, sticking and sliding.
fn contacts_in_lanes_are_one_at_a_time_bit_for_bit(case: &LawCase) {
    let config = case.config();
    let law = config.contact.build(&WallMaterials::plain(1)).unwrap();
    let (m, r, v) = (mass(R), R, case.speed);
    // Case c: a normal turning about a tilted axis, an overlap growing then shrinking, a slip of
    // 0, 0.01, 0.1 and 1 times the impact speed (at rest, sticking, sliding).
    const SLIP: [Real; 4] = [0.0, 0.01, 0.1, 1.0];
    for (what, r_eff, m_eff) in [("pair", 0.5 * r, 0.5 * m), ("wall", r, m)] {
        let probe = || match what {
            "pair" => law.pair_probe(),
            _ => law.wall_probe(0).expect("one wall"),
        };
        let contact = |c: usize, step: usize| {
            let (t, k) = (step as Real, c as Real);
            let angle = 0.01 * t * (1.0 + k);
            let normal = Vec3::new(angle.sin(), angle.cos(), 0.1 * k).normalize();
            let along = Vec3::new(angle.cos(), -angle.sin(), 0.3).normalize();
            ContactPoint {
                normal,
                overlap: 0.02 * r * (1e-3 + (t / 40.0 * std::f64::consts::PI).sin().abs()),
                velocity: SLIP[c] * v * along - 0.1 * v * (t / 20.0).cos() * normal,
                effective_radius: r_eff,
                effective_mass: m_eff,
            }
        };
        for first in (0..SLIP.len()).step_by(LANES) {
            let cases: [usize; LANES] = std::array::from_fn(|l| (first + l) % SLIP.len());
            let mut lanes = probe();
            let mut one: Vec<_> = cases.iter().map(|_| probe()).collect();
            for step in 0..80 {
                let c = cases.map(|c| contact(c, step));
                let together = lanes.force_lanes(&c, 1e-6);
                for l in 0..LANES {
                    let single = one[l].force(&c[l], 1e-6);
                    assert!(
                        together[l] == single,
                        "{} {what}: slip case {} at step {step}: in lanes {:?}, one at a time {:?}",
                        case.name,
                        cases[l],
                        together[l],
                        single
                    );
                }
            }
        }
    }
}

fn sphere(position: Vec3, velocity: Vec3, spin: Vec3, radius: Real) -> ParticleInit {
    ParticleInit {
        position,
        velocity,
        angular_velocity: spin,
        radius,
        density: RHO,
    }
}

fn two(x: [Vec3; 2], v: [Vec3; 2], w: [Vec3; 2], r: [Real; 2]) -> SceneSetup {
    let mut particles = Particles::default();
    for k in 0..2 {
        particles.push(sphere(x[k], v[k], w[k], r[k]));
    }
    SceneSetup {
        particles,
        walls: vec![],
        gravity: Vec3::ZERO,
        periodic: Default::default(),
        glued: Default::default(),
    }
}

/// One sphere `p` and the plane y = 0 (normal +y), without gravity.
pub fn with_floor(p: ParticleInit) -> SceneSetup {
    with_walls(p, vec![floor(WallMotion::default(), toml::Table::new())])
}

/// One sphere `p` and the walls `walls`, without gravity.
pub fn with_walls(p: ParticleInit, walls: Vec<Wall>) -> SceneSetup {
    let mut particles = Particles::default();
    particles.push(p);
    SceneSetup {
        particles,
        walls,
        gravity: Vec3::ZERO,
        periodic: Default::default(),
        glued: Default::default(),
    }
}

/// The plane y = 0 (normal +y) named `floor`, moving with `motion`, with the contact table of
/// its own `contact` (keys of the law's `[contact.wall]`; empty: that table's parameters).
pub fn floor(motion: WallMotion, contact: toml::Table) -> Wall {
    Wall {
        name: "floor".into(),
        shape: WallShape::Plane {
            point: Vec3::ZERO,
            normal: Vec3::Y,
        },
        motion,
        contact,
    }
}

/// What [`audit`] measured over one impact.
#[derive(Debug, Default)]
struct Audit {
    /// Largest |F_t|/(μ|F_n|).
    coulomb: Real,
    /// Kinetic energy before and after, J.
    ke: (Real, Real),
    /// Steps in contact.
    touching: usize,
    /// Largest overlap, m.
    max_overlap: Real,
    /// Σ(μ|F_n| − |F_t|)·Δt over the contact, N·s: the tangential impulse short of gross
    /// sliding throughout.
    sliding_deficit: Real,
    /// Σ max(−F_n, 0)·Δt over the contact, N·s: the impulse of an attractive normal force.
    attraction: Real,
}

/// Steps `sim` through its contact, checking at every step the loads against the state the
/// step started from (zero force while apart, Newton's third law, levers, rolling resistance,
/// Coulomb bound). `mu`, `mu_r` are the law's friction coefficients.
fn audit(name: &str, sim: &mut Simulation, mu: Real, mu_r: Real) -> Audit {
    let outputs = *sim.world.resource::<KernelOutputs>();
    let mut out = Audit {
        ke: (sim.particles().kinetic_energy(), 0.0),
        ..Default::default()
    };
    let mut touched = false;
    for _ in 0..200_000 {
        let before = by_id(sim.particles());
        let (n, overlap) = geometry(&before);
        if touched && overlap <= 0.0 && out.touching > 0 {
            out.ke.1 = sim.particles().kinetic_energy();
            return out;
        }
        sim.step();
        let (f0, t0, w0) = loads_of(sim, 0);
        if overlap <= 0.0 {
            assert!(
                f0 == Vec3::ZERO && t0 == Vec3::ZERO && w0 == 0.0,
                "{name}: load while apart"
            );
            continue;
        }
        touched = true;
        out.touching += 1;
        out.max_overlap = out.max_overlap.max(overlap);
        let fnorm = f0.dot(n);
        let ft = f0 - fnorm * n;
        let scale = f0.length();
        out.sliding_deficit += (mu * fnorm.abs() - ft.length()) * sim.clock().dt;
        out.attraction += (-fnorm).max(0.0) * sim.clock().dt;
        if mu > 0.0 {
            let ratio = ft.length() / (mu * fnorm.abs());
            out.coulomb = out.coulomb.max(ratio);
            assert!(
                ft.length() <= mu * fnorm.abs() * (1.0 + 1e-12) + 1e-15 * scale,
                "{name}: |F_t| = {} > μ|F_n| = {}",
                ft.length(),
                mu * fnorm.abs()
            );
        } else {
            assert!(
                ft.length() <= 1e-15 * scale,
                "{name}: frictionless F_t {ft}"
            );
        }
        let lever0 = before[0].radius - 0.5 * overlap;
        let arm = ft.cross(n);
        // What the torque holds besides the lever of the tangential force: the law's pair
        // rolling torque, of magnitude up to μr·R*·|F_n| and with no torsion about the normal.
        let rolled = t0 - lever0 * arm;
        let r_star = match before.len() {
            2 => before[0].radius * before[1].radius / (before[0].radius + before[1].radius),
            _ => before[0].radius,
        };
        let tolerance = 1e-12 * lever0 * scale;
        if outputs.pair_rolling_torque {
            // Against the relative rolling spin of the step's start (the wall is at rest).
            let spin = before[0].spin - before.get(1).map_or(Vec3::ZERO, |b| b.spin);
            let rolling_spin = spin - spin.dot(n) * n;
            assert!(
                rolled.length() <= mu_r * r_star * fnorm.abs() * (1.0 + 1e-12) + tolerance
                    && rolled.dot(n).abs() <= tolerance
                    && rolled.dot(rolling_spin) <= tolerance * rolling_spin.length(),
                "{name}: rolling torque {rolled} beyond μr R* |F_n| = {}, twisting, or not against the relative spin {rolling_spin}",
                mu_r * r_star * fnorm.abs()
            );
        } else {
            assert!(
                rolled.length() <= tolerance,
                "{name}: torque {t0} vs lever·(F_t × n) {}",
                lever0 * arm
            );
        }
        let rolling = |r: Real| {
            if outputs.spin_capped_rolling {
                mu_r * r * fnorm.abs()
            } else {
                0.0
            }
        };
        assert!(
            (w0 - rolling(before[0].radius)).abs() <= 1e-12 * rolling(before[0].radius) + 1e-300,
            "{name}: rolling resistance {w0} vs μr R |F_n| {}",
            rolling(before[0].radius)
        );
        if before.len() == 2 {
            let (f1, t1, w1) = loads_of(sim, 1);
            assert!(
                (f0 + f1).length() <= 1e-15 * scale,
                "{name}: F0 = {f0}, F1 = {f1}"
            );
            let lever1 = before[1].radius - 0.5 * overlap;
            assert!(
                (t1 - lever1 * arm + rolled).length() <= 1e-12 * lever1 * scale,
                "{name}: torque on 1 {t1} vs {}",
                lever1 * arm - rolled
            );
            // Angular momentum about any point is conserved by the contact.
            let spin_up = (before[0].position - before[1].position).cross(f0) + t0 + t1;
            assert!(
                spin_up.length() <= 1e-12 * R * scale,
                "{name}: contact torque about the origin {spin_up}"
            );
            assert!(
                (w1 - rolling(before[1].radius)).abs()
                    <= 1e-12 * rolling(before[1].radius) + 1e-300,
                "{name}: rolling resistance on 1"
            );
        }
    }
    panic!("{name}: contact did not end");
}

fn oblique_spinning_impacts_respect_coulomb_newton_and_energy(case: &LawCase) {
    let config = case.config();
    let (mu, mu_r) = (
        config.contact.sliding_friction(),
        config.contact.rolling_friction(),
    );
    let w = case.speed / R;
    let mut worst = (0.0 as Real, Real::MIN);
    for target in [Target::Sphere, Target::Wall] {
        for angle in [0.0, 20.0, 45.0, 75.0] {
            for spin in [0.0, 0.7 * w, -3.0 * w] {
                let name = format!("{} {target:?} {angle}° spin {spin:.1}", case.name);
                let mut sim = Simulation::new(&case.spec(target, angle, spin).config()).unwrap();
                let a = audit(&name, &mut sim, mu, mu_r);
                assert!(a.touching > 100, "{name}: {} steps in contact", a.touching);
                let (before, after) = a.ke;
                assert!(
                    after <= before * (1.0 + 1e-12),
                    "{name}: KE {before} → {after}"
                );
                worst.0 = worst.0.max(a.coulomb);
                worst.1 = worst.1.max((after - before) / before);
            }
        }
    }
    println!(
        "{}: largest |F_t|/(μ|F_n|) = {:.15}, largest relative KE change {:.3e}",
        case.name, worst.0, worst.1
    );
}

/// A generic pair: unequal radii, 3D velocities and spins, about to touch.
fn generic_pair(v: Real, swapped: bool) -> SceneSetup {
    let (r0, r1) = (R, 0.7 * R);
    let u = Vec3::new(0.3, 1.0, -0.2).normalize();
    let x = [
        0.2 * R * Vec3::X + (r0 + 1e-3 * R) * u,
        -(r1 + 1e-3 * R) * u,
    ];
    let vel = [
        Vec3::new(0.4 * v, -0.6 * v, 0.1 * v),
        Vec3::new(-0.2 * v, 0.4 * v, 0.3 * v),
    ];
    let spin = [
        Vec3::new(1.0, -2.0, 3.0) * v / R,
        Vec3::new(-2.5, 0.5, 1.0) * v / R,
    ];
    let mut particles = Particles::default();
    let order: [usize; 2] = if swapped { [1, 0] } else { [0, 1] };
    for k in order {
        particles.push(sphere(x[k], vel[k], spin[k], [r0, r1][k]));
    }
    SceneSetup {
        particles,
        walls: vec![],
        gravity: Vec3::ZERO,
        periodic: Default::default(),
        glued: Default::default(),
    }
}

fn swapping_the_ids_of_a_pair_mirrors_the_forces(case: &LawCase) {
    let config = case.config();
    let (mu, mu_r) = (
        config.contact.sliding_friction(),
        config.contact.rolling_friction(),
    );
    let mut a = Simulation::from_setup(&config, generic_pair(case.speed, false)).unwrap();
    let mut b = Simulation::from_setup(&config, generic_pair(case.speed, true)).unwrap();
    // Newton, levers (unequal radii) and Coulomb on the generic pair.
    audit(
        &format!("{} generic pair", case.name),
        &mut Simulation::from_setup(&config, generic_pair(case.speed, false)).unwrap(),
        mu,
        mu_r,
    );
    let (mut worst, mut touching, mut scale) = (0.0 as Real, 0, 0.0 as Real);
    for _ in 0..20_000 {
        a.step();
        b.step();
        // Physical sphere k is id k in `a` and id 1 − k in `b`.
        for k in 0..2 {
            let (fa, ta, wa) = loads_of(&a, k);
            let (fb, tb, wb) = loads_of(&b, 1 - k);
            scale = scale.max(fa.length());
            worst = worst
                .max((fa - fb).length())
                .max((ta - tb).length() / R)
                .max((wa - wb).abs() / R);
        }
        if loads_of(&a, 0).0 != Vec3::ZERO {
            touching += 1;
        } else if touching > 0 {
            break;
        }
    }
    assert!(
        touching > 100,
        "{}: touched for {touching} steps",
        case.name
    );
    assert!(
        worst <= 1e-12 * scale,
        "{}: swapped ids change the loads by {worst} N (scale {scale} N)",
        case.name
    );
    let (sa, sb) = (by_id(a.particles()), by_id(b.particles()));
    for k in 0..2 {
        assert!((sa[k].position - sb[1 - k].position).length() <= 1e-15);
        assert!((sa[k].spin - sb[1 - k].spin).length() <= 1e-9 * sa[k].spin.length());
    }
    println!(
        "{}: id swap changes the loads by at most {:.1e} of the largest force",
        case.name,
        worst / scale
    );
}

/// What an `impact` scene collides: a sphere with the plane y = 0, or two spheres.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Target {
    /// The fixed plane y = 0.
    Wall,
    /// An identical sphere moving the other way.
    Sphere,
}

/// An `impact` scene, written out as TOML by [`ImpactSpec::toml`].
#[derive(Debug, Clone)]
pub struct ImpactSpec {
    /// Sphere–wall or sphere–sphere.
    pub target: Target,
    /// Relative approach speed, m/s.
    pub speed: Real,
    /// Angle of incidence from the normal, degrees.
    pub angle_deg: Real,
    /// Spin of the first sphere about +z, rad/s.
    pub spin: Real,
    /// Sphere radius, m.
    pub radius: Real,
    /// Density, kg/m³.
    pub density: Real,
    /// The `[contact]` table (without the header).
    pub contact: String,
    /// Time step, s (the scene default, t_c/2000, when `None`).
    pub dt: Option<Real>,
}

impl ImpactSpec {
    /// A normal impact of spheres of material `m` and radius `radius` at `speed`, with the given
    /// `[contact]` table.
    pub fn normal(target: Target, m: Material, radius: Real, speed: Real, contact: String) -> Self {
        Self {
            target,
            speed,
            angle_deg: 0.0,
            spin: 0.0,
            radius,
            density: m.density,
            contact,
            dt: None,
        }
    }

    /// The scene file.
    pub fn toml(&self) -> String {
        let target = match self.target {
            Target::Wall => "wall",
            Target::Sphere => "sphere",
        };
        let mut s = format!(
            "seed = 1\n\n[scene]\ntype = \"impact\"\ntarget = \"{target}\"\nspeed = {:e}\n\
             angle_deg = {:e}\nspin = {:e}\n\n[particles]\ndiameter = {:e}\ndensity = {:e}\n\n\
             [contact]\n{}\n",
            self.speed,
            self.angle_deg,
            self.spin,
            2.0 * self.radius,
            self.density,
            self.contact
        );
        if let Some(dt) = self.dt {
            s += &format!("[time]\ndt = {dt:e}\n");
        }
        s
    }

    /// The parsed config; panics with the config error.
    pub fn config(&self) -> SceneConfig {
        let text = self.toml();
        SceneConfig::from_toml(&text, &[])
            .unwrap_or_else(|e| panic!("config error: {e}\n{text}"))
            .0
    }

    /// What the impact of this scene measures.
    pub fn run(&self) -> ImpactReport {
        run_impact(&self.config())
    }
}

/// State of one particle, as stored (position and radius, velocity and 1/m, spin and 1/I).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct State {
    /// Centre, m.
    pub position: Vec3,
    /// Velocity, m/s.
    pub velocity: Vec3,
    /// Angular velocity, rad/s.
    pub spin: Vec3,
    /// Radius, m.
    pub radius: Real,
}

/// Every particle's state, indexed by stable id (slots may have been re-sorted).
pub fn by_id(p: &Particles) -> Vec<State> {
    let slot = p.slot_of_id();
    slot.iter()
        .map(|&s| {
            let s = s as usize;
            State {
                position: p.position[s].truncate(),
                velocity: p.velocity[s].truncate(),
                spin: p.angular_velocity[s].truncate(),
                radius: p.position[s].w,
            }
        })
        .collect()
}

/// Force and torque (xyz, and the rolling-resistance magnitude in w) of the last step on the
/// particle with id `id`.
pub fn loads_of(sim: &Simulation, id: usize) -> (Vec3, Vec3, Real) {
    let slot = sim.particles().slot_of_id()[id] as usize;
    let l = sim.loads();
    (
        l.force[slot].truncate(),
        l.torque[slot].truncate(),
        l.torque[slot].w,
    )
}

/// Normal (from the target towards sphere 0) and overlap (m) of the contact of a one- or
/// two-sphere scene; with one sphere the target is the plane y = 0.
pub fn geometry(s: &[State]) -> (Vec3, Real) {
    if s.len() == 1 {
        (Vec3::Y, s[0].radius - s[0].position.y)
    } else {
        let d = s[0].position - s[1].position;
        let dist = d.length();
        (d / dist, s[0].radius + s[1].radius - dist)
    }
}

/// Relative difference |a − b|/|b|.
pub fn rel(a: Real, b: Real) -> Real {
    ((a - b) / b).abs()
}

/// An elastic normal impact's maximum overlap (m), maximum normal force (N) and contact
/// duration (s), each as (name, measured, Hertz theory at the impact speed `speed`, m/s).
pub fn against_hertz(
    r: &ImpactReport,
    h: &HertzImpact,
    speed: Real,
) -> [(&'static str, Real, Real); 3] {
    [
        ("max overlap", r.max_overlap_m, h.max_overlap(speed)),
        ("max force", r.max_normal_force_n, h.max_force(speed)),
        ("duration", r.contact_duration_s, h.contact_time(speed)),
    ]
}

/// An oblique sphere–wall impact next to rigid-body theory of gross sliding (Chung & Ooi 2011).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlidingImpact {
    /// Normal and tangential components of the impact velocity, m/s.
    pub incoming: (Real, Real),
    /// Measured normal restitution, dimensionless.
    pub restitution: Real,
    /// Measured change of the tangential velocity, m/s, and μ(1+e)v_n.
    pub tangential_velocity_change: (Real, Real),
    /// Measured rebound spin, rad/s, and (5/2)μ(1+e)v_n/R.
    pub rebound_spin: (Real, Real),
}

/// The sliding impact of `r`, an impact at `speed` (m/s) and `angle_deg` from the normal of a
/// sphere of radius `radius` (m) with sliding friction `friction`; the theory takes the measured
/// restitution.
pub fn against_gross_sliding(
    r: &ImpactReport,
    speed: Real,
    angle_deg: Real,
    friction: Real,
    radius: Real,
) -> SlidingImpact {
    let th = angle_deg.to_radians();
    let (vn, vt) = (speed * th.cos(), speed * th.sin());
    let e = r.restitution_normal;
    SlidingImpact {
        incoming: (vn, vt),
        restitution: e,
        tangential_velocity_change: (
            vt * (1.0 - r.restitution_tangential.unwrap_or(Real::NAN)),
            sliding_tangential_velocity_change(friction, e, vn),
        ),
        rebound_spin: (
            -r.rebound_angular_velocity_rad_s,
            sliding_rebound_spin(friction, e, vn, radius),
        ),
    }
}

/// Simulates the impact scene of `config`; panics with the error (a test helper).
pub fn run_impact(config: &SceneConfig) -> ImpactReport {
    config
        .scene_as::<ImpactScene>("impact")
        .and_then(|scene| scene.simulate(config))
        .unwrap_or_else(|e| panic!("impact failed: {e}"))
}
