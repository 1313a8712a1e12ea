//! Config errors tell the user what to change (scree_config's contract): an unknown contact model
//! lists the registered ones and suggests the closest; an out-of-range value names the key, the
//! value, the allowed range and the unit; an unknown key is rejected by name, in every table;
//! `--set` overrides are checked exactly like the file; a periodic axis shorter than twice the
//! pair cut-off names the key of its length and the shortest length allowed; and the keys of
//! `[contact.wall]` and of a wall's own `contact` table are checked by their full path
//! (`walls[0].contact.sliding_friction`), where they are written.

use scree_config::SceneConfig;
use scree_core::{ConfigError, Location, Real, format_number};
use scree_tests::config_file;

/// The error of loading `text` with `overrides`.
fn error(text: &str, overrides: &[&str]) -> ConfigError {
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    match SceneConfig::from_toml(text, &overrides) {
        Ok(_) => panic!("accepted: {overrides:?}\n{text}"),
        Err(e) => e,
    }
}

fn base() -> String {
    config_file("impact/base_wall.toml")
}

fn linear() -> String {
    config_file("impact/linear_wall.toml")
}

#[test]
fn unknown_model_lists_the_registered_laws_and_suggests_the_closest() {
    let typo = base().replace("\"zhou_hertz_mindlin\"", "\"zhou_hertz_mindln\"");
    for e in [
        error(&typo, &[]),
        error(&base(), &["contact.model=zhou_hertz_mindln"]),
    ] {
        let text = e.to_string();
        assert!(
            matches!(&e, ConfigError::UnknownName { name, .. } if name == "zhou_hertz_mindln"),
            "{e:?}"
        );
        assert!(
            text.contains("did you mean `zhou_hertz_mindlin`?"),
            "{text}"
        );
        for law in scree_contact::registered_laws() {
            assert!(text.contains(law.name), "{text} lacks {}", law.name);
        }
        assert!(text.contains("contact model"), "{text}");
    }
    // A name far from every law gets the list but no guess.
    let e = error(&base(), &["contact.model=dem"]).to_string();
    assert!(
        e.contains("registered:") && !e.contains("did you mean"),
        "{e}"
    );
    // The same for scene types.
    let e = error(&base(), &["scene.type=impakt"]).to_string();
    assert!(
        e.contains("did you mean `impact`?") && e.contains("box"),
        "{e}"
    );
}

/// Checks an out-of-range error: key, value, allowed range and unit, in the message too.
fn assert_out_of_range(e: &ConfigError, key: &str, value: Real, allowed: &str, unit: &str) {
    let ConfigError::OutOfRange {
        key: k,
        value: v,
        allowed: a,
        unit: u,
    } = e.inner()
    else {
        panic!("not a range error: {e:?}");
    };
    assert_eq!(k, key, "{e}");
    assert_eq!(*v, value, "{e}");
    assert!(a.starts_with(allowed), "{e}: allowed `{a}`");
    assert_eq!(u, unit, "{e}");
    let text = e.to_string();
    for part in [key, &format_number(value), allowed, &format!("({unit})")] {
        assert!(text.contains(part), "`{text}` lacks `{part}`");
    }
}

#[test]
fn out_of_range_values_name_key_value_range_and_unit() {
    let cases: [(String, &str, &str, Real, &str, &str); 7] = [
        (
            base(),
            "contact.poisson_ratio=1.2",
            "contact.poisson_ratio",
            1.2,
            "-1 < value < 1",
            "dimensionless",
        ),
        (
            base(),
            "contact.young_modulus=-1.0e7",
            "contact.young_modulus",
            -1.0e7,
            "value > 0",
            "Pa",
        ),
        (
            linear(),
            "contact.restitution=0.0",
            "contact.restitution",
            0.0,
            "0 < value ≤ 1",
            "dimensionless",
        ),
        (
            base(),
            "particles.diameter=-0.003",
            "particles.diameter",
            -0.003,
            "value > 0",
            "m",
        ),
        (base(), "time.dt=0.0", "time.dt", 0.0, "value > 0", "s"),
        (
            base(),
            "contact.normal_damping=-1e-6",
            "contact.normal_damping",
            -1e-6,
            "value ≥ 0",
            "s",
        ),
        (
            linear(),
            "contact.normal_stiffness=0.0",
            "contact.normal_stiffness",
            0.0,
            "value > 0",
            "N/m",
        ),
    ];
    for (text, set, key, value, allowed, unit) in &cases {
        let by_override = error(text, &[set]);
        assert_out_of_range(&by_override, key, *value, allowed, unit);
        // The same value written in the file gives the same error.
        let (path, raw) = set.split_once('=').unwrap();
        let (table, field) = path.split_once('.').unwrap();
        let edited = edit(text, table, field, raw);
        let by_file = error(&edited, &[]);
        assert_eq!(by_file.inner(), by_override.inner(), "{set}: file vs --set");
        // Each says where the value came from: the override, or its line and column.
        assert!(
            by_override
                .to_string()
                .ends_with(&format!("(from --set {set})")),
            "{by_override}"
        );
        let line = edited
            .lines()
            .position(|l| l.trim_start().starts_with(&format!("{field} =")))
            .unwrap()
            + 1;
        assert!(
            matches!(&by_file, ConfigError::Located { at: Location::File { line: l, .. }, .. } if *l == line),
            "{by_file} (want line {line})"
        );
    }
}

