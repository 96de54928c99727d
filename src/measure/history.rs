//! The run history (`history.csv`): typed rows, the columns a model has, and the CSV written
//! and read back exactly (floats in shortest round-trip form).

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The columns besides the core ones, as the model's effects give them.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Columns {
    /// `strain_y` after `strain`, when y is loaded (biaxial runs).
    #[serde(default)]
    pub strain_y: bool,
    /// Cut-force parts, one per effect: `force_x_PART_pN` and `force_y_PART_pN`.
    pub parts: Vec<String>,
    /// Energy columns, one per effect, e.g. `elastic_zJ`.
    pub energies: Vec<String>,
    /// Broken-bond counts (`broken_bonds`, `broken_crosslinks`), with breakage.
    pub breakage: bool,
    /// Counter columns of the effects, e.g. `vdw_pairs`.
    pub counters: Vec<String>,
}

/// One row of `history.csv`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[allow(non_snake_case)] // unit suffixes name the columns: force_x_pN, work_zJ
pub struct HistoryRow {
    pub step: u64,
    pub time_ns: f64,
    /// Strain along x: 2 v0 t over the length between the x grips.
    pub strain: f64,
    /// Strain along y: 2 v0 t over the length between the y grips (biaxial runs).
    pub strain_y: Option<f64>,
    pub force_x_pN: f64,
    pub force_y_pN: f64,
    /// Cut-force parts across x = 0 (x-components) and y = 0 (y-components), per effect.
    pub parts_x_pN: Vec<f64>,
    pub parts_y_pN: Vec<f64>,
    pub work_zJ: f64,
    pub grip_work_zJ: f64,
    pub kinetic_zJ: f64,
    /// Energy of each effect.
    pub energies_zJ: Vec<f64>,
    pub released_zJ: f64,
    pub energy_residual_zJ: f64,
    /// (broken bonds, broken crosslink bonds), with breakage.
    pub broken: Option<(u64, u64)>,
    pub counters: Vec<u64>,
}

/// A run's history: its columns and rows.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct History {
    pub columns: Columns,
    pub rows: Vec<HistoryRow>,
}

const CORE_START: [&str; 5] = ["step", "time_ns", "strain", "force_x_pN", "force_y_pN"];
/// Written after `strain` when y is loaded.
const STRAIN_Y: &str = "strain_y";
const CORE_MID: [&str; 3] = ["work_zJ", "grip_work_zJ", "kinetic_zJ"];
const CORE_END: [&str; 2] = ["released_zJ", "energy_residual_zJ"];
const BROKEN: [&str; 2] = ["broken_bonds", "broken_crosslinks"];

impl Columns {
    /// Every column name in file order.
    pub fn names(&self) -> Vec<String> {
        let mut h: Vec<String> = CORE_START.iter().map(|s| s.to_string()).collect();
        if self.strain_y {
            h.insert(3, STRAIN_Y.to_string());
        }
        for axis in ["x", "y"] {
            h.extend(self.parts.iter().map(|p| format!("force_{axis}_{p}_pN")));
        }
        h.extend(CORE_MID.iter().map(|s| s.to_string()));
        h.extend(self.energies.iter().cloned());
        h.extend(CORE_END.iter().map(|s| s.to_string()));
        if self.breakage {
            h.extend(BROKEN.iter().map(|s| s.to_string()));
        }
        h.extend(self.counters.iter().cloned());
        h
    }

    /// The columns of a header line, refusing names this layout does not know.
    fn parse(header: &str, path: &Path) -> Result<Self> {
        let names: Vec<&str> = header.split(',').map(str::trim).collect();
        let bad = |what: String| Error::Line {
            path: path.to_path_buf(),
            line: 1,
            message: what,
        };
        let mut c = Columns {
            strain_y: names.get(3) == Some(&STRAIN_Y),
            ..Columns::default()
        };
        let mut core: Vec<&str> = names.iter().take(CORE_START.len() + 1).copied().collect();
        if c.strain_y {
            core.remove(3);
        }
        let mut k = CORE_START.len() + usize::from(c.strain_y);
        if names.len() < k || core[..CORE_START.len()] != CORE_START {
            return Err(bad(format!(
                "the header starts `{}`; expected `{}` (with `{STRAIN_Y}` after `strain` in \
                 biaxial runs)",
                header,
                CORE_START.join(",")
            )));
        }
        while let Some(p) = names[k]
            .strip_prefix("force_x_")
            .and_then(|s| s.strip_suffix("_pN"))
        {
            c.parts.push(p.to_string());
            k += 1;
        }
        for p in &c.parts {
            if names.get(k) != Some(&format!("force_y_{p}_pN").as_str()) {
                return Err(bad(format!("column {} should be `force_y_{p}_pN`", k + 1)));
            }
            k += 1;
        }
        for want in CORE_MID {
            if names.get(k) != Some(&want) {
                return Err(bad(format!("column {} should be `{want}`", k + 1)));
            }
            k += 1;
        }
        while names
            .get(k)
            .is_some_and(|n| n.ends_with("_zJ") && *n != CORE_END[0])
        {
            c.energies.push(names[k].to_string());
            k += 1;
        }
        for want in CORE_END {
            if names.get(k) != Some(&want) {
                return Err(bad(format!("column {} should be `{want}`", k + 1)));
            }
            k += 1;
        }
        if names.get(k) == Some(&BROKEN[0]) {
            if names.get(k + 1) != Some(&BROKEN[1]) {
                return Err(bad(format!("column {} should be `{}`", k + 2, BROKEN[1])));
            }
            c.breakage = true;
            k += 2;
        }
        c.counters = names[k..].iter().map(|s| s.to_string()).collect();
        Ok(c)
    }
}

