//! How similar each case's flow is to the reference's, per axis: the sensitivity ranking of
//! the axes and the figures of `report.md` (`profiles_<axis>.png`, `fields_<axis>.png`,
//! `sensitivity.png`).
//!
//! An axis's cases are the reference and the cases off the reference on that axis alone (in a
//! grid, those with every other axis at its reference value). An axis's sensitivity is the
//! largest field difference over its values ([`Differences::field_l2_pct`]), set against the
//! noise floor, the reference's seed-to-seed spread: the rankings use the seed spread, not the
//! runs' block errors, which leave out the correlation between the blocks of one run.

use std::path::Path;

use plotters::prelude::*;
use scree_analysis::{FONT, PlotResult, speed_colour};
use scree_core::{Real, format_number};

use crate::table::{CaseRow, Differences};
use crate::{Study, SweepError};

/// What one axis changes in the flow over its values.
#[derive(Debug, Clone, PartialEq)]
pub struct AxisSensitivity {
    /// The axis's name.
    pub axis: String,
    /// The value with the largest field difference, and that difference, percent.
    pub largest_field_l2: Option<(String, Real)>,
    /// The largest |Δ angle of repose| over the values, degrees.
    pub largest_angle_deg: Option<Real>,
    /// The largest centre-line profile RMS difference over the values, ωR.
    pub largest_profile_rms_wr: Option<Real>,
    /// The smallest field correlation with the reference over the values.
    pub lowest_correlation: Option<Real>,
}

/// The rows of axis `k`: the reference's first, then the axis's other values in study order.
pub fn axis_rows(rows: &[CaseRow], k: usize) -> Vec<&CaseRow> {
    let Some(reference) = rows.iter().find(|r| r.case.reference) else {
        return Vec::new();
    };
    let mut out = vec![reference];
    out.extend(rows.iter().filter(|r| {
        !r.case.reference
            && r.case.values[k] != reference.case.values[k]
            && r.case
                .values
                .iter()
                .zip(&reference.case.values)
                .enumerate()
                .all(|(j, (a, b))| j == k || a == b)
    }));
    out
}

fn largest(rows: &[&CaseRow], pick: fn(&Differences) -> Option<Real>) -> Option<Real> {
    rows.iter()
        .filter_map(|r| pick(&r.diff))
        .filter(|x| x.is_finite())
        .reduce(Real::max)
}

/// Every axis's sensitivity, the most sensitive (largest field difference) first; axes whose
/// cases have no field difference (another grid) come last.
pub fn sensitivity(study: &Study, rows: &[CaseRow]) -> Vec<AxisSensitivity> {
    let mut out: Vec<AxisSensitivity> = study
        .axes
        .iter()
        .enumerate()
        .map(|(k, axis)| {
            let cases = axis_rows(rows, k);
            let others = &cases[1.min(cases.len())..];
            AxisSensitivity {
                axis: axis.name.clone(),
                largest_field_l2: others
                    .iter()
                    .filter_map(|r| r.diff.field_l2_pct.map(|d| (r.case.values[k].clone(), d)))
                    .max_by(|a, b| a.1.total_cmp(&b.1)),
                largest_angle_deg: largest(others, |d| d.angle_deg.map(Real::abs)),
                largest_profile_rms_wr: largest(others, |d| d.profile_rms_wr),
                lowest_correlation: others
                    .iter()
                    .filter_map(|r| r.diff.field_correlation)
                    .reduce(Real::min),
            }
        })
        .collect();
    out.sort_by(|a, b| {
        let key = |s: &AxisSensitivity| {
            s.largest_field_l2
                .as_ref()
                .map_or(Real::NEG_INFINITY, |x| x.1)
        };
        key(b).total_cmp(&key(a))
    });
    out
}

/// File name of an axis's centre-line profiles plot.
pub fn profiles_file(axis: &str) -> String {
    format!("profiles_{axis}.png")
}

/// File name of an axis's side-by-side velocity fields.
pub fn fields_file(axis: &str) -> String {
    format!("fields_{axis}.png")
}

