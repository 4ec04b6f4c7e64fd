//! One source's fall state machine (skeleton or cloud) and its robust
//! vertical speed.

use std::collections::VecDeque;

use super::fall_types::{FallConfirmation, FallEvent, FallParams, FallSource, FrameCounts};

/// One frame's measurement from one source.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Sample {
    /// Frame number.
    pub frame: usize,
    /// Height of the top of the body above the floor (head, or cloud top), m.
    pub top: f32,
    /// Whether the body is on or near the floor in this frame.
    pub low: bool,
    /// The downward speed at this sample (m/s), filled in by
    /// [`Track::push`]; `None` before, or with too few samples.
    pub speed: Option<f32>,
}

/// Where a track is in the fall sequence.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Phase {
    /// No fall in progress.
    Idle,
    /// A fast descent was seen; waiting for the body to reach the floor.
    Descending {
        onset: usize,
        onset_top: f32,
        peak_speed: f32,
    },
    /// Down on the floor after a fast descent; waiting out the confirmation
    /// time. `still` counts frames on the floor without rising.
    OnFloor {
        onset: usize,
        onset_top: f32,
        peak_speed: f32,
        drop: f32,
        still: usize,
    },
}

/// What another source allows a [`Track`] to do with one sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Gate {
    /// A new descent may start.
    pub may_start: bool,
    /// A fall on the floor may be confirmed; when not, it is held (still on
    /// the floor, its time running) until a later sample may.
    pub may_confirm: bool,
}

impl Gate {
    /// Nothing vetoed.
    pub const OPEN: Gate = Gate {
        may_start: true,
        may_confirm: true,
    };
}

/// The state machine of one source.
#[derive(Debug, Clone)]
pub(crate) struct Track {
    source: FallSource,
    samples: VecDeque<Sample>,
    phase: Phase,
    /// False after an event until the body is seen getting up: off the
    /// floor and `min_drop` above its lowest since the event.
    armed: bool,
    /// While disarmed, the lowest top seen since the event.
    lowest_since_event: f32,
}

impl Track {
    pub fn new(source: FallSource) -> Self {
        Track {
            source,
            samples: VecDeque::new(),
            phase: Phase::Idle,
            armed: true,
            lowest_since_event: f32::NEG_INFINITY,
        }
    }

    /// The highest downward speed computed at a sample from `since` on;
    /// `None` when none was computed then (too few samples).
    pub fn peak_speed_since(&self, since: usize) -> Option<f32> {
        self.samples
            .iter()
            .filter(|s| s.frame >= since)
            .filter_map(|s| s.speed)
            .reduce(f32::max)
    }

    /// Whether the source's last sample is from `frame` and says the body
    /// is low (two of its last three samples low, as the floor phase reads
    /// it).
    pub fn low_at(&self, frame: usize) -> bool {
        self.seen_at(frame) && self.robust_low()
    }

    /// Whether the source's last sample is from `frame`.
    pub fn seen_at(&self, frame: usize) -> bool {
        self.samples.back().is_some_and(|s| s.frame == frame)
    }

    /// Whether a fall is in progress (a fast descent seen, not yet confirmed
    /// or cleared).
    pub fn active(&self) -> bool {
        !matches!(self.phase, Phase::Idle)
    }

    /// The event to report for the fall in progress, confirmed by something
    /// other than the floor rule (the person lost, the stream ended). At the
    /// end of a recording, a descent that has not reached the floor counts
    /// only while it is still fast (at least half the fall speed at the last
    /// sample): one that is slowing down there is the end of a bend or a
    /// squat as likely as a fall cut short.
    pub fn pending_event(
        &self,
        frame: usize,
        confirmation: FallConfirmation,
        p: &FallParams,
    ) -> Option<FallEvent> {
        let last = self.samples.back();
        let last_top = last.map_or(f32::NAN, |s| s.top);
        let still_fast = || {
            last.and_then(|s| s.speed)
                .is_some_and(|v| v >= 0.5 * p.fall_speed)
        };
        let (onset, peak_speed, drop) = match self.phase {
            Phase::Idle => return None,
            Phase::Descending { .. }
                if confirmation == FallConfirmation::EndOfStream && !still_fast() =>
            {
                return None
            }
            Phase::Descending {
                onset,
                onset_top,
                peak_speed,
            } => (onset, peak_speed, onset_top - last_top),
            Phase::OnFloor {
                onset,
                peak_speed,
                drop,
                ..
            } => (onset, peak_speed, drop),
        };
        Some(FallEvent {
            onset_frame: onset,
            confirm_frame: frame,
            confirmation,
            source: self.source,
            peak_speed,
            drop,
        })
    }

