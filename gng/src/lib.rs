//! Growing Neural Gas (Fritzke 1995), GNG with utility (GNG-U, Fritzke
//! 1997) and GNG-U2 (Toda et al. 2016) over points in `R^D`, fast.
//!
//! One engine, [`Gng<D>`](Gng), runs all three variants; [`GngParams`]
//! chooses (see the presets [`GngParams::fritzke_1995`],
//! [`GngParams::fritzke_1997`], [`GngParams::toda_2016`],
//! [`GngParams::fiser_2013`]). The algorithm is the paper's section 3.1,
//! steps 0-10, read with the corrections of its ERRATA 1-7 (the winner's
//! error, every-`lambda` or threshold insertion, the new node's error as a
//! parameter, the utility criterion as Fritzke and Toda define it).
//!
//! Speed comes from Fišer, Faigl & Kulich (2013), "Growing neural gas
//! efficiently": an exact nearest/second-nearest search on a uniform grid
//! that grows with the network (a SIMD-friendly linear scan for small
//! networks), and lazy error decay through one global factor. All search
//! back ends give the identical graph for a seed; [`reference::ReferenceGng`]
//! is a plain implementation (linear scan, eager decay) kept as the oracle.
//!
//! ```
//! use gng::{Gng2, GngParams, Stop};
//! use rand::{Rng, SeedableRng};
//!
//! let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(7);
//! // 2,000 points on a unit square
//! let points: Vec<[f32; 2]> = (0..2000).map(|_| [rng.random(), rng.random()]).collect();
//! let mut net = Gng2::new(GngParams::fiser_2013()).unwrap();
//! let summary = net.train(&points, Stop::Nodes(50), &mut rng).unwrap();
//! assert!(summary.reached);
//! assert_eq!(net.node_count(), 50);
//! // every node is connected, and 50 nodes cover the square finely
//! assert!(net.nodes().all(|n| n.degree() > 0));
//! let qe = net.quantisation_error(&points).unwrap();
//! assert!(qe < 0.01, "quantisation error {qe}");
//! ```
//!
//! Dependencies: `rand` (the caller's RNG drives sampling), `thiserror`
//! (the error enum), `serde` (optional, feature `serde`: snapshots and
//! parameters).

mod error;
mod gng;
mod graph;
mod params;
pub mod reference;
mod scan;
mod search;
mod snapshot;
mod train;
mod view;

pub use crate::error::GngError;
pub use crate::gng::{Gng, Gng2, Gng3, COORD_LIMIT};
pub use crate::params::{GngParams, Inherit, Insertion, Metric, Search, UtilityParams};
pub use crate::snapshot::{NodeSnapshot, Snapshot};
pub use crate::train::{Stop, TrainSummary, NODES_SIGNAL_BUDGET};
pub use crate::view::{EdgeRef, NodeId, NodeRef, NodeWeight};
