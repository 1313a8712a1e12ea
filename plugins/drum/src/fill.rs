//! Filling a drum without overlaps, in O(S log S) time and O(S) memory for the S lattice sites of
//! the drum (at most [`MAX_SITES`]; about twice N at the usual fills).
//!
//! Candidate sites lie on a cubic lattice of spacing 1.06·d_max inside the drum, far enough from
//! every wall that no jittered sphere touches it. The lowest N sites are taken (ties between sites of equal height
//! broken by a seeded shuffle), each is jittered by up to ±0.015·d_max per axis — which keeps
//! every pair at least 1.008·d_max apart — and gets a diameter drawn from `[particles]`. The
//! spheres start at rest and settle under gravity in the run's settling phase.

use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use scree_config::SceneConfig;
use scree_core::{ConfigError, ConfigResult, ParticleInit, Particles, Real, Vec3};

use crate::{AxialEnds, DrumScene};

/// Lattice spacing in units of the largest diameter.
pub const SPACING: Real = 1.06;
/// Largest jitter per axis in units of the largest diameter.
pub const JITTER: Real = 0.015;
/// Most lattice sites a fill may enumerate (a drum of 10⁷ particle volumes and more is refused).
pub const MAX_SITES: Real = 2.0e7;

/// Lattice sites of `drum` for largest diameter `d_max` (m), counted before they are made.
pub fn site_count(drum: &DrumScene, d_max: Real) -> Real {
    let s = SPACING * d_max;
    let cross = scree_core::PI * (drum.radius() / s).powi(2);
    cross * (drum.length / s + 1.0)
}

/// Places the drum's particles.
pub fn fill(drum: &DrumScene, config: &SceneConfig) -> ConfigResult<Particles> {
    let n = drum.particle_count(config);
    let d_max = config.particles.max_diameter();
    let s = SPACING * d_max;
    let clearance = 1.03 * 0.5 * d_max;
    // The jitter moves a centre by up to √2·JITTER·d_max radially.
    // Inside the shell's glued layer, if it has one.
    let reach = drum.radius()
        - drum.shell.thickness()
        - clearance
        - std::f64::consts::SQRT_2 * JITTER * d_max;
    let half = 0.5 * drum.length;
    let z_sites: Vec<Real> = match drum.axial {
        AxialEnds::Walls => {
            let span = 2.0 * (half - clearance);
            let k = if span < 0.0 {
                0
            } else {
                (span / s).floor() as usize + 1
            };
            (0..k).map(|i| -half + clearance + i as Real * s).collect()
        }
        AxialEnds::Periodic => {
            let k = (drum.length / s).floor() as usize;
            let sz = drum.length / k.max(1) as Real;
            (0..k).map(|i| -half + (i as Real + 0.5) * sz).collect()
        }
    };
    let per_axis = (2.0 * reach / s).floor() as i64 + 1;
    let offset = -0.5 * (per_axis - 1) as Real * s;
    let mut sites = Vec::new();
    for iy in 0..per_axis {
        for ix in 0..per_axis {
            let (x, y) = (offset + ix as Real * s, offset + iy as Real * s);
            if x.hypot(y) <= reach {
                sites.extend(z_sites.iter().map(|&z| Vec3::new(x, y, z)));
            }
        }
    }
    if n > sites.len() {
        return Err(ConfigError::OutOfRange {
            key: if drum.particles.is_some() {
                "scene.particles".into()
            } else {
                "scene.fill_level".into()
            },
            value: drum
                .particles
                .map_or(drum.fill_level.unwrap_or(0.0), |p| p as Real),
            allowed: format!(
                "at most {} particles, the lattice sites of the drum (asked for {n})",
                sites.len()
            ),
            unit: if drum.particles.is_some() {
                "particles".into()
            } else {
                "fraction of the drum volume".into()
            },
        });
    }
    let mut rng = Pcg64::seed_from_u64(config.seed);
    sites.shuffle(&mut rng);
    sites.sort_by(|a, b| a.y.total_cmp(&b.y));
    let mut particles = Particles::default();
    for site in sites.into_iter().take(n) {
        let jitter = Vec3::new(
            rng.random_range(-1.0..=1.0),
            rng.random_range(-1.0..=1.0),
            rng.random_range(-1.0..=1.0),
        );
        particles.push(ParticleInit {
            position: site + JITTER * d_max * jitter,
            velocity: Vec3::ZERO,
            angular_velocity: Vec3::ZERO,
            radius: 0.5 * config.particles.sample_diameter(&mut rng),
            density: config.particles.density,
        });
    }
    Ok(particles)
}
