//! One frame's evidence: the GNG nodes with their weights (eqs. 24-25), the
//! silhouette and the floor. The nodes are stored in blocks of nearby nodes
//! (the node loop's unit of work, see [`super::segments`]); the layout is
//! private to the fitness.

use glam::Vec3;

use super::{NodeWeighting, Silhouette};
use crate::{Error, Plane};

/// One frame's evidence: the GNG nodes with their weights, and the
/// silhouette.
#[derive(Debug, Clone, Default)]
pub struct Evidence {
    // The nodes are stored in blocks of up to `BLOCK` nodes near each
    // other (see `spatial_order`); `pos[i]` is where input node `i` went.
    pub(crate) xs: Vec<f32>,
    pub(crate) ys: Vec<f32>,
    pub(crate) zs: Vec<f32>,
    /// The nodes' weights in stored order, padded with zeros to whole
    /// blocks (the padding scores nothing).
    pub(crate) block_weights: Vec<f32>,
    pub(crate) pos: Vec<u32>,
    /// Each node's number of edges, in the order given.
    degrees: Vec<usize>,
    pub(crate) blocks: Vec<Block>,
    pub(crate) weight_sum: f32,
    pub(crate) silhouette: Silhouette,
    /// The floor the person stands on, when the foreground reaches it.
    pub(crate) ground: Option<Plane>,
}

impl Evidence {
    /// Evidence from node positions and degrees (the GNG graph) and an
    /// optional silhouette.
    pub fn new(
        nodes: &[Vec3],
        degrees: &[usize],
        weighting: NodeWeighting,
        silhouette: Option<Silhouette>,
    ) -> Result<Self, Error> {
        if nodes.len() != degrees.len() {
            return Err(Error::InvalidParameter {
                name: "degrees",
                reason: format!("{} degrees for {} nodes", degrees.len(), nodes.len()),
            });
        }
        if nodes.iter().any(|p| !p.is_finite()) {
            return Err(Error::NonFinite {
                what: "GNG node position".into(),
            });
        }
        let weight = |k: usize| weighting.weight(k);
        let mut order: Vec<u32> = (0..nodes.len() as u32).collect();
        let mut blocks = Vec::with_capacity(nodes.len().div_ceil(BLOCK));
        spatial_order(nodes, &mut order, &mut blocks);
        let mut pos = vec![0u32; nodes.len()];
        for (k, &i) in order.iter().enumerate() {
            pos[i as usize] = k as u32;
        }
        // Coordinates padded to whole blocks with a far-away node that no
        // cylinder reaches.
        let padded = nodes.len().div_ceil(BLOCK) * BLOCK;
        let gather = |f: &dyn Fn(usize) -> f32, pad: Option<f32>| -> Vec<f32> {
            let mut v: Vec<f32> = order.iter().map(|&i| f(i as usize)).collect();
            if let Some(p) = pad {
                v.resize(padded, p);
            }
            v
        };
        let block_weights = gather(&|i| weight(degrees[i]), Some(0.0));
        let weight_sum = degrees.iter().map(|&k| weight(k)).sum::<f32>().max(1e-6);
        Ok(Evidence {
            xs: gather(&|i| nodes[i].x, Some(FAR)),
            ys: gather(&|i| nodes[i].y, Some(FAR)),
            zs: gather(&|i| nodes[i].z, Some(FAR)),
            block_weights,
            pos,
            degrees: degrees.to_vec(),
            blocks,
            weight_sum,
            silhouette: silhouette.unwrap_or_default(),
            ground: None,
        })
    }

    /// The same evidence, saying that the person stands on `floor` (the
    /// foreground reaches down to the floor cut): the stance term then
    /// holds the lower ankle at ankle height above it.
    #[must_use]
    pub fn with_ground(mut self, floor: Plane) -> Self {
        self.ground = Some(floor);
        self
    }

    /// The floor the person stands on, if the evidence says so.
    #[must_use]
    pub fn ground(&self) -> Option<Plane> {
        self.ground
    }

    /// Number of nodes.
    #[must_use]
    pub fn node_count(&self) -> usize {
        self.pos.len()
    }

    /// The weights of the stored nodes, without the padding.
    #[cfg(test)]
    pub(crate) fn weights(&self) -> &[f32] {
        &self.block_weights[..self.node_count()]
    }

    /// Length of the stored (block-padded) coordinate arrays.
    pub(crate) fn stored_len(&self) -> usize {
        self.xs.len()
    }

    /// Each node's number of edges (in the order given to
    /// [`Evidence::new`]).
    #[must_use]
    pub fn degrees(&self) -> &[usize] {
        &self.degrees
    }

    /// The person's silhouette, if the evidence has one.
    #[must_use]
    pub fn silhouette(&self) -> Option<&Silhouette> {
        self.silhouette
            .projection
            .is_some()
            .then_some(&self.silhouette)
    }

    /// The evidence as the plain reference fitness reads it
    /// ([`super::reference_terms`]), its nodes in the order given to
    /// [`Evidence::new`] gathered into `nodes`.
    pub fn reference<'a>(&'a self, nodes: &'a mut Vec<Vec3>) -> super::ReferenceEvidence<'a> {
        nodes.clear();
        nodes.extend((0..self.node_count()).map(|i| self.node(i)));
        super::ReferenceEvidence {
            nodes,
            degrees: &self.degrees,
            silhouette: self.silhouette(),
            ground: self.ground,
        }
    }

    /// The position of node `i` (in the order given to [`Evidence::new`]).
    ///
    /// # Panics
    /// If `i` is not below [`Evidence::node_count`].
    #[must_use]
    pub fn node(&self, i: usize) -> Vec3 {
        self.at(self.pos[i] as usize)
    }

