//! A k-d tree over a network's node positions (the `kiddo` crate), for
//! many nearest-node queries against a network that does not move between
//! them: built once in `O(n log n)`, then each query visits a few leaves
//! instead of every node (the linear scan) or the grid's rings of cells.
//!
//! Not used inside the learning loop: there every signal moves the winner
//! and its neighbours, and a tree would have to remove and re-add each of
//! them (measured in `benches/`: the grid and the scan win there).
//!
//! Exactness: kiddo's squared Euclidean distance is `sum_j (a_j - b_j)^2`
//! accumulated from the first coordinate, the same operations in the same
//! order as [`super::dist_sq`] with unit weights, so the distances agree
//! bit for bit with the brute-force scan. Ties (equally near nodes) go to
//! the smaller node index, as in every other back end.

use std::num::NonZeroUsize;

use kiddo::{ImmutableKdTree, SquaredEuclidean};

/// Nodes as a k-d tree; items are dense node indices.
pub(crate) struct NodeTree<const D: usize> {
    tree: ImmutableKdTree<f32, D>,
}

const TWO: NonZeroUsize = match NonZeroUsize::new(2) {
    Some(n) => n,
    None => unreachable!(),
};

impl<const D: usize> NodeTree<D> {
    /// A tree of the given positions, or `None` if there are none (or more
    /// than `u32::MAX`, which a network never has).
    pub fn build(pos: &[[f32; D]]) -> Option<Self> {
        if pos.is_empty() {
            return None;
        }
        let tree = ImmutableKdTree::new_from_slice(pos).ok()?;
        Some(NodeTree { tree })
    }

    /// The nearest node to `v` and its squared distance.
    pub fn nearest(&self, v: &[f32; D]) -> (u32, f32) {
        let two = self
            .tree
            .query(v)
            .nearest_n::<SquaredEuclidean<f32>>(TWO)
            .execute();
        let (Some(a), b) = (two.first(), two.get(1)) else {
            return (u32::MAX, f32::INFINITY);
        };
        match b {
            Some(b) if b.distance == a.distance => self.smallest_at(v, a.distance),
            _ => (a.item, a.distance),
        }
    }

    /// Among the nodes at exactly distance `d` (a tie), the smallest index.
    #[cold]
    fn smallest_at(&self, v: &[f32; D], d: f32) -> (u32, f32) {
        let all = self
            .tree
            .query(v)
            .within::<SquaredEuclidean<f32>>(d)
            .unsorted()
            .execute();
        let i = all
            .iter()
            .filter(|r| r.distance == d)
            .map(|r| r.item)
            .min()
            .unwrap_or(u32::MAX);
        (i, d)
    }
}
