//! The numbers the studies take from a run's typed history, each defined once. Peak force,
//! smoothing and work are the engine's (`perinet::measure::{peak, smooth, work_of}` and the
//! history's `work_zJ`, paper Eq. 8 integrated at every step); what only the studies need
//! (failure time, saw-tooth count, the force after failure) is defined here on top of them.

use perinet::measure::{self, History};

/// Linear interpolation of `ys` at time t; None outside the samples.
pub fn interp(ts: &[f64], ys: &[f64], t: f64) -> Option<f64> {
    if ts.is_empty() || t > *ts.last()? + 1e-9 || t < ts[0] - 1e-9 {
        return None;
    }
    let k = ts.partition_point(|&x| x < t);
    if k == 0 {
        return Some(ys[0]);
    }
    if k >= ts.len() {
        return ys.last().copied();
    }
    let (t0, t1) = (ts[k - 1], ts[k]);
    let w = if t1 > t0 { (t - t0) / (t1 - t0) } else { 1.0 };
    Some(ys[k - 1] + w * (ys[k] - ys[k - 1]))
}

/// The force history as the peak sees it: the engine's centred moving average.
pub fn smoothed(f: &[f64]) -> Vec<f64> {
    measure::smooth(f, measure::SMOOTH_HALF)
}

/// Peak force and its time: the engine's definition ([`perinet::measure::peak`]).
pub fn peak(t: &[f64], f: &[f64]) -> (f64, f64) {
    measure::peak(t, f)
}

/// The first time after the peak at which the smoothed force is below `frac` of the peak.
pub fn failure_time(t: &[f64], f: &[f64], frac: f64) -> Option<f64> {
    let (p, tp) = peak(t, f);
    t.iter()
        .zip(smoothed(f))
        .find(|(&tt, v)| tt > tp && *v < frac * p)
        .map(|(&tt, _)| tt)
}

/// Saw-tooth peaks: maxima of the smoothed force that rise at least `frac`·peak above the
/// preceding trough and are followed by a drop of at least `frac`·peak (a hysteresis count,
/// so ringing below the threshold is not counted). The main peak counts as one.
pub fn sawtooth_peaks(f: &[f64], frac: f64) -> usize {
    let s = smoothed(f);
    let top = s.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if top.is_nan() || top <= 0.0 {
        return 0;
    }
    let d = frac * top;
    let mut count = 0;
    let mut rising = true;
    let mut trough = s.first().copied().unwrap_or(0.0).min(0.0);
    let mut hi = f64::NEG_INFINITY;
    let mut lo = f64::INFINITY;
    for &v in &s {
        if rising {
            hi = hi.max(v);
            if hi - trough >= d && hi - v >= d {
                count += 1;
                rising = false;
                lo = v;
            }
        } else {
            lo = lo.min(v);
            if v - lo >= d {
                rising = true;
                trough = lo;
                hi = v;
            }
        }
    }
    count
}

/// The cut force after a time (failure): its mean and minimum, the mean of each effect's
/// part (which pairs across the plane carry it: bonds or vdW pairs), and how the cut-plane
/// work and the grips' work change over that interval.
#[allow(non_snake_case)]
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct AfterFailure {
    pub from_ns: f64,
    pub to_ns: f64,
    pub mean_pN: f64,
    pub min_pN: f64,
    /// (effect, mean of its part of the x-cut force).
    pub parts_mean_pN: Vec<(String, f64)>,
    pub cut_work_change_zJ: f64,
    pub grip_work_change_zJ: f64,
    pub cut_work_at_failure_zJ: f64,
}

impl AfterFailure {
    /// The x-cut force of `h` from `from` to the end; None when no row lies after `from`.
    #[allow(non_snake_case)]
    pub fn of(h: &History, from: f64) -> Option<AfterFailure> {
        let rows: Vec<usize> = (0..h.rows.len())
            .filter(|&k| h.rows[k].time_ns >= from)
            .collect();
        let (&first, &last) = (rows.first()?, rows.last()?);
        let mean =
            |v: &dyn Fn(usize) -> f64| rows.iter().map(|&k| v(k)).sum::<f64>() / rows.len() as f64;
        let parts_mean_pN = h
            .columns
            .parts
            .iter()
            .enumerate()
            .map(|(j, name)| (name.clone(), mean(&|k| h.rows[k].parts_x_pN[j])))
            .collect();
        let (a, b) = (&h.rows[first], &h.rows[last]);
        Some(AfterFailure {
            from_ns: a.time_ns,
            to_ns: b.time_ns,
            mean_pN: mean(&|k| h.rows[k].force_x_pN),
            min_pN: rows
                .iter()
                .map(|&k| h.rows[k].force_x_pN)
                .fold(f64::INFINITY, f64::min),
            parts_mean_pN,
            cut_work_change_zJ: b.work_zJ - a.work_zJ,
            grip_work_change_zJ: b.grip_work_zJ - a.grip_work_zJ,
            cut_work_at_failure_zJ: a.work_zJ,
        })
    }

    /// The mean part of effect `name`, if the run has it.
    pub fn part(&self, name: &str) -> Option<f64> {
        self.parts_mean_pN
            .iter()
            .find(|(n, _)| n == name)
            .map(|p| p.1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sawtooth_counts_separated_peaks_only() {
        // Two clear peaks (1.0 and 0.8) separated by a drop to 0.2, plus ringing of 2 %.
        let f: Vec<f64> = (0..400)
            .map(|k| {
                let t = k as f64 / 100.0;
                let base =
                    (-(t - 1.0).powi(2) * 8.0).exp() + 0.8 * (-(t - 3.0).powi(2) * 8.0).exp();
                base + 0.02 * (k as f64 * 2.0).sin()
            })
            .collect();
        assert_eq!(sawtooth_peaks(&f, 0.1), 2);
        let one: Vec<f64> = (0..200).map(|k| (k as f64 / 50.0).sin().max(0.0)).collect();
        assert_eq!(sawtooth_peaks(&one, 0.1), 1);
    }

    #[test]
    fn interp_and_failure() {
        let t = [0.0, 1.0, 2.0];
        assert_eq!(interp(&t, &[0.0, 2.0, 4.0], 1.5), Some(3.0));
        assert_eq!(interp(&t, &[0.0, 2.0, 4.0], 2.5), None);
        let t: Vec<f64> = (0..100).map(|k| k as f64 * 0.1).collect();
        let f: Vec<f64> = t.iter().map(|&x| if x < 5.0 { x } else { 0.0 }).collect();
        let tf = failure_time(&t, &f, 0.2).unwrap();
        assert!(tf > 4.5 && tf < 5.5, "{tf}");
    }
}
