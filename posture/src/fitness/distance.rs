//! The distance transform of the silhouette's mask: a two-pass 3-4 chamfer
//! distance (Borgefors, *Distance transformations in digital images*,
//! CVGIP 34, 1986), in cells.

/// Two-pass 3-4 chamfer distance (Borgefors 1986) to the non-zero cells of
/// `occupied`, in cells. Each pass takes a row's three neighbours in the
/// previous row for all its cells at once (a loop that vectorises), then
/// sweeps the row for the neighbour beside each cell: the minimum over the
/// same candidates as a cell-by-cell pass, so the same distances.
pub(crate) fn chamfer_distance(occupied: &[f32], w: usize, h: usize) -> Vec<f32> {
    const BIG: f32 = 1.0e6;
    let mut d: Vec<f32> = occupied
        .iter()
        .map(|&z| if z > 0.0 { 0.0 } else { BIG })
        .collect();
    if w == 0 || h == 0 || d.len() < w * h {
        return d;
    }
    let (a, b) = (1.0f32, 1.4f32);
    // The neighbours in row `from` of each cell of row `to`.
    let from_row = |d: &mut [f32], from: usize, to: usize| {
        let (src, dst) = if from < to {
            let (lo, hi) = d.split_at_mut(to * w);
            (&lo[from * w..(from + 1) * w], &mut hi[..w])
        } else {
            let (lo, hi) = d.split_at_mut(from * w);
            (&hi[..w], &mut lo[to * w..(to + 1) * w])
        };
        dst[0] = dst[0].min(src[0] + a);
        if w > 1 {
            dst[0] = dst[0].min(src[1] + b);
            dst[w - 1] = dst[w - 1].min(src[w - 1] + a).min(src[w - 2] + b);
        }
        for x in 1..w.saturating_sub(1) {
            dst[x] = dst[x]
                .min(src[x] + a)
                .min(src[x - 1] + b)
                .min(src[x + 1] + b);
        }
    };
    for y in 0..h {
        if y > 0 {
            from_row(&mut d, y - 1, y);
        }
        let row = &mut d[y * w..(y + 1) * w];
        for x in 1..w {
            row[x] = row[x].min(row[x - 1] + a);
        }
    }
    for y in (0..h).rev() {
        if y + 1 < h {
            from_row(&mut d, y + 1, y);
        }
        let row = &mut d[y * w..(y + 1) * w];
        for x in (0..w - 1).rev() {
            row[x] = row[x].min(row[x + 1] + a);
        }
    }
    // No mask at all: no coverage information.
    if d.iter().all(|&v| v >= BIG) {
        d.iter_mut().for_each(|v| *v = 0.0);
    }
    d
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The cell-by-cell two-pass chamfer distance (the form `chamfer_distance`
    /// had until session 11), as a reference.
    fn chamfer_reference(occupied: &[f32], w: usize, h: usize) -> Vec<f32> {
        const BIG: f32 = 1.0e6;
        let mut d: Vec<f32> = occupied
            .iter()
            .map(|&z| if z > 0.0 { 0.0 } else { BIG })
            .collect();
        if w == 0 || h == 0 {
            return d;
        }
        let (a, b) = (1.0f32, 1.4f32);
        for y in 0..h {
            for x in 0..w {
                let i = y * w + x;
                let mut v = d[i];
                if x > 0 {
                    v = v.min(d[i - 1] + a);
                }
                if y > 0 {
                    v = v.min(d[i - w] + a);
                    if x > 0 {
                        v = v.min(d[i - w - 1] + b);
                    }
                    if x + 1 < w {
                        v = v.min(d[i - w + 1] + b);
                    }
                }
                d[i] = v;
            }
        }
        for y in (0..h).rev() {
            for x in (0..w).rev() {
                let i = y * w + x;
                let mut v = d[i];
                if x + 1 < w {
                    v = v.min(d[i + 1] + a);
                }
                if y + 1 < h {
                    v = v.min(d[i + w] + a);
                    if x + 1 < w {
                        v = v.min(d[i + w + 1] + b);
                    }
                    if x > 0 {
                        v = v.min(d[i + w - 1] + b);
                    }
                }
                d[i] = v;
            }
        }
        // No mask at all: no coverage information.
        if d.iter().all(|&v| v >= BIG) {
            d.iter_mut().for_each(|v| *v = 0.0);
        }
        d
    }

    #[test]
    fn the_row_wise_chamfer_equals_the_cell_by_cell_one() {
        let mut state = 5u32;
        let mut next = || {
            state = state.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            state >> 8
        };
        for (w, h) in [(1, 1), (1, 7), (9, 1), (2, 2), (37, 23), (160, 120)] {
            for density in [0, 1, 20, 500] {
                let occupied: Vec<f32> = (0..w * h)
                    .map(|_| if next() % 1000 < density { 2.5 } else { 0.0 })
                    .collect();
                let fast = chamfer_distance(&occupied, w, h);
                let slow = chamfer_reference(&occupied, w, h);
                let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&fast), bits(&slow), "{w}x{h}, density {density}");
            }
        }
    }

    #[test]
    fn chamfer_distance_counts_cells() {
        let mut occ = vec![0.0; 25];
        occ[12] = 1.0; // centre of 5x5
        let d = chamfer_distance(&occ, 5, 5);
        assert_eq!(d[12], 0.0);
        assert_eq!(d[13], 1.0);
        assert!((d[18] - 1.4).abs() < 1e-6);
        assert!((d[14] - 2.0).abs() < 1e-6);
        let none = chamfer_distance(&[0.0; 4], 2, 2);
        assert!(none.iter().all(|&v| v == 0.0));
    }
}