/// `text` with `field` of `[table]` set to `raw` (the key must be present).
fn edit(text: &str, table: &str, field: &str, raw: &str) -> String {
    let mut in_table = false;
    let mut done = false;
    let lines: Vec<String> = text
        .lines()
        .map(|l| {
            let t = l.trim();
            if t.starts_with('[') {
                in_table = t == format!("[{table}]");
            }
            if in_table && !done && t.split('=').next().map(str::trim) == Some(field) {
                done = true;
                format!("{field} = {raw}")
            } else {
                l.to_string()
            }
        })
        .collect();
    assert!(done, "{table}.{field} not in the file");
    lines.join("\n") + "\n"
}

/// The refusal of `time_step` for `text` with `overrides` (loading must succeed).
fn guard_error(text: &str, overrides: &[&str]) -> ConfigError {
    let config = scree_tests::scene(text, overrides);
    match scree_engine::time_step(&config) {
        Ok(t) => panic!("dt = {} s accepted: {overrides:?}", t.dt_s),
        Err(e) => e,
    }
}

/// Rayleigh time of the base material's 3 mm spheres, s (independent formula).
fn base_rayleigh_time() -> Real {
    scree_testkit::timestep::rayleigh_time(1.5e-3, 2500.0, 1e7, 0.5)
}

#[test]
fn a_time_step_beyond_the_stability_bound_is_refused_with_the_recommended_one() {
    // The pair collision at 1 m/s lasts 283.11 us (the header of impact/base_pair.toml): the
    // bound is a tenth of it. The impact scene asks for 1/2000 of its own (wall) collision,
    // finer than the engine's automatic step, so that is the recommendation.
    let e = guard_error(&base(), &["time.dt=1e-4"]);
    assert_out_of_range(&e, "time.dt", 1e-4, "0 < value ≤ 2.83e-5", "s");
    let text = e.to_string();
    for part in [
        "steps per particle-particle collision at 1 m/s",
        "the recommended time step is 1.63e-7 s",
        "of the Rayleigh time",
        "`time.dt = \"auto\"`",
        "`--force`",
    ] {
        assert!(text.contains(part), "`{text}` lacks `{part}`");
    }
    // The same through Simulation::new, which every command builds.
    let config = scree_tests::scene(&base(), &["time.dt=1e-4"]);
    let built = scree_engine::Simulation::new(&config)
        .err()
        .expect("refused");
    assert_eq!(built.inner(), e.inner());

    // Given as a fraction of the Rayleigh time, the refusal names that key, the fraction and
    // the bound as a fraction, in its unit.
    let t_r = base_rayleigh_time();
    let e = guard_error(&base(), &["time={dt_over_rayleigh=0.5}"]);
    let ConfigError::OutOfRange {
        key,
        value,
        allowed,
        unit,
    } = e.inner()
    else {
        panic!("{e:?}");
    };
    assert_eq!(key, "time.dt_over_rayleigh");
    assert!((value - 0.5).abs() < 1e-12, "{value}");
    let bound = 283.11e-6 / 10.0 / t_r;
    assert!(
        allowed.starts_with(&format!("0 < value ≤ {}", format_number(bound))),
        "{allowed} (bound {bound})"
    );
    assert!(
        unit.starts_with("dimensionless, a fraction of the Rayleigh time 1.35e-4 s"),
        "{unit}"
    );
    assert!(
        e.to_string().contains("the recommended time step is"),
        "{e}"
    );
}

