//! Small-sample statistics for the studies: mean, sample standard deviation and the
//! Student-t confidence interval of the mean.

/// Mean, sample standard deviation (n − 1), and the half-width of the 95 % confidence
/// interval of the mean (Student t with n − 1 degrees of freedom).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Spread {
    pub n: usize,
    pub mean: f64,
    pub sd: f64,
    pub ci95: f64,
    pub min: f64,
    pub max: f64,
}

impl Spread {
    pub fn of(v: &[f64]) -> Spread {
        let n = v.len();
        let mean = if n == 0 {
            f64::NAN
        } else {
            v.iter().sum::<f64>() / n as f64
        };
        let sd = if n < 2 {
            f64::NAN
        } else {
            (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt()
        };
        let ci95 = if n < 2 {
            f64::NAN
        } else {
            t975(n - 1) * sd / (n as f64).sqrt()
        };
        let min = v.iter().copied().fold(f64::INFINITY, f64::min);
        let max = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        Spread {
            n,
            mean,
            sd,
            ci95,
            min,
            max,
        }
    }

    /// Coefficient of variation sd/mean.
    pub fn cv(&self) -> f64 {
        self.sd / self.mean.abs()
    }

    /// Largest deviation from the mean relative to the mean.
    pub fn max_dev(&self) -> f64 {
        (self.max - self.mean).max(self.mean - self.min) / self.mean.abs()
    }
}

/// 97.5 % quantile of Student's t with `df` degrees of freedom (table to 30, then the
/// normal value with the first-order correction).
pub fn t975(df: usize) -> f64 {
    const T: [f64; 30] = [
        12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160,
        2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056,
        2.052, 2.048, 2.045, 2.042,
    ];
    match df {
        0 => f64::NAN,
        1..=30 => T[df - 1],
        _ => 1.960 + 2.4 / df as f64,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spread_of_known_sample() {
        let s = Spread::of(&[1.0, 2.0, 3.0, 4.0]);
        assert_eq!(s.mean, 2.5);
        assert!((s.sd - (5.0f64 / 3.0).sqrt()).abs() < 1e-15);
        assert!((s.ci95 - 3.182 * s.sd / 2.0).abs() < 1e-12);
        assert!((s.max_dev() - 0.6).abs() < 1e-12);
    }
}
