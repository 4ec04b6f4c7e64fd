//! The whole system of the paper's Fig. 1: foreground extraction, a GNG-U2
//! graph kept across frames, and the skeleton fitted by PSO.
//!
//! Each frame flows one way: depth frame -> foreground (points and
//! silhouette) -> graph (nodes and degrees) -> tracker (which builds its
//! evidence, [`Tracker::evidence`], and fits it) -> skeleton with per-joint
//! confidence ([`crate::Fit`]) -> the caller's condition stage (see
//! [`crate::run`]). The pipeline asks the tracker only for what it offers
//! ([`Tracker::min_points`], [`Tracker::evidence`], [`Tracker::step`]).

use std::time::Instant;

use glam::Vec3;
use gng::{Gng3, GngParams, Stop};
use rand::SeedableRng;
use rand_pcg::Pcg64Mcg;

use crate::condition::{estimate_floor, FloorParams};
use crate::fitness::{Evidence, Silhouette};
use crate::foreground::{BackgroundModel, Foreground, ForegroundExtractor, ForegroundParams};
use crate::tracker::{TrackStatus, Tracker, TrackerParams};
use crate::{DepthImage, Error, Intrinsics, Plane, Sequence, Skeleton};

/// Settings of the whole pipeline. `Default` is the measured configuration
/// documented in `benches/BENCHMARKS.md`.
#[derive(Debug, Clone)]
pub struct PipelineParams {
    /// Foreground extraction.
    pub foreground: ForegroundParams,
    /// The GNG-U2 network (Toda et al. 2016's values, with a node cap and a
    /// shorter insertion period so that the first frame grows quickly).
    pub gng: GngParams,
    /// Signals per frame once the network has grown (Toda et al. run about
    /// 2,000 per sensor frame).
    pub signals_per_frame: usize,
    /// Signals of the first frame with a person (the network grows from two
    /// nodes).
    pub initial_signals: usize,
    /// The skeleton tracker.
    pub tracker: TrackerParams,
    /// Down-sampling of the silhouette used by the coverage term.
    pub silhouette_step: usize,
    /// Seed of the GNG's random numbers.
    pub seed: u64,
}

impl Default for PipelineParams {
    fn default() -> Self {
        let mut gng = GngParams::toda_2016();
        gng.max_nodes = 160;
        gng.lambda = 100;
        PipelineParams {
            foreground: ForegroundParams::default(),
            gng,
            signals_per_frame: 2000,
            initial_signals: 20_000,
            tracker: TrackerParams::default(),
            silhouette_step: 2,
            seed: 7,
        }
    }
}

/// A [`PipelineParams`] setting of the pipeline's own that breaks its
/// invariant (its stages' settings have their own errors).
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum PipelineParamsError {
    /// [`PipelineParams::signals_per_frame`] is zero.
    #[error("pipeline setting signals_per_frame must be at least 1")]
    ZeroSignalsPerFrame,
}

/// Pipeline settings whose invariants hold, its stages' too (made by
/// [`PipelineParams::check`]); they read as the [`PipelineParams`] they were
/// checked from.
#[derive(Debug, Clone)]
pub struct CheckedPipelineParams(PipelineParams);

impl std::ops::Deref for CheckedPipelineParams {
    type Target = PipelineParams;

    fn deref(&self) -> &PipelineParams {
        &self.0
    }
}

impl PipelineParams {
    /// Checks the pipeline's settings, then its stages' (foreground, GNG,
    /// tracker, in that order), into the checked form.
    ///
    /// # Errors
    /// [`Error::PipelineParams`], else the first stage's error:
    /// [`Error::ForegroundParams`], [`Error::Gng`], the tracker's
    /// [`Error::TrackerParams`] or [`Error::Fitness`].
    pub fn check(self) -> Result<CheckedPipelineParams, Error> {
        if self.signals_per_frame == 0 {
            return Err(PipelineParamsError::ZeroSignalsPerFrame.into());
        }
        self.foreground.validate()?;
        // gng checks its settings when a network is built
        Gng3::new(self.gng.clone())?;
        self.tracker.validate()?;
        Ok(CheckedPipelineParams(self))
    }

