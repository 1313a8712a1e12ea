//! Time-averaged cross-section field on a square grid in the x–y plane, binned or
//! coarse-grained.

use glam::DVec2;
use scree_core::{PI, Particles, Real};
use serde::{Deserialize, Serialize};

use crate::stat::median;

/// How a particle's count, volume and momentum spread over the cells of a [`FieldGrid`].
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(tag = "kernel", rename_all = "snake_case")]
pub enum Kernel {
    /// All of it in the cell of the particle's centre: a solid fraction that moves in steps of
    /// one sphere per cell.
    #[default]
    Bin,
    /// Coarse-graining (as MercuryCG, Weinhart et al. 2012) with a Gaussian of standard
    /// deviation `width` (m) in the x–y plane, cut off at [`GAUSSIAN_CUTOFF_WIDTHS`] widths: each
    /// cell takes the Gaussian's integral over its square (exact, through the error function),
    /// renormalised over the cells the cut-off kernel reaches on the grid, so that every particle
    /// adds exactly its own count, volume and momentum to the grid.
    Gaussian {
        /// Standard deviation of the kernel, m.
        width: Real,
    },
}

/// Cut-off of the Gaussian kernel, in widths (standard deviations): 3, where MercuryCG cuts it.
pub const GAUSSIAN_CUTOFF_WIDTHS: Real = 3.0;

impl Kernel {
    /// Weights of the cells of one grid axis for a particle at coordinate `x` (m): pushes
    /// `(cell index, weight)` into `out` for every cell the kernel reaches, with weights summing
    /// to one over the cells on the grid (none when it reaches no cell). `origin` is the grid's
    /// lower edge, `cell` the cell edge, `n` the cells on the axis.
    fn axis_weights(
        self,
        x: Real,
        origin: Real,
        cell: Real,
        n: usize,
        out: &mut Vec<(usize, Real)>,
    ) {
        out.clear();
        match self {
            Self::Bin => {
                let f = ((x - origin) / cell).floor();
                if f >= 0.0 && f < n as Real {
                    out.push((f as usize, 1.0));
                }
            }
            Self::Gaussian { width } => {
                let reach = GAUSSIAN_CUTOFF_WIDTHS * width;
                let lo = (((x - reach - origin) / cell).floor().max(0.0)) as usize;
                let hi = ((x + reach - origin) / cell).floor().min(n as Real - 1.0);
                if hi < 0.0 || lo >= n {
                    return;
                }
                // Normal CDF of the cut-off kernel at a cell edge.
                let cdf = |edge: Real| {
                    let t = (edge - x).clamp(-reach, reach) / (width * std::f64::consts::SQRT_2);
                    0.5 * libm::erf(t)
                };
                let mut total = 0.0;
                for i in lo..=hi as usize {
                    let a = origin + i as Real * cell;
                    let w = cdf(a + cell) - cdf(a);
                    if w > 0.0 {
                        out.push((i, w));
                        total += w;
                    }
                }
                if total > 0.0 {
                    for (_, w) in out.iter_mut() {
                        *w /= total;
                    }
                } else {
                    out.clear();
                }
            }
        }
    }
}

/// Time-averaged cross-section field of a drum: a square grid of `n × n` cells of edge `cell` (m)
/// covering at least [−R, R]² in the x–y plane, centred on the drum axis (x = y = 0).
///
/// Each snapshot ([`FieldGrid::accumulate`]) spreads every particle whose centre z lies in the
/// analysed slab over the cells its [`Kernel`] reaches (or bins it into the cell of its centre);
/// the derived quantities ([`FieldGrid::cells`]) are averages over all snapshots. The grid
/// half-width `radius` is taken as the drum radius by the free-surface detection (surface points
/// within one cell of the wall are discarded there).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FieldGrid {
    radius: Real,
    cell: Real,
    n: usize,
    origin: Real,
    snapshots: usize,
    /// How particles spread over cells (grids saved before kernels existed were binned).
    #[serde(default)]
    kernel: Kernel,
    /// Particles binned, summed over snapshots (dimensionless).
    count: Vec<Real>,
    /// Σ u, Σ v over binned particles, m/s.
    sum_vel: Vec<DVec2>,
    /// Σ x, Σ y of binned particle centres, m.
    sum_pos: Vec<DVec2>,
    /// Σ solid volume / (cell area × slab length), i.e. solid fraction summed over snapshots.
    sum_phi: Vec<Real>,
    /// Σ V·u / (cell area × slab length): solid volume flux density summed over snapshots, m/s.
    sum_flux: Vec<DVec2>,
}

