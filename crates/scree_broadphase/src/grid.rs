//! The uniform cell grid of one rebuild.

use rayon::prelude::*;
use scree_core::{Real, Vec3, Vec4, format_number};

use crate::PeriodicBox;

/// A uniform grid of `n[0] × n[1] × n[2]` cells, x fastest. On a periodic axis it spans the
/// period exactly (at least 3 cells); on an open axis it spans the bounding box of the finite
/// particle positions, and coordinates outside are clamped into the edge cells.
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
}

impl Grid {
    /// A grid of cells no smaller than `cell_min` (m) on every axis, with at most
    /// `max_cells` cells (cells are enlarged uniformly until it fits). Errors when a periodic
    /// axis holds fewer than 3 cells of `cell_min`.
    pub(crate) fn new(
        position: &[Vec4],
        cell_min: Real,
        periodic: &PeriodicBox,
        max_cells: usize,
    ) -> Result<Grid, String> {
        let (lo, hi) = bounding_box(position);
        let mut origin = [0.0; 3];
        let mut extent = [0.0; 3];
        let mut period = [None; 3];
        for a in 0..3 {
            match periodic.axes[a] {
                Some((l, h)) => {
                    origin[a] = l;
                    extent[a] = h - l;
                    period[a] = Some(h - l);
                    let cells = (extent[a] / cell_min).floor();
                    if cells.is_nan() || cells < 3.0 {
                        return Err(format!(
                            "scene.periodic: periodic axis {} has length {} m, which holds fewer \
                             than 3 broadphase cells of {} m (2 × largest radius + skin)",
                            ["x", "y", "z"][a],
                            format_number(extent[a]),
                            format_number(cell_min)
                        ));
                    }
                }
                None if lo[a] <= hi[a] => {
                    origin[a] = lo[a];
                    extent[a] = hi[a] - lo[a];
                }
                None => {}
            }
        }
        let cells_at = |scale: Real| -> [Real; 3] {
            std::array::from_fn(|a| {
                let k = (extent[a] / (cell_min * scale)).floor();
                let min = if period[a].is_some() { 3.0 } else { 1.0 };
                if k >= min { k } else { min }
            })
        };
        let mut scale = 1.0;
        let mut n = cells_at(scale);
        loop {
            let total = n[0] * n[1] * n[2];
            let at_min = (0..3).all(|a| n[a] <= if period[a].is_some() { 3.0 } else { 1.0 });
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
        Ok(Grid {
            origin,
            inv_w,
            n,
            period,
        })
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
        (c[2] * self.n[1] + c[1]) * self.n[0] + c[0]
    }

    /// Cell coordinates of linear index `cell`.
    pub(crate) fn coords(&self, cell: usize) -> [usize; 3] {
        let nx = self.n[0];
        let ny = self.n[1];
        [cell % nx, (cell / nx) % ny, cell / (nx * ny)]
    }

    /// The neighbour cells of coordinate `c` on axis `a` (itself and the adjacent ones, wrapped on
    /// a periodic axis) with the image displacement (m) to add to a partner found there; returns
    /// the entries and how many are valid.
    pub(crate) fn stencil(&self, a: usize, c: usize) -> ([(usize, Real); 3], usize) {
        let n = self.n[a];
        let mut out = [(0, 0.0); 3];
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
