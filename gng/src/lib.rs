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
//! "ERRATA n" in these docs is item n of the workspace's `docs/errata.md`,
//! which says what the paper prints, what this crate does instead, and why.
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
//! # Variants
//!
//! | variant | preset | what differs |
//! |---|---|---|
//! | GNG (Fritzke 1995) | [`GngParams::fritzke_1995`], [`GngParams::fiser_2013`] | no utility |
//! | GNG-U (Fritzke 1997) | [`GngParams::fritzke_1997`] | utility `U`, node of least `U` removed when `E_max > k U`, checked every `lambda` |
//! | GNG-U2 (Toda et al. 2016) | [`GngParams::toda_2016`] | Euclidean (not squared) accumulation, check every `kappa = 10`, own utility decay, optional distance weights |
//!
//! Where the paper's text is literally wrong its form is still available:
//! threshold insertion ([`Insertion::ErrorThreshold`], ERRATA 3) and
//! `E_r = 0.1 (E_q + E_f)` ([`Inherit::ScaledSum`], ERRATA 4).
//!
//! The node weights of the paper's fitness (eqs. 24-25, by degree or
//! inverse degree, ERRATA 15) are not here: they belong to the fitness,
//! and `posture` computes them from [`NodeRef::degree`] (see CHANGELOG.md).
//!
//! # Tracking
//!
//! [`Gng::train`] keeps the network between calls, so a sequence of frames
//! is followed by calling it once per frame with that frame's points (the
//! paper's use, with GNG-U2 and about 2,000 signals per frame):
//!
//! ```
//! use gng::{Gng3, GngParams, Stop};
//! use rand::{Rng, SeedableRng};
//!
//! let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(3);
//! let cloud: Vec<[f32; 3]> = (0..3000).map(|_| [rng.random(), rng.random(), rng.random()]).collect();
//! let mut net = Gng3::new(GngParams::toda_2016()).unwrap();
//! net.train(&cloud, Stop::Signals(30_000), &mut rng).unwrap();
//! let mut frame = cloud.clone();
//! for _ in 0..10 {
//!     frame.iter_mut().for_each(|p| p[2] += 0.05); // the person moves up
//!     net.train(&frame, Stop::Signals(2000), &mut rng).unwrap();
//! }
//! let mean_z: f32 = net.nodes().map(|n| n.position()[2]).sum::<f32>() / net.node_count() as f32;
//! assert!((mean_z - 1.0).abs() < 0.1, "{mean_z}");
//! ```
//!
//! # Determinism
//!
//! The caller's RNG drives all randomness; the same seed gives the
//! bit-identical network, whatever [`Search`] back end is chosen (ties go to
//! the smaller node index). Node handles ([`NodeId`]) are generational: a
//! handle to a removed node returns `None`, never another node.
//!
//! # Nearest-node queries
//!
//! [`Gng::nearest`] answers one point from the training's own search
//! structure; [`Gng::nearest_nodes`] answers many: from the grid where the
//! network has one, and from a k-d tree (crate `kiddo`) built for the call
//! instead of a long linear scan. [`Lookup::KdTree`] asks for the tree,
//! which wins for queries away from the learned cloud (the measurements
//! are in [`Lookup`]'s docs and the `gng` report's `lookup` field).
//! Every choice gives the same nodes and bit-identical distances,
//! which `tests/lookup.rs` checks against a brute-force scan.
//!
//! # Dependencies
//!
//! - `rand`: the caller's RNG draws the signals.
//! - `thiserror`: the error enum.
//! - `kiddo`: the k-d tree behind batches of nearest-node queries. It is
//!   not the search inside the learning loop, where every signal moves a
//!   few nodes: there a tree would remove and re-add each of them, which
//!   alone costs more than a whole step with the grid (measured by the
//!   `gng` report's `kdtree_in_loop_us_per_signal`).
//! - `serde` (optional, feature `serde`): snapshots and parameters.

mod error;
mod gng;
mod graph;
mod lookup;
mod params;
pub mod reference;
mod scan;
mod search;
mod snapshot;
mod train;
mod view;

pub use crate::error::GngError;
pub use crate::gng::{Gng, Gng2, Gng3, COORD_LIMIT};
pub use crate::lookup::{Lookup, NearestNode, KD_TREE_FROM_NODES, KD_TREE_FROM_QUERIES};
pub use crate::params::{GngParams, Inherit, Insertion, Metric, Search, UtilityParams};
pub use crate::snapshot::{NodeSnapshot, Snapshot};
pub use crate::train::{Stop, TrainSummary, NODES_SIGNAL_BUDGET};
pub use crate::view::{EdgeRef, NodeId, NodeRef};

/// The README's example, run as a doctest (so the README cannot go stale).
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
