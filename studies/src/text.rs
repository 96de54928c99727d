//! Formatting for the pages: numbers, tables, and the words of a comparison, each chosen from
//! the values compared (a page never states "higher" or "within" without the numbers that
//! make it so).

use perinet::measure::RunChecks;

pub fn pct(x: f64) -> String {
    if x.is_finite() {
        format!("{:.1} %", 100.0 * x)
    } else {
        "n/a".into()
    }
}

/// Engineering notation with 4 significant digits.
pub fn sci(x: f64) -> String {
    if x.is_finite() {
        format!("{x:.4e}")
    } else {
        "n/a".into()
    }
}

/// A number with `digits` decimals, or "n/a".
pub fn num(x: f64, digits: usize) -> String {
    if x.is_finite() {
        format!("{x:.digits$}")
    } else {
        "n/a".into()
    }
}

pub fn human_time(s: f64) -> String {
    if !s.is_finite() {
        "n/a".into()
    } else if s < 90.0 {
        format!("{s:.1} s")
    } else if s < 5400.0 {
        format!("{:.1} min", s / 60.0)
    } else {
        format!("{:.2} h", s / 3600.0)
    }
}

/// A markdown table.
pub fn table(head: &[&str], rows: &[Vec<String>]) -> String {
    let mut s = format!("| {} |\n|{}\n", head.join(" | "), "---|".repeat(head.len()));
    for r in rows {
        s.push_str(&format!("| {} |\n", r.join(" | ")));
    }
    s
}

/// Items joined as "a, b and c".
pub fn list(items: &[String]) -> String {
    match items.len() {
        0 => String::new(),
        1 => items[0].clone(),
        n => format!("{} and {}", items[..n - 1].join(", "), items[n - 1]),
    }
}

/// Numbers joined with " → ".
pub fn arrow(items: &[String]) -> String {
    items.join(" → ")
}

/// Force axis: pN, or nN when forces pass 2 nN. Returns (scale, unit).
pub fn force_unit(max_abs_pn: f64) -> (f64, &'static str) {
    if max_abs_pn > 2000.0 {
        (1e-3, "nN")
    } else {
        (1.0, "pN")
    }
}

/// Relative difference |a − b| / mean(|a|, |b|).
pub fn rel_diff(a: f64, b: f64) -> f64 {
    (a - b).abs() / (0.5 * (a.abs() + b.abs()))
}

/// How a measured value stands against a reference, with a stated tolerance.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Cmp {
    Above,
    Below,
    Level,
    /// One of the two is not there (no valid run).
    Unknown,
}

impl Cmp {
    /// `value` against `reference`: Level when they differ by at most `tol` of |reference|.
    pub fn rel(value: f64, reference: f64, tol: f64) -> Cmp {
        if !(value.is_finite() && reference.is_finite()) {
            Cmp::Unknown
        } else if value > reference + tol * reference.abs() {
            Cmp::Above
        } else if value < reference - tol * reference.abs() {
            Cmp::Below
        } else {
            Cmp::Level
        }
    }
    /// `value` against `reference`: Level when they differ by at most `tol` (absolute).
    pub fn abs(value: f64, reference: f64, tol: f64) -> Cmp {
        if !(value.is_finite() && reference.is_finite()) {
            Cmp::Unknown
        } else if value > reference + tol {
            Cmp::Above
        } else if value < reference - tol {
            Cmp::Below
        } else {
            Cmp::Level
        }
    }
    /// The word for this outcome among the three given.
    pub fn word<'a>(self, above: &'a str, below: &'a str, level: &'a str) -> &'a str {
        match self {
            Cmp::Above => above,
            Cmp::Below => below,
            Cmp::Level => level,
            Cmp::Unknown => "not measurable (no valid run)",
        }
    }
}

/// "within" or "outside" as `x` is or is not at most `limit`.
pub fn within(x: f64, limit: f64) -> &'static str {
    if !x.is_finite() {
        "not measurable against"
    } else if x <= limit {
        "within"
    } else {
        "outside"
    }
}

/// "holds" or "does not hold".
pub fn holds(b: bool) -> &'static str {
    if b {
        "holds"
    } else {
        "does not hold"
    }
}

/// "k of n" with the right noun form, e.g. `of_n(1, 3, "seed")` = "1 of 3 seeds".
pub fn of_n(k: usize, n: usize, noun: &str) -> String {
    format!("{k} of {n} {noun}{}", if n == 1 { "" } else { "s" })
}

/// [`failed_kinds`]' name for a run that misses the energy balance.
pub const ENERGY_FAILED: &str = "energy residual above the tolerance";

/// Which checks a run failed, in short words.
pub fn failed_kinds(c: &RunChecks) -> Vec<&'static str> {
    let ratio = c.residual_over_grip_work.or(c.residual_over_energy_change);
    let mut why = Vec::new();
    if ratio.is_some_and(|r| r > c.tolerance) {
        why.push(ENERGY_FAILED);
    }
    if c.step_above_bound {
        why.push("time step above a stable bound");
    }
    if c.non_finite {
        why.push("non-finite");
    }
    // The engine may fail a run for a reason without a flag (e.g. a relaxation that did not
    // converge): name it by its message's kind.
    if c.failed.len() > why.len() {
        why.push(if c.failed.iter().any(|f| f.contains("relaxation")) {
            "relaxation did not converge"
        } else {
            "another check (see checks.failed)"
        });
    }
    why
}

/// A table cell for a run's checks: "ok" with the residual, or why it is invalid.
pub fn checks_cell(c: &RunChecks) -> String {
    let ratio = c.residual_over_grip_work.or(c.residual_over_energy_change);
    let residual = ratio.map_or(String::new(), |r| format!(" ({} residual)", pct(r)));
    if c.valid {
        format!("ok{residual}")
    } else {
        format!("**invalid**: {}{residual}", failed_kinds(c).join(", "))
    }
}

/// The sentence that says which runs are excluded from the findings and why, or None when
/// every run passed its checks. `runs` holds (name, checks).
pub fn exclusions(runs: &[(String, &RunChecks)]) -> Option<String> {
    let bad: Vec<String> = runs
        .iter()
        .filter(|(_, c)| !c.valid)
        .map(|(n, c)| format!("`{n}` ({})", c.failed.join("; ")))
        .collect();
    if bad.is_empty() {
        return None;
    }
    Some(format!(
        "**Excluded.** {} fail their checks and no finding below rests on them (every table \
         marks them **invalid**, every figure draws them dashed): {}.",
        of_n(bad.len(), runs.len(), "run"),
        bad.join(", ")
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn words_follow_values() {
        assert_eq!(Cmp::rel(1.2, 1.0, 0.1), Cmp::Above);
        assert_eq!(Cmp::rel(0.95, 1.0, 0.1), Cmp::Level);
        assert_eq!(Cmp::rel(0.5, 1.0, 0.1), Cmp::Below);
        assert_eq!(Cmp::rel(f64::NAN, 1.0, 0.1), Cmp::Unknown);
        assert_eq!(Cmp::abs(-0.3, -0.1, 0.05), Cmp::Below);
        assert_eq!(within(0.05, 0.1), "within");
        assert_eq!(within(0.15, 0.1), "outside");
        assert_eq!(list(&["a".into(), "b".into(), "c".into()]), "a, b and c");
        assert_eq!(of_n(1, 1, "seed"), "1 of 1 seed");
    }
}
