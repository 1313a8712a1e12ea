//! The shipped study files (`configs/studies/`, told from scene files by their `[study]` table)
//! load, and every run they plan is a valid scene whose time step passes the guard, forced
//! exactly where a value is above it. The speed-accuracy study varies what it says it varies.

use std::path::Path;

use scree_core::Real;
use scree_engine::{DtSource, time_step};
use scree_sweep::{Study, plan};
use scree_tests::{configs_dir, rel, study_files};

#[test]
fn every_study_plans_valid_runs_forced_exactly_above_the_guard() {
    let files = study_files();
    let names: Vec<String> = files
        .iter()
        .map(|f| f.strip_prefix(configs_dir()).unwrap().display().to_string())
        .collect();
    for expected in ["studies/smoke.toml", "studies/speed-accuracy.toml"] {
        assert!(
            names.iter().any(|n| n == expected),
            "{expected} in {names:?}"
        );
    }
    for file in &files {
        let study = Study::load(file).unwrap_or_else(|e| panic!("{e}"));
        let cases = study.cases();
        let runs = plan(&study, &cases, Path::new("unused"))
            .unwrap_or_else(|e| panic!("{}: {e}", file.display()));
        assert_eq!(
            runs.len(),
            cases.iter().map(|c| c.seeds.len()).sum::<usize>()
        );
        assert!(cases[0].reference && cases[0].seeds.len() >= 3);
        for run in &runs {
            let case = &cases[run.case];
            // The same scene without the case's run flags.
            let overrides: Vec<&str> = study
                .set
                .iter()
                .chain(&case.overrides)
                .map(String::as_str)
                .collect();
            let unforced = scree_tests::scene(&study.scene_text, &overrides);
            let above = time_step(&unforced).is_err();
            assert_eq!(
                above,
                case.flags.force,
                "{}: case {} is {}forced",
                file.display(),
                case.name,
                if case.flags.force { "" } else { "not " }
            );
            assert_eq!(run.config.seed, run.seed);
        }
    }
}

#[test]
fn the_speed_accuracy_study_varies_one_knob_at_a_time_from_the_paper() {
    let study = Study::load(&configs_dir().join("studies/speed-accuracy.toml")).unwrap();
    assert!(study.scene.ends_with("paper/base.toml"));
    let cases = study.cases();
    let runs = plan(&study, &cases, Path::new("unused")).unwrap();
    let step = |name: &str| {
        let run = runs
            .iter()
            .find(|r| cases[r.case].name == name)
            .unwrap_or_else(|| panic!("no case {name}"));
        time_step(&run.config).unwrap()
    };
    // The reference keeps the paper's 4e-7 s, 0.297 % of the Rayleigh time.
    let reference = step("reference");
    assert_eq!(reference.dt_s, 4e-7);
    assert!((reference.dt_over_rayleigh.unwrap() - 0.00297).abs() < 5e-6);
    for (name, fraction) in [
        ("dt-1pct", 0.01),
        ("dt-3pct", 0.03),
        ("dt-7pct", 0.07),
        ("dt-10pct", 0.1),
        ("dt-20pct", 0.2),
        ("dt-30pct", 0.3),
    ] {
        let s = step(name);
        assert_eq!(s.dt_source, DtSource::DtOverRayleigh);
        assert!(rel(s.dt_over_rayleigh.unwrap(), fraction) < 1e-12, "{name}");
    }
    // A softer material keeps the reference's fraction of its own, longer, Rayleigh time.
    for (name, factor) in [("young-x0.1", 0.1_f64), ("young-x0.01", 0.01)] {
        let s = step(name);
        assert!(rel(s.dt_over_rayleigh.unwrap(), 0.00297) < 1e-12, "{name}");
        let longer = s.rayleigh_time_s.unwrap() / reference.rayleigh_time_s.unwrap();
        assert!(rel(longer, factor.powf(-0.5)) < 1e-9, "{name}: {longer}");
    }
    let names: Vec<&str> = cases.iter().map(|c| c.name.as_str()).collect();
    for expected in [
        "law-linear",
        "law-hertz_mindlin",
        "rolling-off",
        "ends-periodic",
        "skin-0.1d",
        "skin-0.5d",
        "sort-never",
        "sort-every100",
    ] {
        assert!(names.contains(&expected), "{expected} in {names:?}");
    }
    let model = |name: &str| {
        let run = runs.iter().find(|r| cases[r.case].name == name).unwrap();
        run.config.contact_model()
    };
    assert_eq!(model("law-linear"), "linear_spring_dashpot");
    assert_eq!(model("law-hertz_mindlin"), "hertz_mindlin");
    assert_eq!(model("reference"), "zhou_hertz_mindlin");
}

/// The similarity study's size axis holds the Froude number and the fill: every case's ω and
/// particle count follow from its drum and spheres as the paper's Table 1 has them (6832, 543
/// and 184,608 spheres; 27.6 to 40 rpm), and every drum's field grid is the same in x/R. The
/// reduced size and material studies share their reference, run for run.
#[test]
fn the_similarity_size_study_derives_speed_and_count_per_case() {
    use scree_scene_drum::DrumScene;
    for file in [
        "paper/similarity-size.toml",
        "paper/similarity-size-reduced.toml",
    ] {
        let study = Study::load(&configs_dir().join(file)).unwrap();
        let cases = study.cases();
        let runs = plan(&study, &cases, Path::new("unused")).unwrap();
        for run in &runs {
            let name = &cases[run.case].name;
            let config = &run.config;
            let drum: DrumScene = config.scene_as("drum").unwrap();
            assert!(rel(drum.froude_number(), 0.0894) < 1e-12, "{file} {name}");
            let n = drum.particle_count(config) as Real;
            // Fill 35 % at packing 0.65: the paper's counts to the rounding of its fill level.
            let paper = match name.as_str() {
                "d-1mm" => Some(184_608.0),
                "d-7mm" => Some(543.0),
                "reference" => Some(6832.0),
                _ => None,
            };
            if let Some(p) = paper {
                assert!(
                    rel(n, p) < 0.012,
                    "{file} {name}: {n} spheres, the paper {p}"
                );
            }
            let rpm = drum.omega() * 60.0 / (2.0 * std::f64::consts::PI);
            let paper_rpm = match name.as_str() {
                "D-100mm" => 40.0,
                "D-210mm" => 27.6,
                _ => 32.66,
            };
            assert!(rel(rpm, paper_rpm) < 0.002, "{file} {name}: {rpm} rpm");
            // Cells of D/50 and a kernel of D/100 in every drum (the defaults, d and d/2, in the
            // reference).
            let d = config.particles.mean_diameter();
            let cell = config.sampling.cell_size.unwrap_or(d);
            assert!(rel(cell, drum.diameter / 50.0) < 1e-12, "{file} {name}");
            let width = config.sampling.kernel_width.unwrap_or(0.5 * d);
            assert!(rel(width, drum.diameter / 100.0) < 1e-12, "{file} {name}");
        }
    }
    let reference_runs = |file: &str| {
        let study = Study::load(&configs_dir().join(file)).unwrap();
        let cases = study.cases();
        let runs = plan(&study, &cases, Path::new("unused")).unwrap();
        runs.into_iter()
            .filter(|r| cases[r.case].reference)
            .map(|r| (r.seed, serde_json::to_value(&r.config).unwrap()))
            .collect::<Vec<_>>()
    };
    assert_eq!(
        reference_runs("paper/similarity-size-reduced.toml"),
        reference_runs("paper/similarity-material-reduced.toml")
    );
}
