use rand::Rng;
use rand_distr::{Distribution, LogNormal, Normal};
use scree_core::tagged::{refuse_keys, required};
use scree_core::{ConfigError, ConfigResult, PI, Real};
use serde::{Deserialize, Serialize};

/// `[particles]`: the granular material. Give either `diameter` (monodisperse) or a
/// `[particles.size]` distribution.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParticlesConfig {
    /// Sphere diameter, m (monodisperse).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub diameter: Option<Real>,
    /// Size distribution by number (polydisperse).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub size: Option<SizeDistribution>,
    /// Material density, kg/m³.
    pub density: Real,
}

/// A distribution of sphere diameters by number, truncated to `[min, max]` (m).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(
    tag = "kind",
    rename_all = "snake_case",
    deny_unknown_fields,
    try_from = "SizeTable"
)]
pub enum SizeDistribution {
    /// Uniform between `min` and `max`, m.
    Uniform {
        /// Smallest diameter, m.
        min: Real,
        /// Largest diameter, m.
        max: Real,
    },
    /// Normal with `mean` and `std_dev` (m), truncated to `[min, max]`.
    Normal {
        /// Mean diameter before truncation, m.
        mean: Real,
        /// Standard deviation, m.
        std_dev: Real,
        /// Smallest diameter, m.
        min: Real,
        /// Largest diameter, m.
        max: Real,
    },
    /// Log-normal: ln d is normal with median `median` (m) and `sigma` (dimensionless),
    /// truncated to `[min, max]`.
    Lognormal {
        /// Median diameter, m.
        median: Real,
        /// Standard deviation of ln d, dimensionless.
        sigma: Real,
        /// Smallest diameter, m.
        min: Real,
        /// Largest diameter, m.
        max: Real,
    },
}

/// `[particles.size]` as written: the keys of every kind, read as a plain struct so that a
/// refused value keeps its key path (see [`scree_core::tagged`]).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SizeTable {
    kind: SizeKind,
    min: Real,
    max: Real,
    mean: Option<Real>,
    std_dev: Option<Real>,
    median: Option<Real>,
    sigma: Option<Real>,
}

/// The `kind` of a [`SizeTable`].
#[derive(Deserialize)]
#[serde(rename_all = "snake_case")]
enum SizeKind {
    Uniform,
    Normal,
    Lognormal,
}

impl TryFrom<SizeTable> for SizeDistribution {
    type Error = String;

    fn try_from(t: SizeTable) -> Result<Self, String> {
        let (min, max) = (t.min, t.max);
        let normal = [("mean", t.mean.is_some()), ("std_dev", t.std_dev.is_some())];
        let lognormal = [("median", t.median.is_some()), ("sigma", t.sigma.is_some())];
        Ok(match t.kind {
            SizeKind::Uniform => {
                refuse_keys("kind", "uniform", &[normal, lognormal].concat())?;
                Self::Uniform { min, max }
            }
            SizeKind::Normal => {
                refuse_keys("kind", "normal", &lognormal)?;
                Self::Normal {
                    mean: required(t.mean, "mean")?,
                    std_dev: required(t.std_dev, "std_dev")?,
                    min,
                    max,
                }
            }
            SizeKind::Lognormal => {
                refuse_keys("kind", "lognormal", &normal)?;
                Self::Lognormal {
                    median: required(t.median, "median")?,
                    sigma: required(t.sigma, "sigma")?,
                    min,
                    max,
                }
            }
        })
    }
}

impl SizeDistribution {
    fn bounds(&self) -> (Real, Real) {
        match *self {
            Self::Uniform { min, max }
            | Self::Normal { min, max, .. }
            | Self::Lognormal { min, max, .. } => (min, max),
        }
    }

    fn validate(&self) -> ConfigResult<()> {
        let (min, max) = self.bounds();
        ConfigError::check_positive("particles.size.min", min, "m")?;
        ConfigError::check_range("particles.size.max", max, Some((min, false)), None, "m")?;
        match *self {
            Self::Uniform { .. } => {}
            Self::Normal { mean, std_dev, .. } => {
                ConfigError::check_positive("particles.size.mean", mean, "m")?;
                ConfigError::check_positive("particles.size.std_dev", std_dev, "m")?;
            }
            Self::Lognormal { median, sigma, .. } => {
                ConfigError::check_positive("particles.size.median", median, "m")?;
                ConfigError::check_positive("particles.size.sigma", sigma, "dimensionless")?;
            }
        }
        Ok(())
    }

    /// Probability density before truncation at diameter `d` (m), up to a constant factor.
    fn density(&self, d: Real) -> Real {
        match *self {
            Self::Uniform { .. } => 1.0,
            Self::Normal { mean, std_dev, .. } => (-0.5 * ((d - mean) / std_dev).powi(2)).exp(),
            Self::Lognormal { median, sigma, .. } => {
                (-0.5 * ((d / median).ln() / sigma).powi(2)).exp() / d
            }
        }
    }