/// File name of the sensitivity chart.
pub const SENSITIVITY_FILE: &str = "sensitivity.png";

/// Writes the figures of every axis and the sensitivity chart to `dir`, atomically.
pub fn write_figures(dir: &Path, study: &Study, rows: &[CaseRow]) -> Result<(), SweepError> {
    let failed = |path: &Path| {
        let path = path.to_path_buf();
        move |e: std::io::Error| SweepError::Output(format!("cannot write {}: {e}", path.display()))
    };
    for (k, axis) in study.axes.iter().enumerate() {
        let cases = axis_rows(rows, k);
        let labels: Vec<String> = cases.iter().map(|r| label(&axis.name, r, k)).collect();
        let path = dir.join(profiles_file(&axis.name));
        scree_analysis::render_atomic(&path, |p| draw_profiles(p, &axis.name, &cases, &labels))
            .map_err(failed(&path))?;
        let path = dir.join(fields_file(&axis.name));
        scree_analysis::render_atomic(&path, |p| draw_fields(p, &axis.name, &cases, &labels))
            .map_err(failed(&path))?;
    }
    let path = dir.join(SENSITIVITY_FILE);
    let ranking = sensitivity(study, rows);
    let noise = rows
        .iter()
        .find(|r| r.case.reference)
        .and_then(|r| r.diff.noise_field_l2_pct);
    scree_analysis::render_atomic(&path, |p| draw_sensitivity(p, &ranking, noise))
        .map_err(failed(&path))
}

/// `axis = value`, with `(reference)` for the reference.
fn label(axis: &str, row: &CaseRow, k: usize) -> String {
    let value = &row.case.values[k];
    if row.case.reference {
        format!("{axis} = {value} (reference)")
    } else {
        format!("{axis} = {value}")
    }
}

/// A colour per case, the reference black.
fn case_colour(i: usize) -> RGBColor {
    const PALETTE: [RGBColor; 8] = [
        RGBColor(0, 0, 0),
        RGBColor(31, 119, 180),
        RGBColor(214, 39, 40),
        RGBColor(44, 160, 44),
        RGBColor(255, 127, 14),
        RGBColor(148, 103, 189),
        RGBColor(140, 86, 75),
        RGBColor(23, 190, 207),
    ];
    PALETTE[i % PALETTE.len()]
}

/// Size of the profiles plot, pixels.
const PROFILES_SIZE: (u32, u32) = (800, 650);

fn draw_profiles(path: &Path, axis: &str, cases: &[&CaseRow], labels: &[String]) -> PlotResult {
    let root = BitMapBackend::new(path, PROFILES_SIZE).into_drawing_area();
    root.fill(&WHITE)?;
    let profiles: Vec<_> = cases.iter().map(|r| r.profile.as_ref()).collect();
    let points = || profiles.iter().flatten().flat_map(|p| p.points().iter());
    let (umin, umax) = points().fold((0.0, 0.0), |(a, b): (Real, Real), p| {
        (a.min(p.1), b.max(p.1))
    });
    let zmax = points().fold(0.0, |a: Real, p| a.max(p.0));
    let zmin = points().fold(0.0, |a: Real, p| a.min(p.0));
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!("centre-line velocity profiles, axis `{axis}`"),
            (FONT, 20),
        )
        .margin(20)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(
            (umin - 0.1)..(umax + 0.1),
            (zmax.max(0.1) + 0.02)..(zmin - 0.02),
        )?;
    chart
        .configure_mesh()
        .x_desc("streamwise velocity u_s / (ωR)")
        .y_desc("depth below the free surface / R")
        .x_label_formatter(&|v| format!("{v:.1}"))
        .y_label_formatter(&|v| format!("{v:.2}"))
        .label_style((FONT, 14))
        .draw()?;
    for (i, (profile, name)) in profiles.iter().zip(labels).enumerate() {
        let Some(profile) = profile else { continue };
        let colour = case_colour(i);
        let width = if i == 0 { 3 } else { 2 };
        chart
            .draw_series(LineSeries::new(
                profile.points().iter().map(|p| (p.1, p.0)),
                colour.stroke_width(width),
            ))?
            .label(name.clone())
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], colour.stroke_width(3)));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font((FONT, 14))
        .position(SeriesLabelPosition::LowerRight)
        .draw()?;
    root.present()?;
    Ok(())
}