#[test]
fn force_runs_above_the_bound_with_a_warning() {
    let mut config = scree_tests::scene(&base(), &["time.dt=1e-4"]);
    config.flags.force = true;
    let step = scree_engine::time_step(&config).expect("forced");
    assert_eq!(step.dt_s, 1e-4);
    let warning = step.warning.expect("a warning");
    for part in ["1e-4 s", "above the stability bound 2.83e-5 s", "forced"] {
        assert!(warning.contains(part), "`{warning}` lacks `{part}`");
    }
    assert!(scree_engine::Simulation::new(&config).is_ok());
    // Below the bound, force changes nothing and warns of nothing.
    let mut config = scree_tests::scene(&base(), &[]);
    config.flags.force = true;
    assert_eq!(scree_engine::time_step(&config).unwrap().warning, None);
}

#[test]
fn dt_over_rayleigh_is_a_fraction_of_the_rayleigh_time_of_the_smallest_sphere() {
    let t_r = base_rayleigh_time();
    let step = scree_engine::time_step(&scree_tests::scene(
        &base(),
        &["time={dt_over_rayleigh=0.01}"],
    ))
    .unwrap();
    assert_eq!(step.dt_source, scree_engine::DtSource::DtOverRayleigh);
    assert!(
        scree_tests::rel(step.dt_s, 0.01 * t_r) < 1e-12,
        "{}",
        step.dt_s
    );
    assert!(scree_tests::rel(step.rayleigh_time_s.unwrap(), t_r) < 1e-12);
    // A size distribution (in the small drum: impacts are between equal spheres): the Rayleigh
    // time of its smallest allowed sphere, 2 mm here.
    let drum = config_file("drum/small.toml");
    let sized = drum.replace(
        "diameter = 0.004\ndensity = 2500.0\n",
        "density = 2500.0\n[particles.size]\nkind = \"uniform\"\nmin = 0.002\nmax = 0.006\n",
    );
    assert_ne!(sized, drum);
    let step = scree_engine::time_step(&scree_tests::scene(
        &sized,
        &["time={dt_over_rayleigh=0.01}"],
    ))
    .unwrap();
    let t_small = scree_testkit::timestep::rayleigh_time(1e-3, 2500.0, 1e7, 0.5);
    assert!(scree_tests::rel(step.dt_s, 0.01 * t_small) < 1e-12);

    // Both keys, a bad fraction, or a law without a Rayleigh time: refused, naming the keys.
    let e = error(&base(), &["time.dt_over_rayleigh=0.01"]).to_string();
    assert!(
        e.contains("time.dt, time.dt_over_rayleigh")
            && e.contains("not both")
            && e.contains("--set 'time={dt_over_rayleigh=0.01}'"),
        "{e}"
    );
    let e = error(&base(), &["time={dt = \"auto\", dt_over_rayleigh = 0.01}"]).to_string();
    assert!(e.contains("time.dt, time.dt_over_rayleigh"), "{e}");
    for bad in [0.0, -0.1] {
        let e = error(&base(), &[&format!("time={{dt_over_rayleigh={bad}}}")]);
        assert_out_of_range(
            &e,
            "time.dt_over_rayleigh",
            bad,
            "value > 0",
            "dimensionless, a fraction of the Rayleigh time",
        );
    }
    let e = guard_error(&linear(), &["time={dt_over_rayleigh=0.01}"]).to_string();
    assert!(
        e.contains("time.dt_over_rayleigh")
            && e.contains("`linear_spring_dashpot` has no elastic constants")
            && e.contains("give `time.dt`"),
        "{e}"
    );
}

