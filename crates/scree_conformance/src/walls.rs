//! The checks of walls with contact parameters of their own, run by [`crate::check_law`] on
//! every law:
//!
//! - its key table: every wall key `wall.X` falls back to a particle key `X`; a law with
//!   `sliding_friction` or `rolling_friction` has the wall key of each; each bounded wall key is
//!   refused just outside its range and accepted inside it, in `[contact.wall]` and in a
//!   `[[walls]]` entry's `contact` table, with errors naming the full key path and the unit; an
//!   unknown key of a wall's table is refused by its path;
//! - merging: a wall whose own table sets a wall key (over another value in `[contact.wall]`)
//!   feels, bit for bit and step by step, what it feels when `[contact.wall]` sets that value,
//!   in a scene whose walls have two materials (the touched wall is material 1);
//! - what is installed: no tangential history and no torques when every pair and every wall is
//!   frictionless and rolling-free; friction kernels when only a wall's own table has μ > 0; a
//!   rolling model when only a wall's own table has μr > 0;
//! - theory, on walls with their own μ_w (and μr = 0 at the wall):
//!   - gross sliding: a sphere hitting at 60° a wall of μ_w = 0.1 changes its tangential velocity
//!     by μ_w(1+e)v_n and spins up to (5/2)μ_w(1+e)v_n/R (Maw, Barber & Fawcett 1976), with e
//!     measured in the run; where the law has `wall.restitution`, the wall's own e_w = 0.7 comes
//!     back to 1 % of 1 − e_w;
//!   - a sphere set down at rest on a wall moving tangentially at V, μ_w = 0.8: it slides with
//!     |F_t| = μ_w|F_n| (v = μ_w·g·t, ω = 5μ_w·g·t/(2R)) until it rolls without slip at
//!     t* = 2V/(7μ_w·g), its centre then at 2V/7.

use scree_config::SceneConfig;
use scree_contact::{KernelOutputs, LawKey, LawRegistration, WallMaterials, registered_keys};
use scree_core::{ConfigError, Real, Vec3};
use scree_engine::Simulation;
use scree_testkit::chung_ooi::{
    gross_sliding_threshold, sliding_rebound_spin, sliding_tangential_velocity_change,
};
use scree_walls::{Wall, WallMotion, WallShape};

use crate::{LawCase, R, Target, audit, by_id, floor, loads_of, rel, sphere, with_walls};

/// Runs every wall check on the law of `reg`, whose conformance case is `case`.
pub(crate) fn check(reg: &LawRegistration, case: &LawCase) {
    wall_keys_fall_back_to_the_particles_and_drive_validation(reg, case);
    a_wall_table_of_its_own_acts_as_contact_wall(reg, case);
    what_is_installed_follows_the_pairs_and_every_wall(reg, case);
    gross_sliding_and_rebound_on_a_wall_of_its_own_friction_and_restitution(reg, case);
    a_sphere_set_down_on_a_moving_wall_rolls_off_at_two_sevenths_of_its_speed(reg, case);
}

/// Gravity of the moving-wall check, m/s².
const G: Real = 9.81;

/// The wall keys of the law: (name within a wall table, its entry).
fn wall_keys(reg: &LawRegistration) -> impl Iterator<Item = (&'static str, &'static LawKey)> {
    reg.keys
        .iter()
        .filter_map(|k| Some((k.key.strip_prefix("wall.")?, k)))
}

/// Whether the law has the wall key `wall.<name>`.
fn has_wall_key(reg: &LawRegistration, name: &str) -> bool {
    wall_keys(reg).any(|(n, _)| n == name)
}

/// A wall table of the given keys, those the law has.
fn own_table(reg: &LawRegistration, values: &[(&str, Real)]) -> toml::Table {
    values
        .iter()
        .filter(|(name, _)| has_wall_key(reg, name))
        .map(|&(name, v)| (name.to_owned(), toml::Value::Float(v)))
        .collect()
}

