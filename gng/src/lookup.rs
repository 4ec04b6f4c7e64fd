//! Nearest-node queries against a trained network: which node stands for
//! a point (eqs. 1-2 without the learning step), for one point or many.
//!
//! One query uses the network's own search structure (the grid or the
//! linear scan the training keeps in step). Many queries against the same
//! network can pay for building a k-d tree first (crate `kiddo`); which
//! structure answers is a [`Lookup`]. Every choice returns the same nodes
//! and bit-identical distances: the brute-force scan's, ties going to the
//! node listed first by [`Gng::nodes`].

use crate::gng::{check_points, check_signal};
use crate::search::linear::Soa;
use crate::search::tree::NodeTree;
use crate::{Gng, GngError, NodeId};

/// With at least this many query points (and [`KD_TREE_FROM_NODES`]
/// nodes searched by a linear scan, and unit distance weights)
/// [`Lookup::Auto`] builds a k-d tree; otherwise the network's own index
/// answers. (Building costs about 30 queries' worth.)
pub const KD_TREE_FROM_QUERIES: usize = 256;

/// See [`KD_TREE_FROM_QUERIES`]: below about 1,000 nodes the linear scan
/// is as fast as the tree.
pub const KD_TREE_FROM_NODES: usize = 1000;

/// Which structure answers a batch of nearest-node queries
/// ([`Gng::nearest_nodes_with`]). The answers are the same whichever it is.
///
/// What the measurements say (the `gng` report's `lookup` field: 20,000
/// queries against networks grown on `human20k`, best of several runs):
/// for query points on the cloud the network learned, the grid is the
/// fastest at every size (about 3-4 ms at 200-5,000 nodes, the tree
/// 5-17 ms, the scan 4-78 ms); the tree beats the linear scan from about
/// 1,000 nodes; for queries spread over the cloud's bounding box (much
/// empty space, where the grid searches ring after ring of empty cells)
/// the tree wins from about 1,000 nodes, two to four times faster than
/// the grid. [`Lookup::Auto`] follows the first finding (the grid where the
/// network has one, the tree instead of a long linear scan);
/// [`Lookup::KdTree`] is there for the second.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Lookup {
    /// The network's own index when it is the grid; when it is the linear
    /// scan, the k-d tree for a batch of at least [`KD_TREE_FROM_QUERIES`]
    /// points against at least [`KD_TREE_FROM_NODES`] nodes (a network
    /// with distance weights other than 1 always uses its own index).
    #[default]
    Auto,
    /// The search structure the training uses (the grid, or the linear
    /// scan for a small network, as [`crate::Search`] chose).
    Index,
    /// A linear scan over all nodes.
    Scan,
    /// A k-d tree (crate `kiddo`) built for the call. A network with
    /// distance weights other than 1 uses its own index instead (a tree
    /// over scaled coordinates would round differently).
    KdTree,
}

/// A point's nearest node and the (weighted) squared distance to it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NearestNode {
    /// The node.
    pub node: NodeId,
    /// `sum_j (w_j (p_j - v_j))^2`.
    pub dist_sq: f32,
}

impl<const D: usize> Gng<D> {
    /// The node nearest to `p`, with the squared distance (weighted by
    /// [`crate::GngParams::weights`]).
    ///
    /// # Errors
    /// [`GngError::EmptyNetwork`] before the first signal;
    /// [`GngError::NonFiniteSignal`] or [`GngError::CoordinateTooLarge`]
    /// for a bad point.
    pub fn nearest(&self, p: &[f32; D]) -> Result<NearestNode, GngError> {
        check_signal(p)?;
        if self.graph.len() == 0 {
            return Err(GngError::EmptyNetwork);
        }
        let n = self.nearest2(p);
        Ok(NearestNode {
            node: self.id_of(n.i1),
            dist_sq: n.d1,
        })
    }

    /// The nearest node of each point, by [`Lookup::Auto`].
    ///
    /// # Errors
    /// As [`Gng::nearest_nodes_with`].
    pub fn nearest_nodes(&self, points: &[[f32; D]]) -> Result<Vec<NearestNode>, GngError> {
        self.nearest_nodes_with(points, Lookup::Auto)
    }

    /// The nearest node of each point (in the points' order), found with
    /// `lookup`. An empty slice gives an empty result.
    ///
    /// # Errors
    /// [`GngError::EmptyNetwork`] before the first signal;
    /// [`GngError::NonFinitePoint`] or [`GngError::CoordinateTooLarge`]
    /// naming the first bad point.
    pub fn nearest_nodes_with(
        &self,
        points: &[[f32; D]],
        lookup: Lookup,
    ) -> Result<Vec<NearestNode>, GngError> {
        let mut out = Vec::with_capacity(points.len());
        self.for_each_nearest(points, lookup, |i, d| {
            out.push(NearestNode {
                node: self.id_of(i),
                dist_sq: d,
            });
        })?;
        Ok(out)
    }

    /// Calls `f(dense index, squared distance)` for each point's nearest
    /// node, in the points' order.
    pub(crate) fn for_each_nearest(
        &self,
        points: &[[f32; D]],
        lookup: Lookup,
        mut f: impl FnMut(u32, f32),
    ) -> Result<(), GngError> {
        if points.is_empty() {
            return Ok(());
        }
        check_points(points)?;
        if self.graph.len() == 0 {
            return Err(GngError::EmptyNetwork);
        }
        let lookup = match lookup {
            _ if self.weighted => Lookup::Index,
            Lookup::Auto
                if !self.uses_grid()
                    && points.len() >= KD_TREE_FROM_QUERIES
                    && self.graph.len() >= KD_TREE_FROM_NODES =>
            {
                Lookup::KdTree
            }
            Lookup::Auto => Lookup::Index,
            other => other,
        };
        let tree = match lookup {
            Lookup::KdTree => NodeTree::build(&self.graph.pos),
            _ => None,
        };
        if let Some(tree) = tree {
            for p in points {
                let (i, d) = tree.nearest(p);
                f(i, d);
            }
        } else if lookup == Lookup::Scan {
            let soa = Soa::build(&self.graph.pos);
            for p in points {
                let n = soa.nearest2(p, &self.weights, self.weighted);
                f(n.i1, n.d1);
            }
        } else {
            for p in points {
                let n = self.nearest2(p);
                f(n.i1, n.d1);
            }
        }
        Ok(())
    }
}