#[test]
fn auto_and_a_missing_dt_pick_half_the_smaller_stability_bound() {
    // The small drum: 4 mm spheres of the base material meeting at √(2 g · 0.05 D) = 0.280 m/s
    // (faster than its wall speed ωR = 0.187 m/s).
    let drum = config_file("drum/small.toml");
    let hertz = scree_testkit::hertz::HertzImpact::particle_particle(1e7, 0.5, 2e-3, 2500.0)
        .contact_time((2.0 * 9.81 * 0.05 * 0.08_f64).sqrt());
    let t_r = scree_testkit::timestep::rayleigh_time(2e-3, 2500.0, 1e7, 0.5);
    let expected = (t_r / 2.0).min(hertz / 20.0);
    let missing = drum.replace("[time]\ndt = 1.5e-5\n", "");
    assert_ne!(missing, drum);
    for (text, set) in [(&missing, &[][..]), (&drum, &["time.dt=auto"][..])] {
        let step = scree_engine::time_step(&scree_tests::scene(text, set)).unwrap();
        assert_eq!(step.dt_source, scree_engine::DtSource::Auto);
        assert!(
            scree_tests::rel(step.dt_s, expected) < 1e-6,
            "{} vs {expected}",
            step.dt_s
        );
        assert_eq!(step.dt_s, step.auto_dt_s);
        assert_eq!(step.auto_dt_safety, scree_engine::AUTO_DT_SAFETY);
        assert!(step.dt_s <= step.dt_limit_s / 2.0 * (1.0 + 1e-12));
    }
    // Stiffer spheres meeting slower (weak gravity) make the Rayleigh time the smaller bound.
    let stiff = scree_engine::time_step(&scree_tests::scene(
        &missing,
        &["contact.young_modulus=1e10", "scene.gravity=1e-3"],
    ))
    .unwrap();
    let t_r = stiff.rayleigh_time_s.unwrap();
    assert!(t_r < stiff.dt_limit_s, "{t_r} vs {}", stiff.dt_limit_s);
    assert_eq!(stiff.dt_s, 0.5 * t_r);
    // A value that is neither a number nor "auto" names the key and what it takes.
    let e = error(&drum, &["time.dt=fast"]).to_string();
    assert!(
        e.contains("time.dt")
            && e.contains("\"fast\"")
            && e.contains("expected a time step in s or \"auto\""),
        "{e}"
    );
}

#[test]
fn unknown_keys_are_rejected_by_name_in_every_table() {
    let pair = config_file("impact/base_pair.toml");
    let wall = |extra: &str| {
        format!(
            "{pair}\n[[walls]]\nname = \"plate\"\nshape = \"plane\"\npoint = [0.0, -0.01, 0.0]\n\
             normal = [0.0, 1.0, 0.0]\n{extra}"
        )
    };
    // The wall table itself is accepted.
    SceneConfig::from_toml(&wall(""), &[]).unwrap_or_else(|e| panic!("{e}"));
    let cases = [
        (
            base().replace("young_modulus", "youngs_modulus"),
            "youngs_modulus",
        ),
        (base().replace("seed = 1", "sed = 1"), "sed"),
        (base().replace("speed = 1.0", "spead = 1.0"), "spead"),
        (
            base().replace("density = 2500.0", "density = 2500.0\ncolour = 1"),
            "colour",
        ),
        (base().replace("dt = 1.0e-8", "step = 1.0e-8"), "step"),
        (linear().replace("restitution", "restitutio"), "restitutio"),
        (base() + "\n[broadphase]\nskins = 1e-4\n", "skins"),
        (wall("colour = \"red\"\n"), "colour"),
        (wall("motion = { speed = 1.0 }\n"), "speed"),
    ];
    for (text, key) in &cases {
        let e = error(text, &[]).to_string();
        assert!(e.contains(&format!("`{key}`")), "{key}: {e}");
        assert!(e.contains("unknown field"), "{key}: {e}");
    }
    // Overrides are checked like the file: an unknown key set from the command line fails too.
    let e = error(&base(), &["contact.youngs_modulus=1e7"]).to_string();
    assert!(
        e.contains("`youngs_modulus`") && e.contains("unknown field"),
        "{e}"
    );
    let e = error(&base(), &["scene.spead=2.0"]).to_string();
    assert!(e.contains("`spead`"), "{e}");
}

