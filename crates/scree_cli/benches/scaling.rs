//! Cost per particle-step against the particle count: each saved state stepped on 1 and 2
//! threads (or `--threads`), one after the other, each timing a `scree bench --from STATE
//! --json` process of its own, with its resident memory (that state's alone, whatever ran
//! before it).
//!
//! ```sh
//! cargo bench -p scree_cli --bench scaling -- --steps 2000 --out docs/results/scaling \
//!     out/state-d7mm/checkpoint out/state-quick/checkpoint out/base-state/checkpoint \
//!     out/state-d210/checkpoint out/state-d1mm/checkpoint
//! ```
//!
//! Paths are relative to the repository root. Writes `scaling.csv` (one row per timing: state,
//! round, particles, steps, particle-steps per second, ns per particle-step, the per-set seconds,
//! candidate and touching pairs, the resident memory after the timed steps, the ratio to the
//! reference) and `scaling.png` (the median ns per particle-step against the particle count, one
//! line per thread count) to the `--out` folder. Each state is timed at the time step it was made
//! with, and `--steps` is scaled down for large states so that every case takes about the same
//! wall time (at least 100 steps).
//!
//! On a shared machine a state's cost drifts by tens of per cent within minutes, so a ratio of
//! two costs taken minutes apart says little. `--rounds R` repeats the whole set R times, the
//! states and the thread counts in reverse order every other round, and `--reference STATE`
//! times that state before the first state of each round and thread count and again after every
//! state, so that each state's cost is divided by the mean of the reference's two timings around
//! it. The medians of these ratios over the rounds, with their ranges, are printed and written
//! to `ratios.csv`:
//!
//! ```sh
//! cargo bench -p scree_cli --bench scaling -- --rounds 8 --out out/ratio \
//!     --reference out/base-state-adaptive/checkpoint out/state-d1mm/checkpoint
//! ```

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use plotters::prelude::*;
use scree_analysis::{FONT, PlotResult, median, render_atomic};
use scree_cli::bench::BenchReport;
use scree_core::format_number;

/// One timing of one state at one thread count.
struct Row {
    /// The state's checkpoint, as given.
    state: String,
    /// Round of the timing, from 0.
    round: usize,
    /// Worker threads asked for.
    threads: usize,
    /// What `scree bench` reported.
    report: BenchReport,
    /// Cost per particle-step over the mean of the reference's two timings around it
    /// (dimensionless); `None` for the reference itself and without one.
    ratio: Option<f64>,
}

/// Wall-clock ns per particle-step of a timing.
fn cost(report: &BenchReport) -> f64 {
    1e9 / report.particle_steps_per_s
}

/// The median, lowest and highest of the finite `values`; `None` without any.
fn median_and_range(values: Vec<f64>) -> Option<(f64, f64, f64)> {
    let finite: Vec<f64> = values.into_iter().filter(|v| v.is_finite()).collect();
    let lo = finite.iter().copied().reduce(f64::min)?;
    let hi = finite.iter().copied().reduce(f64::max)?;
    Some((median(finite)?, lo, hi))
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1).filter(|a| a != "--bench");
    let (mut steps, mut out, mut threads, mut states) = (
        2000_u64,
        from_root("out/scaling"),
        vec![1, 2],
        Vec::<String>::new(),
    );
    let (mut rounds, mut reference) = (1_usize, None::<String>);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--steps" => steps = args.next().ok_or("--steps N")?.parse()?,
            "--rounds" => rounds = args.next().ok_or("--rounds R")?.parse::<usize>()?.max(1),
            "--reference" => reference = Some(args.next().ok_or("--reference STATE")?),
            "--out" => out = from_root(&args.next().ok_or("--out DIR")?),
            "--threads" => {
                threads = args
                    .next()
                    .ok_or("--threads 1,2")?
                    .split(',')
                    .map(str::parse)
                    .collect::<Result<_, _>>()?
            }
            _ => states.push(a),
        }
    }
    if threads.contains(&0) {
        return Err("--threads: give thread counts of at least 1, such as 1,2".into());
    }
    // Each state and thread count once, in the order given; the reference is not a state.
    keep_first(&mut threads, Vec::new());
    keep_first(&mut states, reference.iter().cloned().collect());
    if states.is_empty() {
        return Err(
            "give the checkpoints to time (see the doc comment of benches/scaling.rs)".into(),
        );
    }
    std::fs::create_dir_all(&out)?;
    let reference = (reference.as_deref())
        .map(|name| Case::load(name, steps))
        .transpose()?;
    let states = (states.iter())
        .map(|name| Case::load(name, steps))
        .collect::<Result<Vec<_>, _>>()?;
    let mut rows = Vec::new();
    for round in 0..rounds {
        let (mut order, mut thread_order): (Vec<&Case>, Vec<usize>) =
            (states.iter().collect(), threads.clone());
        if round % 2 == 1 {
            order.reverse();
            thread_order.reverse();
        }
        for t in thread_order {
            let time = |case: &Case| -> Result<Row, Box<dyn std::error::Error>> {
                let report = case.time(t)?;
                eprintln!(
                    "round {round}: {} ({} particles), {t} threads: {:.1} ns per particle-step",
                    case.name,
                    report.particles,
                    cost(&report)
                );
                Ok(Row {
                    state: case.name.clone(),
                    round,
                    threads: t,
                    report,
                    ratio: None,
                })
            };
            let mut before = reference.as_ref().map(time).transpose()?;
            for case in order.iter().copied() {
                let mut row = time(case)?;
                let after = reference.as_ref().map(time).transpose()?;
                if let (Some(b), Some(a)) = (&before, &after) {
                    row.ratio =
                        Some(cost(&row.report) / (0.5 * (cost(&b.report) + cost(&a.report))));
                }
                rows.extend(before.take());
                rows.push(row);
                before = after;
            }
            rows.extend(before);
        }
        // After every round, so that a failed timing loses no earlier round.
        write_csv(&out.join("scaling.csv"), &rows)?;
    }
    let names = reference.iter().chain(&states).map(|c| &c.name);
    let medians = summarise(&rows, names, &threads);
    write_ratios(&out.join("ratios.csv"), &medians)?;
    render_atomic(&out.join("scaling.png"), |p| draw(p, &medians, &threads))?;
    eprintln!(
        "written: {}/scaling.csv, ratios.csv, scaling.png",
        out.display()
    );
    Ok(())
}