impl HistoryRow {
    /// The row as CSV in the order of `Columns::names`.
    pub fn csv(&self) -> String {
        use std::fmt::Write as _;
        let mut s = String::with_capacity(256);
        let _ = write!(s, "{},{:?},{:?}", self.step, self.time_ns, self.strain);
        if let Some(e) = self.strain_y {
            let _ = write!(s, ",{e:?}");
        }
        let _ = write!(s, ",{:?},{:?}", self.force_x_pN, self.force_y_pN);
        for v in self.parts_x_pN.iter().chain(&self.parts_y_pN) {
            let _ = write!(s, ",{v:?}");
        }
        let _ = write!(
            s,
            ",{:?},{:?},{:?}",
            self.work_zJ, self.grip_work_zJ, self.kinetic_zJ
        );
        for v in &self.energies_zJ {
            let _ = write!(s, ",{v:?}");
        }
        let _ = write!(s, ",{:?},{:?}", self.released_zJ, self.energy_residual_zJ);
        if let Some((b, x)) = self.broken {
            let _ = write!(s, ",{b},{x}");
        }
        for v in &self.counters {
            let _ = write!(s, ",{v}");
        }
        s
    }

    #[allow(non_snake_case)] // the fields' own names
    fn parse(line: &str, c: &Columns, ln: usize, path: &Path) -> Result<Self> {
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        let want = c.names().len();
        let err = |message: String| Error::Line {
            path: path.to_path_buf(),
            line: ln,
            message,
        };
        if fields.len() != want {
            return Err(err(format!(
                "{} fields; the header has {want}",
                fields.len()
            )));
        }
        let mut it = fields.into_iter();
        let mut f = || -> Result<f64> {
            let t = it.next().expect("counted");
            t.parse::<f64>()
                .map_err(|_| err(format!("`{t}` is not a number")))
        };
        let mut u = |v: f64| -> Result<u64> {
            if v >= 0.0 && v.fract() == 0.0 {
                Ok(v as u64)
            } else {
                Err(err(format!("`{v}` is not a count")))
            }
        };
        let step = u(f()?)?;
        let (time_ns, strain) = (f()?, f()?);
        let strain_y = if c.strain_y { Some(f()?) } else { None };
        let (force_x_pN, force_y_pN) = (f()?, f()?);
        let parts_x_pN = c.parts.iter().map(|_| f()).collect::<Result<_>>()?;
        let parts_y_pN = c.parts.iter().map(|_| f()).collect::<Result<_>>()?;
        let (work_zJ, grip_work_zJ, kinetic_zJ) = (f()?, f()?, f()?);
        let energies_zJ = c.energies.iter().map(|_| f()).collect::<Result<_>>()?;
        let (released_zJ, energy_residual_zJ) = (f()?, f()?);
        let broken = if c.breakage {
            Some((u(f()?)?, u(f()?)?))
        } else {
            None
        };
        let counters = c
            .counters
            .iter()
            .map(|_| f().and_then(&mut u))
            .collect::<Result<_>>()?;
        Ok(HistoryRow {
            step,
            time_ns,
            strain,
            strain_y,
            force_x_pN,
            force_y_pN,
            parts_x_pN,
            parts_y_pN,
            work_zJ,
            grip_work_zJ,
            kinetic_zJ,
            energies_zJ,
            released_zJ,
            energy_residual_zJ,
            broken,
            counters,
        })
    }
}

impl History {
    pub fn new(columns: Columns) -> Self {
        History {
            columns,
            rows: Vec::new(),
        }
    }

    /// The header line.
    pub fn header(&self) -> String {
        self.columns.names().join(",")
    }

    /// The whole file's text.
    pub fn to_csv(&self) -> String {
        let mut text = String::with_capacity(256 * (self.rows.len() + 1));
        text.push_str(&self.header());
        text.push('\n');
        for r in &self.rows {
            text.push_str(&r.csv());
            text.push('\n');
        }
        text
    }

