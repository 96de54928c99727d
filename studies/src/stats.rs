//! Small-sample statistics for the studies: mean, sample standard deviation, the Student-t
//! confidence interval of the mean, quantiles, and the largest deviation over every subset of
//! three (to compare many realisations with the paper's three like for like).

/// Mean, sample standard deviation (n − 1), and the half-width of the 95 % confidence
/// interval of the mean (Student t with n − 1 degrees of freedom).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Spread {
    pub n: usize,
    pub mean: f64,
    pub sd: f64,
    pub ci95: f64,
    pub min: f64,
    pub max: f64,
}

impl Spread {
    /// The spread of the finite values of `v` (NaN marks a value that is not there).
    pub fn of(v: &[f64]) -> Spread {
        let v: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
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
            min: if n == 0 { f64::NAN } else { min },
            max: if n == 0 { f64::NAN } else { max },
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

    /// The standard deviation, or 0 when it is undefined (one value): for error bars.
    pub fn sd_or_zero(&self) -> f64 {
        if self.sd.is_finite() {
            self.sd
        } else {
            0.0
        }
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

/// The largest relative deviation from their mean of every subset of three of `v`, the
/// measure the paper reports for its three realisations.
pub fn triples_max_dev(v: &[f64]) -> Vec<f64> {
    let mut out = Vec::new();
    for i in 0..v.len() {
        for j in i + 1..v.len() {
            for k in j + 1..v.len() {
                out.push(Spread::of(&[v[i], v[j], v[k]]).max_dev());
            }
        }
    }
    out
}

/// The q-quantile (0..=1) of `v` by linear interpolation between order statistics.
pub fn quantile(v: &[f64], q: f64) -> f64 {
    let mut s: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
    if s.is_empty() {
        return f64::NAN;
    }
    s.sort_by(f64::total_cmp);
    let pos = q.clamp(0.0, 1.0) * (s.len() - 1) as f64;
    let (lo, hi) = (pos.floor() as usize, pos.ceil() as usize);
    s[lo] + (pos - lo as f64) * (s[hi] - s[lo])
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
        assert_eq!(Spread::of(&[1.0, f64::NAN, 3.0]).n, 2);
    }

    #[test]
    fn triples_and_quantiles() {
        // Four values give four triples; {1, 2, 3} deviates by 50 % from its mean 2.
        let t = triples_max_dev(&[1.0, 2.0, 3.0, 2.0]);
        assert_eq!(t.len(), 4);
        assert!(t.iter().any(|d| (d - 0.5).abs() < 1e-12));
        assert_eq!(quantile(&[3.0, 1.0, 2.0], 0.5), 2.0);
        assert_eq!(quantile(&[1.0, 2.0], 0.25), 1.25);
    }
}
