//! `sweep.csv`: one row per case, its cost, its metrics and its differences from the reference,
//! each difference next to the reference's seed-to-seed spread.
//!
//! A case's metric is the mean over its finished seeds; its spread is their sample standard
//! deviation (n − 1 in the denominator; empty for one seed). Differences are the case's mean
//! less the reference's: the angle of repose in degrees, the flowing-layer thickness in mean
//! particle diameters d, the surface velocity in percent of the reference's, and the velocity
//! field's relative L2 difference in percent ([`Field::relative_l2`]). The noise floor next to
//! each is the reference's own spread over its seeds, in the same unit (the surface velocity's
//! in percent of its mean, the field's by [`Field::seed_spread`]). The similarity measures add
//! the thickness in drum radii (δ/R), the field's correlation with the reference's
//! ([`Field::correlation`]) and the centre-line profile's RMS difference in ωR
//! ([`Profile::rms_difference`], noise [`Profile::seed_spread`]); each run's block-averaged
//! standard errors (from its `summary.json`) are reported beside the seed spread, as the
//! standard error of the case's mean, √(Σ se²)/n over its n seeds. Costs are means over the
//! case's seeds.

use std::fmt::Write as _;
use std::path::Path;

pub use scree_analysis::Stat;
use scree_core::Real;
use scree_scene_drum::run::DrumSummary;

use crate::execute::read_summary;
use crate::{Case, Field, Profile, RunRecord, RunStatus, Study, SweepError};

/// File name of the table in the sweep's folder.
pub const CSV_FILE: &str = "sweep.csv";

/// What a case cost, as means over its finished seeds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cost {
    /// Steps of a run.
    pub steps: u64,
    /// Simulated time of a run, s.
    pub simulated_time_s: Real,
    /// Wall-clock time of a run, s.
    pub wall_time_s: Real,
    /// Wall-clock seconds per simulated second, dimensionless.
    pub wall_s_per_simulated_s: Real,
    /// Particle-steps per wall-clock second, 1/s.
    pub particle_steps_per_s: Real,
    /// The reference's wall seconds per simulated second over this case's, dimensionless.
    pub speedup: Option<Real>,
}

/// A case's differences from the reference, each with the reference's seed-to-seed spread.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Differences {
    /// Angle of repose, case − reference, degrees.
    pub angle_deg: Option<Real>,
    /// The reference's sample standard deviation of the angle, degrees.
    pub noise_angle_deg: Option<Real>,
    /// Flowing-layer thickness, case − reference, mean diameters.
    pub thickness_d: Option<Real>,
    /// The reference's sample standard deviation of the thickness, mean diameters.
    pub noise_thickness_d: Option<Real>,
    /// Surface velocity, (case − reference) / reference, percent.
    pub surface_velocity_pct: Option<Real>,
    /// The reference's sample standard deviation of the surface velocity over its mean, percent.
    pub noise_surface_velocity_pct: Option<Real>,
    /// Relative L2 difference of the velocity field, percent.
    pub field_l2_pct: Option<Real>,
    /// The reference's field spread over its seeds, percent.
    pub noise_field_l2_pct: Option<Real>,
    /// Flowing-layer thickness, case − reference, drum radii.
    pub thickness_r: Option<Real>,
    /// The reference's sample standard deviation of the thickness, drum radii.
    pub noise_thickness_r: Option<Real>,
    /// Correlation of the velocity field with the reference's, dimensionless.
    pub field_correlation: Option<Real>,
    /// RMS difference of the centre-line profile from the reference's, in ωR.
    pub profile_rms_wr: Option<Real>,
    /// The reference's profile spread over its seeds, in ωR.
    pub noise_profile_rms_wr: Option<Real>,
}

/// The standard errors of a case's mean metrics from its runs' block averaging.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BlockSe {
    /// Angle of repose, degrees.
    pub angle_deg: Option<Real>,
    /// Flowing-layer thickness, mean diameters.
    pub thickness_d: Option<Real>,
    /// Surface velocity, in ωR.
    pub surface_velocity_wr: Option<Real>,
}