/// Side of one field panel, pixels.
const FIELD_PANEL: u32 = 340;

fn draw_fields(path: &Path, axis: &str, cases: &[&CaseRow], labels: &[String]) -> PlotResult {
    let n = cases.len().max(1) as u32;
    // Title 40 px, each panel's caption 22 px: the plotting areas stay square.
    let size = (FIELD_PANEL * n, FIELD_PANEL + 62);
    let root = BitMapBackend::new(path, size).into_drawing_area();
    root.fill(&WHITE)?;
    let root = root.titled(
        &format!("velocity fields, axis `{axis}`: speed / (ωR), 0 (pale) to the largest (red), cells of φ ≥ 0.1"),
        (FONT, 16),
    )?;
    let vmax = cases
        .iter()
        .filter_map(|r| r.field.as_ref())
        .flat_map(|f| f.cells().map(|c| c.1[0].hypot(c.1[1])))
        .fold(0.0, Real::max)
        .max(1e-9);
    let panels = root.split_evenly((1, n as usize));
    for ((panel, row), name) in panels.iter().zip(cases).zip(labels) {
        let mut chart = ChartBuilder::on(panel)
            .caption(name, (FONT, 14))
            .margin(8)
            .build_cartesian_2d(-1.05..1.05, -1.05..1.05)?;
        if let Some(field) = &row.field {
            let h = 0.5 * field.spacing();
            chart.draw_series(field.cells().filter(|c| c.2 >= 0.1).map(|(x, u, _)| {
                let speed = u[0].hypot(u[1]) / vmax;
                Rectangle::new(
                    [(x[0] - h, x[1] - h), (x[0] + h, x[1] + h)],
                    speed_colour(speed).filled(),
                )
            }))?;
        }
        // The shell, r = R, over the cells.
        chart.draw_series(LineSeries::new(
            (0..=180).map(|i| {
                let a = i as Real * std::f64::consts::PI / 90.0;
                (a.cos(), a.sin())
            }),
            BLACK.stroke_width(1),
        ))?;
    }
    root.present()?;
    Ok(())
}

/// Size of the sensitivity chart, pixels.
const SENSITIVITY_SIZE: (u32, u32) = (800, 420);

fn draw_sensitivity(path: &Path, ranking: &[AxisSensitivity], noise: Option<Real>) -> PlotResult {
    let root = BitMapBackend::new(path, SENSITIVITY_SIZE).into_drawing_area();
    root.fill(&WHITE)?;
    let bars: Vec<(String, Real)> = ranking
        .iter()
        .filter_map(|s| {
            s.largest_field_l2
                .as_ref()
                .map(|(v, d)| (format!("{} ({v})", s.axis), *d))
        })
        .collect();
    let top = bars.iter().map(|b| b.1).chain(noise).fold(1.0, Real::max) * 1.15;
    let n = bars.len().max(1);
    // Room right of the longest bar for its label.
    let right = top * 1.6;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "largest velocity-field difference over each axis (grey: the noise floor)",
            (FONT, 18),
        )
        .margin(20)
        .x_label_area_size(45)
        .y_label_area_size(10)
        .build_cartesian_2d(0.0..right, 0.0..n as Real)?;
    chart
        .configure_mesh()
        .disable_y_mesh()
        .y_labels(0)
        .x_desc("field relative L2 difference from the reference (%)")
        .x_label_formatter(&|v| format_number(*v))
        .label_style((FONT, 14))
        .draw()?;
    // Bar i from the top: the most sensitive axis first.
    let row = |i: usize| (n - 1 - i) as Real;
    chart.draw_series(bars.iter().enumerate().map(|(i, (_, d))| {
        Rectangle::new(
            [(0.0, row(i) + 0.2), (*d, row(i) + 0.8)],
            case_colour(1).filled(),
        )
    }))?;
    chart.draw_series(bars.iter().enumerate().map(|(i, (name, d))| {
        Text::new(
            format!("{name}: {}", format_number(*d)),
            (d + 0.02 * right, row(i) + 0.6),
            (FONT, 14),
        )
    }))?;
    if let Some(noise) = noise {
        chart.draw_series(LineSeries::new(
            [(noise, 0.0), (noise, n as Real)],
            RGBColor(150, 150, 150).stroke_width(2),
        ))?;
    }
    root.present()?;
    Ok(())
}

