//! Read access to a network: typed node handles, node and edge views.

use crate::graph::FREE;
use crate::Gng;

/// A handle to a node. It stays valid while the node lives; after the node
/// is removed, lookups with it return `None` (the slot's generation
/// changed), even if a new node reuses the slot.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct NodeId {
    pub(crate) slot: u32,
    pub(crate) generation: u32,
}

impl NodeId {
    /// The slot number (reused after removals; pair it with
    /// [`NodeId::generation`] to tell nodes apart).
    #[must_use]
    pub fn slot(self) -> u32 {
        self.slot
    }

    /// How many nodes used this slot before this one.
    #[must_use]
    pub fn generation(self) -> u32 {
        self.generation
    }
}

/// A borrowed view of one node.
#[derive(Debug, Clone, Copy)]
pub struct NodeRef<'a, const D: usize> {
    pub(crate) net: &'a Gng<D>,
    pub(crate) dense: u32,
}

impl<const D: usize> NodeRef<'_, D> {
    /// The node's handle.
    #[must_use]
    pub fn id(&self) -> NodeId {
        self.net.id_of(self.dense)
    }

    /// The reference vector `w_i`.
    #[must_use]
    pub fn position(&self) -> [f32; D] {
        self.net.graph.position(self.dense)
    }

    /// The accumulated error `E_i` (decayed to the current step).
    #[must_use]
    pub fn error(&self) -> f32 {
        self.net.true_error(self.dense) as f32
    }

    /// The utility `U_i` (0 unless the utility extension is on).
    #[must_use]
    pub fn utility(&self) -> f32 {
        self.net.true_utility(self.dense) as f32
    }

    /// The number of edges at this node.
    #[must_use]
    pub fn degree(&self) -> usize {
        self.net.graph.degree(self.dense)
    }

    /// The handles of the node's neighbours.
    pub fn neighbours(&self) -> impl Iterator<Item = NodeId> + '_ {
        self.net
            .graph
            .adj_iter(self.dense)
            .map(|a| self.net.id_of(a.node))
    }
}

/// An edge between nodes `a` and `b` with its age (signals won by either
/// end since it was last refreshed, eqs. 3, 7).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct EdgeRef {
    /// One end.
    pub a: NodeId,
    /// The other end.
    pub b: NodeId,
    /// The edge's age.
    pub age: u32,
}

impl<const D: usize> Gng<D> {
    pub(crate) fn id_of(&self, dense: u32) -> NodeId {
        let slot = self.graph.slot_of[dense as usize];
        NodeId {
            slot,
            generation: self.graph.slots[slot as usize].generation,
        }
    }

    pub(crate) fn dense_of(&self, id: NodeId) -> Option<u32> {
        let s = self.graph.slots.get(id.slot as usize)?;
        (s.dense != FREE && s.generation == id.generation).then_some(s.dense)
    }

    /// Number of nodes.
    #[must_use]
    pub fn node_count(&self) -> usize {
        self.graph.len()
    }

    /// Number of edges.
    #[must_use]
    pub fn edge_count(&self) -> usize {
        self.graph.edges.len()
    }

    /// All nodes, in the internal (dense) order.
    pub fn nodes(&self) -> impl Iterator<Item = NodeRef<'_, D>> + '_ {
        (0..self.graph.len() as u32).map(move |dense| NodeRef { net: self, dense })
    }

    /// All edges.
    pub fn edges(&self) -> impl Iterator<Item = EdgeRef> + '_ {
        self.graph.edges.iter().map(move |e| EdgeRef {
            a: self.id_of(e.a),
            b: self.id_of(e.b),
            age: e.age,
        })
    }

    /// The node behind a handle, or `None` if it was removed.
    #[must_use]
    pub fn node(&self, id: NodeId) -> Option<NodeRef<'_, D>> {
        self.dense_of(id).map(|dense| NodeRef { net: self, dense })
    }
}