/// One row of `sweep.csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct CaseRow {
    /// The case.
    pub case: Case,
    /// `ok` (every seed finished), `partial` (some failed) or `failed` (none finished).
    pub status: &'static str,
    /// Seeds that finished.
    pub finished: usize,
    /// The failed seeds' errors.
    pub errors: Vec<(u64, String)>,
    /// Threads of each run.
    pub threads: usize,
    /// Runs at a time in this sweep.
    pub jobs: usize,
    /// What it cost (`None` when no seed finished).
    pub cost: Option<Cost>,
    /// Dynamic angle of repose, degrees.
    pub angle_deg: Option<Stat>,
    /// Flowing-layer thickness, mean diameters.
    pub thickness_d: Option<Stat>,
    /// Largest surface velocity over the wall speed ωR, dimensionless.
    pub surface_velocity_wr: Option<Stat>,
    /// Flowing-layer thickness over the drum radius, dimensionless.
    pub thickness_r: Option<Stat>,
    /// Standard errors of the means from the runs' block averaging.
    pub block_se: BlockSe,
    /// The case's own field spread over its seeds, percent (`None` for one seed).
    pub field_spread_pct: Option<Real>,
    /// True when every finished seed passed the stationarity check.
    pub steady: bool,
    /// True when a finished seed's bed slipped along the shell.
    pub bed_slips: bool,
    /// Differences from the reference.
    pub diff: Differences,
    /// The case's mean velocity field over its seeds (`None` when none finished or the seeds'
    /// grids differ).
    pub field: Option<Field>,
    /// The case's mean centre-line profile over its seeds.
    pub profile: Option<Profile>,
}

/// The finished runs of one case: summaries, fields and centre-line profiles.
struct Finished {
    summaries: Vec<DrumSummary>,
    fields: Vec<Field>,
    profiles: Vec<Profile>,
}

/// The drum radius R (m) and wall speed ωR (m/s) of a run, from its summary.
fn scales(s: &DrumSummary) -> (Real, Real) {
    let f = &s.flow;
    let wall_speed = f.max_surface_velocity_m_s / f.surface_velocity_over_wall_speed;
    (wall_speed / f.rotation_rad_s, wall_speed)
}

fn finished(runs: &[&RunRecord]) -> Result<Finished, SweepError> {
    let mut out = Finished {
        summaries: Vec::new(),
        fields: Vec::new(),
        profiles: Vec::new(),
    };
    for r in runs.iter().filter(|r| r.status == RunStatus::Finished) {
        let summary = read_summary(&r.dir).ok_or_else(|| {
            SweepError::Output(format!("{}: the summary cannot be read", r.dir.display()))
        })?;
        let path = r.dir.join("field.csv");
        let field = Field::read(&path)
            .map_err(|e| SweepError::Output(format!("{}: {e}", path.display())))?;
        let (radius, wall_speed) = scales(&summary);
        let path = r.dir.join("profile.csv");
        let profile = Profile::read(&path, radius, wall_speed)
            .map_err(|e| SweepError::Output(format!("{}: {e}", path.display())))?;
        out.summaries.push(summary);
        out.fields.push(field);
        out.profiles.push(profile);
    }
    Ok(out)
}

