//! PNG plots of the field and the centre-line profile (plotters, bitmap backend).
//!
//! Text (title, axis labels, colour-bar ticks) is drawn with DejaVu Sans, embedded in the
//! binary (the `dejavu` crate) and registered with plotters as `"sans-serif"`, so no system
//! font is needed.

use std::error::Error;
use std::io;
use std::path::Path;
use std::sync::OnceLock;

use glam::DVec2;
use plotters::coord::Shift;
use plotters::prelude::*;
use scree_core::Real;

use crate::{CentreLine, CentreLineProfile, FieldGrid, SurfaceFit};

/// What a drawing function returns: plotters' errors, boxed.
pub type PlotResult = Result<(), Box<dyn Error>>;

/// Tick label with `decimals` decimals and no "−0".
fn tick(v: Real, decimals: usize) -> String {
    let s = format!("{v:.decimals$}");
    if s.trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        s.trim_start_matches('-').to_string()
    } else {
        s
    }
}

/// Size of [`plot_field_png`] images, pixels.
pub const FIELD_PNG_SIZE: (u32, u32) = (900, 900);
/// Size of [`plot_profile_png`] images, pixels.
pub const PROFILE_PNG_SIZE: (u32, u32) = (700, 500);

/// Colour of a normalised speed `t` ∈ [0, 1]: pale blue (slow) through yellow to red (fast),
/// light enough everywhere for black arrows on top.
pub fn speed_colour(t: Real) -> RGBColor {
    const STOPS: [(Real, [Real; 3]); 5] = [
        (0.0, [240.0, 249.0, 255.0]),
        (0.3, [158.0, 202.0, 225.0]),
        (0.55, [254.0, 224.0, 144.0]),
        (0.8, [253.0, 141.0, 60.0]),
        (1.0, [215.0, 48.0, 31.0]),
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let k = STOPS.iter().position(|s| s.0 >= t).unwrap_or(4).max(1);
    let ((t0, c0), (t1, c1)) = (STOPS[k - 1], STOPS[k]);
    let w = (t - t0) / (t1 - t0);
    let ch = |i: usize| (c0[i] + w * (c1[i] - c0[i])).round() as u8;
    RGBColor(ch(0), ch(1), ch(2))
}

/// Font family under which the embedded DejaVu Sans is registered (by [`render_atomic`]).
pub const FONT: &str = "sans-serif";

/// Registers the embedded DejaVu Sans with plotters as [`FONT`], once per process; says whether
/// plotters accepted it.
fn font_registered() -> bool {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    *REGISTERED.get_or_init(|| {
        plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular()).is_ok()
    })
}

/// Draws the image of `path` atomically (see [`scree_core::write_atomic_with`]): `draw` gets
/// the temporary path (same extension, so the encoder picks the same format), with the embedded
/// font registered as [`FONT`]. Every PNG of scree is drawn through it.
pub fn render_atomic(path: &Path, draw: impl FnOnce(&Path) -> PlotResult) -> io::Result<()> {
    if !font_registered() {
        return Err(io::Error::other(format!(
            "cannot draw {}: the embedded DejaVu Sans font did not load",
            path.display()
        )));
    }
    scree_core::write_atomic_with(path, |tmp| {
        draw(tmp).map_err(|e| io::Error::other(format!("cannot draw {}: {e}", path.display())))
    })
}

/// Plots the field of the drum of `radius` (m): cell speed |u| as a colour map inside the drum
/// circle, mean-velocity arrows on a coarser lattice, the fitted free surface (blue) and the
/// centre line (green), with a colour bar (m/s) and a title giving the angle and `omega_z`
/// (rad/s). 900 × 900 px PNG, written atomically (to `<path>.tmp.png`, then renamed: the
/// encoder picks the format from the extension).
pub fn plot_field_png(
    path: impl AsRef<Path>,
    field: &FieldGrid,
    surface_fit: &SurfaceFit,
    centre_line: &CentreLine,
    radius: Real,
    omega_z: Real,
) -> io::Result<()> {
    render_atomic(path.as_ref(), |p| {
        draw_field(p, field, surface_fit, centre_line, radius, omega_z)
    })
}