/// The conformance scene of `case` as a TOML table, edited by `edit`, as text.
fn scene_text(case: &LawCase, edit: impl FnOnce(&mut toml::Table)) -> String {
    let mut scene: toml::Table = case
        .spec(Target::Sphere, 0.0, 0.0)
        .toml()
        .parse()
        .expect("the conformance scene parses");
    edit(&mut scene);
    toml::to_string(&scene).expect("a TOML table serialises")
}

/// The `[contact]` table of a scene table.
fn contact(scene: &mut toml::Table) -> &mut toml::Table {
    scene
        .get_mut("contact")
        .and_then(toml::Value::as_table_mut)
        .expect("the scene has [contact]")
}

/// Sets `[contact.wall] <name> = value` in a scene table.
fn set_contact_wall(scene: &mut toml::Table, name: &str, value: Real) {
    contact(scene)
        .entry("wall")
        .or_insert_with(|| toml::Value::Table(toml::Table::new()))
        .as_table_mut()
        .expect("[contact.wall] is a table")
        .insert(name.to_owned(), toml::Value::Float(value));
}

/// Adds the [`ceiling`] as a `[[walls]]` entry whose own `contact` table is `table`.
fn add_wall_with_table(scene: &mut toml::Table, table: toml::Table) {
    let wall = Wall {
        contact: table,
        ..ceiling()
    };
    let wall = toml::Value::try_from(&wall).expect("a wall serialises");
    scene.insert("walls".into(), toml::Value::Array(vec![wall]));
}

/// The config of a scene text; panics naming the law on an error.
fn config_of(case: &LawCase, text: &str) -> SceneConfig {
    SceneConfig::from_toml(text, &[])
        .unwrap_or_else(|e| panic!("{}: {e}\n{text}", case.name))
        .0
}

/// The plane y = 1 m facing down, far from the spheres of the checks, with no table of its own.
fn ceiling() -> Wall {
    Wall::fixed(
        "ceiling",
        WallShape::Plane {
            point: Vec3::Y,
            normal: -Vec3::Y,
        },
    )
}

/// A value of the wall key `k` inside its range: `factor` (near 1) times the example's value
/// `x` of the particle key, or times a value inside the bounds where the example has none.
fn inside(k: &LawKey, x: Option<Real>, factor: Real) -> Real {
    let base = match (x, k.lower, k.upper) {
        (Some(x), ..) if x != 0.0 => x,
        (_, Some((lo, _)), Some((hi, _))) => 0.5 * (lo + hi),
        (_, Some((lo, _)), None) => lo + 1.0,
        (_, None, Some((hi, _))) => hi - 1.0,
        (_, None, None) => 1.0,
    };
    factor * base
}

/// The example's numeric value of key `name`.
fn example_value(case: &LawCase, name: &str) -> Option<Real> {
    let example: toml::Table = toml::from_str(case.example).ok()?;
    let v = example.get(name)?;
    v.as_float().or_else(|| v.as_integer().map(|i| i as Real))
}