/// The similarity section of `report.md`: the sensitivity ranking and every axis's figures.
pub fn report_section(study: &Study, rows: &[CaseRow]) -> String {
    use std::fmt::Write as _;
    let n = |v: Option<Real>| v.map_or("-".into(), format_number);
    let reference = rows.iter().find(|r| r.case.reference);
    let noise = reference.map(|r| r.diff).unwrap_or_default();
    let mut s = String::from(
        "## Similarity to the reference\n\n\
         Dimensionless: lengths in the drum radius R, velocities in the wall speed ωR. The field \
         L2 difference and correlation are over the cells both mean fields occupy; the profile \
         RMS difference is over the depths both centre lines cover. Error bars: `±` beside a \
         metric is the seed-to-seed standard deviation (cases with several seeds), `[se]` the \
         standard error of the mean from each run's block averaging over its sampling window; \
         blocks of one run are correlated, so the seed spread is the honest error, and the \
         rankings use it.\n\n",
    );
    let _ = writeln!(
        s,
        "| case | field L2 (%) | field correlation | profile RMS (ωR) | angle (°) | δ/R | δ/d | u_s/(ωR) | steady |\n|---|---|---|---|---|---|---|---|---|"
    );
    for r in rows {
        let d = &r.diff;
        let with_se = |stat: Option<crate::table::Stat>, se: Option<Real>| {
            let mut t = crate::report::stat(stat);
            if let Some(se) = se {
                let _ = write!(t, " [{}]", format_number(se));
            }
            t
        };
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            r.case.name,
            n(d.field_l2_pct),
            n(d.field_correlation),
            n(d.profile_rms_wr),
            with_se(r.angle_deg, r.block_se.angle_deg),
            with_se(r.thickness_r, None),
            with_se(r.thickness_d, r.block_se.thickness_d),
            with_se(r.surface_velocity_wr, r.block_se.surface_velocity_wr),
            if r.steady { "yes" } else { "**no**" },
        );
    }
    let _ = writeln!(
        s,
        "\nNoise floors (the reference's seed spread): field {} %, profile {} ωR, angle {}°, \
         thickness {} d ({} R).\n\n## Sensitivity\n\n\
         | rank | axis | largest field L2 (%) (at value) | largest \\|Δ angle\\| (°) | largest profile RMS (ωR) | lowest correlation |\n|---|---|---|---|---|---|",
        n(noise.noise_field_l2_pct),
        n(noise.noise_profile_rms_wr),
        n(noise.noise_angle_deg),
        n(noise.noise_thickness_d),
        n(noise.noise_thickness_r),
    );
    for (i, a) in sensitivity(study, rows).iter().enumerate() {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} |",
            i + 1,
            a.axis,
            a.largest_field_l2
                .as_ref()
                .map_or("-".into(), |(v, d)| format!("{} ({v})", format_number(*d))),
            n(a.largest_angle_deg),
            n(a.largest_profile_rms_wr),
            n(a.lowest_correlation),
        );
    }
    let _ = writeln!(s, "\n![sensitivity]({SENSITIVITY_FILE})\n");
    for axis in &study.axes {
        let _ = writeln!(
            s,
            "### Axis `{0}`\n\n![profiles, {0}]({1})\n\n![fields, {0}]({2})\n",
            axis.name,
            profiles_file(&axis.name),
            fields_file(&axis.name)
        );
    }
    s
}