fn draw_field(
    path: &Path,
    field: &FieldGrid,
    fit: &SurfaceFit,
    line: &CentreLine,
    radius: Real,
    omega_z: Real,
) -> PlotResult {
    let root = BitMapBackend::new(path, FIELD_PNG_SIZE).into_drawing_area();
    root.fill(&WHITE)?;
    let root = root.titled(
        &format!(
            "speed |u| (m/s), ω = {omega_z:.3} rad/s, dynamic angle of repose {:.1}°",
            fit.dynamic_angle_of_repose_deg
        ),
        (FONT, 20),
    )?;
    let (main, bar) = root.split_horizontally(FIELD_PNG_SIZE.0 - 110);

    let cells: Vec<_> = field
        .cells()
        .filter(|c| {
            c.count > 0.0 && DVec2::new(c.x, c.y).length() <= radius + 0.5 * field.cell_size()
        })
        .collect();
    let vmax = cells.iter().map(|c| c.speed).fold(0.0, Real::max);
    let vmax = if vmax > 0.0 { vmax } else { 1.0 };

    let lim = 1.05 * radius;
    let mut chart = equal_aspect_chart(&main, lim)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("x (m)")
        .y_desc("y (m)")
        .x_label_formatter(&|v| tick(*v, 3))
        .y_label_formatter(&|v| tick(*v, 3))
        .label_style((FONT, 14))
        .draw()?;
    let h = 0.5 * field.cell_size();
    chart.draw_series(cells.iter().map(|c| {
        Rectangle::new(
            [(c.x - h, c.y - h), (c.x + h, c.y + h)],
            speed_colour(c.speed / vmax).filled(),
        )
    }))?;
    // Drum wall.
    let circle: Vec<(Real, Real)> = (0..=360)
        .map(|k| {
            let a = (k as Real).to_radians();
            (radius * a.cos(), radius * a.sin())
        })
        .collect();
    chart.draw_series(LineSeries::new(circle, BLACK.stroke_width(2)))?;
    // Arrows on a coarser lattice, ≈ 22 across the drum.
    let n = field.cells_per_side();
    let stride = n.div_ceil(22).max(1);
    let scale = 0.9 * stride as Real * field.cell_size() / vmax;
    for iy in (stride / 2..n).step_by(stride) {
        for ix in (stride / 2..n).step_by(stride) {
            let c = field.cell(ix, iy);
            let base = DVec2::new(c.x, c.y);
            if c.count <= 0.0 || base.length() > radius || c.speed < 1e-3 * vmax {
                continue;
            }
            let tip = base + scale * DVec2::new(c.u, c.v);
            let back = (base - tip) * 0.3;
            let wing = |a: Real| {
                let (s, co) = a.sin_cos();
                tip + DVec2::new(co * back.x - s * back.y, s * back.x + co * back.y)
            };
            let (w1, w2) = (wing(0.45), wing(-0.45));
            chart.draw_series([
                PathElement::new(
                    vec![(base.x, base.y), (tip.x, tip.y)],
                    BLACK.stroke_width(1),
                ),
                PathElement::new(
                    vec![(w1.x, w1.y), (tip.x, tip.y), (w2.x, w2.y)],
                    BLACK.stroke_width(1),
                ),
            ])?;
        }
    }
    // Fitted free surface across the drum and the centre line.
    if let Some([a, b]) = fit.circle_intersections(radius) {
        chart.draw_series(LineSeries::new(
            [(a.x, a.y), (b.x, b.y)],
            BLUE.stroke_width(3),
        ))?;
    }
    let (p, q) = (radius * line.into_bed, -radius * line.into_bed);
    chart.draw_series(LineSeries::new(
        [(p.x, p.y), (q.x, q.y)],
        plotters::style::full_palette::GREEN_800.stroke_width(3),
    ))?;
    let s0 = line.surface_point;
    chart.draw_series([Circle::new((s0.x, s0.y), 5, BLUE.filled())])?;

    draw_colour_bar(&bar, vmax)?;
    root.present()?;
    Ok(())
}

/// A chart on `area` spanning ±`lim` (m) in both axes with square pixels.
fn equal_aspect_chart<'a, 'b>(
    area: &'a DrawingArea<BitMapBackend<'b>, Shift>,
    lim: Real,
) -> Result<
    ChartContext<
        'a,
        BitMapBackend<'b>,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    Box<dyn Error>,
> {
    let build = |xl: Real, yl: Real| {
        ChartBuilder::on(area)
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d(-xl..xl, -yl..yl)
    };
    let probe = build(lim, lim)?;
    let (w, h) = probe.plotting_area().dim_in_pixel();
    let (w, h) = (w.max(1) as Real, h.max(1) as Real);
    let (xl, yl) = if w >= h {
        (lim * w / h, lim)
    } else {
        (lim, lim * h / w)
    };
    Ok(build(xl, yl)?)
}