    /// The node stored at `k` (the evidence's own order).
    pub(crate) fn at(&self, k: usize) -> Vec3 {
        Vec3::new(self.xs[k], self.ys[k], self.zs[k])
    }

    /// The lowest and highest of the nodes' positions along `dir` (their
    /// dot products with it); infinities without nodes.
    pub(crate) fn span_along(&self, dir: Vec3) -> (f32, f32) {
        (0..self.node_count())
            .map(|i| self.node(i).dot(dir))
            .fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), h| {
                (lo.min(h), hi.max(h))
            })
    }

    /// The centroid of the nodes (ERRATA 17: it seeds the root position).
    #[must_use]
    pub fn centroid(&self) -> Option<Vec3> {
        let n = self.node_count();
        (n > 0).then(|| {
            // In input order (as the literal term; the node term sums in
            // stored order).
            let s = |v: &[f32]| self.pos.iter().map(|&k| v[k as usize]).sum::<f32>() / n as f32;
            Vec3::new(s(&self.xs), s(&self.ys), s(&self.zs))
        })
    }
}

/// Nodes per block of [`Evidence`].
pub(crate) const BLOCK: usize = 8;

/// Coordinate of the padding nodes that fill the last block (metres): far
/// beyond every cylinder's reach, small enough to square in `f32`.
const FAR: f32 = 1.0e6;

/// The bounding box of one block of stored nodes (block `k` holds nodes
/// `k * BLOCK ..`): the node loop skips a link's cylinder for every block
/// its reach cannot touch.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Block {
    pub(crate) lo: Vec3,
    pub(crate) hi: Vec3,
}

/// Orders `idx` (indices into `nodes`) into blocks of [`BLOCK`] nearby
/// nodes by recursive halving along the widest axis of their bounding box
/// (a k-d tree's leaves), appending the blocks' boxes to `blocks`. Ties
/// break by index, so the order depends only on the input.
fn spatial_order(nodes: &[Vec3], idx: &mut [u32], blocks: &mut Vec<Block>) {
    if idx.is_empty() {
        return;
    }
    let (lo, hi) = idx.iter().fold(
        (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
        |(lo, hi), &i| (lo.min(nodes[i as usize]), hi.max(nodes[i as usize])),
    );
    if idx.len() <= BLOCK {
        blocks.push(Block { lo, hi });
        return;
    }
    let extent = hi - lo;
    let axis = if extent.x >= extent.y && extent.x >= extent.z {
        0
    } else if extent.y >= extent.z {
        1
    } else {
        2
    };
    idx.sort_unstable_by(|&a, &b| {
        nodes[a as usize][axis]
            .total_cmp(&nodes[b as usize][axis])
            .then(a.cmp(&b))
    });
    // Whole blocks on the left, so only the last block is short.
    let left = (idx.len().div_ceil(BLOCK) / 2) * BLOCK;
    let (l, r) = idx.split_at_mut(left);
    spatial_order(nodes, l, blocks);
    spatial_order(nodes, r, blocks);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fitness::test_support::unit_stream;

    #[test]
    fn nodes_are_stored_in_bounded_blocks_and_found_in_input_order() {
        let mut next = unit_stream(7);
        let nodes: Vec<Vec3> = (0..77)
            .map(|_| Vec3::new(next(), next() * 2.0, 3.0 + next()))
            .collect();
        let degrees: Vec<usize> = (0..nodes.len()).map(|i| 1 + i % 4).collect();
        let ev = Evidence::new(&nodes, &degrees, NodeWeighting::Degree, None).unwrap();
        for (i, p) in nodes.iter().enumerate() {
            assert_eq!(ev.node(i), *p);
            assert_eq!(ev.weights()[ev.pos[i] as usize], degrees[i] as f32);
        }
        // one box per block of BLOCK stored nodes, bounding its nodes; the
        // padding that fills the last block lies outside every box
        assert_eq!(ev.blocks.len(), nodes.len().div_ceil(BLOCK));
        assert_eq!(ev.stored_len(), ev.blocks.len() * BLOCK);
        for k in 0..ev.stored_len() {
            let b = ev.blocks[k / BLOCK];
            let g = ev.at(k);
            let inside = g.cmpge(b.lo).all() && g.cmple(b.hi).all();
            assert_eq!(inside, k < nodes.len(), "stored node {k}");
        }
        // the boxes are a k-d tree's disjoint leaves: together no larger
        // than the cloud's box (eight random nodes span about half of it)
        let volume = |lo: Vec3, hi: Vec3| (hi - lo).max(Vec3::ZERO).element_product();
        let total: f32 = ev.blocks.iter().map(|b| volume(b.lo, b.hi)).sum();
        assert!(total <= volume(Vec3::new(0.0, 0.0, 3.0), Vec3::new(1.0, 2.0, 4.0)));
    }

    #[test]
    fn weights_follow_the_degree() {
        let nodes = [Vec3::ZERO, Vec3::X];
        let deg = Evidence::new(&nodes, &[1, 3], NodeWeighting::Degree, None).unwrap();
        let inv = Evidence::new(&nodes, &[1, 4], NodeWeighting::InverseDegree, None).unwrap();
        assert_eq!(deg.weights(), [1.0, 3.0]);
        assert_eq!(inv.weights(), [1.0, 0.25]);
        assert!(Evidence::new(&nodes, &[1], NodeWeighting::Degree, None).is_err());
        assert!(Evidence::new(&[Vec3::NAN], &[1], NodeWeighting::Degree, None).is_err());
    }
}