fn wall_keys_fall_back_to_the_particles_and_drive_validation(
    reg: &LawRegistration,
    case: &LawCase,
) {
    let name = reg.name;
    assert_eq!(
        registered_keys(name),
        reg.keys,
        "{name}: the registry holds another key table (is this registration submitted?)"
    );
    for key in ["sliding_friction", "rolling_friction"] {
        if reg.keys.iter().any(|k| k.key == key) {
            assert!(
                has_wall_key(reg, key),
                "{name}: has `{key}` but no `wall.{key}`: a wall must be able to have its own"
            );
        }
    }
    for (key, k) in wall_keys(reg) {
        assert!(
            reg.keys.iter().any(|p| p.key == key),
            "{name}: `wall.{key}` has no particle key `{key}` to fall back to"
        );
        let good = inside(k, example_value(case, key), 0.8);
        let outside = [
            k.lower.map(|(lo, _)| lo - 1.0 - lo.abs()),
            k.upper.map(|(hi, _)| hi + 1.0 + hi.abs()),
        ];
        let values = outside
            .into_iter()
            .flatten()
            .map(|v| (v, false))
            .chain([(good, true)]);
        for (value, valid) in values {
            let one = toml::Table::from_iter([(key.to_owned(), toml::Value::Float(value))]);
            for (path, text) in [
                (
                    format!("contact.wall.{key}"),
                    scene_text(case, |s| set_contact_wall(s, key, value)),
                ),
                (
                    format!("walls[0].contact.{key}"),
                    scene_text(case, |s| add_wall_with_table(s, one.clone())),
                ),
            ] {
                match (valid, SceneConfig::from_toml(&text, &[])) {
                    (true, Err(e)) => panic!("{name}: {path} = {value} refused: {e}"),
                    (false, Ok(_)) => panic!("{name}: {path} = {value} accepted"),
                    (false, Err(e)) => {
                        let e = e.to_string();
                        assert!(
                            e.contains(&format!("`{path}`")) && e.contains(k.unit),
                            "{name}: {path} = {value} refused with `{e}`"
                        );
                    }
                    (true, Ok(_)) => {}
                }
            }
        }
    }
    let unknown = toml::Table::from_iter([("no_such_key".to_owned(), toml::Value::Float(1.0))]);
    let text = scene_text(case, |s| add_wall_with_table(s, unknown));
    let e = SceneConfig::from_toml(&text, &[])
        .err()
        .unwrap_or_else(|| panic!("{name}: a wall's unknown key accepted"));
    assert!(
        matches!(e.inner(), ConfigError::Invalid { key, .. } if key == "walls[0].contact.no_such_key"),
        "{name}: unknown wall key refused with `{e}`"
    );
}

/// Steps two simulations of one sphere through its contact with the floor and asserts that
/// the sphere's loads are equal bit for bit at every step (`what` names the comparison).
fn same_loads_through_the_contact(what: &str, a: &mut Simulation, b: &mut Simulation) {
    let mut touching = 0;
    for _ in 0..200_000 {
        a.step();
        b.step();
        let (la, lb) = (loads_of(a, 0), loads_of(b, 0));
        assert!(la == lb, "{what}: loads {la:?} vs {lb:?}");
        if la.0 != Vec3::ZERO {
            touching += 1;
        } else if touching > 0 {
            break;
        }
    }
    assert!(touching > 100, "{what}: {touching} steps in contact");
    assert_eq!(by_id(a.particles()), by_id(b.particles()), "{what}: states");
}

fn a_wall_table_of_its_own_acts_as_contact_wall(reg: &LawRegistration, case: &LawCase) {
    let v = case.speed;
    // An oblique, spinning sphere about to touch the floor.
    let ball = || {
        sphere(
            Vec3::new(0.0, R * (1.0 + 1e-3), 0.0),
            Vec3::new(0.5 * v, -v, 0.2 * v),
            Vec3::new(1.0, -2.0, 3.0) * v / R,
            R,
        )
    };
    for (key, k) in wall_keys(reg) {
        let x = example_value(case, key);
        let (own, other) = (inside(k, x, 0.8), inside(k, x, 0.9));
        let table = toml::Table::from_iter([(key.to_owned(), toml::Value::Float(own))]);
        // The ceiling keeps the `[contact.wall]` material (index 0), the floor has its own (1).
        let mut a = Simulation::from_setup(
            &config_of(case, &scene_text(case, |s| set_contact_wall(s, key, other))),
            with_walls(ball(), vec![ceiling(), floor(WallMotion::default(), table)]),
        )
        .unwrap_or_else(|e| panic!("{}: {e}", case.name));
        let mut b = Simulation::from_setup(
            &config_of(case, &scene_text(case, |s| set_contact_wall(s, key, own))),
            with_walls(
                ball(),
                vec![ceiling(), floor(WallMotion::default(), toml::Table::new())],
            ),
        )
        .unwrap_or_else(|e| panic!("{}: {e}", case.name));
        same_loads_through_the_contact(
            &format!(
                "{}: floor's own {key} = {own} over [contact.wall] {key} = {other}, vs [contact.wall] {key} = {own}",
                case.name
            ),
            &mut a,
            &mut b,
        );
    }
}