fn draw_colour_bar(area: &DrawingArea<BitMapBackend<'_>, Shift>, vmax: Real) -> PlotResult {
    let mut chart = ChartBuilder::on(area)
        .margin_top(60)
        .margin_bottom(80)
        .margin_right(10)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..1.0, 0.0..vmax)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_labels(6)
        .y_label_formatter(&|v| tick(*v, 3))
        .label_style((FONT, 13))
        .draw()?;
    let steps = 64;
    chart.draw_series((0..steps).map(|k| {
        let (a, b) = (k as Real / steps as Real, (k + 1) as Real / steps as Real);
        Rectangle::new(
            [(0.0, a * vmax), (1.0, b * vmax)],
            speed_colour(0.5 * (a + b)).filled(),
        )
    }))?;
    chart.draw_series([Rectangle::new(
        [(0.0, 0.0), (1.0, vmax)],
        BLACK.stroke_width(1),
    )])?;
    Ok(())
}

/// Plots the centre-line profile: streamwise velocity u_s (m/s, positive downslope) against depth
/// below the free surface (m, increasing downwards), with the surface (depth 0), u_s = 0 and the
/// zero-velocity depth marked. 700 × 500 px PNG, written atomically (to `<path>.tmp.png`,
/// then renamed).
pub fn plot_profile_png(path: impl AsRef<Path>, profile: &CentreLineProfile) -> io::Result<()> {
    render_atomic(path.as_ref(), |p| draw_profile(p, profile))
}

fn draw_profile(path: &Path, profile: &CentreLineProfile) -> PlotResult {
    let pts: Vec<(Real, Real)> = profile.filled().map(|p| (p.u_s, -p.depth)).collect();
    let (mut umin, mut umax) = pts
        .iter()
        .fold((0.0, 0.0), |(lo, hi): (Real, Real), &(u, _)| {
            (lo.min(u), hi.max(u))
        });
    let (mut hmin, mut hmax) = pts
        .iter()
        .fold((0.0, 0.0), |(lo, hi): (Real, Real), &(_, y)| {
            (lo.min(y), hi.max(y))
        });
    if umax - umin <= 0.0 {
        (umin, umax) = (-1.0, 1.0);
    }
    if hmax - hmin <= 0.0 {
        (hmin, hmax) = (-1.0, 1.0);
    }
    let (du, dh) = (0.05 * (umax - umin), 0.05 * (hmax - hmin));
    let root = BitMapBackend::new(path, PROFILE_PNG_SIZE).into_drawing_area();
    root.fill(&WHITE)?;
    let thickness = profile.flowing_layer_thickness().ok();
    let caption = match thickness {
        Some(h) => format!(
            "centre-line profile: flowing layer {:.1} mm (red), surface (blue)",
            1e3 * h
        ),
        None => "centre-line profile: no zero-velocity depth found".to_string(),
    };
    let mut chart = ChartBuilder::on(&root)
        .margin(15)
        .caption(&caption, (FONT, 20))
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d((umin - du)..(umax + du), (hmin - dh)..(hmax + dh))?;
    chart
        .configure_mesh()
        .x_desc("streamwise velocity u_s (m/s, + downslope)")
        .y_desc("depth below free surface (m)")
        .x_label_formatter(&|v| tick(*v, 2))
        .y_label_formatter(&|v| tick(-*v, 3))
        .label_style((FONT, 14))
        .draw()?;
    let grey = RGBColor(150, 150, 150);
    chart.draw_series(LineSeries::new(
        [(0.0, hmin - dh), (0.0, hmax + dh)],
        grey.stroke_width(1),
    ))?;
    chart.draw_series(LineSeries::new(
        [(umin - du, 0.0), (umax + du, 0.0)],
        BLUE.stroke_width(2),
    ))?;
    if let Some(h) = thickness {
        chart.draw_series(LineSeries::new(
            [(umin - du, -h), (umax + du, -h)],
            RED.stroke_width(2),
        ))?;
    }
    chart.draw_series(LineSeries::new(pts.iter().copied(), BLACK.stroke_width(2)))?;
    chart.draw_series(pts.iter().map(|&p| Circle::new(p, 3, BLACK.filled())))?;
    root.present()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The embedded font loads and actually puts ink on the bitmap.
    #[test]
    fn embedded_font_draws_text() {
        assert!(font_registered());
        let (w, h) = (200, 60);
        let mut buf = vec![255u8; (w * h * 3) as usize];
        {
            let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
            root.draw_text(
                "u_s (m/s) 0.125",
                &(FONT, 20).into_font().color(&BLACK),
                (5, 20),
            )
            .unwrap();
            root.present().unwrap();
        }
        let dark = buf
            .chunks(3)
            .filter(|px| px.iter().all(|&c| c < 128))
            .count();
        assert!(dark > 100, "{dark} dark pixels");
    }
}
