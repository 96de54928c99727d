//! Where fibres really touch in 3-D: segment pairs of different fibres whose centre lines come
//! closer than the contact distance, grouped into crossovers. A top-view crossing that is
//! apart in z is not a crossover.

use super::geometry::segment_distance;
use super::Network;
use crate::neighbours::PointIndex;
use nalgebra::Vector3;

/// One crossover between fibres `a < b`.
#[derive(Debug, Clone, PartialEq)]
pub struct Crossover {
    pub a: u32,
    pub b: u32,
    /// Midpoints of the closest approach of each touching segment pair.
    pub contacts: Vec<Vector3<f64>>,
    /// Closest centre-line distance (nm).
    pub min_distance: f64,
}

struct Contact {
    a: u32,
    b: u32,
    sa: usize,
    sb: usize,
    point: Vector3<f64>,
    dist: f64,
}

/// Segments of the network as node index pairs; a one-node fibre is a point segment.
fn segments(net: &Network) -> Vec<(usize, usize)> {
    let mut s = Vec::new();
    for k in 0..net.fibres() {
        let r = net.fibre_range(k);
        if r.len() == 1 {
            s.push((r.start, r.start));
        }
        for i in r.start + 1..r.end {
            s.push((i - 1, i));
        }
    }
    s
}

/// Finds the crossovers. Touching segment pairs of the same two fibres belong to one crossover
/// when their segment indices are within `join_within` of each other along both fibres.
pub fn find(net: &Network, contact_distance: f64, join_within: usize) -> Vec<Crossover> {
    let segs = segments(net);
    let mids: Vec<Vector3<f64>> = segs
        .iter()
        .map(|&(i, j)| 0.5 * (net.x0[i] + net.x0[j]))
        .collect();
    let max_half = segs
        .iter()
        .map(|&(i, j)| 0.5 * (net.x0[j] - net.x0[i]).norm())
        .fold(0.0, f64::max);
    let reach = contact_distance + 2.0 * max_half;
    let index = PointIndex::new_for_radius(&mids, reach);
    let mut contacts = Vec::new();
    let mut buf = Vec::new();
    for (s, &(i0, i1)) in segs.iter().enumerate() {
        buf.clear();
        index.within(&mids, &mids[s], reach, &mut buf);
        let fa = net.fibre[i0];
        for &t in &buf {
            let (j0, j1) = segs[t as usize];
            let fb = net.fibre[j0];
            if fb <= fa {
                continue;
            }
            let (d, c1, c2) = segment_distance(&net.x0[i0], &net.x0[i1], &net.x0[j0], &net.x0[j1]);
            if d < contact_distance {
                contacts.push(Contact {
                    a: fa,
                    b: fb,
                    sa: s,
                    sb: t as usize,
                    point: 0.5 * (c1 + c2),
                    dist: d,
                });
            }
        }
    }
    contacts.sort_by_key(|c| (c.a, c.b, c.sa, c.sb));
    // Group by fibre pair, then join contacts that are close along both fibres.
    let mut out = Vec::new();
    let mut start = 0;
    while start < contacts.len() {
        let mut end = start + 1;
        while end < contacts.len()
            && (contacts[end].a, contacts[end].b) == (contacts[start].a, contacts[start].b)
        {
            end += 1;
        }
        out.extend(join(&contacts[start..end], join_within));
        start = end;
    }
    out
}

