//! `report.md` and `error_vs_cost.png`: the sweep's table for a person, and each case's error
//! against its cost, with the noise floor drawn in.

use std::fmt::Write as _;
use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;
use scree_analysis::{FONT, PlotResult, render_atomic};
use scree_core::{Real, format_number};

use crate::table::{CSV_FILE, CaseRow, Stat};
use crate::{Mode, RunRecord, RunStatus, Study, SweepError};

/// File name of the report in the sweep's folder.
pub const REPORT_FILE: &str = "report.md";
/// File name of the plot of error against cost.
pub const PLOT_FILE: &str = "error_vs_cost.png";
/// Size of the plot, pixels.
pub const PLOT_SIZE: (u32, u32) = (1300, 560);

/// A number to 3 significant figures, or `-`.
fn n3(v: Option<Real>) -> String {
    v.map_or("-".into(), format_number)
}

/// A mean with its spread: `33.1 ± 0.4`.
pub(crate) fn stat(s: Option<Stat>) -> String {
    match s {
        None => "-".into(),
        Some(Stat { mean, sd: None }) => format_number(mean),
        Some(Stat { mean, sd: Some(sd) }) => {
            format!("{} ± {}", format_number(mean), format_number(sd))
        }
    }
}

/// A difference with the noise floor beside it: `0.52 (noise 0.31)`.
fn diff(d: Option<Real>, noise: Option<Real>) -> String {
    match (d, noise) {
        (None, _) => "-".into(),
        (Some(d), None) => format_number(d),
        (Some(d), Some(n)) => format!("{} ({})", format_number(d), format_number(n)),
    }
}