/// One cell of a [`FieldGrid`], averaged over all snapshots.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FieldCell {
    /// Column index (along x), 0-based.
    pub ix: usize,
    /// Row index (along y), 0-based.
    pub iy: usize,
    /// Cell centre x, m.
    pub x: Real,
    /// Cell centre y, m.
    pub y: Real,
    /// Mean x of the binned particle centres, m (the cell centre when the cell is empty).
    pub mean_x: Real,
    /// Mean y of the binned particle centres, m (the cell centre when the cell is empty).
    pub mean_y: Real,
    /// Count-weighted mean velocity x, m/s (0 when empty).
    pub u: Real,
    /// Count-weighted mean velocity y, m/s (0 when empty).
    pub v: Real,
    /// Magnitude of the mean velocity √(u² + v²), m/s.
    pub speed: Real,
    /// Mean number of particles per snapshot, kernel-weighted (dimensionless).
    pub count: Real,
    /// Mean solid fraction: solid volume per snapshot / (cell area × slab length) (dimensionless).
    pub solid_fraction: Real,
    /// Mean solid volume flux density Σ V·u / (cell area × slab length), x component, m/s.
    pub flux_x: Real,
    /// Mean solid volume flux density, y component, m/s.
    pub flux_y: Real,
}

/// Bilinear interpolation of the per-snapshot sums at a point (internal).
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct FieldSample {
    /// Mean particles per snapshot (interpolated).
    pub count: Real,
    /// Interpolated Σu per snapshot, m/s.
    pub sum_vel: DVec2,
    /// Interpolated solid fraction.
    pub phi: Real,
    /// Interpolated solid volume flux density, m/s.
    pub flux: DVec2,
}

impl FieldSample {
    /// Count-weighted mean velocity, m/s (zero when empty).
    pub fn velocity(&self) -> DVec2 {
        if self.count > 0.0 {
            self.sum_vel / self.count
        } else {
            DVec2::ZERO
        }
    }
}

/// Cells per side of a grid of cells of edge `cell` (m) covering [−radius, radius] (m):
/// ⌈2·radius/cell⌉, at least 1 (a ratio within 1e-9 above a whole number counts as that number).
fn cells_per_side(radius: Real, cell: Real) -> usize {
    ((2.0 * radius / cell) - 1e-9).ceil().max(1.0) as usize
}

impl FieldGrid {
    /// Checks that the accumulators match the grid (as a restored checkpoint must): `n × n`
    /// cells in every array, positive finite radius and cell size. Returns what disagrees.
    pub fn check_consistent(&self) -> Result<(), String> {
        let cells = self.n * self.n;
        let lengths = [
            self.count.len(),
            self.sum_vel.len(),
            self.sum_pos.len(),
            self.sum_phi.len(),
            self.sum_flux.len(),
        ];
        if !(self.radius.is_finite()
            && self.radius > 0.0
            && self.cell.is_finite()
            && self.cell > 0.0)
        {
            return Err(format!(
                "grid radius {} m, cell {} m",
                self.radius, self.cell
            ));
        }
        if self.n != cells_per_side(self.radius, self.cell) || lengths.iter().any(|&l| l != cells) {
            return Err(format!(
                "{} cells per side but arrays of {lengths:?} entries",
                self.n
            ));
        }
        Ok(())
    }

    /// An empty binning grid of cells of edge `cell` (m) covering [−radius, radius]² (m); the
    /// cell count per side is ⌈2·radius/cell⌉, centred on the origin, so the grid may reach
    /// slightly past the drum. Panics unless `radius` and `cell` are positive and finite.
    pub fn new(radius: Real, cell: Real) -> Self {
        Self::with_kernel(radius, cell, Kernel::Bin)
    }

    /// [`FieldGrid::new`] with particles spread by `kernel`. Panics unless `radius`, `cell` and
    /// a Gaussian's width are positive and finite.
    pub fn with_kernel(radius: Real, cell: Real, kernel: Kernel) -> Self {
        if let Kernel::Gaussian { width } = kernel {
            assert!(
                width.is_finite() && width > 0.0,
                "FieldGrid kernel width must be positive (m), got {width}"
            );
        }
        assert!(
            radius.is_finite() && radius > 0.0,
            "FieldGrid radius must be positive (m), got {radius}"
        );
        assert!(
            cell.is_finite() && cell > 0.0,
            "FieldGrid cell size must be positive (m), got {cell}"
        );
        let n = cells_per_side(radius, cell);
        let cells = n * n;
        Self {
            radius,
            cell,
            n,
            origin: -0.5 * n as Real * cell,
            snapshots: 0,
            kernel,
            count: vec![0.0; cells],
            sum_vel: vec![DVec2::ZERO; cells],
            sum_pos: vec![DVec2::ZERO; cells],
            sum_phi: vec![0.0; cells],
            sum_flux: vec![DVec2::ZERO; cells],
        }
    }

