//! Synthetic drum beds whose surface angle, flowing layer, flux and passive rotation are known
//! by construction; the analysis must recover them.

use std::collections::HashSet;
use std::path::PathBuf;

use scree_analysis::{
    AnalysisError, AnalysisSettings, CentreLine, FieldGrid, Kernel, analyse, analyse_full,
    fit_surface, flux_balance, plot_field_png, plot_profile_png, read_field_csv, write_field_csv,
    write_metrics_json, write_profile_csv,
};
use scree_core::{PI, ParticleInit, Particles, Real, Vec3};

const R: Real = 0.1; // drum radius, m
const CELL: Real = 0.004; // grid cell, m
const SPACING: Real = 0.0005; // lattice spacing, m
const RP: Real = 0.0002; // particle radius, m
const SLAB: (Real, Real) = (-0.00025, 0.00025); // analysed z slab, m
/// Lattice points lie within this radius, m; the N ≈ π·R_BED²/SPACING² points stand for a disc
/// of this radius (Gauss circle problem), so it is the bed's edge in the flux balance.
const R_BED: Real = R - 0.5 * SPACING;

/// The default analysis settings for the lattice's spheres.
fn settings() -> AnalysisSettings {
    AnalysisSettings::defaults_for(2.0 * RP)
}

/// Solid fraction of the lattice: one sphere per spacing² × slab length.
fn lattice_phi() -> Real {
    4.0 / 3.0 * PI * RP.powi(3) / (SPACING * SPACING * (SLAB.1 - SLAB.0))
}

/// A bed below the surface y = a + b·x in a drum turning at `omega` (rad/s): rigid rotation
/// below depth `h`, and in the top layer a linear streamwise profile from `u0` (downslope) at
/// the surface to the rigid value −|ω|(ρ0 + h) at depth h, where ρ0 is the distance from the
/// drum centre to the surface.
#[derive(Debug, Clone, Copy)]
struct Bed {
    slope: Real,
    rho0: Real,
    omega: Real,
    h: Real,
    u0: Real,
}

impl Bed {
    fn norm(&self) -> Real {
        (1.0 + self.slope * self.slope).sqrt()
    }
    fn intercept(&self) -> Real {
        -self.rho0 * self.norm()
    }
    /// Upslope speed of the rigid bed on the centre line at depth h, m/s.
    fn w(&self) -> Real {
        self.omega.abs() * (self.rho0 + self.h)
    }
    /// The surface speed that balances the flux across the centre line, m/s: the layer carries
    /// downslope φ·u0·d0/2 with d0 = h·u0/(u0 + W); upslope go φ·W·(h − d0)/2 in the layer and
    /// φ·|ω|·(R_BED² − (ρ0 + h)²)/2 in the rigid bed; equal when
    /// u0 = W + |ω|(R_BED² − (ρ0 + h)²)/h.
    fn balanced(slope: Real, rho0: Real, omega: Real, h: Real) -> Self {
        let mut bed = Self {
            slope,
            rho0,
            omega,
            h,
            u0: 0.0,
        };
        bed.u0 = bed.w() + omega.abs() * (R_BED * R_BED - (rho0 + h).powi(2)) / h;
        bed
    }
    /// Depth where the layer's velocity changes sign, m.
    fn zero_depth(&self) -> Real {
        self.h * self.u0 / (self.u0 + self.w())
    }
    /// Analytic downslope and upslope flux across the centre line, m²/s.
    fn fluxes(&self) -> (Real, Real) {
        let phi = lattice_phi();
        let d0 = self.zero_depth();
        let down = 0.5 * phi * self.u0 * d0;
        let up = 0.5 * phi * self.w() * (self.h - d0)
            + 0.5 * phi * self.omega.abs() * (R_BED * R_BED - (self.rho0 + self.h).powi(2));
        (down, up)
    }
    fn particles(&self, sign_of_velocity: Real) -> Particles {
        let (a, b, s) = (self.intercept(), self.slope, self.norm());
        let down = if b > 0.0 { -1.0 } else { 1.0 } * glam::DVec2::new(1.0, b) / s;
        let mut p = Particles::default();
        let n = (2.0 * R / SPACING).round() as usize;
        for j in 0..n {
            for i in 0..n {
                let x = -R + (i as Real + 0.5) * SPACING;
                let y = -R + (j as Real + 0.5) * SPACING;
                let depth = (a + b * x - y) / s;
                if depth <= 0.0 || (x * x + y * y).sqrt() > R_BED {
                    continue;
                }
                let vel = if depth >= self.h {
                    self.omega * glam::DVec2::new(-y, x)
                } else {
                    let us = self.u0 + (-self.w() - self.u0) * depth / self.h;
                    us * down
                };
                let vel = sign_of_velocity * vel;
                p.push(ParticleInit {
                    position: Vec3::new(x, y, 0.0),
                    velocity: Vec3::new(vel.x, vel.y, 0.0),
                    angular_velocity: Vec3::ZERO,
                    radius: RP,
                    density: 2500.0,
                });
            }
        }
        p
    }
    fn field(&self) -> FieldGrid {
        let mut f = FieldGrid::new(R, CELL);
        f.accumulate(&self.particles(1.0), SLAB);
        f
    }
}

