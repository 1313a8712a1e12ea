//! The velocity field of a case against the reference's, on the drum's own scales.
//!
//! Each run's `field.csv` holds the time-averaged cells of the cross-section grid with their
//! centres in x/R, y/R and their mean velocity in u/(ωR), v/(ωR). Runs of one drum on one
//! sampling grid have the same cell centres, bit for bit; fields are compared only on the same
//! grid (same spacing and offset in x/R), never interpolated: a case on another grid (another
//! drum diameter, another `sampling.cell_size` relative to it) gets no field difference.
//!
//! - A case's field is the mean over its seeds of the cells every seed occupies.
//! - [`Field::relative_l2`]: over the cells both fields occupy, with weights w the mean of the
//!   two cells' solid fractions, `sqrt(Σ w |u_a − u_b|² / Σ w |u_b|²)`, u the velocity vector in
//!   units of ωR: 0 for a field against itself.
//! - [`Field::correlation`]: over the same cells and weights, the correlation coefficient of the
//!   two velocity fields, `Σ w (u_a − ū_a)·(u_b − ū_b) / sqrt(Σ w |u_a − ū_a|² Σ w |u_b − ū_b|²)`
//!   with ū the weighted mean vector: 1 for fields of the same pattern whatever their scale.
//! - [`Field::seed_spread`]: the same norm of the cell-wise sample standard deviation over the
//!   seeds (n − 1 in the denominator), against the mean field: the seed-to-seed spread that a
//!   difference is set against.

use std::collections::BTreeMap;
use std::path::Path;

use scree_analysis::{FieldCsvCell, read_field_csv};
use scree_core::Real;

/// Resolution of the keys that match cells by their centre in x/R, dimensionless.
const KEY_RESOLUTION: Real = 1e-6;

/// One cell: velocity in units of ωR and solid fraction, dimensionless.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Cell {
    u: Real,
    v: Real,
    solid_fraction: Real,
}

/// A time-averaged field on the x/R, y/R grid of its run: the occupied cells by centre.
#[derive(Debug, Clone, PartialEq)]
pub struct Field {
    /// Cells keyed by their centre in units of [`KEY_RESOLUTION`].
    cells: BTreeMap<(i64, i64), Cell>,
    /// Spacing of the cell centres along x/R, dimensionless (0 with fewer than two columns).
    spacing: Real,
}

fn key(x: Real) -> i64 {
    (x / KEY_RESOLUTION).round() as i64
}

impl Field {
    /// The field of a `field.csv`.
    pub fn read(path: &Path) -> std::io::Result<Self> {
        Ok(Self::from_cells(&read_field_csv(path)?))
    }

    /// The field of the rows of a `field.csv`.
    pub fn from_cells(rows: &[FieldCsvCell]) -> Self {
        let cells: BTreeMap<_, _> = rows
            .iter()
            .map(|r| {
                (
                    (key(r.x_over_r), key(r.y_over_r)),
                    Cell {
                        u: r.u_over_wr,
                        v: r.v_over_wr,
                        solid_fraction: r.solid_fraction,
                    },
                )
            })
            .collect();
        let mut columns: Vec<i64> = cells.keys().map(|k| k.0).collect();
        columns.dedup();
        let spacing = columns
            .windows(2)
            .map(|w| w[1] - w[0])
            .min()
            .map_or(0.0, |d| d as Real * KEY_RESOLUTION);
        Self { cells, spacing }
    }