    /// Back to idle after an event at `frame`, disarmed until the body gets
    /// up. A source seen lately carries on from its last top, so one that
    /// lags behind the source that raised the event (still descending in
    /// its own view) cannot raise the same fall again; one not seen for
    /// `lost` frames re-arms on its first sample off the floor.
    pub fn reset_after_event(&mut self, frame: usize, n: &FrameCounts) {
        self.phase = Phase::Idle;
        self.armed = false;
        self.lowest_since_event = match self.samples.back() {
            Some(s) if frame.saturating_sub(s.frame) <= n.lost => s.top,
            _ => f32::NEG_INFINITY,
        };
    }

    /// A frame without a sample from this source: drops a fall in progress
    /// that has run out of time (another source, or the detector's lost
    /// rule, takes over).
    pub fn expire(&mut self, frame: usize, n: &FrameCounts) {
        let last = self.samples.back().map_or(0, |s| s.frame);
        match self.phase {
            Phase::Descending { onset, .. } if frame.saturating_sub(onset) > n.max_fall => {
                self.phase = Phase::Idle;
            }
            Phase::OnFloor { .. } if frame.saturating_sub(last) >= n.lost => {
                self.phase = Phase::Idle;
            }
            _ => {}
        }
    }

    /// Feeds one sample (frames strictly increasing); returns an event when a
    /// fall is confirmed on the floor. Another source can veto a new descent
    /// or hold back a confirmation (`gate`).
    pub fn push(
        &mut self,
        s: Sample,
        p: &FallParams,
        n: &FrameCounts,
        gate: Gate,
    ) -> Option<FallEvent> {
        if self
            .samples
            .back()
            .is_some_and(|last| s.frame <= last.frame)
        {
            return None;
        }
        let dt = self.samples.back().map_or(1, |last| s.frame - last.frame);
        self.samples.push_back(s);
        while self
            .samples
            .front()
            .is_some_and(|f| f.frame + n.history < s.frame)
        {
            self.samples.pop_front();
        }
        let speed = self.downward_speed(s.frame, n.velocity_window, p.fps);
        if let Some(last) = self.samples.back_mut() {
            last.speed = speed;
        }
        let low = self.robust_low();
        let top = self.robust_top();
        if !self.armed {
            self.lowest_since_event = self.lowest_since_event.min(top);
            if !low && top >= self.lowest_since_event + p.min_drop {
                self.armed = true;
            }
        }
        if let Phase::Idle = self.phase {
            if gate.may_start && self.armed && speed.is_some_and(|v| v >= p.fall_speed) {
                let (onset, onset_top) = self.find_onset(s.frame, n, p.onset_tolerance);
                self.phase = Phase::Descending {
                    onset,
                    onset_top,
                    peak_speed: speed.unwrap_or(0.0),
                };
            }
        }
        match self.phase {
            Phase::Idle => None,
            Phase::Descending {
                onset,
                onset_top,
                peak_speed,
            } => {
                let peak_speed = speed.map_or(peak_speed, |v| v.max(peak_speed));
                let drop = onset_top - top;
                self.phase = if low && drop >= p.min_drop {
                    Phase::OnFloor {
                        onset,
                        onset_top,
                        peak_speed,
                        drop,
                        still: 0,
                    }
                } else if speed.is_some_and(|v| v < p.stop_speed)
                    || s.frame.saturating_sub(onset) > n.max_fall
                {
                    // The descent stopped above the floor, or took too long:
                    // sitting down, bending, a controlled lowering.
                    Phase::Idle
                } else {
                    Phase::Descending {
                        onset,
                        onset_top,
                        peak_speed,
                    }
                };
                None
            }
            Phase::OnFloor {
                onset,
                onset_top,
                peak_speed,
                drop,
                still,
            } => {
                if !low {
                    self.phase = Phase::Idle; // up again before confirmation
                    return None;
                }
                let rising = speed.is_some_and(|v| -v > p.rise_speed);
                let still = if rising { still } else { still + dt };
                let drop = drop.max(onset_top - top);
                if still >= n.confirm && gate.may_confirm {
                    let event = FallEvent {
                        onset_frame: onset,
                        confirm_frame: s.frame,
                        confirmation: FallConfirmation::OnFloor,
                        source: self.source,
                        peak_speed,
                        drop,
                    };
                    self.reset_after_event(s.frame, n);
                    return Some(event);
                }
                self.phase = Phase::OnFloor {
                    onset,
                    onset_top,
                    peak_speed,
                    drop,
                    still,
                };
                None
            }
        }
    }

