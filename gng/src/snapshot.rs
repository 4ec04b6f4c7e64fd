//! A plain-data copy of a network, serialisable with the `serde` feature.

use crate::view::{EdgeRef, NodeId};
use crate::Gng;

/// One node of a [`Snapshot`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct NodeSnapshot<const D: usize> {
    /// The node's handle in the network it was taken from.
    pub id: NodeId,
    /// Its reference vector.
    #[cfg_attr(feature = "serde", serde(with = "array_serde"))]
    pub position: [f32; D],
    /// Its accumulated error.
    pub error: f32,
    /// Its utility.
    pub utility: f32,
    /// Its number of edges.
    pub degree: usize,
}

/// The nodes and edges of a network at one moment.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Snapshot<const D: usize> {
    /// All nodes.
    pub nodes: Vec<NodeSnapshot<D>>,
    /// All edges.
    pub edges: Vec<EdgeRef>,
    /// Learning signals the network had processed.
    pub signals: u64,
}

impl<const D: usize> Gng<D> {
    /// A copy of the nodes and edges.
    #[must_use]
    pub fn snapshot(&self) -> Snapshot<D> {
        Snapshot {
            nodes: self
                .nodes()
                .map(|n| NodeSnapshot {
                    id: n.id(),
                    position: n.position(),
                    error: n.error(),
                    utility: n.utility(),
                    degree: n.degree(),
                })
                .collect(),
            edges: self.edges().collect(),
            signals: self.signals,
        }
    }
}

/// `[f32; D]` as a sequence (serde derives arrays only up to length 32 and
/// not for a generic length).
#[cfg(feature = "serde")]
mod array_serde {
    use serde::de::{Error, SeqAccess, Visitor};
    use serde::ser::SerializeTuple;
    use serde::{Deserializer, Serializer};

    pub fn serialize<S: Serializer, const D: usize>(a: &[f32; D], s: S) -> Result<S::Ok, S::Error> {
        let mut t = s.serialize_tuple(D)?;
        for x in a {
            t.serialize_element(x)?;
        }
        t.end()
    }

    struct ArrayVisitor<const D: usize>;

    impl<'de, const D: usize> Visitor<'de> for ArrayVisitor<D> {
        type Value = [f32; D];

        fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
            write!(f, "an array of {D} numbers")
        }

        fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<[f32; D], A::Error> {
            let mut out = [0.0f32; D];
            for (k, slot) in out.iter_mut().enumerate() {
                *slot = seq
                    .next_element()?
                    .ok_or_else(|| A::Error::invalid_length(k, &self))?;
            }
            if seq.next_element::<f32>()?.is_some() {
                return Err(A::Error::invalid_length(D + 1, &self));
            }
            Ok(out)
        }
    }

    pub fn deserialize<'de, De: Deserializer<'de>, const D: usize>(
        d: De,
    ) -> Result<[f32; D], De::Error> {
        d.deserialize_tuple(D, ArrayVisitor::<D>)
    }
}