    /// Checks the settings; see [`PipelineParams::check`].
    ///
    /// # Errors
    /// As [`PipelineParams::check`].
    pub fn validate(&self) -> Result<(), Error> {
        self.clone().check().map(|_| ())
    }
}

/// Pixels from the image edge within which the person counts as cut by the
/// border (the median filter leaves the outermost pixels unreliable).
const BORDER_MARGIN: u32 = 2;

/// How far above the foreground's floor cut (metres) the person's lowest
/// point may be for the person to count as standing on the floor.
const STANCE_REACH: f32 = 0.04;

/// Wall-clock time of each stage of one frame, milliseconds.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StageTimings {
    /// Foreground extraction and back-projection.
    pub foreground_ms: f64,
    /// GNG update.
    pub gng_ms: f64,
    /// Evidence (weights, silhouette) and the PSO fit.
    pub fit_ms: f64,
    /// The whole frame.
    pub total_ms: f64,
}

/// The result of one frame.
#[derive(Debug, Clone)]
pub struct FrameOutput {
    /// What the tracker did.
    pub status: TrackStatus,
    /// The skeleton (camera frame, metres), when a person was fitted (also
    /// when the fit is [`TrackStatus::Lost`]: then it is the best guess).
    pub skeleton: Option<Skeleton>,
    /// The fitness of the skeleton (lower is better).
    pub fitness: f32,
    /// Per-joint confidence in `[0, 1]`, indexed by [`crate::Joint::index`].
    pub confidence: [f32; 16],
    /// Foreground points of the person.
    pub foreground_points: usize,
    /// GNG nodes.
    pub nodes: usize,
    /// Fitness evaluations spent.
    pub evaluations: usize,
    /// The person reaches the left or right border of the image (see
    /// [`Foreground::touches_border`]), so part of the body may be out of
    /// view and the skeleton is a guess for that part. Always false for
    /// [`Pipeline::process_cloud`].
    pub truncated: bool,
    /// Timing of each stage.
    pub timings: StageTimings,
}

/// Depth frames in, skeletons out.
#[derive(Debug, Clone)]
pub struct Pipeline {
    params: CheckedPipelineParams,
    intrinsics: Intrinsics,
    foreground: ForegroundExtractor,
    floor: Option<Plane>,
    gng: Gng3,
    grown: bool,
    tracker: Tracker,
    rng: Pcg64Mcg,
    last_fg: Option<Foreground>,
    last_ev: Option<Evidence>,
    cloud: Vec<[f32; 3]>,
}

impl Pipeline {
    /// A pipeline for a camera with `intrinsics`, a background model and,
    /// when known, the floor plane.
    pub fn new(
        params: PipelineParams,
        intrinsics: Intrinsics,
        background: BackgroundModel,
        floor: Option<Plane>,
    ) -> Result<Self, Error> {
        intrinsics.validate()?;
        let params = params.check()?;
        let foreground = ForegroundExtractor::new(params.foreground, intrinsics, background)?;
        let gng = Gng3::new(params.gng.clone())?;
        let up = floor.map_or(Vec3::NEG_Y, |f| f.normal());
        let tracker = Tracker::new(params.tracker.clone(), up)?;
        let rng = Pcg64Mcg::seed_from_u64(params.seed);
        Ok(Pipeline {
            params,
            intrinsics,
            foreground,
            floor,
            gng,
            grown: false,
            tracker,
            rng,
            last_fg: None,
            last_ev: None,
            cloud: Vec::new(),
        })
    }