/// The text of `report.md`.
pub fn report_text(
    study: &Study,
    rows: &[CaseRow],
    runs: &[RunRecord],
    wall_time_s: Real,
) -> String {
    let mut s = format!("# Study `{}`\n\n", study.name);
    if let Some(d) = &study.description {
        let _ = writeln!(s, "{}\n", d.trim());
    }
    let skipped = runs.iter().filter(|r| r.skipped).count();
    let reference = rows.iter().find(|r| r.case.reference);
    let _ = writeln!(
        s,
        "- study file `{}`, base scene `{}`",
        study.path.display(),
        study.scene.display()
    );
    let _ = writeln!(
        s,
        "- {} cases ({}), {} runs, {} of them finished before this session and skipped",
        rows.len(),
        match study.mode {
            Mode::OneAtATime => "one axis at a time",
            Mode::Grid => "every combination of the axes",
        },
        runs.len(),
        skipped
    );
    if !study.set.is_empty() {
        let _ = writeln!(
            s,
            "- every case: `{}`",
            study.set.join("`, `").replace('|', "\\|")
        );
    }
    if let Some(r) = rows.first() {
        let _ = writeln!(
            s,
            "- each run on {} thread(s), {} at a time; this session took {} s of wall time",
            r.threads,
            r.jobs,
            format_number(wall_time_s)
        );
    }
    if let Some(r) = reference {
        let _ = writeln!(
            s,
            "- the reference ran with seeds {}",
            r.case
                .seeds
                .iter()
                .map(u64::to_string)
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    let _ = writeln!(
        s,
        "\nThe full table, in full precision, is [{CSV_FILE}]({CSV_FILE}).\n\n## Cases\n\n\
         | case | overrides | status | wall s / sim. s | speed-up | angle (°) | Δ angle (°) | Δ thickness (d) | Δ surface velocity (%) | field L2 (%) |\n\
         |---|---|---|---|---|---|---|---|---|---|"
    );
    for r in rows {
        let d = &r.diff;
        let overrides = if r.case.overrides.is_empty() {
            "-".to_string()
        } else {
            format!("`{}`", r.case.overrides.join("`, `"))
        };
        let mut status = format!(
            "{} ({} of {} seeds)",
            r.status,
            r.finished,
            r.case.seeds.len()
        );
        if r.case.flags.force {
            status.push_str(", forced");
        }
        if r.bed_slips {
            status.push_str(", bed slips");
        } else if r.finished > 0 && !r.steady {
            status.push_str(", not steady");
        }
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            r.case.name,
            overrides.replace('|', "\\|"),
            status,
            n3(r.cost.map(|c| c.wall_s_per_simulated_s)),
            n3(r.cost.and_then(|c| c.speedup)),
            stat(r.angle_deg),
            diff(d.angle_deg, d.noise_angle_deg),
            diff(d.thickness_d, d.noise_thickness_d),
            diff(d.surface_velocity_pct, d.noise_surface_velocity_pct),
            diff(d.field_l2_pct, d.noise_field_l2_pct),
        );
    }
    let seeds = reference.map_or(0, |r| r.finished);
    let _ = writeln!(
        s,
        "\nEach difference is the case's mean over its seeds less the reference's; in brackets \
         beside it, the noise floor: the reference's sample standard deviation over its {seeds} \
         seeds (surface velocity: over its mean, in %; field: the relative L2 norm of the \
         cell-wise sample standard deviation). A difference within the noise floor is no \
         measured error. The field's relative L2 difference is taken over the cells both fields \
         occupy on their common x/R, y/R grid, weighted by the cells' mean solid fraction, \
         with the velocity in units of ωR.\n\n![error against cost]({PLOT_FILE})\n"
    );
    s.push_str(&crate::similarity::report_section(study, rows));
    let failed: Vec<&RunRecord> = runs
        .iter()
        .filter(|r| matches!(r.status, RunStatus::Failed(_)))
        .collect();
    if !failed.is_empty() {
        let _ = writeln!(
            s,
            "## Runs that failed\n\nA failed run is skipped when the sweep is run again; delete its folder to run it anew.\n"
        );
        for r in failed {
            if let RunStatus::Failed(e) = &r.status {
                let name = rows.get(r.case).map_or("?", |row| row.case.name.as_str());
                let _ = writeln!(s, "- `{name}` seed {}: {e}", r.seed);
            }
        }
    }
    s
}

/// Writes `report.md` and `error_vs_cost.png` to `dir`, atomically.
pub fn write(
    dir: &Path,
    study: &Study,
    rows: &[CaseRow],
    runs: &[RunRecord],
    wall_time_s: Real,
) -> Result<(), SweepError> {
    let failed = |path: &Path| {
        let path = path.to_path_buf();
        move |e: std::io::Error| SweepError::Output(format!("cannot write {}: {e}", path.display()))
    };
    let report = dir.join(REPORT_FILE);
    scree_core::write_atomic(
        &report,
        report_text(study, rows, runs, wall_time_s).as_bytes(),
    )
    .map_err(failed(&report))?;
    let plot = dir.join(PLOT_FILE);
    render_atomic(&plot, |p| draw(p, rows)).map_err(failed(&plot))?;
    crate::similarity::write_figures(dir, study, rows)
}

/// One point of a panel: cost (wall s per simulated s), error, case name.
type Point = (Real, Real, String);

fn draw(path: &Path, rows: &[CaseRow]) -> PlotResult {
    let root = BitMapBackend::new(path, PLOT_SIZE).into_drawing_area();
    root.fill(&WHITE)?;
    let root = root.titled(
        "error against cost (grey: the noise floor, the reference's seed-to-seed spread)",
        (FONT, 20),
    )?;
    let (left, right) = root.split_horizontally(PLOT_SIZE.0 / 2);
    let points = |error: fn(&CaseRow) -> Option<Real>| -> Vec<Point> {
        rows.iter()
            .filter_map(|r| {
                let cost = r.cost?.wall_s_per_simulated_s;
                let e = error(r)?;
                (cost > 0.0 && e.is_finite()).then(|| (cost, e, r.case.name.clone()))
            })
            .collect()
    };
    let noise = rows.first().map(|r| r.diff);
    panel(
        &left,
        "velocity field: relative L2 difference (%)",
        &points(|r| r.diff.field_l2_pct),
        noise.and_then(|d| d.noise_field_l2_pct),
    )?;
    panel(
        &right,
        "|difference in the angle of repose| (°)",
        &points(|r| r.diff.angle_deg.map(Real::abs)),
        noise.and_then(|d| d.noise_angle_deg),
    )?;
    root.present()?;
    Ok(())
}

/// One panel: `points` against a logarithmic cost axis, with the `noise` level as a grey line;
/// the error axis is logarithmic too, so that an outlier leaves the others readable, and an
/// error of 0 (the reference) sits on its bottom edge.
fn panel(
    area: &DrawingArea<BitMapBackend<'_>, Shift>,
    y_desc: &str,
    points: &[Point],
    noise: Option<Real>,
) -> PlotResult {
    let (lo, hi) = points
        .iter()
        .fold((Real::INFINITY, 0.0), |(lo, hi): (Real, Real), p| {
            (lo.min(p.0), hi.max(p.0))
        });
    // Whole decades, so that the logarithmic axis has labelled ticks however close the costs.
    let (xlo, xhi) = if lo.is_finite() && hi > 0.0 {
        (
            (10.0 as Real).powf((lo / 1.2).log10().floor()),
            (10.0 as Real).powf((hi * 1.2).log10().ceil()),
        )
    } else {
        (1.0, 10.0)
    };
    let errors = || points.iter().map(|p| p.1).chain(noise).filter(|&e| e > 0.0);
    let top = errors().fold(0.0, Real::max);
    let bottom = errors().fold(Real::INFINITY, Real::min);
    let (ylo, ytop) = if top > 0.0 {
        (
            (10.0 as Real).powf((bottom / 2.0).log10().floor()),
            (10.0 as Real).powf((top * 1.5).log10().ceil()),
        )
    } else {
        (0.1, 1.0)
    };
    let mut chart = ChartBuilder::on(area)
        .margin(20)
        .x_label_area_size(45)
        .y_label_area_size(65)
        .build_cartesian_2d((xlo..xhi).log_scale(), (ylo..ytop).log_scale())?;
    chart
        .configure_mesh()
        .x_desc("cost: wall-clock seconds per simulated second")
        .y_desc(y_desc)
        .x_label_formatter(&|v| format_number(*v))
        .y_label_formatter(&|v| format_number(*v))
        .label_style((FONT, 14))
        .draw()?;
    if let Some(n) = noise {
        chart.draw_series(LineSeries::new(
            [(xlo, n), (xhi, n)],
            RGBColor(150, 150, 150).stroke_width(2),
        ))?;
    }
    chart.draw_series(points.iter().map(|(x, y, name)| {
        EmptyElement::at((*x, y.max(ylo)))
            + Circle::new((0, 0), 5, BLUE.filled())
            + Text::new(name.clone(), (7, -14), (FONT, 13))
    }))?;
    Ok(())
}