    /// E[dᵏ] of the truncated distribution, mᵏ (Simpson's rule on 2000 intervals).
    pub fn moment(&self, k: i32) -> Real {
        let (a, b) = self.bounds();
        if b == a {
            return a.powi(k);
        }
        let n = 2000;
        let h = (b - a) / n as Real;
        let (mut num, mut den) = (0.0, 0.0);
        for i in 0..=n {
            let d = a + i as Real * h;
            let w = if i == 0 || i == n {
                1.0
            } else if i % 2 == 1 {
                4.0
            } else {
                2.0
            };
            let p = w * self.density(d);
            num += p * d.powi(k);
            den += p;
        }
        num / den
    }

    /// Draws one diameter, m (rejection on the truncation bounds).
    pub fn sample(&self, rng: &mut impl Rng) -> Real {
        let (min, max) = self.bounds();
        loop {
            let d = match *self {
                Self::Uniform { .. } => rng.random_range(min..=max),
                Self::Normal { mean, std_dev, .. } => {
                    Normal::new(mean, std_dev).map_or(mean, |n| n.sample(rng))
                }
                Self::Lognormal { median, sigma, .. } => {
                    LogNormal::new(median.ln(), sigma).map_or(median, |n| n.sample(rng))
                }
            };
            if (min..=max).contains(&d) {
                return d;
            }
        }
    }
}

impl ParticlesConfig {
    /// Checks sizes and density: exactly one of `diameter` and `[particles.size]`.
    pub fn validate(&self) -> ConfigResult<()> {
        match (self.diameter, &self.size) {
            (Some(d), None) => {
                ConfigError::check_positive("particles.diameter", d, "m")?;
            }
            (None, Some(s)) => s.validate()?,
            _ => {
                return Err(ConfigError::Invalid {
                    key: "particles.diameter, particles.size".into(),
                    message: "give exactly one: `diameter` for equal spheres or a `[particles.size]` distribution".into(),
                });
            }
        }
        ConfigError::check_positive("particles.density", self.density, "kg/m^3")?;
        Ok(())
    }

    /// Number-mean diameter, m.
    pub fn mean_diameter(&self) -> Real {
        self.diameter
            .or(self.size.map(|s| s.moment(1)))
            .unwrap_or(0.0)
    }

    /// Smallest diameter, m.
    pub fn min_diameter(&self) -> Real {
        self.diameter
            .or(self.size.map(|s| s.bounds().0))
            .unwrap_or(0.0)
    }

    /// Largest diameter, m.
    pub fn max_diameter(&self) -> Real {
        self.diameter
            .or(self.size.map(|s| s.bounds().1))
            .unwrap_or(0.0)
    }

    /// Mean volume of one sphere, m³.
    pub fn mean_volume(&self) -> Real {
        PI / 6.0
            * self
                .diameter
                .map_or_else(|| self.size.map_or(0.0, |s| s.moment(3)), |d| d.powi(3))
    }

    /// Mass of a sphere of the mean diameter, kg.
    pub fn mass(&self) -> Real {
        self.density * PI / 6.0 * self.mean_diameter().powi(3)
    }

    /// Draws one diameter, m.
    pub fn sample_diameter(&self, rng: &mut impl Rng) -> Real {
        match (self.diameter, &self.size) {
            (Some(d), _) => d,
            (None, Some(s)) => s.sample(rng),
            (None, None) => 0.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn uniform_moments_are_analytic() {
        let s = SizeDistribution::Uniform {
            min: 0.002,
            max: 0.004,
        };
        assert!((s.moment(1) - 0.003).abs() < 1e-12);
        let e3 = (0.004f64.powi(4) - 0.002f64.powi(4)) / (4.0 * 0.002);
        assert!((s.moment(3) - e3).abs() < 1e-9 * e3);
    }

    #[test]
    fn samples_stay_in_bounds_and_match_the_mean() {
        let s = SizeDistribution::Normal {
            mean: 0.003,
            std_dev: 0.0005,
            min: 0.002,
            max: 0.0035,
        };
        let mut rng = rand_pcg::Pcg64::seed_from_u64(7);
        let draws: Vec<Real> = (0..20000).map(|_| s.sample(&mut rng)).collect();
        assert!(draws.iter().all(|d| (0.002..=0.0035).contains(d)));
        let mean = draws.iter().sum::<Real>() / draws.len() as Real;
        assert!(
            (mean - s.moment(1)).abs() < 2e-5,
            "{mean} vs {}",
            s.moment(1)
        );
    }
}