/// What the kernels of a scene of the config `text` with the floor's own table `table`
/// produce, and whether its schedule carries a tangential history.
fn installed(case: &LawCase, text: &str, table: toml::Table) -> (KernelOutputs, bool) {
    let ball = sphere(Vec3::new(0.0, 2.0 * R, 0.0), Vec3::ZERO, Vec3::ZERO, R);
    let sim = Simulation::from_setup(
        &config_of(case, text),
        with_walls(ball, vec![ceiling(), floor(WallMotion::default(), table)]),
    )
    .unwrap_or_else(|e| panic!("{}: {e}", case.name));
    let history = sim
        .manifest()
        .systems
        .iter()
        .any(|(_, n)| n.contains("history"));
    (*sim.world.resource::<KernelOutputs>(), history)
}

fn what_is_installed_follows_the_pairs_and_every_wall(reg: &LawRegistration, case: &LawCase) {
    let name = reg.name;
    if !["sliding_friction", "rolling_friction"]
        .iter()
        .all(|k| reg.keys.iter().any(|d| d.key == *k) && has_wall_key(reg, k))
    {
        return;
    }
    let still = scene_text(case, |s| {
        for key in ["sliding_friction", "rolling_friction"] {
            contact(s).insert(key.into(), toml::Value::Float(0.0));
        }
    });
    let (none, history) = installed(case, &still, toml::Table::new());
    assert!(
        !none.torques && !none.spin_capped_rolling && !none.pair_rolling_torque && !history,
        "{name}: μ = μr = 0 for pairs and walls installs {none:?}, history {history}"
    );
    let (sliding, history) = installed(case, &still, own_table(reg, &[("sliding_friction", 0.4)]));
    assert!(
        sliding.torques && history,
        "{name}: one wall's own μ = 0.4 installs {sliding:?}, history {history}"
    );
    let (rolling, _) = installed(case, &still, own_table(reg, &[("rolling_friction", 0.01)]));
    assert!(
        rolling.spin_capped_rolling || rolling.pair_rolling_torque,
        "{name}: one wall's own μr = 0.01 installs {rolling:?}"
    );
}