    /// Parses a history written by [`History::to_csv`]; `path` names it in errors.
    pub fn parse(text: &str, path: &Path) -> Result<Self> {
        let mut lines = text
            .lines()
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty());
        let Some((_, header)) = lines.next() else {
            return Err(Error::Parse {
                path: path.to_path_buf(),
                message: "empty history".into(),
            });
        };
        let columns = Columns::parse(header, path)?;
        let rows = lines
            .map(|(n, l)| HistoryRow::parse(l, &columns, n + 1, path))
            .collect::<Result<_>>()?;
        Ok(History { columns, rows })
    }

    pub fn read(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        Self::parse(&text, path)
    }

    pub fn len(&self) -> usize {
        self.rows.len()
    }
    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    /// A core quantity over the run, e.g. `h.series(|r| r.force_x_pN)`.
    pub fn series(&self, get: impl Fn(&HistoryRow) -> f64) -> Vec<f64> {
        self.rows.iter().map(get).collect()
    }
    pub fn time(&self) -> Vec<f64> {
        self.series(|r| r.time_ns)
    }

    /// Cut-force part of effect `name` across plane 0 (x) or 1 (y), if the run has it.
    pub fn part(&self, name: &str, plane: usize) -> Option<Vec<f64>> {
        let k = self.columns.parts.iter().position(|p| p == name)?;
        Some(self.series(|r| {
            if plane == 0 {
                r.parts_x_pN[k]
            } else {
                r.parts_y_pN[k]
            }
        }))
    }

    /// Energy column `column` (e.g. `vdw_zJ`), if the run has it.
    pub fn energy(&self, column: &str) -> Option<Vec<f64>> {
        let k = self.columns.energies.iter().position(|p| p == column)?;
        Some(self.series(|r| r.energies_zJ[k]))
    }

    /// Counter column `column` (e.g. `neighbour_rebuilds`), if the run has it.
    pub fn counter(&self, column: &str) -> Option<Vec<u64>> {
        let k = self.columns.counters.iter().position(|p| p == column)?;
        Some(self.rows.iter().map(|r| r.counters[k]).collect())
    }

    /// Broken bonds at every row (zeros without breakage).
    pub fn broken_bonds(&self) -> Vec<u64> {
        self.rows
            .iter()
            .map(|r| r.broken.map_or(0, |b| b.0))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> History {
        let columns = Columns {
            strain_y: true,
            parts: vec!["bond".into(), "vdw".into()],
            energies: vec!["elastic_zJ".into(), "vdw_zJ".into()],
            breakage: true,
            counters: vec!["vdw_pairs".into(), "neighbour_rebuilds".into()],
        };
        let row = HistoryRow {
            step: 3,
            time_ns: 0.1 + 0.2,
            strain: 1.0 / 3.0,
            strain_y: Some(0.25),
            force_x_pN: -2.5e-300,
            force_y_pN: 7.0,
            parts_x_pN: vec![1.0, 2.0],
            parts_y_pN: vec![3.0, 4.0],
            work_zJ: 5.0,
            grip_work_zJ: 6.0,
            kinetic_zJ: 7.0,
            energies_zJ: vec![8.0, -9.0],
            released_zJ: 10.0,
            energy_residual_zJ: 1e-17,
            broken: Some((11, 12)),
            counters: vec![13, 14],
        };
        History {
            columns,
            rows: vec![row.clone(), row],
        }
    }

    #[test]
    fn header_is_the_classic_layout() {
        assert_eq!(
            sample().header(),
            "step,time_ns,strain,strain_y,force_x_pN,force_y_pN,force_x_bond_pN,force_x_vdw_pN,force_y_bond_pN,force_y_vdw_pN,work_zJ,grip_work_zJ,kinetic_zJ,elastic_zJ,vdw_zJ,released_zJ,energy_residual_zJ,broken_bonds,broken_crosslinks,vdw_pairs,neighbour_rebuilds"
        );
    }

    #[test]
    fn csv_round_trips_exactly() {
        let h = sample();
        let back = History::parse(&h.to_csv(), Path::new("h.csv")).unwrap();
        assert_eq!(back, h);
        let mut plain = sample();
        plain.columns = Columns {
            parts: vec!["bond".into()],
            energies: vec!["elastic_zJ".into()],
            ..Default::default()
        };
        for r in plain.rows.iter_mut() {
            r.parts_x_pN.truncate(1);
            r.parts_y_pN.truncate(1);
            r.energies_zJ.truncate(1);
            r.broken = None;
            r.strain_y = None;
            r.counters.clear();
        }
        assert_eq!(
            History::parse(&plain.to_csv(), Path::new("h.csv")).unwrap(),
            plain
        );
    }

    #[test]
    fn unknown_or_short_rows_are_errors() {
        let text = sample().to_csv().replace("work_zJ", "wrk_zJ");
        let e = History::parse(&text, Path::new("h.csv"))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("h.csv: line 1") && e.contains("`work_zJ`"),
            "{e}"
        );
        let mut text = sample().to_csv();
        text.push_str("1,2,3\n");
        let e = History::parse(&text, Path::new("h.csv"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("line 4: 3 fields"), "{e}");
    }
}