    /// Downward speed of the top (m/s, positive falling) over the samples of
    /// the last `window` frames: the Theil–Sen estimator, the median of the
    /// pairwise slopes (Theil 1950; Sen 1968), which a glitch of one or two
    /// frames in a 7-sample window cannot move. `None` with fewer than 3
    /// samples or when they span less than half the window.
    fn downward_speed(&self, frame: usize, window: usize, fps: f32) -> Option<f32> {
        let recent: Vec<Sample> = self
            .samples
            .iter()
            .filter(|s| s.frame + window >= frame)
            .copied()
            .collect();
        let span = recent.last()?.frame - recent.first()?.frame;
        if recent.len() < 3 || 2 * span < window {
            return None;
        }
        let mut slopes = Vec::with_capacity(recent.len() * (recent.len() - 1) / 2);
        for (i, a) in recent.iter().enumerate() {
            for b in &recent[i + 1..] {
                slopes.push((b.top - a.top) / (b.frame - a.frame) as f32);
            }
        }
        let mid = slopes.len() / 2;
        let (_, m, _) = slopes.select_nth_unstable_by(mid, f32::total_cmp);
        Some(-*m * fps)
    }

    /// Whether at least two of the last three samples are low (one sample:
    /// that one), so one misclassified frame neither starts nor ends a floor
    /// phase.
    fn robust_low(&self) -> bool {
        let k = self.samples.len().min(3);
        let lows = self.samples.iter().rev().take(k).filter(|s| s.low).count();
        if k < 3 {
            lows * 2 >= k.max(1) && lows > 0
        } else {
            lows >= 2
        }
    }

    /// The median top of the last three samples.
    fn robust_top(&self) -> f32 {
        let mut v: Vec<f32> = self.samples.iter().rev().take(3).map(|s| s.top).collect();
        v.sort_by(f32::total_cmp);
        v.get(v.len() / 2).copied().unwrap_or(f32::NAN)
    }