    /// An empty grid of the same geometry and kernel.
    pub fn empty_like(&self) -> Self {
        Self::with_kernel(self.radius, self.cell, self.kernel)
    }

    /// How particles spread over the cells.
    pub fn kernel(&self) -> Kernel {
        self.kernel
    }

    /// Adds the sums of `other`, a grid of the same geometry and kernel, snapshots included.
    /// Panics when the geometries differ.
    pub fn merge(&mut self, other: &Self) {
        assert!(
            self.n == other.n && self.cell == other.cell && self.kernel == other.kernel,
            "FieldGrid::merge: grids differ"
        );
        for k in 0..self.count.len() {
            self.count[k] += other.count[k];
            self.sum_vel[k] += other.sum_vel[k];
            self.sum_pos[k] += other.sum_pos[k];
            self.sum_phi[k] += other.sum_phi[k];
            self.sum_flux[k] += other.sum_flux[k];
        }
        self.snapshots += other.snapshots;
    }

    /// Grid half-width as given to [`FieldGrid::new`], taken as the drum radius, m.
    pub fn radius(&self) -> Real {
        self.radius
    }

    /// Cell edge, m.
    pub fn cell_size(&self) -> Real {
        self.cell
    }

    /// Cells per side (the grid has `n × n` cells).
    pub fn cells_per_side(&self) -> usize {
        self.n
    }

    /// Number of snapshots accumulated so far.
    pub fn snapshots(&self) -> usize {
        self.snapshots
    }

    /// Centre of cell (`ix`, `iy`), m.
    pub fn cell_centre(&self, ix: usize, iy: usize) -> DVec2 {
        DVec2::new(
            self.origin + (ix as Real + 0.5) * self.cell,
            self.origin + (iy as Real + 0.5) * self.cell,
        )
    }

    /// Cell (`ix`, `iy`) containing the point (`x`, `y`) in m, or `None` outside the grid.
    pub fn cell_of(&self, x: Real, y: Real) -> Option<(usize, usize)> {
        let fx = ((x - self.origin) / self.cell).floor();
        let fy = ((y - self.origin) / self.cell).floor();
        let n = self.n as Real;
        (fx >= 0.0 && fy >= 0.0 && fx < n && fy < n).then_some((fx as usize, fy as usize))
    }

    /// Adds one snapshot: every particle whose centre z (m) lies in `z_range` = (z_lo, z_hi)
    /// (half-open, z_lo ≤ z < z_hi) adds to each cell its kernel reaches (with [`Kernel::Bin`],
    /// the cell of its centre when on the grid), times the cell's weight, its count, velocity
    /// (x, y), centre and solid volume 4/3·π·r³ divided by (cell area × (z_hi − z_lo)). The
    /// snapshot counter grows by one even when no particle falls in the slab. Panics unless
    /// z_hi > z_lo.
    pub fn accumulate(&mut self, particles: &Particles, z_range: (Real, Real)) {
        self.add_snapshot(particles, z_range, |z| z);
    }

    /// As [`FieldGrid::accumulate`] for an axis periodic over `z_range` (m): each centre's z is
    /// first wrapped into the period, so particles that drifted past a periodic boundary since
    /// the last neighbour-list rebuild still count. Panics unless z_hi > z_lo.
    pub fn accumulate_periodic(&mut self, particles: &Particles, z_range: (Real, Real)) {
        let (z_lo, z_hi) = z_range;
        self.add_snapshot(particles, z_range, |z| {
            z_lo + (z - z_lo).rem_euclid(z_hi - z_lo)
        });
    }

    fn add_snapshot(
        &mut self,
        particles: &Particles,
        z_range: (Real, Real),
        wrap: impl Fn(Real) -> Real,
    ) {
        let (z_lo, z_hi) = z_range;
        assert!(
            z_hi > z_lo,
            "FieldGrid::accumulate: z_range must have z_hi > z_lo (m), got {z_range:?}"
        );
        let cell_volume = self.cell * self.cell * (z_hi - z_lo);
        let (mut wx, mut wy) = (Vec::new(), Vec::new());
        for (p, v) in particles.position.iter().zip(&particles.velocity) {
            let z = wrap(p.z);
            // Kinematic spheres (1/m = 0: a rough shell's glued layer) are walls, not flow.
            if v.w == 0.0 || !(z >= z_lo && z < z_hi) {
                continue;
            }
            self.kernel
                .axis_weights(p.x, self.origin, self.cell, self.n, &mut wx);
            self.kernel
                .axis_weights(p.y, self.origin, self.cell, self.n, &mut wy);
            let vel = DVec2::new(v.x, v.y);
            let pos = DVec2::new(p.x, p.y);
            let phi = 4.0 / 3.0 * PI * p.w.powi(3) / cell_volume;
            for &(iy, w_y) in &wy {
                for &(ix, w_x) in &wx {
                    let (k, w) = (iy * self.n + ix, w_x * w_y);
                    self.count[k] += w;
                    self.sum_vel[k] += w * vel;
                    self.sum_pos[k] += w * pos;
                    self.sum_phi[k] += w * phi;
                    self.sum_flux[k] += w * phi * vel;
                }
            }
        }
        self.snapshots += 1;
    }