/// 32° surface, centre 25 mm above it (≈ 35 % fill), 16 mm layer.
fn standard(omega: Real) -> Bed {
    let slope = omega.signum() * 32.0_f64.to_radians().tan();
    Bed::balanced(slope, 0.025, omega, 0.016)
}

fn out_dir(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn rolling_bed_metrics_match_construction() {
    for omega in [2.0, -2.0] {
        let bed = standard(omega);
        let field = bed.field();
        let a = analyse_full(&field, omega, R, 2.0 * RP, &settings()).unwrap();
        let m = a.metrics;
        let angle = bed.slope.abs().atan().to_degrees();
        assert!(
            (m.dynamic_angle_of_repose_deg - angle).abs() < 0.5,
            "ω {omega}: angle {} vs {angle}",
            m.dynamic_angle_of_repose_deg
        );
        assert_eq!(m.surface_slope.signum(), bed.slope.signum());
        assert!(
            (m.surface_intercept_m - bed.intercept()).abs() < 0.5 * CELL,
            "ω {omega}: intercept {} vs {}",
            m.surface_intercept_m,
            bed.intercept()
        );
        let d0 = bed.zero_depth();
        assert!(
            (m.flowing_layer_thickness_m - d0).abs() < CELL,
            "ω {omega}: layer {} vs {d0}",
            m.flowing_layer_thickness_m
        );
        assert!(
            (m.flowing_layer_thickness_diameters - m.flowing_layer_thickness_m / (2.0 * RP)).abs()
                < 1e-9
        );
        // The fastest sample sits at the surface, where the bilinear sample averages the top
        // half cell: within the velocity drop over one cell.
        let gradient = (bed.u0 + bed.w()) / bed.h;
        assert!(
            (m.max_surface_velocity_m_s - bed.u0).abs() < gradient * CELL,
            "ω {omega}: max u_s {} vs {}",
            m.max_surface_velocity_m_s,
            bed.u0
        );
        // Flux: balanced by construction, and each side equal to its analytic value. With the
        // layer only ≈ 4 cells thick, cell averaging and interpolation cost a few per cent.
        let (down, up) = bed.fluxes();
        assert!((down - up).abs() < 1e-12 * down);
        assert!(
            m.flux_balance_rel < 0.05,
            "ω {omega}: flux {} down vs {} up",
            m.flux_downslope,
            m.flux_upslope
        );
        assert!(
            (m.flux_downslope - down).abs() < 0.04 * down,
            "ω {omega}: down {} vs {down}",
            m.flux_downslope
        );
        assert!(
            (m.flux_upslope - up).abs() < 0.04 * up,
            "ω {omega}: up {} vs {up}",
            m.flux_upslope
        );
        // The deep bed rotates rigidly.
        let err = m.passive_solid_body_error.expect("passive cells");
        assert!(err < 1e-9, "ω {omega}: solid-body error {err}");
        assert!(m.passive_cells > 20, "ω {omega}: {} cells", m.passive_cells);
        // The centre line is perpendicular to the surface and passes through the centre.
        let t = a.line.downslope;
        assert!(t.dot(a.line.into_bed).abs() < 1e-12);
        assert!(t.y < 0.0 && a.line.into_bed.y < 0.0);
        assert!(a.line.surface_point.perp_dot(a.line.into_bed).abs() < 1e-12);
        // Samples along the line: downslope at the surface, upslope at depth.
        let deep = a
            .profile
            .filled()
            .filter(|p| p.depth > 2.0 * bed.h && p.depth < 0.05)
            .collect::<Vec<_>>();
        assert!(!deep.is_empty());
        for p in deep {
            let rho = p.x.hypot(p.y);
            assert!(
                (p.u_s + omega.abs() * rho).abs() < 1e-9,
                "rigid u_s {} at ρ {rho}",
                p.u_s
            );
        }
    }
}

#[test]
fn solid_body_error_sees_a_slipping_bed() {
    // The same bed, but the passive part turns at 90 % of the drum speed: error 0.1.
    let bed = standard(2.0);
    let mut p = bed.particles(1.0);
    let (a, b, s) = (bed.intercept(), bed.slope, bed.norm());
    for (pos, vel) in p.position.iter().zip(p.velocity.iter_mut()) {
        if (a + b * pos.x - pos.y) / s >= bed.h {
            vel.x *= 0.9;
            vel.y *= 0.9;
        }
    }
    let mut field = FieldGrid::new(R, CELL);
    field.accumulate(&p, SLAB);
    let fit = fit_surface(&field, 0.5).unwrap();
    let check = scree_analysis::solid_body_check(&field, &fit, 2.0, R, 3.0 * bed.h, 1.0)
        .expect("passive cells");
    assert!(
        (check.mean_relative_error - 0.1).abs() < 1e-9,
        "{}",
        check.mean_relative_error
    );
}

#[test]
fn passive_rotation_sees_a_bed_lagging_near_the_shell() {
    // The bed turns rigidly (ω = 2 rad/s), except the spheres within 10 mm of the shell, which
    // move at 80 % of the drum's speed: the profile shows 0.8 in the bins 0-10 mm deep (the
    // cells straddling 10 mm mix both), 1 deeper, and the overall ratio lies between.
    let bed = standard(2.0);
    let mut p = bed.particles(1.0);
    let (a, b, s) = (bed.intercept(), bed.slope, bed.norm());
    for (pos, vel) in p.position.iter().zip(p.velocity.iter_mut()) {
        if (a + b * pos.x - pos.y) / s >= bed.h && pos.x.hypot(pos.y) > R - 0.010 {
            vel.x *= 0.8;
            vel.y *= 0.8;
        }
    }
    let mut field = FieldGrid::new(R, CELL);
    field.accumulate(&p, SLAB);
    let fit = fit_surface(&field, 0.5).unwrap();
    let d = 0.002; // bins of 2 mm
    let (overall, profile) =
        scree_analysis::passive_rotation(&field, &fit, 2.0, R, 3.0 * bed.h, 1.0, d)
            .expect("passive cells");
    for bin in &profile {
        let depth = bin.depth_over_d * d;
        if depth < 0.006 {
            assert!((bin.speed_ratio - 0.8).abs() < 1e-9, "{bin:?}");
        } else if depth > 0.014 {
            assert!((bin.speed_ratio - 1.0).abs() < 1e-9, "{bin:?}");
        }
    }
    assert!(profile.iter().any(|b| b.depth_over_d * d > 0.014));
    assert!(overall > 0.8 && overall < 1.0, "{overall}");
}

#[test]
fn unbalanced_layer_is_reported() {
    // Surface speed 1.5 × the balancing one: the analytic fluxes no longer match.
    let mut bed = standard(2.0);
    bed.u0 *= 1.5;
    let (down, up) = bed.fluxes();
    let expected = (down - up).abs() / down.max(up);
    let field = bed.field();
    let fit = fit_surface(&field, 0.5).unwrap();
    let fb = flux_balance(&field, &CentreLine::from_fit(&fit)).unwrap();
    assert!(fb.downslope > fb.upslope);
    assert!(
        (fb.relative_difference - expected).abs() < 0.05,
        "{} vs {expected}",
        fb.relative_difference
    );
    assert!((fb.zero_velocity_depth - bed.zero_depth()).abs() < CELL);
}

#[test]
fn outputs_are_written() {
    let omega = 2.0;
    let bed = standard(omega);
    let particles = bed.particles(1.0);
    let mut field = FieldGrid::new(R, CELL);
    field.accumulate(&particles, SLAB);
    let a = analyse_full(&field, omega, R, 2.0 * RP, &settings()).unwrap();
    let dir = out_dir("outputs_are_written");

    // Field CSV: one row per occupied cell, counted here from the particle centres.
    let occupied: HashSet<(i64, i64)> = particles
        .position
        .iter()
        .map(|p| {
            (
                ((p.x + R) / CELL).floor() as i64,
                ((p.y + R) / CELL).floor() as i64,
            )
        })
        .collect();
    let csv = dir.join("field.csv");
    write_field_csv(&csv, &field, omega, R).unwrap();
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "x,y,u,v,speed,count,solid_fraction,x_over_r,y_over_r,u_over_wr,v_over_wr"
    );
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), occupied.len());
    assert!(rows.iter().all(|r| r.split(',').count() == 11));
    assert!(!dir.join("field.csv.tmp").exists());
    // It reads back cell for cell, in the drum's scales.
    let read = read_field_csv(&csv).unwrap();
    let filled: Vec<_> = field.cells().filter(|c| c.count > 0.0).collect();
    assert_eq!(read.len(), filled.len());
    for (r, c) in read.iter().zip(&filled) {
        assert_eq!((r.x_over_r, r.y_over_r), (c.x / R, c.y / R));
        assert_eq!(r.u_over_wr, c.u / (omega.abs() * R));
        assert_eq!((r.count, r.solid_fraction), (c.count, c.solid_fraction));
    }

    let prof = dir.join("profile.csv");
    write_profile_csv(&prof, &a.profile).unwrap();
    let text = std::fs::read_to_string(&prof).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next().unwrap(), "depth_m,u_s_m_s,solid_fraction");
    let rows = lines.count();
    // The bed along the centre line is R − ρ0 deep: about that many cells, plus the smeared
    // surface and wall samples.
    let cells_deep = ((R - bed.rho0) / CELL).round() as usize;
    assert!(
        rows >= cells_deep && rows <= cells_deep + 3,
        "{rows} vs {cells_deep}"
    );

    let json = dir.join("metrics.json");
    write_metrics_json(&json, &a.metrics).unwrap();
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert!(v["dynamic_angle_of_repose_deg"].as_f64().unwrap() > 31.5);
    assert!(v["passive_solid_body_error"].is_number());

    for (name, size) in [("field.png", (900, 900)), ("profile.png", (700, 500))] {
        let png = dir.join(name);
        let _ = std::fs::remove_file(&png);
        if name == "field.png" {
            plot_field_png(&png, &field, &a.fit, &a.line, R, omega).unwrap();
        } else {
            plot_profile_png(&png, &a.profile).unwrap();
        }
        let bytes = std::fs::read(&png).unwrap();
        assert!(bytes.len() > 1000, "{name}: {} bytes", bytes.len());
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{name}");
        let w = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
        let h = u32::from_be_bytes(bytes[20..24].try_into().unwrap());
        assert_eq!((w, h), size, "{name}");
    }
}

