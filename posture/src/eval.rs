//! Accuracy against ground truth: mean per-joint position error (MPJPE) and
//! the percentage of correct keypoints within 10 cm (PCK@10cm) over the 15
//! joints of the paper.

use dh_skeleton::Joint;

use crate::{JointSet, Skeleton};

/// Accumulates per-joint errors over frames.
#[derive(Debug, Clone, Default)]
pub struct Accuracy {
    sum: [f64; 15],
    count: [usize; 15],
    /// Ground-truth joints (present in the truth) counted, estimated or not.
    scored: usize,
    /// Of those, within the PCK threshold.
    correct: usize,
    frames: usize,
}

/// The PCK threshold, metres.
pub const PCK_THRESHOLD: f32 = 0.10;

impl Accuracy {
    /// Adds one frame: the estimate (`None` when the tracker gave none) and
    /// the ground truth. A joint missing from the truth is not scored; a
    /// missing estimate counts as a miss for PCK and is left out of MPJPE.
    pub fn add(&mut self, estimate: Option<&Skeleton>, truth: &JointSet) {
        let mut any = false;
        for (i, j) in Joint::SCORED.iter().enumerate() {
            let Some(t) = truth.get(*j) else { continue };
            any = true;
            self.scored += 1;
            if let Some(e) = estimate {
                let err = e.get(*j).distance(t);
                if err.is_finite() {
                    self.sum[i] += f64::from(err);
                    self.count[i] += 1;
                    if err <= PCK_THRESHOLD {
                        self.correct += 1;
                    }
                }
            }
        }
        if any {
            self.frames += 1;
        }
    }

    /// Frames with ground truth.
    #[must_use]
    pub fn frames(&self) -> usize {
        self.frames
    }

    /// Mean per-joint position error over all estimated joints, metres.
    #[must_use]
    pub fn mpjpe(&self) -> Option<f64> {
        let n: usize = self.count.iter().sum();
        (n > 0).then(|| self.sum.iter().sum::<f64>() / n as f64)
    }

    /// Share of scored joints within [`PCK_THRESHOLD`] (missing estimates
    /// are misses).
    #[must_use]
    pub fn pck(&self) -> Option<f64> {
        (self.scored > 0).then(|| self.correct as f64 / self.scored as f64)
    }

    /// Mean error per joint (metres), in [`Joint::SCORED`] order.
    #[must_use]
    pub fn per_joint(&self) -> Vec<(Joint, Option<f64>)> {
        Joint::SCORED
            .iter()
            .enumerate()
            .map(|(i, &j)| {
                (
                    j,
                    (self.count[i] > 0).then(|| self.sum[i] / self.count[i] as f64),
                )
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    #[test]
    fn mpjpe_and_pck_count_misses() {
        let truth_skel = Skeleton {
            joints: [Vec3::ZERO; 16],
        };
        let truth = JointSet::from(&truth_skel);
        let mut est = truth_skel;
        est.joints[Joint::LeftHand.index()] = Vec3::new(0.3, 0.0, 0.0);
        let mut acc = Accuracy::default();
        acc.add(Some(&est), &truth);
        acc.add(None, &truth);
        // 15 joints, one 0.3 m off, in the first frame; none in the second.
        assert!((acc.mpjpe().unwrap() - 0.3 / 15.0).abs() < 1e-9);
        assert!((acc.pck().unwrap() - 14.0 / 30.0).abs() < 1e-9);
        assert_eq!(acc.frames(), 2);
        let per = acc.per_joint();
        assert!((per[Joint::LeftHand.index()].1.unwrap() - 0.3).abs() < 1e-6);
        assert_eq!(Accuracy::default().mpjpe(), None);
    }
}
