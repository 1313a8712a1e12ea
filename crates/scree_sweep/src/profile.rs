//! The centre-line velocity profile of a case against the reference's, in the drum's own
//! scales: depth below the free surface in units of the drum radius R, streamwise velocity in
//! units of the wall speed ωR.
//!
//! Each run's `profile.csv` holds the profile's filled points (depth in m, u_s in m/s); its
//! summary gives R and ωR. Profiles are compared at the reference's depths, the other profile
//! interpolated linearly between its own points, over the depths both cover.
//!
//! - [`Profile::rms_difference`]: `sqrt(mean (u_case − u_ref)²)` over those depths, in ωR.
//! - [`Profile::seed_spread`]: the root mean square over depths of the sample standard deviation
//!   of the seeds' profiles: the noise that a difference is set against.

use std::path::Path;

use scree_core::Real;

/// A centre-line profile: (depth/R, u_s/(ωR)) by increasing depth, dimensionless.
#[derive(Debug, Clone, PartialEq)]
pub struct Profile {
    points: Vec<(Real, Real)>,
}

impl Profile {
    /// The profile of a `profile.csv` (header `depth_m,u_s_m_s,...`) of a drum of radius
    /// `radius` (m) and wall speed `wall_speed` (ωR, m/s).
    pub fn read(path: &Path, radius: Real, wall_speed: Real) -> std::io::Result<Self> {
        let text = std::fs::read_to_string(path)?;
        let bad = |line: &str| {
            std::io::Error::new(
                std::io::ErrorKind::InvalidData,
                format!("{}: `{line}` is not depth_m,u_s_m_s,...", path.display()),
            )
        };
        let mut points = Vec::new();
        for line in text.lines().skip(1).filter(|l| !l.trim().is_empty()) {
            let mut fields = line.split(',');
            let mut next = || -> Option<Real> { fields.next()?.trim().parse().ok() };
            let (depth, u) = (
                next().ok_or_else(|| bad(line))?,
                next().ok_or_else(|| bad(line))?,
            );
            points.push((depth / radius, u / wall_speed));
        }
        Ok(Self::from_points(points))
    }

    /// A profile of (depth/R, u_s/(ωR)) points, sorted here by depth.
    pub fn from_points(mut points: Vec<(Real, Real)>) -> Self {
        points.retain(|p| p.0.is_finite() && p.1.is_finite());
        points.sort_by(|a, b| a.0.total_cmp(&b.0));
        Self { points }
    }

    /// The points, (depth/R, u_s/(ωR)) by increasing depth.
    pub fn points(&self) -> &[(Real, Real)] {
        &self.points
    }

    /// The velocity at depth `z` (in R), linear between the neighbouring points; `None` outside
    /// the profile.
    pub fn at(&self, z: Real) -> Option<Real> {
        let k = self.points.partition_point(|p| p.0 < z);
        match (k.checked_sub(1).map(|i| self.points[i]), self.points.get(k)) {
            (_, Some(&(z1, u1))) if z1 == z => Some(u1),
            (Some((z0, u0)), Some(&(z1, u1))) => Some(u0 + (u1 - u0) * (z - z0) / (z1 - z0)),
            _ => None,
        }
    }

    /// The mean of `profiles` at the first one's depths that every one covers; `None` for none.
    pub fn mean(profiles: &[Profile]) -> Option<Profile> {
        let first = profiles.first()?;
        let points = first
            .points
            .iter()
            .filter_map(|&(z, _)| {
                let values: Option<Vec<Real>> = profiles.iter().map(|p| p.at(z)).collect();
                let values = values?;
                Some((z, values.iter().sum::<Real>() / values.len() as Real))
            })
            .collect();
        Some(Profile { points })
    }

    /// The root-mean-square difference from `reference` at its depths that this profile covers,
    /// in ωR; `None` without a common depth.
    pub fn rms_difference(&self, reference: &Profile) -> Option<Real> {
        let d: Vec<Real> = reference
            .points
            .iter()
            .filter_map(|&(z, u)| self.at(z).map(|a| (a - u).powi(2)))
            .collect();
        (!d.is_empty()).then(|| (d.iter().sum::<Real>() / d.len() as Real).sqrt())
    }

    /// The seeds' spread: the root mean square over the mean profile's depths of the sample
    /// standard deviation of `profiles` (at least two), in ωR.
    pub fn seed_spread(profiles: &[Profile]) -> Option<Real> {
        if profiles.len() < 2 {
            return None;
        }
        let mean = Profile::mean(profiles)?;
        let n = profiles.len() as Real;
        let variances: Vec<Real> = mean
            .points
            .iter()
            .filter_map(|&(z, m)| {
                let s: Option<Real> = profiles
                    .iter()
                    .map(|p| p.at(z).map(|u| (u - m).powi(2)))
                    .sum();
                s.map(|s| s / (n - 1.0))
            })
            .collect();
        (!variances.is_empty())
            .then(|| (variances.iter().sum::<Real>() / variances.len() as Real).sqrt())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn linear(slope: Real, offset: Real, depths: &[Real]) -> Profile {
        Profile::from_points(depths.iter().map(|&z| (z, offset + slope * z)).collect())
    }

    #[test]
    fn a_shifted_profile_differs_by_the_shift_over_the_common_depths() {
        let a = linear(-2.0, 1.0, &[0.0, 0.1, 0.2, 0.3]);
        let b = linear(-2.0, 1.05, &[0.05, 0.15, 0.25, 0.35]);
        // b interpolated at a's depths 0.1, 0.2, 0.3 (0.0 is outside b): 0.05 everywhere.
        assert!((b.rms_difference(&a).unwrap() - 0.05).abs() < 1e-12);
        assert_eq!(a.rms_difference(&a), Some(0.0));
        assert_eq!(b.at(0.0), None);
        assert!((b.at(0.1).unwrap() - 0.85).abs() < 1e-12);
    }

    #[test]
    fn the_seed_spread_is_the_rms_of_the_pointwise_sample_standard_deviation() {
        let depths = [0.0, 0.1, 0.2];
        let seeds = [
            linear(-1.0, 0.97, &depths),
            linear(-1.0, 1.0, &depths),
            linear(-1.0, 1.03, &depths),
        ];
        assert!((Profile::seed_spread(&seeds).unwrap() - 0.03).abs() < 1e-12);
        assert_eq!(Profile::seed_spread(&seeds[..1]), None);
        let mean = Profile::mean(&seeds).unwrap();
        assert!(mean.rms_difference(&seeds[1]).unwrap() < 1e-15);
    }
}