/// The rows of `sweep.csv` for a study's `cases` (the reference first) from their `runs`, each
/// run on `threads` threads, `jobs` at a time.
pub fn case_rows(
    cases: &[Case],
    runs: &[RunRecord],
    threads: usize,
    jobs: usize,
) -> Result<Vec<CaseRow>, SweepError> {
    let per_case: Vec<Finished> = (0..cases.len())
        .map(|k| finished(&runs.iter().filter(|r| r.case == k).collect::<Vec<_>>()))
        .collect::<Result<_, _>>()?;
    let reference = cases.iter().position(|c| c.reference).map(|k| {
        (
            &per_case[k],
            Field::mean(&per_case[k].fields),
            Profile::mean(&per_case[k].profiles),
        )
    });
    let metric = |f: &Finished, g: fn(&DrumSummary) -> Real| Stat::of(f.summaries.iter().map(g));
    let angle = |s: &DrumSummary| s.flow.dynamic_angle_of_repose_deg;
    let thickness = |s: &DrumSummary| s.flow.flowing_layer_thickness_over_d;
    let velocity = |s: &DrumSummary| s.flow.surface_velocity_over_wall_speed;
    let thickness_r = |s: &DrumSummary| s.flow.flowing_layer_thickness_m / scales(s).0;
    let cost = |f: &Finished| {
        let mean =
            |g: fn(&DrumSummary) -> Real| Stat::of(f.summaries.iter().map(g)).map(|s| s.mean);
        Some(Cost {
            steps: f.summaries.first()?.steps,
            simulated_time_s: mean(|s| s.simulated_time_s)?,
            wall_time_s: mean(|s| s.wall_time_s)?,
            wall_s_per_simulated_s: mean(|s| s.wall_time_s / s.simulated_time_s)?,
            particle_steps_per_s: mean(|s| s.particle_steps_per_s)?,
            speedup: None,
        })
    };
    // The standard error of a mean over seeds from each seed's own error: √(Σ se²) / n.
    let block_se = |f: &Finished, g: fn(&DrumSummary) -> Option<Real>| {
        let se: Option<Vec<Real>> = f.summaries.iter().map(g).collect();
        se.filter(|v| !v.is_empty())
            .map(|v| v.iter().map(|x| x * x).sum::<Real>().sqrt() / v.len() as Real)
    };
    let reference_cost = reference.as_ref().and_then(|(r, _, _)| cost(r));
    let noise = reference.as_ref().map(|(r, _, _)| {
        let sd = |g| metric(r, g).and_then(|s| s.sd);
        (
            sd(angle),
            sd(thickness),
            metric(r, velocity).and_then(|s| s.sd.map(|sd| 100.0 * sd / s.mean)),
            Field::seed_spread(&r.fields).map(|x| 100.0 * x),
            sd(thickness_r),
            Profile::seed_spread(&r.profiles),
        )
    });
    let rows = cases
        .iter()
        .zip(&per_case)
        .enumerate()
        .map(|(k, (case, f))| {
            let errors: Vec<(u64, String)> = runs
                .iter()
                .filter(|r| r.case == k)
                .filter_map(|r| match &r.status {
                    RunStatus::Failed(e) => Some((r.seed, e.clone())),
                    RunStatus::Finished => None,
                })
                .collect();
            let (a, t, u) = (metric(f, angle), metric(f, thickness), metric(f, velocity));
            let mut diff = Differences::default();
            if let Some((r, r_field, r_profile)) = &reference {
                let d = |x: Option<Stat>, y: Option<Stat>| Some(x?.mean - y?.mean);
                diff.angle_deg = d(a, metric(r, angle));
                diff.thickness_d = d(t, metric(r, thickness));
                diff.surface_velocity_pct = d(u, metric(r, velocity))
                    .zip(metric(r, velocity))
                    .map(|(d, r)| 100.0 * d / r.mean);
                let field = Field::mean(&f.fields);
                diff.field_l2_pct = field
                    .as_ref()
                    .zip(r_field.as_ref())
                    .and_then(|(a, b)| a.relative_l2(b))
                    .map(|x| 100.0 * x);
                diff.field_correlation = field
                    .as_ref()
                    .zip(r_field.as_ref())
                    .and_then(|(a, b)| a.correlation(b));
                diff.thickness_r = d(metric(f, thickness_r), metric(r, thickness_r));
                diff.profile_rms_wr = Profile::mean(&f.profiles)
                    .zip(r_profile.as_ref())
                    .and_then(|(a, b)| a.rms_difference(b));
            }
            if let Some((na, nt, nu, nf, ntr, np)) = noise {
                diff.noise_angle_deg = na;
                diff.noise_thickness_d = nt;
                diff.noise_surface_velocity_pct = nu;
                diff.noise_field_l2_pct = nf;
                diff.noise_thickness_r = ntr;
                diff.noise_profile_rms_wr = np;
            }
            let mut cost = cost(f);
            if let (Some(c), Some(r)) = (&mut cost, reference_cost) {
                c.speedup = Some(r.wall_s_per_simulated_s / c.wall_s_per_simulated_s);
            }
            CaseRow {
                case: case.clone(),
                status: match (f.summaries.len(), errors.len()) {
                    (0, _) => "failed",
                    (_, 0) => "ok",
                    _ => "partial",
                },
                finished: f.summaries.len(),
                errors,
                threads,
                jobs,
                cost,
                angle_deg: a,
                thickness_d: t,
                surface_velocity_wr: u,
                thickness_r: metric(f, thickness_r),
                block_se: BlockSe {
                    angle_deg: block_se(f, |s| s.flow.standard_errors.angle_deg),
                    thickness_d: block_se(f, |s| s.flow.standard_errors.thickness_d),
                    surface_velocity_wr: block_se(f, |s| {
                        s.flow.standard_errors.surface_velocity_wr
                    }),
                },
                field_spread_pct: Field::seed_spread(&f.fields).map(|x| 100.0 * x),
                steady: f.summaries.iter().all(|s| s.flow.steady_state.steady),
                bed_slips: f.summaries.iter().any(|s| s.flow.shell.bed_slips),
                diff,
                field: Field::mean(&f.fields),
                profile: Profile::mean(&f.profiles),
            }
        })
        .collect();
    Ok(rows)
}

