//! The uniform cell grid of one rebuild.

use rayon::prelude::*;
use scree_core::{Real, Vec3, Vec4};

use crate::PeriodicBox;

/// A uniform grid of `n[0] × n[1] × n[2]` cells, numbered with the axis of fewest cells fastest
/// and the axis of most cells slowest (ties in x, y, z order). On a periodic axis it spans the
/// period exactly; on an open axis it spans the bounding box of the finite particle positions,
/// and coordinates outside are clamped into the edge cells.
///
/// A periodic axis of 3 or more cells takes each pair's image shift from the stencil offset. A
/// *short* periodic axis (1 or 2 cells, a period below three cell edges) visits each of its cells
/// once and takes the shift from the minimum image of the pair's separation instead
/// ([`Grid::min_image`]): with 2 cells, cell +1 and cell −1 are the same cell, and with 1 cell
/// both are the cell itself.
#[derive(Debug, Clone)]
pub(crate) struct Grid {
    /// Lower corner, m.
    origin: [Real; 3],
    /// 1 / cell edge, 1/m.
    inv_w: [Real; 3],
    /// Cells per axis.
    pub(crate) n: [usize; 3],
    /// Period per axis, m (`None` on open axes).
    pub(crate) period: [Option<Real>; 3],
    /// Step of the linear cell index per cell along each axis. With the longest axis slowest,
    /// the cells adjacent to a cell lie within ± the product of the two shorter axes' counts,
    /// so the particles, pairs and loads a cell's contacts touch stay close in memory after a
    /// re-sort (a drum's bed is thin along its axis: numbered along it first, the base drum's
    /// neighbour cells, in a grid of 37 × 34 × 6, lie within ±6·34 cells instead of ±37·34).
    stride: [usize; 3],
}

impl Grid {
    /// A grid of cells no smaller than `cell_min` (m) on every axis, with at most
    /// `max_cells` cells (cells are enlarged uniformly until it fits, keeping at least 3 cells
    /// on a periodic axis that holds 3). A periodic axis shorter than `cell_min` still gets one
    /// cell: every pair is then listed once, with its minimum image.
    pub(crate) fn new(
        position: &[Vec4],
        cell_min: Real,
        periodic: &PeriodicBox,
        max_cells: usize,
    ) -> Grid {
        let (lo, hi) = bounding_box(position);
        let mut origin = [0.0; 3];
        let mut extent = [0.0; 3];
        let mut period = [None; 3];
        for a in 0..3 {
            match periodic.bounds(a) {
                Some((l, h)) => {
                    origin[a] = l;
                    extent[a] = h - l;
                    period[a] = Some(h - l);
                }
                None if lo[a] <= hi[a] => {
                    origin[a] = lo[a];
                    extent[a] = hi[a] - lo[a];
                }
                None => {}
            }
        }
        // Fewest cells per axis: 1, or on a periodic axis as many as fit, up to 3 (NaN gives 1).
        let fewest: [Real; 3] = std::array::from_fn(|a| {
            let fit = period[a].map_or(1.0, |p| (p / cell_min).floor());
            if fit >= 3.0 {
                3.0
            } else if fit >= 1.0 {
                fit
            } else {
                1.0
            }
        });
        let cells_at = |scale: Real| -> [Real; 3] {
            std::array::from_fn(|a| {
                let k = (extent[a] / (cell_min * scale)).floor();
                if k >= fewest[a] { k } else { fewest[a] }
            })
        };
        let mut scale = 1.0;
        let mut n = cells_at(scale);
        loop {
            let total = n[0] * n[1] * n[2];
            let at_min = (0..3).all(|a| n[a] <= fewest[a]);
            if total <= max_cells as Real || at_min {
                break;
            }
            scale *= (total / max_cells as Real).cbrt().max(1.05);
            n = cells_at(scale);
        }
        let n: [usize; 3] = n.map(|k| k as usize);
        let inv_w = std::array::from_fn(|a| {
            let w = if period[a].is_some() {
                extent[a] / n[a] as Real
            } else {
                (extent[a] / n[a] as Real).max(cell_min * scale)
            };
            1.0 / w
        });
        Grid {
            origin,
            inv_w,
            n,
            period,
            stride: strides(n),
        }
    }

    /// Number of cells.
    pub(crate) fn count(&self) -> usize {
        self.n[0] * self.n[1] * self.n[2]
    }

    /// Linear index of the cell holding `x` (m); out-of-range and non-finite coordinates are
    /// clamped into the grid.
    pub(crate) fn cell_of(&self, x: Vec3) -> usize {
        let x = x.to_array();
        let c: [usize; 3] = std::array::from_fn(|a| {
            // `as usize` saturates: negative and NaN give 0.
            let t = ((x[a] - self.origin[a]) * self.inv_w[a]).floor() as usize;
            t.min(self.n[a] - 1)
        });
        self.index(c)
    }