/// The crossovers of one fibre pair: its touching segment pairs (sorted by `sa`, then `sb`),
/// joined when their segment indices are within `within` of each other along both fibres
/// (union-find). Each contact is compared only with those after it whose `sa` is within
/// reach, so a crumpled pair of fibres touching at thousands of segment pairs costs about
/// that many comparisons times the contacts per stretch of `within` segments, not their
/// square. A component's root is its first contact, and crossovers come in the order of
/// their first contacts, whatever order the joins are made in.
fn join(group: &[Contact], within: usize) -> Vec<Crossover> {
    debug_assert!(group
        .windows(2)
        .all(|w| (w[0].sa, w[0].sb) <= (w[1].sa, w[1].sb)));
    let mut parent: Vec<usize> = (0..group.len()).collect();
    fn root(p: &mut [usize], mut i: usize) -> usize {
        while p[i] != i {
            p[i] = p[p[i]];
            i = p[i];
        }
        i
    }
    for i in 0..group.len() {
        for j in i + 1..group.len() {
            if group[j].sa > group[i].sa + within {
                break;
            }
            if group[i].sb.abs_diff(group[j].sb) <= within {
                let (ri, rj) = (root(&mut parent, i), root(&mut parent, j));
                if ri != rj {
                    parent[ri.max(rj)] = ri.min(rj);
                }
            }
        }
    }
    let mut slot: Vec<usize> = vec![usize::MAX; group.len()];
    let mut out: Vec<Crossover> = Vec::new();
    for (i, c) in group.iter().enumerate() {
        let r = root(&mut parent, i);
        if slot[r] == usize::MAX {
            slot[r] = out.len();
            out.push(Crossover {
                a: c.a,
                b: c.b,
                contacts: Vec::new(),
                min_distance: f64::INFINITY,
            });
        }
        let x = &mut out[slot[r]];
        x.contacts.push(c.point);
        x.min_distance = x.min_distance.min(c.dist);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line(a: [f64; 3], e: [f64; 3], n: usize) -> Vec<Vector3<f64>> {
        (0..n)
            .map(|k| Vector3::from(a) + Vector3::from(e) * k as f64)
            .collect()
    }

    /// The windowed join groups contacts as comparing every pair of them does (the
    /// definition), with the same order of crossovers and of their contacts, on dense random
    /// contact sets like those of two crumpled fibres.
    #[test]
    fn join_equals_all_pairs() {
        use rand::{Rng, SeedableRng};
        fn by_all_pairs(group: &[Contact], within: usize) -> Vec<Vec<usize>> {
            let mut label: Vec<usize> = (0..group.len()).collect();
            loop {
                let mut moved = false;
                for i in 0..group.len() {
                    for j in 0..group.len() {
                        if group[i].sa.abs_diff(group[j].sa) <= within
                            && group[i].sb.abs_diff(group[j].sb) <= within
                            && label[j] < label[i]
                        {
                            label[i] = label[j];
                            moved = true;
                        }
                    }
                }
                if !moved {
                    break;
                }
            }
            let mut firsts: Vec<usize> = Vec::new();
            let mut out: Vec<Vec<usize>> = Vec::new();
            for (i, &l) in label.iter().enumerate() {
                match firsts.iter().position(|&f| f == l) {
                    Some(k) => out[k].push(i),
                    None => {
                        firsts.push(l);
                        out.push(vec![i]);
                    }
                }
            }
            out
        }
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        for (n, span) in [(40, 60), (300, 200), (2000, 300)] {
            let mut group: Vec<Contact> = (0..n)
                .map(|k| Contact {
                    a: 0,
                    b: 1,
                    sa: rng.gen_range(0..span),
                    sb: rng.gen_range(0..span),
                    point: Vector3::new(k as f64, 0.0, 0.0),
                    dist: rng.gen_range(0.0..1.0),
                })
                .collect();
            group.sort_by_key(|c| (c.sa, c.sb));
            let want = by_all_pairs(&group, 4);
            let got = join(&group, 4);
            assert_eq!(got.len(), want.len(), "n = {n}");
            for (x, members) in got.iter().zip(&want) {
                let points: Vec<Vector3<f64>> = members.iter().map(|&i| group[i].point).collect();
                assert_eq!(x.contacts, points);
                let d = members
                    .iter()
                    .map(|&i| group[i].dist)
                    .fold(f64::INFINITY, f64::min);
                assert_eq!(x.min_distance, d);
            }
            assert!(
                want.len() > 1 && want.iter().any(|m| m.len() > 1),
                "n = {n}"
            );
        }
    }

    #[test]
    fn touching_in_3d_only() {
        // Fibre 0 along x at z = 0; fibre 1 along y at z = 1.0 (touching);
        // fibre 2 along y at z = 2.0 (a top-view crossing, apart in z).
        let net = Network::from_fibres(
            vec![
                line([-10.0, 0.3, 0.0], [1.0, 0.0, 0.0], 21),
                line([0.4, -10.0, 1.0], [0.0, 1.0, 0.0], 21),
                line([5.4, -10.0, 2.0], [0.0, 1.0, 0.0], 21),
            ],
            1.0,
            None,
        );
        let x = find(&net, 1.235, 4);
        assert_eq!(x.len(), 1, "{x:?}");
        assert_eq!((x[0].a, x[0].b), (0, 1));
        assert!((x[0].min_distance - 1.0).abs() < 1e-12);
    }
}