/// Keeps the first of each item of `items` in order, dropping those already in `seen`.
fn keep_first<T: PartialEq + Clone>(items: &mut Vec<T>, mut seen: Vec<T>) {
    items.retain(|x| {
        let new = !seen.contains(x);
        if new {
            seen.push(x.clone());
        }
        new
    });
}

/// A saved state to time: its checkpoint as given and its path, and how many steps a timing
/// takes.
struct Case {
    name: String,
    path: PathBuf,
    steps: u64,
}

impl Case {
    /// The checkpoint `name`, timed for twenty steps first for its particle count: about 1e8
    /// particle-steps per timing (enough rebuilds in the largest), within [100, `steps`].
    fn load(name: &str, steps: u64) -> Result<Case, Box<dyn std::error::Error>> {
        let mut case = Case {
            name: name.to_owned(),
            path: from_root(name),
            steps: 20,
        };
        let particles = case.time(1)?.particles as u64;
        case.steps = (100_000_000 / particles.max(1)).clamp(100, steps);
        Ok(case)
    }

    /// Times the state on `threads` threads in a `scree bench` process of its own.
    fn time(&self, threads: usize) -> Result<BenchReport, Box<dyn std::error::Error>> {
        let run = std::process::Command::new(env!("CARGO_BIN_EXE_scree"))
            .args([
                "--threads",
                &threads.to_string(),
                "bench",
                "--json",
                "--steps",
            ])
            .arg(self.steps.to_string())
            .arg("--from")
            .arg(&self.path)
            .output()?;
        if !run.status.success() {
            return Err(format!(
                "scree bench --from {}: {}",
                self.path.display(),
                String::from_utf8_lossy(&run.stderr)
            )
            .into());
        }
        Ok(serde_json::from_slice(&run.stdout)?)
    }
}

/// One state at one thread count over the rounds.
struct Median {
    /// The state's checkpoint, as given.
    state: String,
    /// Worker threads asked for.
    threads: usize,
    /// Particles of the state.
    particles: usize,
    /// Timings of the state at this thread count.
    timings: usize,
    /// Median, lowest and highest ns per particle-step.
    cost: (f64, f64, f64),
    /// Median, lowest and highest ratio to the reference (`None` without one).
    ratio: Option<(f64, f64, f64)>,
}

/// The medians of every state (in `states` order) and thread count, printed as they are made.
fn summarise<'a>(
    rows: &[Row],
    states: impl Iterator<Item = &'a String>,
    threads: &[usize],
) -> Vec<Median> {
    let mut out = Vec::new();
    for state in states {
        for &t in threads {
            let of: Vec<&Row> = rows
                .iter()
                .filter(|r| &r.state == state && r.threads == t)
                .collect();
            let costs = median_and_range(of.iter().map(|r| cost(&r.report)).collect());
            let (Some(first), Some(costs)) = (of.first(), costs) else {
                continue;
            };
            let m = Median {
                state: state.clone(),
                threads: t,
                particles: first.report.particles,
                timings: of.len(),
                cost: costs,
                ratio: median_and_range(of.iter().filter_map(|r| r.ratio).collect()),
            };
            let (c, lo, hi) = m.cost;
            let ratio = m.ratio.map_or(String::new(), |(r, rlo, rhi)| {
                format!("; {r:.3} of the reference ({rlo:.3}-{rhi:.3})")
            });
            eprintln!(
                "{state}, {t} threads, {} timings: {c:.1} ns per particle-step ({lo:.1}-{hi:.1}){ratio}",
                m.timings
            );
            out.push(m);
        }
    }
    out
}

