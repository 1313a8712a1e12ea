//! Cost per particle-step against the particle count: each saved state stepped on 1 and 2
//! threads (or `--threads`), one after the other in one process, with the resident memory.
//!
//! ```sh
//! cargo bench -p scree_cli --bench scaling -- --steps 2000 --out docs/results/scaling \
//!     out/state-d7mm/checkpoint out/state-quick/checkpoint out/base-state/checkpoint \
//!     out/state-d210/checkpoint out/state-d1mm/checkpoint
//! ```
//!
//! Paths are relative to the repository root. Writes `scaling.csv` (one row per state and thread count: particles, steps, particle-steps
//! per second, ns per particle-step, the per-set seconds, candidate and touching pairs, the
//! resident memory after the timed steps) and `scaling.png` (ns per particle-step against the
//! particle count, one line per thread count) to the `--out` folder. Each state is timed at the
//! time step it was made with, and `--steps` is scaled down for large states so that every
//! case takes about the same wall time (at least 100 steps).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use plotters::prelude::*;
use scree_analysis::{FONT, PlotResult, render_atomic};
use scree_cli::bench::{self, BenchReport};
use scree_core::format_number;

/// One state at one thread count.
struct Row {
    state: String,
    report: BenchReport,
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1).filter(|a| a != "--bench");
    let (mut steps, mut out, mut threads, mut states) = (
        2000_u64,
        from_root("out/scaling"),
        vec![1, 2],
        Vec::<String>::new(),
    );
    while let Some(a) = args.next() {
        match a.as_str() {
            "--steps" => steps = args.next().ok_or("--steps N")?.parse()?,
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
    if states.is_empty() {
        return Err(
            "give the checkpoints to time (see the doc comment of benches/scaling.rs)".into(),
        );
    }
    std::fs::create_dir_all(&out)?;
    let mut rows = Vec::new();
    for name in &states {
        let (checkpoint, _) = scree_engine::read_checkpoint(&from_root(name))?;
        let config = scree_engine::checkpoint_config(&checkpoint, &[], &[], "a benchmark")?;
        // Twenty steps first, for the particle count (and to touch the memory once).
        let particles = bench::run(&config, Some(&checkpoint), 20)?.particles as u64;
        // About 1e8 particle-steps per case (enough rebuilds in the largest), within
        // [100, steps].
        let n = (100_000_000 / particles.max(1)).clamp(100, steps);
        for &t in &threads {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(t).build()?;
            let report = pool.install(|| bench::run(&config, Some(&checkpoint), n))?;
            eprintln!(
                "{name} ({} particles), {t} threads: {:.3e} particle-steps/s",
                report.particles, report.particle_steps_per_s
            );
            rows.push(Row {
                state: name.clone(),
                report,
            });
        }
    }
    write_csv(&out.join("scaling.csv"), &rows)?;
    render_atomic(&out.join("scaling.png"), |p| draw(p, &rows, &threads))?;
    eprintln!("written: {}/scaling.csv, scaling.png", out.display());
    Ok(())
}

/// `path` relative to the repository root (cargo runs benches in the crate's folder).
fn from_root(path: &str) -> PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    root.join(path)
}

fn write_csv(path: &Path, rows: &[Row]) -> std::io::Result<()> {
    let mut s = String::from(
        "state,particles,threads,steps,particle_steps_per_s,ns_per_particle_step,broadphase_s,\
         contact_s,wall_s,integrate_s,sample_s,candidate_pairs,touching_pairs,rebuilds,\
         resident_memory_bytes\n",
    );
    for Row { state, report: r } in rows {
        let t = r.seconds_per_set.unwrap_or_default();
        let _ = writeln!(
            s,
            "{state},{},{},{},{:.6e},{:.3},{:.4},{:.4},{:.4},{:.4},{:.4},{},{},{},{}",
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
        );
    }
    scree_core::write_atomic(path, s.as_bytes())
}

fn draw(path: &Path, rows: &[Row], threads: &[usize]) -> PlotResult {
    let root = BitMapBackend::new(path, (800, 550)).into_drawing_area();
    root.fill(&WHITE)?;
    let cost = |r: &Row| 1e9 / r.report.particle_steps_per_s;
    let n = |r: &Row| r.report.particles as f64;
    let (nlo, nhi) = rows.iter().fold((f64::INFINITY, 0.0_f64), |(lo, hi), r| {
        (lo.min(n(r)), hi.max(n(r)))
    });
    let chi = rows.iter().map(cost).fold(0.0, f64::max);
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
            .filter(|r| r.report.threads == t)
            .map(|r| (n(r), cost(r)))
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
