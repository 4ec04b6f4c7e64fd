//! The `serde` feature: a [`KinematicTree`] serialises as its table and is
//! validated again when deserialised.

use serde::{Deserialize, Deserializer, Serialize, Serializer};

use crate::spec::FrameSpec;
use crate::tree::KinematicTree;

#[derive(Serialize, Deserialize)]
struct Table {
    frames: Vec<FrameSpec>,
    n_angles: usize,
    n_lengths: usize,
}

impl Serialize for KinematicTree {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        Table {
            frames: self.frames().to_vec(),
            n_angles: self.n_angles(),
            n_lengths: self.n_lengths(),
        }
        .serialize(s)
    }
}

impl<'de> Deserialize<'de> for KinematicTree {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let t = Table::deserialize(d)?;
        KinematicTree::new(t.frames, t.n_angles, t.n_lengths).map_err(serde::de::Error::custom)
    }
}