#[test]
fn overrides_are_checked_like_the_file() {
    // contact.poisson_ratio = 2: the same range error from --set as from the file.
    let e = error(&base(), &["contact.poisson_ratio=2"]);
    assert_out_of_range(
        &e,
        "contact.poisson_ratio",
        2.0,
        "-1 < value < 1",
        "dimensionless",
    );
    assert_eq!(
        error(&edit(&base(), "contact", "poisson_ratio", "2.0"), &[]).inner(),
        e.inner()
    );
    // A value of the wrong type is refused, naming the key.
    let e = error(&base(), &["contact.poisson_ratio=\"half\""]).to_string();
    assert!(e.contains("poisson_ratio"), "{e}");
    // A malformed override names itself.
    let e = error(&base(), &["contact.poisson_ratio"]).to_string();
    assert!(
        e.contains("contact.poisson_ratio") && e.contains("key.path=value"),
        "{e}"
    );
    // A valid override is applied (and then checked): poisson 0.3 passes and is used.
    let overrides = vec!["contact.poisson_ratio=0.3".to_string()];
    let (config, _) = SceneConfig::from_toml(&base(), &overrides).unwrap();
    assert!(
        config.to_toml().contains("poisson_ratio = 0.3"),
        "{}",
        config.to_toml()
    );
}

#[test]
fn a_periodic_box_axis_shorter_than_twice_the_cutoff_names_its_size_key() {
    // 3 mm spheres, default skin 0.6 mm: cut-off 3.6 mm, shortest period 7.2 mm.
    let build = |x: &str| {
        let config = scree_tests::scene(
            &config_file("box/settling_10k.toml"),
            &[
                &format!("scene.size=[{x}, 0.12, 0.066]"),
                "scene.periodic=[\"x\"]",
                "scene.particles=100",
            ],
        );
        scree_engine::Simulation::new(&config).map(|_| ())
    };
    assert!(build("0.0072").is_ok(), "the shortest period is accepted");
    let e = build("0.007").expect_err("below twice the cut-off");
    assert_out_of_range(
        &e,
        "scene.size[0]",
        0.007,
        "value ≥ 7.2e-3 on periodic axis x",
        "m",
    );
}

/// `(line, column)` (from 1) where `needle` starts in `text`.
fn position(text: &str, needle: &str) -> (usize, usize) {
    let start = text
        .find(needle)
        .unwrap_or_else(|| panic!("`{needle}` not in the file"));
    let before = &text[..start];
    (
        before.matches('\n').count() + 1,
        before.rsplit('\n').next().unwrap_or("").chars().count() + 1,
    )
}

#[test]
fn wrong_types_name_the_full_key_and_where_the_value_is() {
    let drum = config_file("drum/small.toml");
    let pair = config_file("impact/base_pair.toml");
    let walls = format!(
        "{pair}\n[[walls]]\nname = \"plate\"\nshape = \"plane\"\npoint = [0.0, -0.01, 0.0]\n\
         normal = [0.0, 1.0, 0.0]\n\n[[walls]]\nname = \"shell\"\nshape = \"cylinder\"\n\
         point = [0.0, 0.0, 0.0]\naxis = [0.0, 0.0, 1.0]\nradius = \"wide\"\n"
    );
    let sized = drum.replace(
        "diameter = 0.004\n",
        "size = { kind = \"uniform\", min = 0.003, max = \"big\" }\n",
    );
    let cases = [
        // (file, text of the refused value, key, start of the message)
        (
            drum.replace("diameter = 0.080", "diameter = \"wide\""),
            "\"wide\"",
            "scene.diameter",
            "invalid type: string \"wide\", expected f64",
        ),
        (
            drum.replace("young_modulus = 1.0e7", "young_modulus = [1.0e7]"),
            "[1.0e7]",
            "contact.young_modulus",
            "invalid type: sequence, expected f64",
        ),
        (
            drum.replace("density = 2500.0", "density = true"),
            "true",
            "particles.density",
            "invalid type: boolean `true`, expected f64",
        ),
        (
            sized.clone(),
            "\"big\"",
            "particles.size.max",
            "invalid type: string \"big\", expected f64",
        ),
        (
            drum.replace("dt = 1.5e-5", "dt = { value = 1.5e-5 }"),
            "{ value",
            "time.dt",
            "invalid type: map, expected a time step in s or \"auto\"",
        ),
        (
            walls.clone(),
            "\"wide\"",
            "walls[1].radius",
            "invalid type: string \"wide\", expected f64",
        ),
    ];
    for (text, value, key, message) in &cases {
        let e = error(text, &[]);
        let (line, column) = position(text, value);
        let shown = e.to_string();
        assert!(
            matches!(&e, ConfigError::Schema { key: k, message: m, at: Location::File { line: l, column: c } }
                if k == key && m.starts_with(message) && (*l, *c) == (line, column)),
            "{key}: {shown} (want line {line}, column {column})"
        );
        assert!(
            shown.starts_with(&format!("{key}: {message}"))
                && shown.ends_with(&format!("(line {line}, column {column})")),
            "{shown}"
        );
    }
    // A value from --set names the override instead of a line.
    let e = error(&drum, &["scene.diameter=wide"]).to_string();
    assert_eq!(
        e,
        "scene.diameter: invalid type: string \"wide\", expected f64 (from --set scene.diameter=wide)"
    );
}