/// A CSV field, quoted when it holds a comma, a quote or a line break.
fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// A number in full precision, or an empty field.
fn num(v: Option<Real>) -> String {
    v.map_or(String::new(), |v| v.to_string())
}

/// The header of `sweep.csv` for `study`: the fixed columns with one `axis_<name>` column per
/// axis after `case`.
pub fn csv_header(study: &Study) -> Vec<String> {
    let mut h = vec!["case".to_string()];
    h.extend(study.axes.iter().map(|a| format!("axis_{}", a.name)));
    h.extend(
        [
            "overrides",
            "force",
            "seeds",
            "status",
            "finished",
            "threads",
            "jobs",
            "steps",
            "simulated_time_s",
            "wall_time_s",
            "wall_s_per_simulated_s",
            "particle_steps_per_s",
            "speedup",
            "angle_deg",
            "angle_sd_deg",
            "thickness_d",
            "thickness_sd_d",
            "surface_velocity_wr",
            "surface_velocity_sd_wr",
            "field_spread_pct",
            "steady",
            "bed_slips",
            "d_angle_deg",
            "noise_angle_deg",
            "d_thickness_d",
            "noise_thickness_d",
            "d_surface_velocity_pct",
            "noise_surface_velocity_pct",
            "field_l2_pct",
            "noise_field_l2_pct",
            "thickness_r",
            "thickness_sd_r",
            "angle_se_deg",
            "thickness_se_d",
            "surface_velocity_se_wr",
            "d_thickness_r",
            "noise_thickness_r",
            "field_correlation",
            "profile_rms_wr",
            "noise_profile_rms_wr",
        ]
        .map(String::from),
    );
    h
}

/// The text of `sweep.csv`.
pub fn csv_text(study: &Study, rows: &[CaseRow]) -> String {
    let mut s = csv_header(study).join(",");
    s.push('\n');
    for r in rows {
        let c = &r.case;
        let cost = r.cost;
        let stat = |x: Option<Stat>| [num(x.map(|s| s.mean)), num(x.and_then(|s| s.sd))];
        let d = &r.diff;
        let mut fields = vec![c.name.clone()];
        fields.extend(c.values.iter().cloned());
        fields.extend([
            c.overrides.join("; "),
            c.flags.force.to_string(),
            c.seeds
                .iter()
                .map(u64::to_string)
                .collect::<Vec<_>>()
                .join(" "),
            r.status.to_string(),
            r.finished.to_string(),
            r.threads.to_string(),
            r.jobs.to_string(),
            cost.map_or(String::new(), |c| c.steps.to_string()),
            num(cost.map(|c| c.simulated_time_s)),
            num(cost.map(|c| c.wall_time_s)),
            num(cost.map(|c| c.wall_s_per_simulated_s)),
            num(cost.map(|c| c.particle_steps_per_s)),
            num(cost.and_then(|c| c.speedup)),
        ]);
        fields.extend(stat(r.angle_deg));
        fields.extend(stat(r.thickness_d));
        fields.extend(stat(r.surface_velocity_wr));
        fields.extend([
            num(r.field_spread_pct),
            r.steady.to_string(),
            r.bed_slips.to_string(),
            num(d.angle_deg),
            num(d.noise_angle_deg),
            num(d.thickness_d),
            num(d.noise_thickness_d),
            num(d.surface_velocity_pct),
            num(d.noise_surface_velocity_pct),
            num(d.field_l2_pct),
            num(d.noise_field_l2_pct),
        ]);
        fields.extend(stat(r.thickness_r));
        let se = &r.block_se;
        fields.extend([
            num(se.angle_deg),
            num(se.thickness_d),
            num(se.surface_velocity_wr),
            num(d.thickness_r),
            num(d.noise_thickness_r),
            num(d.field_correlation),
            num(d.profile_rms_wr),
            num(d.noise_profile_rms_wr),
        ]);
        let line: Vec<String> = fields.iter().map(|f| csv_field(f)).collect();
        let _ = writeln!(s, "{}", line.join(","));
    }
    s
}

/// Writes `sweep.csv` to `path`, atomically.
pub fn write_csv(path: &Path, study: &Study, rows: &[CaseRow]) -> Result<(), SweepError> {
    scree_core::write_atomic(path, csv_text(study, rows).as_bytes())
        .map_err(|e| SweepError::Output(format!("cannot write {}: {e}", path.display())))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fields_with_commas_or_quotes_are_quoted() {
        assert_eq!(csv_field("a=1"), "a=1");
        assert_eq!(
            csv_field("contact={model=\"x\", k=1}"),
            "\"contact={model=\"\"x\"\", k=1}\""
        );
    }
}
