//! S1 (paper §3.4, Fig. 3): convergence of the vdW force between two parallel straight
//! fibres with the node spacing. No time stepping: the total force on one fibre is summed
//! from the model's per-node forces at the reference state (`Model::forces`, the path of
//! `perinet forces`), F_y/F_0 against Δx/(s_max − s_0).

use crate::framework::{Ctx, Report};
use crate::paper;
use crate::plot::{self, Figure, Series};
use crate::scenes;
use crate::text::{pct, table, within};
use nalgebra::Vector3;
use perinet::model::Model;
use perinet::scene::{NetworkSource, Scene};
use perinet::Result;
use serde::{Deserialize, Serialize};

/// The paper's zero-force and peak-force separations (nm), §3.4.
pub const S0: f64 = 1.235;
pub const S_MAX: f64 = 1.372;
/// Fibre length (nm).
pub const LENGTH: f64 = 200.0;
/// Unit fibre axis and unit separation direction: the paper's x and y rotated rigidly off
/// the coordinate axes (see the scene file for why).
pub const AXIS: [f64; 3] = [0.8, 0.48, 0.36];
pub const NORMAL: [f64; 3] = [0.6, -0.64, -0.48];
/// Spacing of the reference sum F_0 (nm).
pub const DX_REF: f64 = 0.05;
/// The distances of the paper's Fig. 3 (nm).
pub const DISTANCES: [f64; 2] = [1.5, 3.0];

/// Total force (pN) on fibre 0 from fibre 1 along the separation at distance d, spacing dx,
/// fibre 1 shifted by dx/2 along its axis or not.
pub fn fibre_force(base: &Scene, d: f64, dx: f64, shifted: bool) -> Result<f64> {
    let mut s = base.clone();
    if let NetworkSource::Straight(st) = &mut s.network {
        st.spacing = dx;
        for k in 0..3 {
            st.fibres[0].start[k] = 0.0;
            st.fibres[0].end[k] = LENGTH * AXIS[k];
            st.fibres[1].start[k] = d * NORMAL[k];
            st.fibres[1].end[k] = d * NORMAL[k] + LENGTH * AXIS[k];
        }
        st.fibres[1].shift = if shifted { 0.5 * dx } else { 0.0 };
    }
    let ls = scenes::load(&s, scenes::S1.0)?;
    let mut model = Model::build(&ls)?;
    let x = model.net.x0.clone();
    let mut f = vec![Vector3::zeros(); x.len()];
    model.forces(&x, &mut f);
    let n = Vector3::from(NORMAL);
    Ok(model.net.fibre_range(0).map(|i| f[i].dot(&n)).sum::<f64>())
}

pub fn spacings(quick: bool) -> Vec<f64> {
    if quick {
        vec![0.2, 0.5, 1.0, 1.5, 2.0]
    } else {
        (2..=20).map(|k| k as f64 / 10.0).collect()
    }
}

/// What S1 measured at one distance.
#[allow(non_snake_case)]
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Distance {
    pub d: f64,
    pub f0_pN: f64,
    /// |F(2 DX_REF)/F(DX_REF) − 1|: how converged F_0 is.
    pub f0_change: f64,
    /// (Δx, F/F_0) aligned and shifted.
    pub aligned: Vec<(f64, f64)>,
    pub shifted: Vec<(f64, f64)>,
}

