//! Each vector body against its portable twin, bit for bit.

use super::*;
use crate::body::BodyModel;
use crate::fitness::evidence::Evidence;
use crate::fitness::segments::{
    fill_segments, nearest_cylinder, nearest_cylinder_portable, Segment, SegmentGroup, Segments,
    OUTSIDE,
};
use crate::fitness::silhouette::LANES;
use crate::fitness::terms::coverage::{coverage_sums, coverage_sums_portable};
use crate::fitness::terms::node::{score_nodes, score_nodes_portable};
use crate::fitness::test_support::{block_silhouette, unit_stream};
use crate::fitness::{FitnessForm, NodeWeighting};

#[test]
fn every_build_of_the_node_loop_agrees_bit_for_bit() {
    // 203 nodes (not a multiple of the block) around 3 to 40 segments
    // (a limb, the body's 24, and more), one of them non-finite (a NaN
    // pose) in the larger sets.
    let mut unit = unit_stream(12345);
    let mut next = || unit() - 0.5;
    let nodes: Vec<Vec3> = (0..203)
        .map(|_| Vec3::new(next(), next() * 2.0, 3.0 + next()))
        .collect();
    let ev = Evidence::new(&nodes, &vec![2; nodes.len()], NodeWeighting::Uniform, None).unwrap();
    for count in [3, 9, 24, 40] {
        let mut segs: Vec<Segment> = (0..count)
            .map(|_| {
                let a = Vec3::new(next(), next() * 2.0, 3.0 + next());
                let ab = Vec3::new(next(), next(), next()) * 0.6;
                let rho = 0.03 + 0.05 * (next() + 0.5);
                Segment::new(a, ab, rho, rho + 0.12)
            })
            .collect();
        if count > 3 {
            segs[5] = Segment::new(Vec3::NAN, Vec3::X, 0.05, 0.17);
        }
        let segs = {
            let mut grouped = Segments::default();
            segs.iter().for_each(|s| grouped.push(s));
            grouped
        };
        let mut dispatched = vec![OUTSIDE; ev.stored_len()];
        nearest_cylinder(&segs, &ev, None, &mut dispatched);
        let mut portable = vec![OUTSIDE; ev.stored_len()];
        nearest_cylinder_portable(&segs, &ev, None, &mut portable);
        // every node against every segment, no blocks skipped
        let scalar: Vec<f32> = (0..nodes.len())
            .map(|k| {
                let g = ev.at(k);
                segs.iter()
                    .map(|s| s.score_distance(g))
                    .fold(OUTSIDE, |m, e| if e < m { e } else { m })
            })
            .collect();
        let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&dispatched), bits(&portable), "{count} segments");
        let n = nodes.len();
        assert_eq!(bits(&portable[..n]), bits(&scalar), "{count} segments");
        // the padding that fills the last block is out of every reach
        assert!(portable[n..].iter().all(|&d| d == OUTSIDE));
        assert!(portable.iter().any(|&d| d < OUTSIDE), "some node inside");
        assert!(portable[..n].contains(&OUTSIDE), "some node outside");
    }
}

#[test]
fn every_build_of_the_node_scores_agrees_bit_for_bit() {
    // 203 nodes of mixed degrees: the last block is padded.
    let mut next = unit_stream(777);
    let nodes: Vec<Vec3> = (0..203)
        .map(|_| Vec3::new(next(), next() * 2.0, 3.0 + next()))
        .collect();
    let degrees: Vec<usize> = (0..203).map(|i| 1 + i % 5).collect();
    let ev = Evidence::new(&nodes, &degrees, NodeWeighting::InverseDegree, None).unwrap();
    let params = FitnessParams::default();
    let best: Vec<f32> = (0..ev.stored_len())
        .map(|k| match k % 4 {
            _ if k >= nodes.len() => OUTSIDE,
            0 => OUTSIDE,
            1 => 0.0,
            _ => next() * 0.15,
        })
        .collect();
    let fast = score_nodes(&params, &best, &ev);
    let portable = score_nodes_portable(&params, &best, &ev);
    assert_eq!(fast.to_bits(), portable.to_bits());
    // eq. 22 in f64, node by node in input order
    let two_sigma2 = 2.0 * f64::from(params.sigma).powi(2);
    let mut sum = 0.0f64;
    let mut weight = 0.0f64;
    for i in 0..nodes.len() {
        let k = ev.pos[i] as usize;
        let e = f64::from(best[k]);
        let d = if best[k] < OUTSIDE {
            1.0 - (-e * e / two_sigma2).exp()
        } else {
            f64::from(params.tau)
        };
        let w = 1.0 / degrees[i] as f64;
        sum += w * d;
        weight += w;
    }
    // exp_neg's error is below 1.1e-3
    assert!(
        (f64::from(portable) - sum / weight).abs() < 2e-3,
        "{portable}"
    );
}

