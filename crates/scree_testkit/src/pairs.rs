//! Brute-force neighbour pairs: the O(N²) reference that the cell list is checked against.

use std::collections::BTreeMap;

use scree_core::{Particles, Real, Vec3};

/// Slots `i` and `j` keyed as [`brute_force_pairs`] keys a pair, by the stable ids `id`: (smaller
/// id, larger id), with the sign (±1) that turns a vector seen from slot `i` (an image shift, a
/// tangential displacement) into the same vector seen from the smaller id.
pub fn by_ids(id: &[u32], i: usize, j: usize) -> ((u32, u32), Real) {
    if id[i] < id[j] {
        ((id[i], id[j]), 1.0)
    } else {
        ((id[j], id[i]), -1.0)
    }
}

/// Per axis with a period `l` (m), the image shift among `−l`, 0 and `l` (m) that brings `xj`
/// nearest to `xi` (m); 0 on open axes (`None`).
pub fn min_image_shift(xi: Vec3, xj: Vec3, period: [Option<Real>; 3]) -> Vec3 {
    Vec3::from_array(std::array::from_fn(|a| match period[a] {
        None => 0.0,
        Some(l) => [-l, 0.0, l]
            .into_iter()
            .min_by(|s, t| {
                let ds = (xi[a] - (xj[a] + s)).abs();
                let dt = (xi[a] - (xj[a] + t)).abs();
                ds.total_cmp(&dt)
            })
            .unwrap_or(0.0),
    }))
}

/// Every pair of `particles` whose centre distance under the minimum image is below
/// `r_i + r_j + extra` (`extra` in m; `period` per axis in m, `None` for an open axis), keyed by
/// (smaller stable id, larger stable id), with the image shift (m) to add to the centre of the
/// larger id. Centres must lie within one period of each other on periodic axes.
pub fn brute_force_pairs(
    particles: &Particles,
    extra: Real,
    period: [Option<Real>; 3],
) -> BTreeMap<(u32, u32), Vec3> {
    let (x, id) = (&particles.position, &particles.id);
    let mut out = BTreeMap::new();
    for a in 0..x.len() {
        for b in 0..x.len() {
            if id[a] >= id[b] {
                continue;
            }
            let (xa, xb) = (x[a].truncate(), x[b].truncate());
            let shift = min_image_shift(xa, xb, period);
            let cut = x[a].w + x[b].w + extra;
            if (xa - (xb + shift)).length_squared() < cut * cut {
                out.insert((id[a], id[b]), shift);
            }
        }
    }
    out
}
