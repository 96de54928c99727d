//! The node table (`[network.table]`): CSV with header `fibre,x,y,z` (nm), one node per
//! line, the nodes of each fibre consecutive and in order along it. Fibre labels are
//! integers; fibres are numbered in order of first appearance. The writer is
//! `io::table::to_csv`.

use super::Network;
use crate::error::{Checker, Error, Result};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use std::path::Path;

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Table {
    /// Path of the CSV, relative to the scene file.
    pub path: String,
    /// Nominal node spacing used for node volumes V = A Δ (nm); defaults to the mean
    /// segment length of the table.
    #[serde(default)]
    pub spacing: Option<f64>,
}

impl Table {
    pub fn validate(&self, c: &Checker) -> Result<()> {
        if let Some(sp) = self.spacing {
            c.positive("network.table.spacing", sp)?;
        }
        Ok(())
    }
}

pub fn read(path: &Path, spacing: Option<f64>) -> Result<Network> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    parse(&text, path, spacing)
}

/// Parses a node table's text; `path` names it in errors (with the line where there is one).
pub fn parse(text: &str, path: &Path, spacing: Option<f64>) -> Result<Network> {
    let err = LineErr(path);
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(n, l)| (n + 1, l))
        .filter(|(_, l)| !l.trim().is_empty());
    let Some((hn, header)) = lines.next() else {
        return Err(err.at(1, "empty file; expected the header `fibre,x,y,z`".into()));
    };
    check_header(header, hn, &err)?;
    let fibres = read_fibres(lines, &err)?;
    if fibres.is_empty() {
        return Err(err.at(hn, "no nodes after the header".into()));
    }
    let mut net = Network::from_fibres(fibres, 1.0, None);
    net.spacing = node_spacing(&net, path, spacing)?;
    Ok(net)
}

/// Builds the errors of one table file at a line.
struct LineErr<'a>(&'a Path);

impl LineErr<'_> {
    fn at(&self, line: usize, message: String) -> Error {
        Error::Line {
            path: self.0.to_path_buf(),
            line,
            message,
        }
    }
}

fn check_header(header: &str, line: usize, err: &LineErr) -> Result<()> {
    let cols: Vec<String> = header
        .split(',')
        .map(|c| c.trim().to_ascii_lowercase())
        .collect();
    if cols != ["fibre", "x", "y", "z"] {
        return Err(err.at(
            line,
            format!("header is `{}`; expected `fibre,x,y,z`", header.trim()),
        ));
    }
    Ok(())
}

/// One data row: the fibre label and the node's position.
fn parse_row(line: &str, ln: usize, err: &LineErr) -> Result<(i64, Vector3<f64>)> {
    let f: Vec<&str> = line.split(',').map(str::trim).collect();
    if f.len() != 4 {
        return Err(err.at(ln, format!("{} fields; expected 4 (fibre,x,y,z)", f.len())));
    }
    let label: i64 = f[0]
        .parse()
        .map_err(|_| err.at(ln, format!("fibre `{}` is not an integer", f[0])))?;
    let mut p = Vector3::zeros();
    for (k, axis) in ["x", "y", "z"].into_iter().enumerate() {
        let v: f64 = f[k + 1]
            .parse()
            .map_err(|_| err.at(ln, format!("{axis} = `{}` is not a number", f[k + 1])))?;
        if !v.is_finite() {
            return Err(err.at(ln, format!("{axis} = {v} is not finite")));
        }
        p[k] = v;
    }
    Ok((label, p))
}

/// The data rows grouped into fibres: each label's rows consecutive, no node repeating the
/// one before it.
fn read_fibres<'t>(
    lines: impl Iterator<Item = (usize, &'t str)>,
    err: &LineErr,
) -> Result<Vec<Vec<Vector3<f64>>>> {
    let mut fibres: Vec<Vec<Vector3<f64>>> = Vec::new();
    let mut labels: Vec<i64> = Vec::new();
    for (ln, line) in lines {
        let (label, p) = parse_row(line, ln, err)?;
        if labels.last() != Some(&label) {
            if labels.contains(&label) {
                return Err(err.at(
                    ln,
                    format!("fibre {label} appears again after other fibres; its nodes must be consecutive"),
                ));
            }
            labels.push(label);
            fibres.push(Vec::new());
        }
        let fib = fibres.last_mut().expect("pushed");
        if fib.last().is_some_and(|prev| (p - prev).norm() == 0.0) {
            return Err(err.at(
                ln,
                format!("node repeats the previous node of fibre {label}"),
            ));
        }
        fib.push(p);
    }
    Ok(fibres)
}

/// The nominal spacing Δ of the node volumes: the scene's, else the mean segment length.
fn node_spacing(net: &Network, path: &Path, spacing: Option<f64>) -> Result<f64> {
    let spacing = match spacing {
        Some(s) => s,
        None => net.mean_segment_length().ok_or_else(|| Error::Invalid {
            path: path.to_path_buf(),
            field: "network.table.spacing".into(),
            value: "absent".into(),
            allowed: "given when no fibre has two nodes".into(),
        })?,
    };
    // Finite coordinates can still be too large to measure: |Δx|² overflows past ~1e154 nm
    // and the node volume V = A Δ would be infinite.
    if !spacing.is_finite() {
        return Err(Error::Parse {
            path: path.to_path_buf(),
            message: format!(
                "the mean segment length is {spacing} nm: coordinates too large to compute with"
            ),
        });
    }
    Ok(spacing)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip() {
        let text = "fibre,x,y,z\n0,0,0,0\n0,1,0,0\n0,2,0,0\n5,0.5,1,0.25\n5,0.5,2,0.25\n";
        let net = parse(text, Path::new("t.csv"), None).unwrap();
        assert_eq!(net.fibres(), 2);
        assert_eq!(net.nodes(), 5);
        assert!((net.spacing - 1.0).abs() < 1e-15);
        assert_eq!(net.x0[3], Vector3::new(0.5, 1.0, 0.25));
    }

    #[test]
    fn errors_name_the_line() {
        let e = parse("fibre,x,y,z\n0,0,0,0\n0,zz,0,0\n", Path::new("t.csv"), None).unwrap_err();
        assert_eq!(e.to_string(), "t.csv: line 3: x = `zz` is not a number");
        let e = parse(
            "fibre,x,y,z\n0,0,0,0\n1,1,0,0\n0,2,0,0\n",
            Path::new("t.csv"),
            None,
        )
        .unwrap_err();
        assert!(e.to_string().contains("line 4"), "{e}");
        let e = parse("id,x,y\n", Path::new("t.csv"), None).unwrap_err();
        assert!(e.to_string().contains("expected `fibre,x,y,z`"), "{e}");
    }
}