#[test]
fn every_build_of_the_segments_agrees_bit_for_bit() {
    use rand::{Rng, SeedableRng};
    let body = BodyModel::new(Vec3::NEG_Y);
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(5);
    let n_points = body.point_count();
    for round in 0..50 {
        let mut points: Vec<Vec3> = (0..n_points)
            .map(|_| {
                Vec3::new(
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                    rng.random_range(2.0..4.0),
                )
            })
            .collect();
        // Now and then a link of length 0, or a NaN point.
        match round % 5 {
            0 => points[body.links()[0].from] = points[body.links()[0].to],
            1 => points[7] = Vec3::NAN,
            _ => {}
        }
        for form in [FitnessForm::Surface, FitnessForm::Axis] {
            let params = FitnessParams {
                form,
                ..FitnessParams::default()
            };
            // the whole body (three groups), and a limb's three links
            for links in [body.links(), &body.links()[..3]] {
                let (mut fast, mut portable) = (Segments::default(), Segments::default());
                fill_segments(&params, links, 1.7, &points, &mut fast);
                fill_segments_portable(&params, links, 1.7, &points, &mut portable);
                assert_eq!(fast.len(), links.len());
                assert_eq!(fast.groups.len(), portable.groups.len());
                let bits = |g: &SegmentGroup| {
                    let mut v: Vec<u32> = Vec::new();
                    for c in [g.a, g.ab, g.lo, g.hi] {
                        v.extend(c.iter().flatten().map(|x| x.to_bits()));
                    }
                    for c in [g.inv_len2, g.rho, g.reach2] {
                        v.extend(c.iter().map(|x| x.to_bits()));
                    }
                    v
                };
                for (f, p) in fast.groups.iter().zip(&portable.groups) {
                    assert_eq!(bits(f), bits(p), "round {round}");
                }
            }
        }
    }
}

#[test]
fn every_build_of_the_coverage_sums_agrees_bit_for_bit() {
    use rand::{Rng, SeedableRng};
    let (k, sil) = block_silhouette(12..31, 4..27);
    let ev = Evidence::new(
        &[Vec3::new(0.0, 0.0, 2.0)],
        &[1],
        NodeWeighting::Uniform,
        Some(sil),
    )
    .unwrap();
    let body = BodyModel::new(Vec3::NEG_Y);
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(21);
    for round in 0..60 {
        // Points over the image and beyond it, now and then behind the
        // camera or NaN.
        let points: Vec<Vec3> = (0..body.point_count())
            .map(|i| match (round + i) % 23 {
                0 => Vec3::NAN,
                1 => Vec3::new(0.0, 0.0, -1.0),
                _ => k.back_project(
                    rng.random_range(-10.0..50.0),
                    rng.random_range(-10.0..40.0),
                    rng.random_range(1.5..2.5),
                ),
            })
            .collect();
        for samples in [1, 3, 5, 8, 9] {
            let params = FitnessParams {
                samples_per_link: samples,
                ..FitnessParams::default()
            };
            // never stopping, and stopping once the sum passes a limit
            for limit in [f32::INFINITY, 2.0, 20.0] {
                let run = |portable: bool| {
                    let stop = |sum: f32| sum >= limit;
                    let links = body.links().iter();
                    if portable {
                        coverage_sums_portable(
                            Simd::PORTABLE,
                            &params,
                            links,
                            1.7,
                            &points,
                            &ev,
                            stop,
                        )
                    } else {
                        coverage_sums(&params, links, 1.7, &points, &ev, stop)
                    }
                };
                let (fast, portable) = (run(false), run(true));
                assert_eq!(fast.0.to_bits(), portable.0.to_bits(), "round {round}");
                assert_eq!(fast.1, portable.1, "round {round}");
            }
        }
    }
}

