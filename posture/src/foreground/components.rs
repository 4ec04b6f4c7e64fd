//! The largest connected component of a mask, with a depth-continuity
//! condition between neighbours.
//!
//! Two 8-neighbours of the mask belong to the same component when their
//! depths differ by at most the continuity threshold at the nearer depth, so
//! that a person touching a wall, a table or the floor is cut from it along
//! the depth step even though they touch in the image (the usual
//! depth-aware region growing of RGB-D segmentation). The flood fill keeps
//! its label image and stack between frames and allocates nothing in steady
//! state.

use super::ForegroundParams;

/// The label of a pixel outside the mask.
pub(crate) const OUT: u32 = u32::MAX;

/// Reusable buffers of the component search.
#[derive(Debug, Clone, Default)]
pub(crate) struct Components {
    labels: Vec<u32>,
    stack: Vec<u32>,
    stats: Vec<Stats>,
}

/// Extent of one component: metric area, image box and depth range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Stats {
    /// Metric area, square metres.
    pub area: f32,
    /// Image box, pixels.
    pub u_min: usize,
    pub u_max: usize,
    pub v_min: usize,
    pub v_max: usize,
    /// Depth range, metres.
    pub z_min: f32,
    pub z_max: f32,
}

impl Stats {
    /// The gap between two components' boxes in metres (0 when they
    /// overlap), the image gap taken at the nearer of the two depths.
    pub fn gap(&self, other: &Stats, f: f32) -> f32 {
        let du = self
            .u_min
            .saturating_sub(other.u_max)
            .max(other.u_min.saturating_sub(self.u_max)) as f32;
        let dv = self
            .v_min
            .saturating_sub(other.v_max)
            .max(other.v_min.saturating_sub(self.v_max)) as f32;
        let dz = (self.z_min - other.z_max)
            .max(other.z_min - self.z_max)
            .max(0.0);
        let z = self.z_min.min(other.z_min);
        let lateral = du.hypot(dv) * z / f;
        lateral.hypot(dz)
    }
}

/// The result of [`Components::largest`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Largest {
    /// The label of the largest component (labels start at 1).
    pub label: u32,
    /// Its metric area, square metres.
    pub area: f32,
}

impl Components {
    /// Labels the components of `mask` (pixels with `z > 0` only) and returns
    /// the one with the largest metric area, each pixel counting
    /// `z^2 * pixel_area` (`pixel_area = 1 / (fx fy)`); `None` when the mask
    /// is empty.
    pub fn largest(
        &mut self,
        mask: &[bool],
        z: &[f32],
        width: usize,
        height: usize,
        pixel_area: f32,
        params: &ForegroundParams,
    ) -> Option<Largest> {
        let n = width * height;
        // one array for both "in the mask" and "labelled": OUT = not in it
        self.labels.clear();
        self.labels
            .extend(mask[..n].iter().map(|&m| if m { 0 } else { OUT }));
        self.stack.clear();
        self.stack.reserve(n);
        let mut best: Option<Largest> = None;
        let mut next = 0u32;
        self.stats.clear();
        for start in 0..n {
            if self.labels[start] != 0 {
                continue;
            }
            next += 1;
            self.labels[start] = next;
            self.stack.push(start as u32);
            let mut area = 0.0f32;
            let mut st = Stats {
                area: 0.0,
                u_min: usize::MAX,
                u_max: 0,
                v_min: usize::MAX,
                v_max: 0,
                z_min: f32::MAX,
                z_max: 0.0,
            };
            while let Some(i) = self.stack.pop() {
                let i = i as usize;
                let zi = z[i];
                area += zi * zi;
                {
                    let (u, v) = (i % width, i / width);
                    st.u_min = st.u_min.min(u);
                    st.u_max = st.u_max.max(u);
                    st.v_min = st.v_min.min(v);
                    st.v_max = st.v_max.max(v);
                    st.z_min = st.z_min.min(zi);
                    st.z_max = st.z_max.max(zi);
                }
                // the stack holds indices; u and v come from one division
                // only at the image border, the interior uses fixed offsets
                let (u, v) = (i % width, i / width);
                if u > 0 && v > 0 && u + 1 < width && v + 1 < height {
                    // Written out: a loop over the eight offsets kept an
                    // iterator's state in the innermost loop.
                    let (up, down) = (i - width, i + width);
                    self.visit(up - 1, zi, next, z, params);
                    self.visit(up, zi, next, z, params);
                    self.visit(up + 1, zi, next, z, params);
                    self.visit(i - 1, zi, next, z, params);
                    self.visit(i + 1, zi, next, z, params);
                    self.visit(down - 1, zi, next, z, params);
                    self.visit(down, zi, next, z, params);
                    self.visit(down + 1, zi, next, z, params);
                } else {
                    for nv in v.saturating_sub(1)..=(v + 1).min(height - 1) {
                        for nu in u.saturating_sub(1)..=(u + 1).min(width - 1) {
                            self.visit(nv * width + nu, zi, next, z, params);
                        }
                    }
                }
            }
            let area = area * pixel_area;
            st.area = area;
            self.stats.push(st);
            if best.is_none_or(|b| area > b.area) {
                best = Some(Largest { label: next, area });
            }
        }
        best
    }

    /// Labels and pushes neighbour `j` of a pixel at depth `zi` when it is in
    /// the mask, unlabelled and depth-continuous with it.
    #[inline(always)]
    fn visit(&mut self, j: usize, zi: f32, label: u32, z: &[f32], params: &ForegroundParams) {
        if self.labels[j] == 0 && (z[j] - zi).abs() <= params.continuity(zi.min(z[j])) {
            self.labels[j] = label;
            self.stack.push(j as u32);
        }
    }

    /// Extent of each component of the last call, indexed by label - 1.
    pub fn stats(&self) -> &[Stats] {
        &self.stats
    }

    /// The label image of the last call (labels from 1; [`OUT`] = not in the
    /// mask).
    pub fn labels(&self) -> &[u32] {
        &self.labels
    }
}