    /// A pipeline for a sequence folder: its background (`background.png`,
    /// else a model learned from its frames) and its floor (`sequence.json`,
    /// else estimated from the background or the first frame).
    pub fn for_sequence(seq: &Sequence, params: PipelineParams) -> Result<Self, Error> {
        let foreground = ForegroundExtractor::from_sequence(seq, params.foreground)?;
        let floor = match seq.meta().floor {
            Some(c) => Some(Plane::from_coefficients(c)?),
            None => estimate_sequence_floor(seq)?,
        };
        let intrinsics = *seq.intrinsics();
        let mut p = Pipeline::new(params, intrinsics, BackgroundModel::None, floor)?;
        p.foreground = foreground;
        Ok(p)
    }

    /// The floor plane in use, if any.
    #[must_use]
    pub fn floor(&self) -> Option<Plane> {
        self.floor
    }

    /// The GNG network.
    #[must_use]
    pub fn gng(&self) -> &Gng3 {
        &self.gng
    }

    /// The tracker.
    #[must_use]
    pub fn tracker(&self) -> &Tracker {
        &self.tracker
    }

    /// The camera.
    #[must_use]
    pub fn intrinsics(&self) -> &Intrinsics {
        &self.intrinsics
    }

    /// The last frame's foreground (`None` before the first frame and after
    /// a frame whose processing failed).
    #[must_use]
    pub fn last_foreground(&self) -> Option<&Foreground> {
        self.last_fg.as_ref()
    }

    /// The evidence (GNG nodes, weights, silhouette) the last frame was
    /// fitted to: score other poses against it with [`Tracker::score`].
    #[must_use]
    pub fn last_evidence(&self) -> Option<&Evidence> {
        self.last_ev.as_ref()
    }

    /// Processes one depth frame.
    pub fn process(&mut self, depth: &DepthImage) -> Result<FrameOutput, Error> {
        let t0 = Instant::now();
        // The last frame's buffers, reused.
        let mut fg = self.last_fg.take().unwrap_or_default();
        self.foreground
            .extract_into(depth, self.floor.as_ref(), &mut fg)?;
        let t1 = Instant::now();
        let silhouette = Silhouette::new(
            &self.intrinsics,
            &fg.pixels,
            &fg.points,
            self.params.silhouette_step,
        )?;
        let mut out = self.fit_points(&fg.points, Some(silhouette))?;
        out.truncated = !fg.is_empty() && fg.touches_border(self.intrinsics.width, BORDER_MARGIN);
        out.timings.foreground_ms = (t1 - t0).as_secs_f64() * 1e3;
        out.timings.total_ms = t0.elapsed().as_secs_f64() * 1e3;
        self.last_fg = Some(fg);
        Ok(out)
    }

    /// Processes a plain point cloud of the person (camera frame, metres),
    /// without a silhouette (so without the coverage term's image part).
    pub fn process_cloud(&mut self, points: &[Vec3]) -> Result<FrameOutput, Error> {
        let t0 = Instant::now();
        let mut out = self.fit_points(points, None)?;
        out.timings.total_ms = t0.elapsed().as_secs_f64() * 1e3;
        Ok(out)
    }

    fn fit_points(
        &mut self,
        points: &[Vec3],
        silhouette: Option<Silhouette>,
    ) -> Result<FrameOutput, Error> {
        if points.iter().any(|p| !p.is_finite()) {
            return Err(Error::NonFinite {
                what: "foreground point".into(),
            });
        }
        let t0 = Instant::now();
        self.cloud.clear();
        self.cloud.extend(points.iter().map(|p| p.to_array()));
        self.train_graph()?;
        let t1 = Instant::now();
        let (nodes, degrees) = self.graph_nodes();
        let ev = self
            .tracker
            .evidence(&nodes, &degrees, silhouette, self.standing_on())?;
        let hint = self.height_hint(points);
        let fit = self.tracker.step(&ev, hint)?;
        self.last_ev = Some(ev);
        let t2 = Instant::now();
        let skeleton = fit.skeleton(self.tracker.body());
        Ok(FrameOutput {
            status: fit.status,
            skeleton,
            fitness: fit.cost,
            confidence: fit.confidence,
            foreground_points: points.len(),
            nodes: nodes.len(),
            evaluations: fit.evaluations,
            truncated: false,
            timings: StageTimings {
                foreground_ms: 0.0,
                gng_ms: (t1 - t0).as_secs_f64() * 1e3,
                fit_ms: (t2 - t1).as_secs_f64() * 1e3,
                total_ms: 0.0,
            },
        })
    }

