//! Regression test (fixed by kiddo 5.3, whose ImmutableKdTree handles shared coordinates).
//! What the bug looked like:
//!
//! (src/neighbours/mod.rs) builds kiddo 4.2's `ImmutableKdTree`, which panics with
//! `called Option::unwrap() on a None value` (kiddo-4.2.1
//! src/immutable/float/construction.rs:92) when more than its bucket size B = 32 points share
//! one coordinate on an axis it splits on. Ordinary perinet input does that: a straight fibre
//! along x (all y and z equal), the S1 pair of parallel fibres, any lattice-like node table,
//! a generated family with γ = 0. `perinet forces` and `perinet run` on such a scene abort
//! with a panic instead of computing.
//!
//! Proposed fix: kiddo ≥ 5's rewritten `ImmutableKdTree` handles duplicate coordinates
//! (kiddo issue #78); or replace the tree by a uniform cell list of cell size r, which is
//! exact, deterministic and indifferent to duplicates. Run these with `-- --ignored`.

mod common;

use common::*;
use nalgebra::Vector3;
use perinet::neighbours::{pairs_within, pairs_within_brute};

#[test]
fn straight_fibre_of_101_nodes_along_x() {
    let text = straight(
        1.0,
        &[([-50.0, 0.0, 0.0], [50.0, 0.0, 0.0], 0.0)],
        "[effects.bonds]\n",
    );
    let m = model(&text); // panics inside the bond search
    assert_eq!(m.net.nodes(), 101);
    assert_eq!(m.topo.len(), 100 + 99 + 98);
}

#[test]
fn neighbour_search_on_collinear_points() {
    // 100 points on the x axis, 0.5 nm apart: y and z are all equal.
    let pts: Vec<Vector3<f64>> = (0..100)
        .map(|k| Vector3::new(0.5 * k as f64, 0.0, 0.0))
        .collect();
    assert_eq!(pairs_within(&pts, 1.5), pairs_within_brute(&pts, 1.5));
}
