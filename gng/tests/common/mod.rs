//! Helpers shared by the integration tests.
#![allow(dead_code)]

use std::collections::{BTreeSet, HashMap};

use gng::reference::ReferenceGng;
use gng::Gng;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64Mcg;

pub fn rng(seed: u64) -> Pcg64Mcg {
    Pcg64Mcg::seed_from_u64(seed)
}

/// `n` points uniform on `[0, 1]^D`.
pub fn uniform<const D: usize>(n: usize, seed: u64) -> Vec<[f32; D]> {
    let mut r = rng(seed);
    (0..n)
        .map(|_| std::array::from_fn(|_| r.random::<f32>()))
        .collect()
}

/// Points on a ring (2-D) of radius 1 with some thickness.
pub fn ring(n: usize, seed: u64) -> Vec<[f32; 2]> {
    let mut r = rng(seed);
    (0..n)
        .map(|_| {
            let t = r.random::<f32>() * std::f32::consts::TAU;
            let rad = 0.8 + 0.2 * r.random::<f32>();
            [rad * t.cos(), rad * t.sin()]
        })
        .collect()
}

/// The graph as (positions in dense order, edge set of dense index pairs with ages).
pub type Shape<const D: usize> = (Vec<[f32; D]>, BTreeSet<(usize, usize, u32)>);

pub fn shape<const D: usize>(net: &Gng<D>) -> Shape<D> {
    let index: HashMap<_, _> = net.nodes().enumerate().map(|(i, n)| (n.id(), i)).collect();
    let pos = net.nodes().map(|n| n.position()).collect();
    let edges = net
        .edges()
        .map(|e| {
            let (a, b) = (index[&e.a], index[&e.b]);
            (a.min(b), a.max(b), e.age)
        })
        .collect();
    (pos, edges)
}

pub fn ref_shape<const D: usize>(net: &ReferenceGng<D>) -> Shape<D> {
    let pos = net.nodes.iter().map(|n| n.position).collect();
    let edges = net
        .edges
        .iter()
        .map(|e| (e.a.min(e.b), e.a.max(e.b), e.age))
        .collect();
    (pos, edges)
}

/// Errors and utilities in dense order.
pub fn values<const D: usize>(net: &Gng<D>) -> Vec<(f32, f32)> {
    net.nodes().map(|n| (n.error(), n.utility())).collect()
}

pub fn ref_values<const D: usize>(net: &ReferenceGng<D>) -> Vec<(f32, f32)> {
    net.nodes
        .iter()
        .map(|n| (n.error as f32, n.utility as f32))
        .collect()
}

/// Asserts two value lists agree to a relative tolerance.
pub fn assert_close(a: &[(f32, f32)], b: &[(f32, f32)], rel: f32) {
    assert_eq!(a.len(), b.len());
    for (k, (x, y)) in a.iter().zip(b).enumerate() {
        for (u, v) in [(x.0, y.0), (x.1, y.1)] {
            assert!(
                approx::relative_eq!(u, v, epsilon = 1e-30, max_relative = rel),
                "node {k}: {u} vs {v}"
            );
        }
    }
}