    /// The occupied cells: centre (x/R, y/R), velocity (u, v)/(ωR) and solid fraction.
    pub fn cells(&self) -> impl Iterator<Item = ([Real; 2], [Real; 2], Real)> + '_ {
        self.cells.iter().map(|(k, c)| {
            (
                [k.0 as Real * KEY_RESOLUTION, k.1 as Real * KEY_RESOLUTION],
                [c.u, c.v],
                c.solid_fraction,
            )
        })
    }

    /// Spacing of the cell centres, in R.
    pub fn spacing(&self) -> Real {
        self.spacing
    }

    /// Whether `other` lies on the same grid: the same spacing, and cell centres at the same
    /// offset (to [`KEY_RESOLUTION`]).
    pub fn same_grid(&self, other: &Field) -> bool {
        let tolerance = 2.0 * KEY_RESOLUTION;
        let offset = |f: &Field| {
            f.cells.keys().next().map(|k| {
                let x = k.0 as Real * KEY_RESOLUTION;
                (x / f.spacing).rem_euclid(1.0) * f.spacing
            })
        };
        (self.spacing - other.spacing).abs() <= tolerance
            && self.spacing > 0.0
            && match (offset(self), offset(other)) {
                (Some(a), Some(b)) => {
                    let d = (a - b).abs();
                    d.min(self.spacing - d) <= tolerance
                }
                _ => false,
            }
    }

    /// The mean of `fields` (all on one grid) over the cells every one of them occupies;
    /// `None` for no fields or fields on different grids.
    pub fn mean(fields: &[Field]) -> Option<Field> {
        let first = fields.first()?;
        if !fields.iter().all(|f| f.same_grid(first)) {
            return None;
        }
        let n = fields.len() as Real;
        let cells = first
            .cells
            .keys()
            .filter_map(|k| {
                let all: Option<Vec<&Cell>> = fields.iter().map(|f| f.cells.get(k)).collect();
                let all = all?;
                let sum = |g: fn(&Cell) -> Real| all.iter().map(|c| g(c)).sum::<Real>() / n;
                Some((
                    *k,
                    Cell {
                        u: sum(|c| c.u),
                        v: sum(|c| c.v),
                        solid_fraction: sum(|c| c.solid_fraction),
                    },
                ))
            })
            .collect();
        Some(Field {
            cells,
            spacing: first.spacing,
        })
    }

    /// The relative L2 difference of this field from `reference` (see the module
    /// documentation), dimensionless; `None` on another grid, without common cells, or for a
    /// reference at rest.
    pub fn relative_l2(&self, reference: &Field) -> Option<Real> {
        let (num, den) =
            self.common(reference)?
                .into_iter()
                .fold((0.0, 0.0), |(num, den), (a, b, w)| {
                    (
                        num + w * ((a.u - b.u).powi(2) + (a.v - b.v).powi(2)),
                        den + w * (b.u.powi(2) + b.v.powi(2)),
                    )
                });
        (den > 0.0).then(|| (num / den).sqrt())
    }

    /// The common cells of this field and `reference` on one grid, with their weights (the mean
    /// of the two solid fractions); `None` on another grid.
    fn common<'a>(&'a self, reference: &'a Field) -> Option<Vec<(&'a Cell, &'a Cell, Real)>> {
        self.same_grid(reference).then(|| {
            self.cells
                .iter()
                .filter_map(|(k, a)| reference.cells.get(k).map(|b| (a, b)))
                .map(|(a, b)| (a, b, 0.5 * (a.solid_fraction + b.solid_fraction)))
                .collect()
        })
    }

    /// The correlation coefficient of this field's velocities with `reference`'s (see the
    /// module documentation), dimensionless in [−1, 1]; `None` on another grid, without common
    /// cells, or for a uniform field.
    pub fn correlation(&self, reference: &Field) -> Option<Real> {
        let cells = self.common(reference)?;
        let total: Real = cells.iter().map(|c| c.2).sum();
        if total <= 0.0 {
            return None;
        }
        let mean = |second: bool| {
            let (u, v) = cells.iter().fold((0.0, 0.0), |(u, v), c| {
                let cell = if second { c.1 } else { c.0 };
                (u + c.2 * cell.u, v + c.2 * cell.v)
            });
            (u / total, v / total)
        };
        let (ma, mb) = (mean(false), mean(true));
        let (mut ab, mut aa, mut bb) = (0.0, 0.0, 0.0);
        for (a, b, w) in &cells {
            let (da, db) = ((a.u - ma.0, a.v - ma.1), (b.u - mb.0, b.v - mb.1));
            ab += w * (da.0 * db.0 + da.1 * db.1);
            aa += w * (da.0 * da.0 + da.1 * da.1);
            bb += w * (db.0 * db.0 + db.1 * db.1);
        }
        (aa > 0.0 && bb > 0.0).then(|| ab / (aa * bb).sqrt())
    }

    /// The seed-to-seed spread of `fields` (one per seed, at least two, on one grid; see the
    /// module documentation), dimensionless; `None` for fewer than two fields or fields on
    /// different grids.
    pub fn seed_spread(fields: &[Field]) -> Option<Real> {
        if fields.len() < 2 {
            return None;
        }
        let mean = Field::mean(fields)?;
        let n = fields.len() as Real;
        let (num, den) = mean.cells.iter().fold((0.0, 0.0), |(num, den), (k, m)| {
            let variance = fields
                .iter()
                .map(|f| {
                    let c = &f.cells[k];
                    (c.u - m.u).powi(2) + (c.v - m.v).powi(2)
                })
                .sum::<Real>()
                / (n - 1.0);
            (
                num + m.solid_fraction * variance,
                den + m.solid_fraction * (m.u.powi(2) + m.v.powi(2)),
            )
        });
        (den > 0.0).then(|| (num / den).sqrt())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A field of cells of spacing h (in x/R) at the centres `at` (column, row indices), with
    /// velocity `u(i, j)`, `v = 0` and solid fraction `phi`.
    fn field(h: Real, at: &[(i32, i32)], u: impl Fn(i32, i32) -> Real, phi: Real) -> Field {
        let rows: Vec<FieldCsvCell> = at
            .iter()
            .map(|&(i, j)| FieldCsvCell {
                x_over_r: -1.0 + (i as Real + 0.5) * h,
                y_over_r: -1.0 + (j as Real + 0.5) * h,
                u_over_wr: u(i, j),
                v_over_wr: 0.0,
                count: 1.0,
                solid_fraction: phi,
            })
            .collect();
        Field::from_cells(&rows)
    }

    const CELLS: [(i32, i32); 4] = [(0, 0), (1, 0), (0, 1), (1, 1)];

    #[test]
    fn a_field_differs_from_itself_by_zero_and_from_a_scaled_copy_by_the_scale() {
        let a = field(0.05, &CELLS, |i, j| 1.0 + (i + j) as Real, 0.6);
        assert_eq!(a.relative_l2(&a), Some(0.0));
        let b = field(0.05, &CELLS, |i, j| 1.1 * (1.0 + (i + j) as Real), 0.6);
        let d = b.relative_l2(&a).unwrap();
        assert!((d - 0.1).abs() < 1e-12, "{d}");
    }

    #[test]
    fn the_correlation_is_one_for_a_scaled_copy_and_minus_one_for_a_reversed_one() {
        let a = field(0.05, &CELLS, |i, j| 1.0 + (i + 2 * j) as Real, 0.6);
        let scaled = field(
            0.05,
            &CELLS,
            |i, j| 0.3 * (1.0 + (i + 2 * j) as Real) + 2.0,
            0.6,
        );
        let reversed = field(0.05, &CELLS, |i, j| -(1.0 + (i + 2 * j) as Real), 0.6);
        assert!((scaled.correlation(&a).unwrap() - 1.0).abs() < 1e-12);
        assert!((reversed.correlation(&a).unwrap() + 1.0).abs() < 1e-12);
        // Two cells against two others in a 2 × 2 field: u = (1, 2, 3, 4) and (1, 2, 4, 3) have
        // Pearson r = 0.8 (deviations ±0.5, ±1.5: Σ da·db = 4, Σ da² = Σ db² = 5).
        let swapped = field(
            0.05,
            &CELLS,
            |i, j| [[1.0, 3.0], [2.0, 4.0]][i as usize][j as usize],
            0.6,
        );
        let crossed = field(
            0.05,
            &CELLS,
            |i, j| [[1.0, 4.0], [2.0, 3.0]][i as usize][j as usize],
            0.6,
        );
        assert!((crossed.correlation(&swapped).unwrap() - 0.8).abs() < 1e-12);
        let uniform = field(0.05, &CELLS, |_, _| 1.0, 0.6);
        assert_eq!(uniform.correlation(&a), None);
    }

    #[test]
    fn only_cells_both_occupy_count_weighted_by_solid_fraction() {
        let a = field(0.05, &CELLS, |_, _| 1.0, 0.5);
        // b lacks cell (1, 1) and differs by 1 in cell (0, 0) only.
        let b = field(
            0.05,
            &CELLS[..3],
            |i, j| if (i, j) == (0, 0) { 2.0 } else { 1.0 },
            0.5,
        );
        let d = b.relative_l2(&a).unwrap();
        assert!((d - (1.0 / 3.0 as Real).sqrt()).abs() < 1e-12, "{d}");
    }

    #[test]
    fn fields_on_other_grids_are_not_compared() {
        let a = field(0.05, &CELLS, |_, _| 1.0, 0.5);
        let coarser = field(0.06, &CELLS, |_, _| 1.0, 0.5);
        assert!(!a.same_grid(&coarser));
        assert_eq!(coarser.relative_l2(&a), None);
        assert_eq!(Field::mean(&[a.clone(), coarser]), None);
        assert!(a.same_grid(&field(0.05, &[(5, 7), (6, 7)], |_, _| 1.0, 0.5)));
    }

    #[test]
    fn the_seed_spread_is_the_norm_of_the_cellwise_sample_standard_deviation() {
        // Three seeds with u = 1 - s, 1, 1 + s in every cell: sample standard deviation s.
        let s = 0.03;
        let seeds: Vec<Field> = [-s, 0.0, s]
            .iter()
            .map(|&d| field(0.05, &CELLS, move |_, _| 1.0 + d, 0.6))
            .collect();
        let spread = Field::seed_spread(&seeds).unwrap();
        assert!((spread - s).abs() < 1e-12, "{spread}");
        assert_eq!(Field::seed_spread(&seeds[..1]), None);
        let mean = Field::mean(&seeds).unwrap();
        assert_eq!(mean.cells.len(), 4);
        assert!(mean.relative_l2(&seeds[1]).unwrap() < 1e-15);
    }
}