#[test]
fn opposite_snapshots_average_to_zero() {
    let bed = standard(2.0);
    let mut field = FieldGrid::new(R, CELL);
    let forward = bed.particles(1.0);
    field.accumulate(&forward, SLAB);
    field.accumulate(&bed.particles(-1.0), SLAB);
    assert_eq!(field.snapshots(), 2);
    let phi = lattice_phi();
    let per_cell = (CELL / SPACING).powi(2);
    let mut full = 0;
    for c in field.cells().filter(|c| c.count > 0.0) {
        assert!(c.u.abs() < 1e-12 && c.v.abs() < 1e-12 && c.speed < 1e-12);
        assert!(c.flux_x.abs() < 1e-12 && c.flux_y.abs() < 1e-12);
        // Each cell holds as many particles per snapshot as one snapshot put there.
        if (c.count - per_cell).abs() < 1e-12 {
            full += 1;
            assert!((c.solid_fraction - phi).abs() < 1e-12 * phi);
        }
    }
    assert!(full > 300, "{full} full cells");
    // One snapshot alone is not zero.
    let mut one = FieldGrid::new(R, CELL);
    one.accumulate(&forward, SLAB);
    assert!(one.cells().any(|c| c.speed > 0.1));
}

#[test]
fn slab_and_grid_limits_are_respected() {
    let mut p = Particles::default();
    // Inside; at z_hi (excluded); below z_lo; off the grid.
    for (z, x) in [(0.0, 0.0), (SLAB.1, 0.0), (SLAB.0 - 1e-4, 0.0), (0.0, 0.5)] {
        p.push(ParticleInit {
            position: Vec3::new(x, 0.001, z),
            velocity: Vec3::new(1.0, 2.0, 3.0),
            angular_velocity: Vec3::ZERO,
            radius: RP,
            density: 2500.0,
        });
    }
    let mut f = FieldGrid::new(R, CELL);
    f.accumulate(&p, SLAB);
    let filled: Vec<_> = f.cells().filter(|c| c.count > 0.0).collect();
    assert_eq!(filled.len(), 1);
    let c = filled[0];
    assert_eq!(c.count, 1.0);
    assert_eq!((c.u, c.v), (1.0, 2.0));
    assert!(c.x.abs() <= 0.5 * CELL + 1e-12 && (c.y - 0.001).abs() <= 0.5 * CELL + 1e-12);
    let vol = 4.0 / 3.0 * PI * RP.powi(3);
    assert!((c.solid_fraction - vol / (CELL * CELL * (SLAB.1 - SLAB.0))).abs() < 1e-12);
}