impl Distance {
    /// |aligned − shifted| at spacing dx (F_0 units).
    pub fn diff_at(&self, dx: f64) -> f64 {
        let at = |v: &[(f64, f64)]| {
            v.iter()
                .find(|p| (p.0 - dx).abs() < 1e-9)
                .map_or(f64::NAN, |p| p.1)
        };
        (at(&self.aligned) - at(&self.shifted)).abs()
    }
    /// The largest |aligned − shifted| and its spacing.
    pub fn worst(&self) -> (f64, f64) {
        self.aligned
            .iter()
            .zip(&self.shifted)
            .map(|(a, b)| (a.0, (a.1 - b.1).abs()))
            .fold((f64::NAN, 0.0), |m, p| if p.1 > m.1 { p } else { m })
    }
    /// Whether |aligned − shifted| never falls as Δx grows.
    pub fn grows_with_spacing(&self) -> bool {
        let d: Vec<f64> = self
            .aligned
            .iter()
            .zip(&self.shifted)
            .map(|(a, b)| (a.1 - b.1).abs())
            .collect();
        d.windows(2).all(|w| w[1] >= w[0])
    }
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct S1Data {
    pub spacings: Vec<f64>,
    pub distances: Vec<Distance>,
}

pub fn measure(quick: bool) -> Result<S1Data> {
    let base = scenes::base(scenes::S1);
    let mut distances = Vec::new();
    for d in DISTANCES {
        let f0 = fibre_force(&base, d, DX_REF, false)?;
        let f0_half = fibre_force(&base, d, 2.0 * DX_REF, false)?;
        let (mut aligned, mut shifted) = (Vec::new(), Vec::new());
        for dx in spacings(quick) {
            aligned.push((dx, fibre_force(&base, d, dx, false)? / f0));
            shifted.push((dx, fibre_force(&base, d, dx, true)? / f0));
        }
        distances.push(Distance {
            d,
            f0_pN: f0,
            f0_change: (f0_half / f0 - 1.0).abs(),
            aligned,
            shifted,
        });
    }
    Ok(S1Data {
        spacings: spacings(quick),
        distances,
    })
}

/// The page and its finding, from the data alone.
pub fn page(data: &S1Data) -> (String, String) {
    let dx = paper::S1_SPACING;
    let claim = data
        .distances
        .iter()
        .find(|d| d.d == paper::S1_DISTANCE)
        .map_or(f64::NAN, |d| d.diff_at(dx));
    let rows: Vec<Vec<String>> = data
        .distances
        .iter()
        .map(|d| {
            let (at, w) = d.worst();
            vec![
                format!("{}", d.d),
                format!("{:.4}", d.f0_pN),
                format!("{:.2e}", d.f0_change),
                pct(d.diff_at(dx)),
                format!("{} at Δx = {at:.1}", pct(w)),
            ]
        })
        .collect();
    let per_d: Vec<String> = data
        .distances
        .iter()
        .map(|d| format!("{} at d = {} nm", pct(d.diff_at(dx)), d.d))
        .collect();
    let growing: Vec<String> = data
        .distances
        .iter()
        .map(|d| {
            format!(
                "{} at d = {} nm (largest {} at Δx = {:.1} nm)",
                if d.grows_with_spacing() {
                    "grows steadily"
                } else {
                    "does not grow steadily"
                },
                d.d,
                pct(d.worst().1),
                d.worst().0
            )
        })
        .collect();
    let (close, far) = (
        data.distances.iter().min_by(|a, b| a.d.total_cmp(&b.d)),
        data.distances.iter().max_by(|a, b| a.d.total_cmp(&b.d)),
    );
    let sensitivity = match (close, far) {
        (Some(c), Some(f)) if c.d < f.d => format!(
            " The closer pair (d = {} nm) is {} sensitive to the placement than the farther \
             (d = {} nm): largest differences {} and {}.",
            c.d,
            if c.worst().1 > f.worst().1 {
                "more"
            } else {
                "not more"
            },
            f.d,
            pct(c.worst().1),
            pct(f.worst().1)
        ),
        _ => String::new(),
    };
    let finding = format!(
        "**Finding.** At Δx = {dx} nm the aligned and the shifted placements differ by {} \
         ({} the paper's < {} at d = {} nm, where they differ by {}); with Δx the difference {}.{}",
        crate::text::list(&per_d),
        within(claim, paper::S1_PLACEMENT_DIFF),
        pct(paper::S1_PLACEMENT_DIFF),
        paper::S1_DISTANCE,
        pct(claim),
        crate::text::list(&growing),
        sensitivity
    );
    let page = format!(
        "Two straight parallel fibres of {LENGTH} nm, a distance d apart (d = {} nm), nodes \
         Δx apart (Δx = {} nm), fibre 2 either aligned with fibre 1 or shifted by Δx/2. F_y is \
         the total vdW force on fibre 1 normal to the fibres (towards fibre 2), summed from \
         `Model::forces` at the reference state (no time stepping); F₀ is the same sum at \
         Δx = {DX_REF} nm (aligned), whose change from Δx = {} nm is given as a check of the \
         limit. vdW as in the network runs but with the cut-off of \
         `scenes/s1_vdw_convergence.toml` so that d = 3 nm sees the tail. The pair lies along \
         a generic axis (a rigid rotation of the paper's layout, which changes no distance). \
         Numbers: [s1.csv](s1.csv).\n\n\
         | | paper (Fig. 3) | perinet |\n|---|---|---|\n\
         | aligned vs shifted at Δx = {dx} nm, d = {} nm | < {} | {} of F₀ |\n\n\
         {}\n\
         ![d = 1.5 nm](s1_d1.5.png)\n\n![d = 3 nm](s1_d3.png)\n\n{finding}\n",
        crate::text::list(&DISTANCES.map(|d| d.to_string())),
        crate::text::list(
            &data
                .spacings
                .iter()
                .map(|d| d.to_string())
                .collect::<Vec<_>>()
        ),
        2.0 * DX_REF,
        paper::S1_DISTANCE,
        pct(paper::S1_PLACEMENT_DIFF),
        pct(claim),
        table(
            &[
                "d (nm)",
                "F₀ (pN)",
                "\\|F(2Δ₀)/F(Δ₀) − 1\\|",
                &format!("\\|aligned − shifted\\| at Δx = {dx}"),
                "largest \\|aligned − shifted\\|",
            ],
            &rows
        ),
    );
    (page, finding)
}

pub fn run(ctx: &mut Ctx) -> Result<Report> {
    let data = measure(ctx.quick)?;
    let s = S_MAX - S0;
    let mut csv = String::from("d_nm,dx_nm,dx_over_s,config,fy_over_f0,f0_pN\n");
    for d in &data.distances {
        for (config, v) in [("aligned", &d.aligned), ("shifted", &d.shifted)] {
            for (dx, r) in v {
                csv.push_str(&format!(
                    "{},{dx:?},{:?},{config},{r:?},{:?}\n",
                    d.d,
                    dx / s,
                    d.f0_pN
                ));
            }
        }
        let scaled = |v: &[(f64, f64)]| v.iter().map(|p| (p.0 / s, p.1)).collect();
        let fig = Figure {
            title: format!("S1: vdW force between two parallel fibres, d = {} nm", d.d),
            x_label: "Δx / (s_max − s₀)".into(),
            y_label: "F_y / F₀".into(),
            series: vec![
                Series::points("aligned", scaled(&d.aligned), 0),
                Series::points("shifted by Δx/2", scaled(&d.shifted), 1),
            ],
            hlines: vec![1.0],
            ..Default::default()
        };
        plot::save(&fig, &ctx.dir, &format!("s1_d{}", d.d))?;
    }
    perinet::io::atomic::write(&ctx.dir.join("s1.csv"), csv.as_bytes())?;
    let (page, finding) = page(&data);
    Ok(Report {
        title: "S1: vdW force convergence between two parallel fibres (paper Fig. 3)".into(),
        page,
        finding,
        results: serde_json::to_value(&data).expect("serialises"),
    })
}
