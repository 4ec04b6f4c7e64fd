//! The grid against brute force, with nodes moving, appearing and
//! disappearing.

use super::*;
use crate::search::linear::Soa;
use crate::search::{dist_sq, Nearest2};
use rand::{Rng, SeedableRng};

fn brute<const D: usize>(pos: &[[f32; D]], v: &[f32; D], w: &[f32; D]) -> Nearest2 {
    let mut b = Nearest2::empty();
    for (i, p) in pos.iter().enumerate() {
        b.offer_in_order(dist_sq(v, p, w), i as u32);
    }
    b
}

/// Random nodes that move, appear and disappear (with the engine's
/// renumbering); every query, also far outside the box, must match the
/// brute-force scan and the linear back end exactly.
fn churn<const D: usize>(seed: u64, w: [f32; D], npc: f32) {
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(seed);
    let mut pos: Vec<[f32; D]> = (0..300)
        .map(|_| std::array::from_fn(|j| rng.random::<f32>() * (1.0 + j as f32)))
        .collect();
    // a few exact duplicates to exercise the tie-break
    pos[7] = pos[3];
    pos[11] = pos[3];
    let mut grid = Grid::build(&pos, npc);
    for round in 0..3000 {
        let v: [f32; D] = std::array::from_fn(|_| rng.random::<f32>() * 5.0 - 2.0);
        let v = if round % 97 == 0 { pos[3] } else { v };
        let want = brute(&pos, &v, &w);
        assert_eq!(grid.nearest2(&v, &w, &pos), want, "round {round}");
        assert_eq!(Soa::build(&pos).nearest2(&v, &w, true), want);
        match rng.random_range(0..10) {
            0 if pos.len() > 3 => {
                let i = rng.random_range(0..pos.len());
                let last = pos.len() - 1;
                pos.swap_remove(i);
                grid.removed(i as u32, (i != last).then_some(last as u32));
            }
            1 => {
                let p: [f32; D] = std::array::from_fn(|_| rng.random::<f32>() * 3.0 - 1.0);
                pos.push(p);
                grid.add((pos.len() - 1) as u32, &p);
            }
            _ => {
                let i = rng.random_range(0..pos.len());
                let eps = if rng.random_bool(0.5) { 0.05 } else { 0.5 };
                let mut step = 0.0f32;
                for j in 0..D {
                    let d = eps * (v[j] - pos[i][j]);
                    pos[i][j] += d;
                    step = step.max(d.abs());
                }
                grid.moved(i as u32, &pos[i], step);
            }
        }
    }
}

#[test]
fn grid_equals_brute_force_2d() {
    churn::<2>(1, [1.0, 1.0], 2.0);
    churn::<2>(2, [0.5, 3.0], 0.5);
}

#[test]
fn grid_equals_brute_force_3d() {
    churn::<3>(3, [1.0, 1.0, 1.0], 2.0);
    churn::<3>(4, [2.0, 1.0, 0.25], 6.0);
}

#[test]
fn grid_equals_brute_force_1d_and_5d() {
    churn::<1>(5, [1.0], 2.0);
    churn::<5>(6, [1.0, 1.0, 1.0, 4.0, 0.1], 2.0);
}

#[test]
fn degenerate_boxes() {
    // all nodes on a line in 3-D, and all at one point
    let line: Vec<[f32; 3]> = (0..50).map(|i| [i as f32 * 0.1, 0.0, 0.0]).collect();
    let g = Grid::build(&line, 2.0);
    let w = [1.0; 3];
    for v in [[0.33, 0.0, 0.0], [2.0, 5.0, -1.0], [-3.0, 0.0, 0.1]] {
        assert_eq!(g.nearest2(&v, &w, &line), brute(&line, &v, &w));
    }
    let same = vec![[1.0f32, 2.0, 3.0]; 5];
    let g = Grid::build(&same, 2.0);
    let v = [0.0, 0.0, 0.0];
    let r = g.nearest2(&v, &w, &same);
    assert_eq!((r.i1, r.i2), (0, 1));
}
