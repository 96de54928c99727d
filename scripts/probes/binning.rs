//! The timing program of scripts/probe-binning.sh (built there against the working tree's
//! engine as a library): for each frame FILE (FILE.pos: the positions as f64 triples, FILE.fib:
//! each node's fibre as u32, little-endian), the medians over 7 rounds of 40 of the vdW list's
//! two binnings at the default reach (cut-off + skin, 4 nm): the node cells a full build leaves
//! for the row searches (`CellList::for_search`) and the cluster search that starts a full build
//! (`Clusters::search`), with the clusters and cluster pairs it finds, and the cells of the
//! reach's width the nodes' box spans (the cell list keeps a dense table up to 16 a node).
use nalgebra::Vector3;
use perinet::neighbours::cells::CellList;
use perinet::neighbours::clusters::Clusters;
use std::time::Instant;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    v[v.len() / 2]
}

fn read(path: &str, width: usize) -> Vec<u8> {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{path}: {e}"));
    assert_eq!(bytes.len() % width, 0, "{path}: not whole records of {width} bytes");
    bytes
}

fn main() {
    let threads: usize = std::env::var("THREADS").map_or(2, |s| s.parse().expect("THREADS"));
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build_global()
        .expect("one pool");
    const REACH: f64 = 4.0;
    for base in std::env::args().skip(1) {
        let f: Vec<f64> = read(&format!("{base}.pos"), 24)
            .chunks(8)
            .map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")))
            .collect();
        let x: Vec<Vector3<f64>> = f.chunks(3).map(|c| Vector3::new(c[0], c[1], c[2])).collect();
        let fibre: Vec<u32> = read(&format!("{base}.fib"), 4)
            .chunks(4)
            .map(|c| u32::from_le_bytes(c.try_into().expect("4 bytes")))
            .collect();
        assert_eq!(x.len(), fibre.len(), "{base}: positions and fibres differ in count");
        let (mut cells, mut search) = (Vec::new(), Vec::new());
        for _ in 0..7 {
            let t0 = Instant::now();
            for _ in 0..40 {
                std::hint::black_box(CellList::for_search(&x, &fibre, REACH));
            }
            cells.push(t0.elapsed().as_secs_f64() / 40.0 * 1e3);
            let t0 = Instant::now();
            for _ in 0..40 {
                std::hint::black_box(Clusters::search(&x, &fibre, REACH));
            }
            search.push(t0.elapsed().as_secs_f64() / 40.0 * 1e3);
        }
        let c = Clusters::search(&x, &fibre, REACH);
        // The cells of the reach's width the nodes' box spans, against the most the cell
        // list keeps a dense table for (16 per node, and 4096).
        let (lo, hi) = x.iter().fold(
            (Vector3::repeat(f64::INFINITY), Vector3::repeat(f64::NEG_INFINITY)),
            |(lo, hi), p| (lo.inf(p), hi.sup(p)),
        );
        let span: f64 = (0..3).map(|k| ((hi[k] - lo[k]) / REACH).floor() + 1.0).product();
        println!(
            "{}: {} nodes, box {:.3e} cells (dense up to {}), node cells {:.3} ms, cluster search {:.3} ms ({} clusters, {} cluster pairs), {threads} threads",
            base.rsplit('/').next().unwrap_or(&base),
            x.len(),
            span,
            16 * x.len() + 4096,
            median(cells),
            median(search),
            c.len(),
            c.pairs() / 2
        );
    }
}