#[test]
fn every_build_of_the_collision_distances_agrees_bit_for_bit() {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(11);
    let v = |r: &mut rand_pcg::Pcg64Mcg| {
        Vec3::new(
            r.random_range(-1.0..1.0),
            r.random_range(-1.0..1.0),
            r.random_range(2.0..4.0),
        )
    };
    for round in 0..100 {
        let mut q = CollisionLanes::default();
        for lane in 0..16 {
            let (p, a) = (v(&mut rng), v(&mut rng));
            // Now and then a segment of length 0, or a NaN point.
            let b = match (round + lane) % 9 {
                0 => a,
                1 => Vec3::NAN,
                _ => v(&mut rng),
            };
            q.set(lane, p, a, b);
        }
        let bits = |d: [f32; 16]| d.map(f32::to_bits);
        assert_eq!(
            bits(q.distances()),
            bits(q.distances_portable()),
            "round {round}"
        );
    }
    // the hand-checked case: (1, 1, 0) from the segment (0, 0, 0)-(2, 0, 0)
    let mut q = CollisionLanes::default();
    q.set(
        0,
        Vec3::new(1.0, 1.0, 0.0),
        Vec3::ZERO,
        Vec3::new(2.0, 0.0, 0.0),
    );
    assert_eq!(q.distances()[0], 1.0);
}

#[test]
fn the_batched_coverage_penalty_equals_the_scalar_one_bit_for_bit() {
    use rand::{Rng, SeedableRng};
    let (k, sil) = block_silhouette(12..31, 4..27);
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(7);
    for round in 0..200 {
        let mut lanes = SampleLanes::default();
        let n = 1 + round % LANES;
        for i in 0..n {
            // Inside, beside and outside the image, behind the camera,
            // and now and then not finite.
            let mut u = rng.random_range(-15.0..55.0);
            let mut v = rng.random_range(-15.0..45.0);
            // Every tenth round: the last column, whose right
            // neighbour is the next row's first cell, and the last
            // cell, whose is the spare one past the grid.
            if round % 10 == 0 {
                u = rng.random_range(39.5..40.0);
                if i % 2 == 0 {
                    v = rng.random_range(29.5..30.0);
                }
            }
            let z = match rng.random_range(0..20) {
                0 => f64::NAN,
                1 => f64::INFINITY,
                2 => -0.5,
                _ => rng.random_range(1.7..2.4),
            };
            let p = k.back_project(u, v, if z.is_finite() { z } else { 2.0 });
            (lanes.x[i], lanes.y[i], lanes.z[i]) = (p.x, p.y, z as f32);
            lanes.rho[i] = rng.random_range(0.02..0.12);
        }
        // The coverage's scale, and one small enough that no penalty
        // reaches the cap (the grid's far corners count too).
        for inv_scale in [20.0, 0.25] {
            let scalar = (0..n).fold(0.0f32, |s, i| {
                let p = Vec3::new(lanes.x[i], lanes.y[i], lanes.z[i]);
                s + (sil.penalty(p, lanes.rho[i]) * inv_scale).min(4.0)
            });
            // Both builds: AVX2 (where the CPU has it) and the portable
            // loop.
            for vector in [true, false] {
                let simd = if vector {
                    Simd::detect()
                } else {
                    Simd::PORTABLE
                };
                let batched = simd.penalty_sum(&sil, &lanes, n, inv_scale);
                assert_eq!(
                    batched.to_bits(),
                    scalar.to_bits(),
                    "round {round}, vector {vector}: {batched} vs {scalar}"
                );
            }
        }
    }
}