#[test]
fn empty_field_says_no_free_surface() {
    let mut f = FieldGrid::new(R, CELL);
    let e = analyse(&f, 2.0, R, 0.001, &settings()).unwrap_err();
    assert_eq!(e, AnalysisError::NoSnapshots);
    f.accumulate(&Particles::default(), SLAB);
    let e = analyse(&f, 2.0, R, 0.001, &settings()).unwrap_err();
    assert!(matches!(e, AnalysisError::NoFreeSurface { .. }));
    assert!(
        e.to_string()
            .starts_with("no free surface found: the bed is empty or the grid has no filled cells"),
        "{e}"
    );
    let e = analyse(&standard(2.0).field(), 2.0, -1.0, 0.001, &settings()).unwrap_err();
    assert!(matches!(e, AnalysisError::InvalidInput { .. }), "{e}");
}

#[test]
fn bed_at_rest_has_no_flowing_layer() {
    let mut bed = standard(2.0);
    bed.omega = 0.0;
    bed.u0 = 0.0;
    let e = analyse(&bed.field(), 2.0, R, 0.001, &settings()).unwrap_err();
    assert!(matches!(e, AnalysisError::NoFlowingLayer { .. }), "{e}");
}

/// Spheres of radius `r` (m) on a square lattice of `spacing` (m) filling the disc of radius
/// `extent` (m), all in the z slab, moving at `velocity` (m/s).
fn square_lattice(spacing: Real, r: Real, extent: Real, velocity: Vec3) -> Particles {
    let mut p = Particles::default();
    let n = (extent / spacing).ceil() as i64;
    for i in -n..=n {
        for j in -n..=n {
            let (x, y) = ((i as Real + 0.31) * spacing, (j as Real + 0.17) * spacing);
            if x.hypot(y) < extent {
                p.push(ParticleInit {
                    position: Vec3::new(x, y, 0.0),
                    velocity: velocity + Vec3::new(0.0, x, 0.0),
                    angular_velocity: Vec3::ZERO,
                    radius: r,
                    density: 2500.0,
                });
            }
        }
    }
    p
}