    /// Averaged cell (`ix`, `iy`); all averages are 0 before the first snapshot. Panics when the
    /// index is off the grid.
    pub fn cell(&self, ix: usize, iy: usize) -> FieldCell {
        assert!(ix < self.n && iy < self.n, "cell index off the grid");
        let k = iy * self.n + ix;
        let c = self.cell_centre(ix, iy);
        let s = self.snapshots.max(1) as Real;
        let total = self.count[k];
        let (vel, mean) = if total > 0.0 {
            (self.sum_vel[k] / total, self.sum_pos[k] / total)
        } else {
            (DVec2::ZERO, c)
        };
        let flux = self.sum_flux[k] / s;
        FieldCell {
            ix,
            iy,
            x: c.x,
            y: c.y,
            mean_x: mean.x,
            mean_y: mean.y,
            u: vel.x,
            v: vel.y,
            speed: vel.length(),
            count: total / s,
            solid_fraction: self.sum_phi[k] / s,
            flux_x: flux.x,
            flux_y: flux.y,
        }
    }

    /// All cells, row by row (iy outer, ix inner), averaged over the snapshots.
    pub fn cells(&self) -> impl Iterator<Item = FieldCell> + '_ {
        (0..self.n).flat_map(move |iy| (0..self.n).map(move |ix| self.cell(ix, iy)))
    }

    /// Bulk solid fraction (dimensionless): the median solid fraction of the cells whose solid
    /// fraction is at least half the median of all cells holding any particle, so that the
    /// partly covered cells at the bed's edge (many, with a coarse-graining kernel) do not pull
    /// it down; `None` when no cell holds a particle.
    pub fn median_filled_solid_fraction(&self) -> Option<Real> {
        let first = median(
            self.cells()
                .filter(|c| c.count > 0.0)
                .map(|c| c.solid_fraction),
        )?;
        median(
            self.cells()
                .filter(|c| c.count > 0.0 && c.solid_fraction >= 0.5 * first)
                .map(|c| c.solid_fraction),
        )
    }

    /// Median mean count per snapshot of the cells that hold any particle, or `None`.
    pub fn median_filled_count(&self) -> Option<Real> {
        median(self.cells().filter(|c| c.count > 0.0).map(|c| c.count))
    }

    /// Bilinear interpolation between the four nearest cell centres of the per-snapshot sums;
    /// cells off the grid count as empty.
    pub(crate) fn sample(&self, p: DVec2) -> FieldSample {
        let s = self.snapshots.max(1) as Real;
        let fx = (p.x - self.origin) / self.cell - 0.5;
        let fy = (p.y - self.origin) / self.cell - 0.5;
        let (i0, j0) = (fx.floor(), fy.floor());
        let (tx, ty) = (fx - i0, fy - j0);
        let mut out = FieldSample::default();
        for (di, wx) in [(0.0, 1.0 - tx), (1.0, tx)] {
            for (dj, wy) in [(0.0, 1.0 - ty), (1.0, ty)] {
                let (i, j) = (i0 + di, j0 + dj);
                let w = wx * wy;
                if w <= 0.0 || i < 0.0 || j < 0.0 || i >= self.n as Real || j >= self.n as Real {
                    continue;
                }
                let k = j as usize * self.n + i as usize;
                out.count += w * self.count[k];
                out.sum_vel += w * self.sum_vel[k];
                out.phi += w * self.sum_phi[k];
                out.flux += w * self.sum_flux[k];
            }
        }
        out.count /= s;
        out.sum_vel /= s;
        out.phi /= s;
        out.flux /= s;
        out
    }

    /// Mean of [`FieldGrid::sample`] over `points` (m); the default sample when there are none.
    pub(crate) fn sample_mean(&self, points: impl Iterator<Item = DVec2>) -> FieldSample {
        let mut out = FieldSample::default();
        let mut n = 0usize;
        for p in points {
            let s = self.sample(p);
            out.count += s.count;
            out.sum_vel += s.sum_vel;
            out.phi += s.phi;
            out.flux += s.flux;
            n += 1;
        }
        if n > 1 {
            let k = 1.0 / n as Real;
            out.count *= k;
            out.sum_vel *= k;
            out.phi *= k;
            out.flux *= k;
        }
        out
    }
}
