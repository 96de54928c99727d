//! S1 (paper §3.4, Fig. 3): convergence of the vdW force between two parallel straight
//! fibres with the node spacing. No time stepping: the total force on one fibre is summed
//! from the model's per-node forces at the reference state (`Model::forces`, the path of
//! `perinet forces`), F_y/F_0 against Δx/(s_max − s_0).

use super::plot::{self, Figure, Series};
use super::{scenes, table, Ctx, Report};
use crate::error::Result;
use crate::model::Model;
use crate::scene::{NetworkSource, Scene};
use nalgebra::Vector3;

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

/// Total y force (pN) on fibre 0 from fibre 1 at separation d, spacing dx, fibre 1 shifted
/// by dx/2 along its axis or not.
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
        (2..=20).map(|k| k as f64 * 0.1).collect()
    }
}

pub fn run(ctx: &mut Ctx) -> Result<Report> {
    let base = scenes::base(scenes::S1);
    let s = S_MAX - S0;
    let mut csv = String::from("d_nm,dx_nm,dx_over_s,config,fy_pN,f0_pN,fy_over_f0\n");
    let mut res = serde_json::Map::new();
    let mut rows = Vec::new();
    for (k, d) in [1.5, 3.0].into_iter().enumerate() {
        let f0 = fibre_force(&base, d, DX_REF, false)?;
        let f0_half = fibre_force(&base, d, 2.0 * DX_REF, false)?;
        let mut aligned = Vec::new();
        let mut shifted = Vec::new();
        for dx in spacings(ctx.quick) {
            for sh in [false, true] {
                let f = fibre_force(&base, d, dx, sh)?;
                csv.push_str(&format!(
                    "{d},{dx:.2},{:.4},{},{f:?},{f0:?},{:?}\n",
                    dx / s,
                    if sh { "shifted" } else { "aligned" },
                    f / f0
                ));
                if sh {
                    shifted.push((dx / s, f / f0));
                } else {
                    aligned.push((dx / s, f / f0));
                }
            }
        }
        let at1 = |v: &[(f64, f64)]| {
            v.iter()
                .find(|p| (p.0 * s - 1.0).abs() < 1e-9)
                .map_or(f64::NAN, |p| p.1)
        };
        let diff1 = (at1(&aligned) - at1(&shifted)).abs();
        let worst = aligned
            .iter()
            .zip(&shifted)
            .map(|(a, b)| (a.0 * s, (a.1 - b.1).abs()))
            .fold((0.0, 0.0), |m, p| if p.1 > m.1 { p } else { m });
        rows.push(vec![
            format!("{d}"),
            format!("{f0:.4}"),
            format!("{:.2e}", (f0_half / f0 - 1.0).abs()),
            format!("{:.4}", at1(&aligned)),
            format!("{:.4}", at1(&shifted)),
            format!("{:.2} %", 100.0 * diff1),
            format!("{:.1} % at Δx = {:.1}", 100.0 * worst.1, worst.0),
        ]);
        res.insert(
            format!("d{d}"),
            serde_json::json!({
                "f0_pN": f0,
                "f0_change_dx0.1_vs_0.05": (f0_half / f0 - 1.0).abs(),
                "aligned_dx1": at1(&aligned),
                "shifted_dx1": at1(&shifted),
                "diff_dx1": diff1,
                "aligned": aligned,
                "shifted": shifted,
            }),
        );
        let fig = Figure {
            title: format!("S1: vdW force between two parallel fibres, d = {d} nm"),
            x_label: "Δx / (s_max − s₀)".into(),
            y_label: "F_y / F₀".into(),
            series: vec![
                Series::points("aligned", aligned, 0),
                Series::points("shifted by Δx/2", shifted, 1),
            ],
            hlines: vec![1.0],
            ..Default::default()
        };
        plot::save(&fig, &ctx.dir, &format!("s1_d{d}"))?;
        let _ = k;
    }
    crate::io::atomic::write(&ctx.dir.join("s1.csv"), csv.as_bytes())?;
    let d3 = res["d3"]["diff_dx1"].as_f64().unwrap_or(f64::NAN);
    let d15 = res["d1.5"]["diff_dx1"].as_f64().unwrap_or(f64::NAN);
    let page = format!(
        "Two straight parallel fibres of 200 nm, a distance d apart (d = 1.5 and 3 nm), nodes \
         Δx apart (Δx = {} nm), fibre 2 either aligned with fibre 1 or shifted by Δx/2. \
         F_y is the total vdW force on fibre 1 normal to the fibres (towards fibre 2), summed from `Model::forces` at the reference \
         state (no time stepping); F₀ is the same sum at Δx = {DX_REF} nm (aligned), whose \
         change from Δx = 0.1 nm is given as a check of the limit. vdW as in the network runs \
         (α = β = 1 zJ/nm⁶, a = 1.1 nm, pair energy w V_p V_q, V = A Δx) but with an 8 nm \
         cut-off so that d = 3 nm sees the tail, and no core cap (no pair is closer than d). \
         The pair lies along a generic axis (a rigid rotation of the paper's layout; kiddo's \
         immutable kd-tree panicked on fibres along x at z = 0; fixed since by kiddo 5, and the \
         rotation changes no distance). \
         Scene: `scenes/s1_vdw_convergence.toml`; numbers: [s1.csv](s1.csv).\n\n\
         | | paper (Fig. 3) | perinet |\n|---|---|---|\n\
         | aligned vs shifted at Δx = 1 nm, d = 3 nm | < 10 % | {:.2} % of F₀ |\n\
         | aligned vs shifted at Δx = 1 nm, d = 1.5 nm | larger (Fig. 3b) | {:.2} % of F₀ |\n\n\
         {}\n\
         ![d = 1.5 nm](s1_d1.5.png)\n\n![d = 3 nm](s1_d3.png)\n\n\
         **Finding.** {}\n",
        if ctx.quick { "0.2, 0.5, 1, 1.5, 2" } else { "0.2, 0.3, …, 2" },
        100.0 * d3,
        100.0 * d15,
        table(
            &["d (nm)", "F₀ (pN)", "|F(0.1)/F(0.05) − 1|", "aligned Δx=1", "shifted Δx=1", "|diff| Δx=1", "largest |diff|"],
            &rows
        ),
        if d3 < 0.1 {
            format!("As in the paper: at Δx = 1 nm the two equivalent placements differ by {:.2} % at d = 3 nm (< 10 %), and by {:.2} % at d = 1.5 nm; the dependence on node placement grows with Δx and is much stronger for the closer fibres.", 100.0 * d3, 100.0 * d15)
        } else {
            format!("Unlike the paper, at Δx = 1 nm the two placements differ by {:.2} % at d = 3 nm.", 100.0 * d3)
        }
    );
    Ok(Report {
        title: "S1: vdW force convergence between two parallel fibres (paper Fig. 3)".into(),
        page,
        results: serde_json::Value::Object(res),
    })
}