fn gross_sliding_and_rebound_on_a_wall_of_its_own_friction_and_restitution(
    reg: &LawRegistration,
    case: &LawCase,
) {
    if !has_wall_key(reg, "sliding_friction") {
        return;
    }
    let (mu_w, e_w, angle) = (0.1, 0.7, 60.0 as Real);
    let table = own_table(
        reg,
        &[
            ("sliding_friction", mu_w),
            ("rolling_friction", 0.0),
            ("restitution", e_w),
        ],
    );
    let own_restitution = table.contains_key("restitution");
    let (vn, vt) = (
        case.speed * angle.to_radians().cos(),
        case.speed * angle.to_radians().sin(),
    );
    let ball = sphere(
        Vec3::new(0.0, R * (1.0 + 1e-3), 0.0),
        Vec3::new(vt, -vn, 0.0),
        Vec3::ZERO,
        R,
    );
    let config = case.config();
    let mut sim = Simulation::from_setup(
        &config,
        with_walls(ball, vec![floor(WallMotion::default(), table)]),
    )
    .unwrap_or_else(|e| panic!("{}: {e}", case.name));
    let what = format!("{} on a wall of μ_w = {mu_w}", case.name);
    // The wall's own μ_w bounds |F_t|, and its μr = 0 leaves no rolling torque.
    let a = audit(&what, &mut sim, mu_w, 0.0);
    let s = by_id(sim.particles())[0];
    let m = 1.0 / sim.particles().velocity[0].w;
    let e = s.velocity.y / vn;
    assert!(
        vt / vn > 1.5 * gross_sliding_threshold(mu_w, e),
        "{what}: {angle}° is not well in gross sliding"
    );
    let (dv, dv_theory) = (
        vt - s.velocity.x,
        sliding_tangential_velocity_change(mu_w, e, vn),
    );
    let (spin, spin_theory) = (-s.spin.z, sliding_rebound_spin(mu_w, e, vn, R));
    // Sliding throughout, the tangential impulse is μ_w times the normal one, m(1+e)v_n, less
    // what the tangential spring was short of the limit while it loaded at first touch (under
    // 1 % of it: the contact slides, as the rigid-body theory assumes), plus 2μ_w times the
    // impulse of an attractive normal force (a law without the clamp), which takes normal
    // momentum back but still bounds the friction by μ_w|F_n|.
    let short = a.sliding_deficit / (m * dv_theory);
    let excess = 2.0 * mu_w * a.attraction / (m * dv_theory);
    let dv_error = dv / dv_theory - 1.0;
    assert!(
        short < 0.01 && dv_error >= -short - 1e-12 && dv_error <= excess + 1e-12,
        "{what}: Δv_t = {dv} vs μ_w(1+e)v_n = {dv_theory} ({short:.2e} short of sliding, {excess:.2e} from attraction)"
    );
    // The lever R − δ/2 ≥ R − δmax/2 turns the tangential impulse into spin.
    let lever = a.max_overlap / (2.0 * R);
    let spin_error = spin / spin_theory - 1.0;
    assert!(
        spin_error >= -lever - short - 1e-12 && spin_error <= excess + 1e-12,
        "{what}: ω = {spin} vs (5/2)μ_w(1+e)v_n/R = {spin_theory} (lever δmax/2R = {lever:.2e})"
    );
    println!(
        "{what}, {angle}°: Δv_t {dv_error:+.3e} off μ_w(1+e)v_n, ω {spin_error:+.3e} off (5/2)μ_w(1+e)v_n/R \
         (short of sliding {short:.1e}, attraction {excess:.1e}, lever δmax/2R {lever:.2e}), e = {e:.6}"
    );
    if own_restitution {
        assert!(
            (e - e_w).abs() <= 0.01 * (1.0 - e_w),
            "{what}: e = {e} vs the wall's own restitution {e_w}"
        );
        println!(
            "{what}: e = {e:.6} vs the wall's own e_w = {e_w} ({:.2e} of 1 − e_w)",
            (e - e_w).abs() / (1.0 - e_w)
        );
    }
}