    /// The graph stage: trains the GNG on the cloud, or forgets it when the
    /// cloud is too small for a person (see [`Tracker::min_points`]), so
    /// that a person who comes back is learned afresh rather than from
    /// stale nodes.
    fn train_graph(&mut self) -> Result<(), Error> {
        if self.cloud.len() >= self.tracker.min_points() {
            let signals = if self.grown {
                self.params.signals_per_frame
            } else {
                self.params.initial_signals
            };
            self.gng
                .train(&self.cloud, Stop::Signals(signals), &mut self.rng)?;
            self.grown = true;
        } else if self.grown {
            self.gng = Gng3::new(self.params.gng.clone())?;
            self.grown = false;
        }
        Ok(())
    }

    /// The graph's nodes and their degrees, none when the cloud is too
    /// small for a person.
    fn graph_nodes(&self) -> (Vec<Vec3>, Vec<usize>) {
        if self.cloud.len() < self.tracker.min_points() {
            return (Vec::new(), Vec::new());
        }
        self.gng
            .nodes()
            .map(|n| (Vec3::from_array(n.position()), n.degree()))
            .unzip()
    }

    /// The floor, when the person's cloud reaches down to the foreground's
    /// floor cut (within [`STANCE_REACH`]): the person stands on it.
    fn standing_on(&self) -> Option<Plane> {
        let floor = self.floor?;
        let cut = self.params.foreground.floor_margin;
        let low = self
            .cloud
            .iter()
            .map(|&p| floor.height(Vec3::from_array(p)))
            .fold(f32::INFINITY, f32::min);
        (low < cut + STANCE_REACH).then_some(floor)
    }

    /// The person's height from the cloud: the highest point above the floor,
    /// or the extent along the up direction without a floor.
    fn height_hint(&self, points: &[Vec3]) -> Option<f32> {
        if points.len() < 50 {
            return None;
        }
        let h = match self.floor {
            Some(f) => points.iter().map(|&p| f.height(p)).fold(f32::MIN, f32::max),
            None => {
                let (lo, hi) = points.iter().fold((f32::MAX, f32::MIN), |(lo, hi), p| {
                    (lo.min(-p.y), hi.max(-p.y))
                });
                hi - lo
            }
        };
        (h.is_finite() && h > 0.5).then_some(h)
    }
}

/// Estimates the floor of a sequence from its background, else from its
/// first frame; `None` when no floor is visible.
fn estimate_sequence_floor(seq: &Sequence) -> Result<Option<Plane>, Error> {
    let k = seq.intrinsics();
    let img = match seq.background() {
        Some(b) => b.clone(),
        None if seq.frame_count() > 0 => seq.read_frame(0)?,
        None => return Ok(None),
    };
    let points = depth_points(k, &img, 2);
    let mut rng = Pcg64Mcg::seed_from_u64(0xf100);
    Ok(estimate_floor(&points, &FloorParams::default(), &mut rng)
        .ok()
        .map(|e| e.plane))
}

/// Back-projects every `step`-th pixel of a depth image.
#[must_use]
pub fn depth_points(k: &Intrinsics, img: &DepthImage, step: u32) -> Vec<Vec3> {
    let mut pts = Vec::new();
    let step = step.max(1);
    for v in (0..img.height()).step_by(step as usize) {
        for u in (0..img.width()).step_by(step as usize) {
            if let Some(d) = img.get(u, v).filter(|&d| d > 0) {
                pts.push(k.back_project(f64::from(u), f64::from(v), f64::from(d) * k.depth_scale));
            }
        }
    }
    pts
}