/// Coarse-graining puts every sphere's volume and momentum on the grid, and nothing else: the
/// grid's total solid volume is the spheres' volume, its total volume flux their Σ V·u, to
/// round-off, spheres at the grid's edge included.
#[test]
fn gaussian_coarse_graining_conserves_mass_and_momentum() {
    let (r, spacing): (Real, Real) = (0.0015, 0.0031);
    let grid_radius = 0.05;
    // The disc reaches past the grid's edge, where the kernel is cut by the grid.
    let p = square_lattice(spacing, r, grid_radius, Vec3::new(0.2, -0.1, 0.0));
    let mut field = FieldGrid::with_kernel(grid_radius, 0.003, Kernel::Gaussian { width: r });
    let slab = (-0.01, 0.01);
    field.accumulate(&p, slab);
    let cell_volume = field.cell_size().powi(2) * (slab.1 - slab.0);
    let (mut volume, mut flux) = (0.0, [0.0, 0.0]);
    for c in field.cells() {
        volume += c.solid_fraction * cell_volume;
        flux[0] += c.flux_x * cell_volume;
        flux[1] += c.flux_y * cell_volume;
    }
    // Spheres whose centre is on the grid (the grid reaches past grid_radius to whole cells).
    let half = 0.5 * field.cells_per_side() as Real * field.cell_size();
    let on_grid: Vec<usize> = (0..p.len())
        .filter(|&i| p.position[i].x.abs() < half && p.position[i].y.abs() < half)
        .collect();
    let v = 4.0 / 3.0 * PI * r.powi(3);
    let expected = on_grid.len() as Real * v;
    let expected_flux = on_grid.iter().fold([0.0, 0.0], |a, &i| {
        [a[0] + v * p.velocity[i].x, a[1] + v * p.velocity[i].y]
    });
    assert!(
        ((volume - expected) / expected).abs() < 1e-12,
        "{volume} vs {expected}"
    );
    for k in 0..2 {
        let scale = expected_flux[0].abs().max(expected_flux[1].abs());
        assert!(
            (flux[k] - expected_flux[k]).abs() < 1e-12 * scale,
            "flux {k}: {} vs {}",
            flux[k],
            expected_flux[k]
        );
    }
}