    /// The onset of the descent that triggered at `frame`: among the samples
    /// of the last `max_fall` frames, smoothed by a centred median of 5, the
    /// latest one within `tolerance` of the level before the descent. That
    /// level is the median of the smoothed tops of the samples before the
    /// speed window that triggered (all of them when there are none): the
    /// highest top would be biased up by the noise (a tracked head jitters by
    /// 2–3 cm, so its highest of 45 frames sits about the tolerance above
    /// its level, and the onset slid back to the last upward jitter), and
    /// the median ignores the part of the descent already in the window.
    /// Returns the onset frame and its smoothed top.
    fn find_onset(&self, frame: usize, n: &FrameCounts, tolerance: f32) -> (usize, f32) {
        let recent: Vec<Sample> = self
            .samples
            .iter()
            .filter(|s| s.frame + n.max_fall >= frame)
            .copied()
            .collect();
        let smooth: Vec<f32> = (0..recent.len())
            .map(|i| {
                let lo = i.saturating_sub(2);
                let hi = (i + 3).min(recent.len());
                let mut w: Vec<f32> = recent[lo..hi].iter().map(|s| s.top).collect();
                w.sort_by(f32::total_cmp);
                w[w.len() / 2]
            })
            .collect();
        let mut before: Vec<f32> = recent
            .iter()
            .zip(&smooth)
            .filter(|(s, _)| s.frame + n.velocity_window <= frame)
            .map(|(_, h)| *h)
            .collect();
        if before.is_empty() {
            before.clone_from(&smooth);
        }
        before.sort_by(f32::total_cmp);
        let level = before.get(before.len() / 2).copied().unwrap_or(f32::NAN);
        let i = smooth
            .iter()
            .rposition(|h| *h >= level - tolerance)
            .unwrap_or(0);
        (
            recent.get(i).map_or(frame, |s| s.frame),
            smooth.get(i).copied().unwrap_or(f32::NAN),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn track_with(tops: &[(usize, f32)]) -> Track {
        let mut t = Track::new(FallSource::Cloud);
        for &(frame, top) in tops {
            t.samples.push_back(Sample {
                frame,
                top,
                low: false,
                speed: None,
            });
        }
        t
    }

    #[test]
    fn theil_sen_speed_ignores_a_two_frame_glitch() {
        // 1.8 m still, with frames 3 and 4 jumping to 2.5 m (a segmentation glitch)
        let tops: Vec<(usize, f32)> = (0..7)
            .map(|f| (f, if f == 3 || f == 4 { 2.5 } else { 1.8 }))
            .collect();
        let v = track_with(&tops).downward_speed(6, 6, 30.0).unwrap();
        assert!(v.abs() < 1e-6, "{v}");
        // a steady fall of 5 cm a frame is 1.5 m/s at 30 fps, whatever one outlier does
        let mut tops: Vec<(usize, f32)> = (0..7).map(|f| (f, 1.8 - 0.05 * f as f32)).collect();
        tops[2].1 = 0.2;
        let v = track_with(&tops).downward_speed(6, 6, 30.0).unwrap();
        assert!((v - 1.5).abs() < 1e-4, "{v}");
    }

    #[test]
    fn speed_needs_enough_samples() {
        let t = track_with(&[(0, 1.0), (6, 0.5)]);
        assert!(t.downward_speed(6, 6, 30.0).is_none());
        let t = track_with(&[(4, 1.0), (5, 0.9), (6, 0.8)]);
        assert!(
            t.downward_speed(6, 6, 30.0).is_none(),
            "spans 2 of 6 frames"
        );
    }

    #[test]
    fn onset_is_the_last_frame_near_the_top() {
        let mut tops: Vec<(usize, f32)> = (0..20).map(|f| (f, 1.75)).collect();
        tops.extend((20..30).map(|f| (f, 1.75 - 0.08 * (f - 19) as f32)));
        let n = FrameCounts {
            velocity_window: 6,
            max_fall: 45,
            confirm: 9,
            lost: 15,
            history: 56,
        };
        let (onset, top) = track_with(&tops).find_onset(29, &n, 0.05);
        assert_eq!(onset, 19);
        assert!((top - 1.75).abs() < 1e-6);
    }

    fn counts() -> FrameCounts {
        FrameCounts {
            velocity_window: 6,
            max_fall: 45,
            confirm: 9,
            lost: 15,
            history: 56,
        }
    }

    /// Feeds `tops` from `first` on (low below 0.6 m); the frames of the events.
    fn feed(t: &mut Track, first: usize, tops: &[f32]) -> Vec<usize> {
        let (p, n) = (FallParams::default(), counts());
        let mut events = Vec::new();
        for (i, &top) in tops.iter().enumerate() {
            let frame = first + i;
            let low = top <= 0.6;
            if let Some(e) = t.push(
                Sample {
                    frame,
                    top,
                    low,
                    speed: None,
                },
                &p,
                &n,
                Gate::OPEN,
            ) {
                events.push(e.confirm_frame);
            }
        }
        events
    }

    #[test]
    fn a_source_lagging_behind_an_event_does_not_raise_it_again() {
        let n = counts();
        let mut t = Track::new(FallSource::Skeleton);
        let mut tops = vec![1.7f32; 30];
        // 2.4 m/s down from frame 30
        tops.extend((1..=8).map(|k| 1.7 - 0.08 * k as f32));
        assert!(feed(&mut t, 0, &tops).is_empty());
        assert!(t.active(), "descending");
        // the other source confirms the fall at frame 37
        t.reset_after_event(37, &n);
        let mut rest: Vec<f32> = (1..=8).map(|k| (1.06 - 0.1 * k as f32).max(0.3)).collect();
        rest.extend([0.3; 40]);
        assert!(
            feed(&mut t, 38, &rest).is_empty(),
            "the same fall raised twice"
        );
        // getting up, standing, and falling again is a new fall
        let start = 38 + rest.len();
        let mut again: Vec<f32> = (1..=20).map(|k| 0.3 + 0.07 * k as f32).collect();
        again.extend([1.7; 30]);
        again.extend((1..=18).map(|k| (1.7 - 0.1 * k as f32).max(0.3)));
        again.extend([0.3; 20]);
        assert_eq!(feed(&mut t, start, &again).len(), 1, "the second fall");
    }

    #[test]
    fn a_source_not_seen_lately_rearms_off_the_floor() {
        let n = counts();
        let mut t = Track::new(FallSource::Skeleton);
        assert!(feed(&mut t, 0, &[1.7; 10]).is_empty());
        // lost from frame 10; an event raised by the other source at 40
        t.reset_after_event(40, &n);
        let mut tops = vec![1.7f32; 30];
        tops.extend((1..=18).map(|k| (1.7 - 0.1 * k as f32).max(0.3)));
        tops.extend([0.3; 20]);
        assert_eq!(feed(&mut t, 41, &tops).len(), 1);
    }

    #[test]
    fn onset_ignores_an_earlier_high_stretch() {
        // a tracked head at 1.65 m +- 1 cm, 6 cm higher for frames 20-24 (a
        // bob of the walk), falling from frame 36 at 6 cm a frame
        let jitter = [0.01, -0.01, 0.0, 0.005, -0.005];
        let mut tops: Vec<(usize, f32)> = (0..36)
            .map(|f| {
                let high = if (20..=24).contains(&f) { 0.06 } else { 0.0 };
                (f, 1.65 + high + jitter[f % 5])
            })
            .collect();
        tops.extend((36..44).map(|f| (f, 1.65 - 0.06 * (f - 35) as f32)));
        let (onset, top) = track_with(&tops).find_onset(43, &counts(), 0.05);
        assert!((34..=36).contains(&onset), "onset {onset}");
        assert!((top - 1.65).abs() < 0.02, "{top}");
    }
}