    /// Linear index of the cell with coordinates `c`.
    pub(crate) fn index(&self, c: [usize; 3]) -> usize {
        c[0] * self.stride[0] + c[1] * self.stride[1] + c[2] * self.stride[2]
    }

    /// An axis whose neighbouring cells have consecutive indices: the one of fewest cells, or,
    /// when that axis has a single cell, the first axis of stride 1.
    pub(crate) fn fastest_axis(&self) -> usize {
        (0..3).position(|a| self.stride[a] == 1).unwrap_or(0)
    }

    /// Cell coordinates of linear index `cell`.
    pub(crate) fn coords(&self, cell: usize) -> [usize; 3] {
        std::array::from_fn(|a| (cell / self.stride[a]) % self.n[a])
    }

    /// Period of axis `a` when it is a short periodic axis (fewer than 3 cells), m.
    fn short_period(&self, a: usize) -> Option<Real> {
        self.period[a].filter(|_| self.n[a] < 3)
    }

    /// True when some periodic axis is short, so that pairs need [`Grid::min_image`].
    pub(crate) fn has_short_axis(&self) -> bool {
        (0..3).any(|a| self.short_period(a).is_some())
    }

    /// `shift` (m) with its component on every short periodic axis of period `L` replaced by the
    /// minimum image of the separation `d = x_i − x_j` (m): `L` when `d > L/2`, `−L` when
    /// `d < −L/2`, else 0, so that `x_i − (x_j + shift)` lies within half a period there.
    pub(crate) fn min_image(&self, d: Vec3, shift: Vec3) -> Vec3 {
        let mut out = shift.to_array();
        for (a, s) in out.iter_mut().enumerate() {
            if let Some(p) = self.short_period(a) {
                *s = if d[a] > 0.5 * p {
                    p
                } else if d[a] < -0.5 * p {
                    -p
                } else {
                    0.0
                };
            }
        }
        Vec3::from_array(out)
    }

    /// The distinct neighbour cells of coordinate `c` on axis `a` (itself and the adjacent ones,
    /// wrapped on a periodic axis) with the image displacement (m) to add to a partner found
    /// there (zero on a short periodic axis, whose shift comes from [`Grid::min_image`]); returns
    /// the entries and how many are valid.
    pub(crate) fn stencil(&self, a: usize, c: usize) -> ([(usize, Real); 3], usize) {
        let n = self.n[a];
        let mut out = [(0, 0.0); 3];
        if self.short_period(a).is_some() {
            for (k, e) in out.iter_mut().take(n).enumerate() {
                *e = (k, 0.0);
            }
            return (out, n);
        }
        let mut k = 0;
        for d in [-1isize, 0, 1] {
            let t = c as isize + d;
            if t >= 0 && (t as usize) < n {
                out[k] = (t as usize, 0.0);
                k += 1;
            } else if let Some(p) = self.period[a] {
                out[k] = if t < 0 { (n - 1, -p) } else { (0, p) };
                k += 1;
            }
        }
        (out, k)
    }
}

/// The index steps of a grid of `n` cells per axis: the axis of fewest cells fastest, the axis
/// of most cells slowest, ties in axis order.
fn strides(n: [usize; 3]) -> [usize; 3] {
    let mut axes = [0, 1, 2];
    axes.sort_by_key(|&a| (n[a], a));
    let mut stride = [0; 3];
    let mut step = 1;
    for a in axes {
        stride[a] = step;
        step *= n[a];
    }
    stride
}

/// Componentwise bounding box of the finite particle centres, m; `lo > hi` when there is none.
fn bounding_box(position: &[Vec4]) -> ([Real; 3], [Real; 3]) {
    let empty = ([Real::INFINITY; 3], [Real::NEG_INFINITY; 3]);
    // min/max are exact, so the reduction order does not change the result.
    position
        .par_iter()
        .fold(
            || empty,
            |(mut lo, mut hi), p| {
                let x = p.truncate().to_array();
                for a in 0..3 {
                    if x[a].is_finite() {
                        lo[a] = lo[a].min(x[a]);
                        hi[a] = hi[a].max(x[a]);
                    }
                }
                (lo, hi)
            },
        )
        .reduce(
            || empty,
            |(l1, h1), (l2, h2)| {
                (
                    std::array::from_fn(|a| l1[a].min(l2[a])),
                    std::array::from_fn(|a| h1[a].max(h2[a])),
                )
            },
        )
}