/// On a lattice whose spacing is not a whole number of cells, binning gives a solid fraction
/// that jumps from cell to cell by whole spheres; a Gaussian of width 0.77 spacings gives the
/// lattice's own solid fraction everywhere inside. The lattice sum of a whole Gaussian is flat
/// to 2·exp(−2π²σ²/s²) ≈ 2e-5 (Poisson summation); the cut-off at 3 widths adds a ripple of at
/// most the kernel's edge value times the spacing, g(3σ)·s = 0.0044 × 1.3 = 0.6 % per axis, so
/// the test allows 0.5 % (measured 0.14 %).
#[test]
fn gaussian_coarse_graining_recovers_the_solid_fraction_that_binning_quantises() {
    let (r, spacing, cell): (Real, Real, Real) = (0.0005, 0.0013, 0.001);
    let slab = (-0.001, 0.001);
    let phi = 4.0 / 3.0 * PI * r.powi(3) / (spacing * spacing * (slab.1 - slab.0));
    let p = square_lattice(spacing, r, 0.04, Vec3::ZERO);
    let inner = |c: &scree_analysis::FieldCell| c.x.hypot(c.y) < 0.03;
    let mut binned = FieldGrid::new(0.05, cell);
    binned.accumulate(&p, slab);
    let bins: Vec<Real> = binned
        .cells()
        .filter(inner)
        .map(|c| c.solid_fraction)
        .collect();
    let worst_bin = bins
        .iter()
        .map(|x| (x / phi - 1.0).abs())
        .fold(0.0, Real::max);
    assert!(
        worst_bin > 0.5,
        "binning should quantise: worst {worst_bin}"
    );
    let mut smooth = FieldGrid::with_kernel(0.05, cell, Kernel::Gaussian { width: 0.001 });
    smooth.accumulate(&p, slab);
    for c in smooth.cells().filter(inner) {
        assert!(
            (c.solid_fraction / phi - 1.0).abs() < 5e-3,
            "cell ({}, {}): {} vs {phi}",
            c.x,
            c.y,
            c.solid_fraction
        );
    }
}