#[test]
fn a_scene_beyond_the_memory_is_refused_before_anything_is_allocated() {
    if scree_config::available_memory().is_none() {
        return; // no memory figure on this system: no guard (see available_memory)
    }
    let paper = config_file("paper/base.toml");
    // Refused when the file is checked, so before Simulation::new allocates anything.
    let text = error(&paper, &["scene.particles=1e10"]).to_string();
    assert!(
        text.starts_with("scene.particles: 1e10 particles need about 7e4 GB (7 kB each)")
            && text.contains("GB of memory available"),
        "{text}"
    );
    let settling = config_file("box/settling_10k.toml");
    let text = error(
        &settling,
        &["scene.particles=1e9", "scene.size=[1000.0, 1000.0, 1000.0]"],
    )
    .to_string();
    assert!(
        text.starts_with("scene.particles: 1e9 particles need about 7000 GB"),
        "{text}"
    );
}

#[test]
fn wall_contact_keys_are_checked_by_their_full_path_where_they_are_written() {
    let plate = |contact: &str| {
        format!(
            "{}\n[[walls]]\nname = \"plate\"\nshape = \"plane\"\npoint = [0.0, -0.01, 0.0]\n\
             normal = [0.0, 1.0, 0.0]\ncontact = {{ {contact} }}\n",
            base()
        )
    };
    let located = |e: &ConfigError, text: &str, value: &str| {
        let (line, column) = position(text, value);
        assert!(
            matches!(e, ConfigError::Located { at: Location::File { line: l, column: c }, .. }
                if (*l, *c) == (line, column)),
            "{e} (want line {line}, column {column})"
        );
    };
    // Out of range in a wall's own table, in [contact.wall], and from --set.
    let text = plate("sliding_friction = -0.5");
    let e = error(&text, &[]);
    assert_out_of_range(
        &e,
        "walls[0].contact.sliding_friction",
        -0.5,
        "value ≥ 0",
        "dimensionless",
    );
    located(&e, &text, "-0.5");
    let text = base() + "\n[contact.wall]\nnormal_damping = -1e-6\n";
    let e = error(&text, &[]);
    assert_out_of_range(&e, "contact.wall.normal_damping", -1e-6, "value ≥ 0", "s");
    located(&e, &text, "-1e-6");
    // zhou_hertz_mindlin has no restitution key, at the walls either.
    let e = error(&base(), &["contact.wall.restitution=0.5"]);
    assert!(
        matches!(e.inner(), ConfigError::Invalid { key, message }
            if key == "contact.wall.restitution" && message.starts_with("unknown wall key")),
        "{e}"
    );
    let e = error(&linear(), &["contact.wall.restitution=1.5"]);
    assert_out_of_range(
        &e,
        "contact.wall.restitution",
        1.5,
        "0 < value ≤ 1",
        "dimensionless",
    );
    assert!(
        e.to_string()
            .contains("from --set contact.wall.restitution=1.5"),
        "{e}"
    );
    // An unknown key, with the closest wall key; a value that is not a number.
    let text = plate("sliding_frction = 0.55");
    let e = error(&text, &[]);
    assert!(
        matches!(e.inner(), ConfigError::Invalid { key, message }
            if key == "walls[0].contact.sliding_frction"
                && message.contains("did you mean `sliding_friction`?")),
        "{e}"
    );
    located(&e, &text, "0.55");
    let e = error(&plate("sliding_friction = \"high\""), &[]);
    assert!(
        matches!(e.inner(), ConfigError::Invalid { key, message }
            if key == "walls[0].contact.sliding_friction" && message.starts_with("must be a number")),
        "{e}"
    );
}
