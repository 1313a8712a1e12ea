//! The mean and spread of a metric over samples: a case's seeds, a run's blocks.

use scree_core::Real;

/// A metric over samples: their mean and sample standard deviation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stat {
    /// Mean over the samples, in the metric's unit.
    pub mean: Real,
    /// Sample standard deviation (n − 1 in the denominator), in the metric's unit (`None` for
    /// one sample).
    pub sd: Option<Real>,
}

impl Stat {
    /// The mean and sample standard deviation of the finite `values`; `None` without any.
    pub fn of(values: impl IntoIterator<Item = Real>) -> Option<Self> {
        let v: Vec<Real> = values.into_iter().filter(|x| x.is_finite()).collect();
        if v.is_empty() {
            return None;
        }
        let n = v.len() as Real;
        let mean = v.iter().sum::<Real>() / n;
        let sd = (v.len() > 1)
            .then(|| (v.iter().map(|x| (x - mean).powi(2)).sum::<Real>() / (n - 1.0)).sqrt());
        Some(Self { mean, sd })
    }
}

/// The median of the finite `values` (the mean of the middle two for an even count), in their
/// unit; `None` without any.
pub fn median(values: impl IntoIterator<Item = Real>) -> Option<Real> {
    let mut v: Vec<Real> = values.into_iter().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return None;
    }
    v.sort_by(Real::total_cmp);
    let m = v.len() / 2;
    Some(if v.len() % 2 == 1 {
        v[m]
    } else {
        0.5 * (v[m - 1] + v[m])
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_spread_is_the_sample_standard_deviation() {
        let s = Stat::of([1.0, 2.0, 3.0]).unwrap();
        assert_eq!((s.mean, s.sd), (2.0, Some(1.0)));
        assert_eq!(Stat::of([4.0]).unwrap().sd, None);
        assert_eq!(Stat::of([Real::NAN]), None);
    }

    #[test]
    fn the_median_is_the_middle_value_or_the_mean_of_the_middle_two() {
        assert_eq!(median([3.0, 1.0, 2.0]), Some(2.0));
        assert_eq!(median([4.0, 1.0, 3.0, 2.0]), Some(2.5));
        assert_eq!(median([Real::NAN, 5.0]), Some(5.0));
        assert_eq!(median([]), None);
    }
}