fn a_sphere_set_down_on_a_moving_wall_rolls_off_at_two_sevenths_of_its_speed(
    reg: &LawRegistration,
    case: &LawCase,
) {
    if !has_wall_key(reg, "sliding_friction") {
        return;
    }
    let (mu_w, speed) = (0.8, 0.05);
    let table = own_table(
        reg,
        &[("sliding_friction", mu_w), ("rolling_friction", 0.0)],
    );
    let what = format!(
        "{} on a wall of μ_w = {mu_w} moving at {speed} m/s",
        case.name
    );
    let config = case.config();
    let m = crate::mass(R);
    // Set down at rest at the overlap where the wall carries its weight.
    let materials = WallMaterials::collect(
        registered_keys(case.name),
        [("floor.contact".to_string(), &table)],
    )
    .unwrap_or_else(|e| panic!("{what}: {e}"));
    let mut probe = config
        .contact
        .build(&materials)
        .unwrap_or_else(|e| panic!("{what}: {e}"))
        .wall_probe(0)
        .expect("one wall");
    let mut force = |overlap: Real| {
        probe.reset();
        let c = scree_contact::ContactPoint {
            normal: Vec3::Y,
            overlap,
            velocity: Vec3::ZERO,
            effective_radius: R,
            effective_mass: m,
        };
        probe.force(&c, 1e-9).normal
    };
    let (mut lo, mut hi) = (0.0, 0.1 * R);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if force(mid) < m * G {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let overlap = 0.5 * (lo + hi);
    let motion = WallMotion {
        velocity: Vec3::new(speed, 0.0, 0.0),
        ..Default::default()
    };
    let ball = sphere(Vec3::new(0.0, R - overlap, 0.0), Vec3::ZERO, Vec3::ZERO, R);
    let mut setup = with_walls(ball, vec![floor(motion, table)]);
    setup.gravity = Vec3::new(0.0, -G, 0.0);
    let mut sim = Simulation::from_setup(&config, setup).unwrap_or_else(|e| panic!("{what}: {e}"));
    let dt = sim.clock().dt;
    // Rigid-body theory with the engine's lever a = R − δ/2 (the contact point in the middle of
    // the overlap): the friction impulse J gives v = J/m and a·ω = (m·a²/I)·v, and the slip
    // v + a·ω − V vanishes at v* = V/(1 + m·a²/I), t* = v*/(μ_w·g); with a = R, 2V/7 and
    // 2V/(7μ_w·g).
    let inertia = 1.0 / sim.particles().angular_velocity[0].w;
    let a = R - 0.5 * overlap;
    let k = m * a * a / inertia;
    let (v_star, t_star) = (speed / (1.0 + k), speed / ((1.0 + k) * mu_w * G));
    let (v_rigid, t_rigid) = (2.0 * speed / 7.0, 2.0 * speed / (7.0 * mu_w * G));
    // Slip of the contact point on the wall, m/s: v + a·ω − V (negative while the wall drags).
    let slip = |s: &crate::State| s.velocity.x + a * s.spin.z - speed;
    let (mut slide_from, mut stick) = (None, None);
    let (mut worst_ratio, mut worst_normal, mut deficit) = (0.0 as Real, 0.0 as Real, 0.0);
    let mut mid_speed = None;
    while sim.clock().time < 3.0 * t_rigid {
        let (t, before) = (sim.clock().time, by_id(sim.particles())[0]);
        if slip(&before) >= 0.0 {
            stick = Some((t, before));
            break;
        }
        sim.step();
        let (f, _, _) = loads_of(&sim, 0);
        let (normal, tangential) = (f.y, Vec3::new(f.x, 0.0, f.z).length());
        assert!(
            f.x >= 0.0 && f.z == 0.0,
            "{what}: F_t = {f} not along the wall's motion"
        );
        worst_normal = worst_normal.max((normal / (m * G) - 1.0).abs());
        deficit += (mu_w * normal.abs() - tangential) * dt;
        let ratio = tangential / (mu_w * normal.abs());
        if slide_from.is_none() && ratio >= 1.0 - 1e-9 {
            slide_from = Some(t + dt);
        }
        if slide_from.is_some() {
            worst_ratio = worst_ratio.max((ratio - 1.0).abs());
            if mid_speed.is_none() && t >= 0.5 * t_star {
                mid_speed = Some((t, before, deficit));
            }
        }
    }
    let slide_from = slide_from.unwrap_or_else(|| panic!("{what}: never slid at μ_w|F_n|"));
    let (t_stick, at_stick) = stick.unwrap_or_else(|| panic!("{what}: never stopped slipping"));
    let (t_mid, at_mid, deficit_mid) =
        mid_speed.unwrap_or_else(|| panic!("{what}: no sliding at t*/2"));
    // F_n = m·g throughout; once the tangential spring has loaded (after `slide_from`),
    // |F_t| = μ_w|F_n| until the slip stops.
    assert!(
        worst_ratio < 1e-9 && worst_normal < 1e-9,
        "{what}: |F_t|/(μ_w|F_n|) off 1 by {worst_ratio:.2e}, F_n/(m g) by {worst_normal:.2e}"
    );
    // v(t) = μ_w·g·t (the leap-frog velocity after the steps up to t) less the impulse D the
    // spring was short of μ_w|F_n| while it loaded, D/m; a·ω = (m·a²/I)·v: both are sums of the
    // same impulses (to the round-off of 10⁵ steps).
    let v_mid = mu_w * G * t_mid - deficit_mid / m;
    assert!(
        rel(at_mid.velocity.x, v_mid) < 1e-9,
        "{what}: v({t_mid}) = {} vs μ_w g t − D/m = {v_mid}",
        at_mid.velocity.x
    );
    assert!(
        rel(a * at_mid.spin.z, k * at_mid.velocity.x) < 1e-9,
        "{what}: ω({t_mid}) = {} vs (m a/I)·v = {}",
        at_mid.spin.z,
        k * at_mid.velocity.x / a
    );
    // The slip stops when v + a·ω = V, whatever the history of F_t: at v*, to the change of v
    // over one step (μ_w·g·Δt), at t* + D/(μ_w·m·g); the first state past it is within a step
    // after it (give or take 1 % of a step for F_n = m·g to 1e-9).
    let t_late = t_star + deficit / (mu_w * m * G);
    assert!(
        (at_stick.velocity.x - v_star).abs() <= mu_w * G * dt,
        "{what}: centre at {} when the slip stops vs V/(1 + m a²/I) = {v_star} (2V/7 = {v_rigid})",
        at_stick.velocity.x
    );
    assert!(
        (-0.01 * dt..=1.01 * dt).contains(&(t_stick - t_late)),
        "{what}: slip stops at {t_stick} s vs t* + D/(μ_w m g) = {t_late} s (t* = {t_star} s, 2V/(7μ_w g) = {t_rigid} s)"
    );
    // It then rolls at v*, the tangential spring oscillating about the rolling state: over whole
    // periods of the oscillation (from one upward zero crossing of the slip to another) the slip
    // adds up to the change of the spring's stretch, at most its amplitude, so the centre's mean
    // speed is v* to the swing of its speed over the number of periods (and a step).
    let (mut sum, mut samples, mut low, mut high) = (0.0, 0, Real::MAX, Real::MIN);
    let (mut last, mut periods, mut mean) = (slip(&at_stick), 0, Real::NAN);
    while sim.clock().time < t_stick + 4.0 * t_star {
        sim.step();
        let s = by_id(sim.particles())[0];
        let u = slip(&s);
        if last < 0.0 && u >= 0.0 {
            periods += 1;
            mean = sum / samples as Real;
        }
        last = u;
        (sum, samples) = (sum + s.velocity.x, samples + 1);
        (low, high) = (low.min(s.velocity.x), high.max(s.velocity.x));
    }
    let swing = 0.5 * (high - low);
    assert!(
        periods >= 3 && (mean - v_star).abs() <= swing / periods as Real + mu_w * G * dt,
        "{what}: rolls on at {mean} m/s over {periods} periods (swinging ±{swing}) vs v* = {v_star}"
    );
    println!(
        "{what}: |F_t|/(μ_w|F_n|) = 1 ± {worst_ratio:.1e} while sliding (spring loaded in {:.0} steps of {dt:.2e} s); \
         slip stops at {t_stick:.6e} s vs 2V/(7μ_w g) = {t_rigid:.6e} s ({:.2e} off; lever-corrected t* {t_star:.6e} s, \
         plus the loading delay D/(μ_w m g) = {:.2e} s: {:.2} steps after it); \
         centre at {:.6e} m/s vs 2V/7 = {v_rigid:.6e} m/s ({:.2e} off; lever-corrected v* {v_star:.6e}, {:.2e} off); \
         then rolls on at {mean:.6e} m/s over {periods} periods of the spring (swinging ±{swing:.1e}), {:.2e} off v*",
        slide_from / dt,
        rel(t_stick, t_rigid),
        t_late - t_star,
        (t_stick - t_late) / dt,
        at_stick.velocity.x,
        rel(at_stick.velocity.x, v_rigid),
        rel(at_stick.velocity.x, v_star),
        rel(mean, v_star)
    );
}