/// `path` relative to the repository root (cargo runs benches in the crate's folder).
fn from_root(path: &str) -> PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    root.join(path)
}

/// Writes `scaling.csv`: one row per timing.
fn write_csv(path: &Path, rows: &[Row]) -> std::io::Result<()> {
    let mut s = String::from(
        "state,round,particles,threads,steps,particle_steps_per_s,ns_per_particle_step,\
         broadphase_s,contact_s,wall_s,integrate_s,sample_s,candidate_pairs,touching_pairs,\
         rebuilds,resident_memory_bytes,ratio_to_reference\n",
    );
    for row in rows {
        let (state, r) = (&row.state, &row.report);
        let t = r.seconds_per_set.unwrap_or_default();
        let _ = writeln!(
            s,
            "{state},{},{},{},{},{:.6e},{:.3},{:.4},{:.4},{:.4},{:.4},{:.4},{},{},{},{},{}",
            row.round,
            r.particles,
            r.threads,
            r.steps,
            r.particle_steps_per_s,
            1e9 / r.particle_steps_per_s,
            t.broadphase,
            t.contact,
            t.wall,
            t.integrate,
            t.sample,
            r.candidate_pairs,
            r.touching_pairs,
            r.rebuilds,
            r.resident_memory_bytes
                .map_or(String::new(), |b| b.to_string()),
            row.ratio.map_or(String::new(), |q| format!("{q:.4}")),
        );
    }
    scree_core::write_atomic(path, s.as_bytes())
}

/// Writes `ratios.csv`: per state and thread count, the median cost and ratio with their ranges.
fn write_ratios(path: &Path, medians: &[Median]) -> std::io::Result<()> {
    let mut s = String::from(
        "state,particles,threads,timings,median_ns_per_particle_step,min_ns,max_ns,\
         median_ratio_to_reference,min_ratio,max_ratio\n",
    );
    for m in medians {
        let (c, lo, hi) = m.cost;
        let ratio = m.ratio.map_or(",,".into(), |(r, rlo, rhi)| {
            format!("{r:.4},{rlo:.4},{rhi:.4}")
        });
        let _ = writeln!(
            s,
            "{},{},{},{},{c:.3},{lo:.3},{hi:.3},{ratio}",
            m.state, m.particles, m.threads, m.timings
        );
    }
    scree_core::write_atomic(path, s.as_bytes())
}

/// Draws `scaling.png`: the median cost per particle-step against the particle count, one line
/// per thread count.
fn draw(path: &Path, rows: &[Median], threads: &[usize]) -> PlotResult {
    let root = BitMapBackend::new(path, (800, 550)).into_drawing_area();
    root.fill(&WHITE)?;
    let median_cost = |r: &Median| r.cost.0;
    let n = |r: &Median| r.particles as f64;
    let (nlo, nhi) = rows.iter().fold((f64::INFINITY, 0.0_f64), |(lo, hi), r| {
        (lo.min(n(r)), hi.max(n(r)))
    });
    let chi = rows.iter().map(median_cost).fold(0.0, f64::max);
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "cost per particle-step against the particle count",
            (FONT, 20),
        )
        .margin(20)
        .x_label_area_size(45)
        .y_label_area_size(65)
        .build_cartesian_2d(((nlo / 1.5)..(nhi * 1.5)).log_scale(), 0.0..(chi * 1.15))?;
    chart
        .configure_mesh()
        .x_desc("particles")
        .y_desc("wall-clock ns per particle-step")
        .x_label_formatter(&|v| format_number(*v))
        .label_style((FONT, 14))
        .draw()?;
    for (k, &t) in threads.iter().enumerate() {
        let colour = Palette99::pick(k).to_rgba();
        let mut points: Vec<(f64, f64)> = rows
            .iter()
            .filter(|r| r.threads == t)
            .map(|r| (n(r), median_cost(r)))
            .collect();
        points.sort_by(|a, b| a.0.total_cmp(&b.0));
        chart
            .draw_series(LineSeries::new(points.clone(), colour.stroke_width(2)))?
            .label(format!("{t} thread{}", if t == 1 { "" } else { "s" }))
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], colour.stroke_width(2)));
        chart.draw_series(points.iter().map(|&p| Circle::new(p, 4, colour.filled())))?;
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .label_font((FONT, 14))
        .draw()?;
    root.present()?;
    Ok(())
}
