//! Every error variant, triggered.

use dh_skeleton::{
    BatchLengths, BatchPositions, BatchRoots, DhRow, Error, FrameSpec, HumanModel, KinematicTree,
    Param, PoseBatch, IDENTITY_ROTATION, MAX_LIVE_TRANSFORMS,
};
use glam::{Affine3A, Vec3A};
use nalgebra::Matrix4;

fn dh(parent: Option<usize>, angle: usize) -> FrameSpec {
    FrameSpec::dh(
        parent,
        DhRow::revolute(angle, 1.0, 0.0, Param::ZERO, Param::length(0), 0.0),
    )
}

fn fixed(parent: Option<usize>) -> FrameSpec {
    FrameSpec::fixed(parent, IDENTITY_ROTATION, [Param::ZERO; 3])
}

fn build(frames: Vec<FrameSpec>) -> Result<KinematicTree, Error> {
    KinematicTree::new(frames, 2, 1)
}

#[test]
fn no_frames() {
    assert_eq!(build(vec![]), Err(Error::NoFrames));
}

#[test]
fn parent_not_before() {
    let e = build(vec![fixed(None), dh(Some(1), 0)]).unwrap_err();
    assert_eq!(
        e,
        Error::ParentNotBefore {
            frame: 1,
            parent: 1
        }
    );
    assert!(e.to_string().contains("frame 1"));
    let e = build(vec![fixed(None), dh(Some(0), 0), dh(Some(5), 0)]).unwrap_err();
    assert_eq!(
        e,
        Error::ParentNotBefore {
            frame: 2,
            parent: 5
        }
    );
}

#[test]
fn angle_out_of_range() {
    let e = build(vec![fixed(None), dh(Some(0), 2)]).unwrap_err();
    assert_eq!(
        e,
        Error::AngleOutOfRange {
            frame: 1,
            angle: 2,
            n_angles: 2
        }
    );
}

#[test]
fn length_out_of_range_in_d_a_and_translation() {
    let mut row = DhRow::revolute(0, 1.0, 0.0, Param::length(1), Param::ZERO, 0.0);
    let e = build(vec![FrameSpec::dh(None, row)]).unwrap_err();
    assert_eq!(
        e,
        Error::LengthOutOfRange {
            frame: 0,
            slot: 1,
            n_lengths: 1
        }
    );
    row.d = Param::ZERO;
    row.a = Param::scaled(3, 0.5);
    let e = build(vec![fixed(None), FrameSpec::dh(Some(0), row)]).unwrap_err();
    assert_eq!(
        e,
        Error::LengthOutOfRange {
            frame: 1,
            slot: 3,
            n_lengths: 1
        }
    );
    let f = FrameSpec::fixed(
        None,
        IDENTITY_ROTATION,
        [Param::ZERO, Param::length(7), Param::ZERO],
    );
    assert_eq!(
        build(vec![f]),
        Err(Error::LengthOutOfRange {
            frame: 0,
            slot: 7,
            n_lengths: 1
        })
    );
}

#[test]
fn non_finite_value_names_the_field() {
    let base = DhRow::revolute(0, 1.0, 0.0, Param::ZERO, Param::ZERO, 0.0);
    let cases: [(DhRow, &str); 5] = [
        (
            DhRow {
                sign: f64::NAN,
                ..base
            },
            "sign",
        ),
        (
            DhRow {
                offset: f64::INFINITY,
                ..base
            },
            "offset",
        ),
        (
            DhRow {
                alpha: f64::NEG_INFINITY,
                ..base
            },
            "alpha",
        ),
        (
            DhRow {
                d: Param::Const(f64::NAN),
                ..base
            },
            "d",
        ),
        (
            DhRow {
                a: Param::scaled(0, f64::INFINITY),
                ..base
            },
            "a",
        ),
    ];
    for (row, field) in cases {
        match build(vec![fixed(None), FrameSpec::dh(Some(0), row)]) {
            Err(Error::NonFiniteValue {
                frame: 1, field: f, ..
            }) => assert_eq!(f, field),
            other => panic!("{field}: {other:?}"),
        }
    }
    let mut r = IDENTITY_ROTATION;
    r[1][2] = f64::NAN;
    let f = FrameSpec::fixed(None, r, [Param::ZERO; 3]);
    assert!(matches!(
        build(vec![f]),
        Err(Error::NonFiniteValue {
            frame: 0,
            field: "rotation",
            ..
        })
    ));
    let f = FrameSpec::fixed(
        None,
        IDENTITY_ROTATION,
        [Param::Const(f64::NAN), Param::ZERO, Param::ZERO],
    );
    assert!(matches!(
        build(vec![f]),
        Err(Error::NonFiniteValue {
            frame: 0,
            field: "translation",
            ..
        })
    ));
}

#[test]
fn not_a_rotation() {
    let scaled = [[2.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let reflection = [[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0]];
    let sheared = [[1.0, 0.1, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    for r in [scaled, reflection, sheared] {
        let frames = vec![fixed(None), FrameSpec::fixed(Some(0), r, [Param::ZERO; 3])];
        assert_eq!(build(frames), Err(Error::NotARotation { frame: 1 }));
    }
}

#[test]
fn too_many_live_transforms() {
    // breadth-first: every first-level frame waits for its child
    let n = MAX_LIVE_TRANSFORMS + 1;
    let mut frames: Vec<FrameSpec> = (0..n).map(|_| dh(None, 0)).collect();
    frames.extend((0..n).map(|i| dh(Some(i), 1)));
    let e = build(frames).unwrap_err();
    assert_eq!(
        e,
        Error::TooManyLiveTransforms {
            frame: MAX_LIVE_TRANSFORMS,
            max: MAX_LIVE_TRANSFORMS
        }
    );
    // the same tree depth-first is fine
    let frames: Vec<FrameSpec> = (0..n)
        .flat_map(|i| [dh(None, 0), dh(Some(2 * i), 1)])
        .collect();
    assert!(build(frames).is_ok());
}

#[test]
fn frame_out_of_range() {
    let tree = build(vec![fixed(None)]).unwrap();
    assert_eq!(
        tree.resolve(1, &[0.0, 0.0], &[1.0]),
        Err(Error::FrameOutOfRange {
            frame: 1,
            frame_count: 1
        })
    );
}

fn human() -> KinematicTree {
    HumanModel::new().tree().clone()
}

#[test]
fn wrong_length_in_every_path() {
    let t = human();
    let n = t.frame_count();
    let (q, l, root) = ([0.0f64; 20], [0.3f64; 8], Matrix4::identity());
    let mut out = vec![Matrix4::zeros(); n];
    let wl = |what, expected, got| {
        Err(Error::WrongLength {
            what,
            expected,
            got,
        })
    };
    assert_eq!(
        t.fk_reference(&q[..19], &l, &root, &mut out),
        wl("angles", 20, 19)
    );
    assert_eq!(
        t.fk_reference(&q, &l[..7], &root, &mut out),
        wl("lengths", 8, 7)
    );
    assert_eq!(
        t.fk_reference(&q, &l, &root, &mut out[..3]),
        wl("output", n, 3)
    );
    assert_eq!(t.resolve(0, &q[..2], &l).map(|_| ()), wl("angles", 20, 2));

    let (qf, lf) = ([0.0f32; 20], [0.3f32; 8]);
    let mut fast = vec![Vec3A::ZERO; n];
    let id = Affine3A::IDENTITY;
    assert_eq!(
        t.fk_fast(&qf[..1], &lf, &id, &mut fast),
        wl("angles", 20, 1)
    );
    assert_eq!(
        t.fk_fast(&qf, &lf[..2], &id, &mut fast),
        wl("lengths", 8, 2)
    );
    assert_eq!(
        t.fk_fast(&qf, &lf, &id, &mut fast[..n - 1]),
        wl("output", n, n - 1)
    );

    let qs = [0.0f32; 60];
    let roots = [id; 2];
    let ok = PoseBatch {
        angles: &qs,
        lengths: BatchLengths::Shared(&lf),
        roots: BatchRoots::Shared(id),
    };
    let mut out3 = BatchPositions::new(n, 3);
    assert_eq!(t.fk_batch(&ok, &mut out3), Ok(()));
    assert_eq!(
        t.fk_batch(&ok, &mut BatchPositions::new(n - 1, 3)),
        wl("output", n, n - 1)
    );
    assert_eq!(
        t.fk_batch(&ok, &mut BatchPositions::new(n, 2)),
        wl("angles", 40, 60)
    );
    let bad = PoseBatch {
        lengths: BatchLengths::PerPose(&lf),
        ..ok
    };
    assert_eq!(t.fk_batch(&bad, &mut out3), wl("lengths", 24, 8));
    let bad = PoseBatch {
        roots: BatchRoots::PerPose(&roots),
        ..ok
    };
    assert_eq!(t.fk_batch(&bad, &mut out3), wl("roots", 3, 2));
    let bad = PoseBatch {
        roots: BatchRoots::Params(&qs[..17]),
        ..ok
    };
    assert_eq!(t.fk_batch(&bad, &mut out3), wl("roots", 18, 17));
}

#[test]
fn non_finite_input_in_every_path() {
    let t = human();
    let n = t.frame_count();
    let nf = |what, index| Err(Error::NonFiniteInput { what, index });
    let mut q = [0.0f64; 20];
    let mut l = [0.3f64; 8];
    let mut root = Matrix4::identity();
    let mut out = vec![Matrix4::zeros(); n];
    q[4] = f64::NAN;
    assert_eq!(t.fk_reference(&q, &l, &root, &mut out), nf("angles", 4));
    q[4] = 0.0;
    l[7] = f64::INFINITY;
    assert_eq!(t.fk_reference(&q, &l, &root, &mut out), nf("lengths", 7));
    l[7] = 0.3;
    root[(1, 3)] = f64::NAN;
    assert_eq!(t.fk_reference(&q, &l, &root, &mut out), nf("root", 13));

    let mut qf = [0.0f32; 20];
    let mut lf = [0.3f32; 8];
    let mut fast = vec![Vec3A::ZERO; n];
    let id = Affine3A::IDENTITY;
    qf[19] = f32::NAN;
    assert_eq!(t.fk_fast(&qf, &lf, &id, &mut fast), nf("angles", 19));
    qf[19] = 0.0;
    lf[0] = f32::NEG_INFINITY;
    assert_eq!(t.fk_fast(&qf, &lf, &id, &mut fast), nf("lengths", 0));
    lf[0] = 0.3;
    let mut bad_root = id;
    bad_root.translation.z = f32::NAN;
    assert_eq!(t.fk_fast(&qf, &lf, &bad_root, &mut fast), nf("root", 11));

    let mut qs = [0.0f32; 40];
    let mut out2 = BatchPositions::new(n, 2);
    let mut params = [0.0f32; 12];
    qs[33] = f32::NAN;
    let b = PoseBatch {
        angles: &qs,
        lengths: BatchLengths::Shared(&lf),
        roots: BatchRoots::Shared(id),
    };
    assert_eq!(t.fk_batch(&b, &mut out2), nf("angles", 33));
    qs[33] = 0.0;
    let lf2 = [0.3, 0.3, 0.3, 0.3, 0.3, f32::NAN, 0.3, 0.3];
    let b = PoseBatch {
        angles: &qs,
        lengths: BatchLengths::Shared(&lf2),
        roots: BatchRoots::Shared(id),
    };
    assert_eq!(t.fk_batch(&b, &mut out2), nf("lengths", 5));
    let b = PoseBatch {
        angles: &qs,
        lengths: BatchLengths::Shared(&lf),
        roots: BatchRoots::Shared(bad_root),
    };
    assert_eq!(t.fk_batch(&b, &mut out2), nf("root", 11));
    params[10] = f32::INFINITY;
    let b = PoseBatch {
        angles: &qs,
        lengths: BatchLengths::Shared(&lf),
        roots: BatchRoots::Params(&params),
    };
    assert_eq!(t.fk_batch(&b, &mut out2), nf("root", 10));
    let roots = [id, bad_root];
    let b = PoseBatch {
        angles: &qs,
        lengths: BatchLengths::Shared(&lf),
        roots: BatchRoots::PerPose(&roots),
    };
    assert_eq!(t.fk_batch(&b, &mut out2), nf("root", 12));
}

#[test]
fn empty_batch_is_fine_and_errors_display_their_fields() {
    let t = human();
    let b = PoseBatch {
        angles: &[],
        lengths: BatchLengths::PerPose(&[]),
        roots: BatchRoots::Params(&[]),
    };
    assert_eq!(
        t.fk_batch(&b, &mut BatchPositions::new(t.frame_count(), 0)),
        Ok(())
    );
    let e = Error::LengthOutOfRange {
        frame: 4,
        slot: 9,
        n_lengths: 8,
    };
    assert_eq!(
        e.to_string(),
        "frame 4: length slot 9 is out of range (the tree has 8 lengths)"
    );
}

#[test]
fn moving_frames_path_errors() {
    let t = human();
    let (na, n) = (t.n_angles(), t.frame_count());
    let lf = [0.3f32; 8];
    let id = Affine3A::IDENTITY;
    let q = [0.1f32; 20];
    let pose = PoseBatch {
        angles: &q,
        lengths: BatchLengths::Shared(&lf),
        roots: BatchRoots::Shared(id),
    };

    // The angle set.
    assert_eq!(
        t.moving_frames(&[0, 20]),
        Err(Error::AngleIndexOutOfRange {
            angle: 20,
            n_angles: 20
        })
    );
    let arm = t.moving_frames(&[0, 1, 2, 3]).unwrap();
    assert_eq!(arm.frame_count(), 4);
    assert_eq!(t.moving_frames(&[]).unwrap().frame_count(), 0);

    // The reference: as fk_batch for one pose.
    let wl = |what, expected, got| {
        Err(Error::WrongLength {
            what,
            expected,
            got,
        })
    };
    let bad = PoseBatch {
        angles: &q[..19],
        ..pose
    };
    assert_eq!(t.frame_transforms(&bad).map(|_| ()), wl("angles", 20, 19));
    let bad = PoseBatch {
        lengths: BatchLengths::PerPose(&lf[..7]),
        ..pose
    };
    assert_eq!(t.frame_transforms(&bad).map(|_| ()), wl("lengths", 8, 7));
    let bad = PoseBatch {
        roots: BatchRoots::Params(&q[..5]),
        ..pose
    };
    assert_eq!(t.frame_transforms(&bad).map(|_| ()), wl("roots", 6, 5));
    let mut qn = q;
    qn[7] = f32::NAN;
    let bad = PoseBatch {
        angles: &qn,
        ..pose
    };
    assert_eq!(
        t.frame_transforms(&bad).map(|_| ()),
        Err(Error::NonFiniteInput {
            what: "angles",
            index: 7
        })
    );
    let reference = t.frame_transforms(&pose).unwrap();
    assert_eq!(reference.frame_count(), n);
    assert_eq!(reference.frame(n), None);
    assert_eq!(reference.origin(n), None);
    assert_eq!(reference.angles(), &q);
    assert_eq!(reference.lengths(), &lf);

    // The batched call.
    let mut angles: Vec<f32> = (0..3).flat_map(|_| q).collect();
    let mut out = BatchPositions::new(arm.frame_count(), 3);
    assert_eq!(
        t.fk_batch_moving(&arm, &reference, &angles, &mut out),
        Ok(())
    );
    assert_eq!(
        t.fk_batch_moving(&arm, &reference, &angles, &mut BatchPositions::new(n, 3)),
        wl("output", 4, n)
    );
    assert_eq!(
        t.fk_batch_moving(&arm, &reference, &angles[..2 * na + 1], &mut out),
        wl("angles", 60, 41)
    );
    angles[na + 2] = 5.0; // a moving angle: fine
    assert_eq!(
        t.fk_batch_moving(&arm, &reference, &angles, &mut out),
        Ok(())
    );
    angles[2 * na + 9] = 0.2; // the neck's: not the reference's
    assert_eq!(
        t.fk_batch_moving(&arm, &reference, &angles, &mut out),
        Err(Error::DiffersFromReference { pose: 2, angle: 9 })
    );
    angles[2 * na + 9] = f32::INFINITY;
    assert_eq!(
        t.fk_batch_moving(&arm, &reference, &angles, &mut out),
        Err(Error::NonFiniteInput {
            what: "angles",
            index: 2 * na + 9
        })
    );
    angles[2 * na + 9] = 0.1;
    // -0.0 and 0.0 are not the same bits: a fixed angle must match exactly.
    let mut qz = q;
    qz[9] = 0.0;
    let zero_ref = t
        .frame_transforms(&PoseBatch {
            angles: &qz,
            ..pose
        })
        .unwrap();
    qz[9] = -0.0;
    assert_eq!(
        t.fk_batch_moving(&arm, &zero_ref, &qz, &mut BatchPositions::new(4, 1)),
        Err(Error::DiffersFromReference { pose: 0, angle: 9 })
    );

    // Made for another tree.
    let small = build(vec![fixed(None), dh(Some(0), 0), dh(Some(1), 1)]).unwrap();
    let small_moving = small.moving_frames(&[1]).unwrap();
    assert_eq!(
        t.fk_batch_moving(&small_moving, &reference, &angles, &mut out),
        Err(Error::TreeMismatch {
            what: "moving frames"
        })
    );
    let small_ref = small
        .frame_transforms(&PoseBatch {
            angles: &[0.0, 0.0],
            lengths: BatchLengths::Shared(&[0.5]),
            roots: BatchRoots::Shared(id),
        })
        .unwrap();
    assert_eq!(
        t.fk_batch_moving(&arm, &small_ref, &angles, &mut out),
        Err(Error::TreeMismatch { what: "reference" })
    );

    // No poses, or no moving frames: nothing to do.
    assert_eq!(
        t.fk_batch_moving(&arm, &reference, &[], &mut BatchPositions::new(4, 0)),
        Ok(())
    );
    let none = t.moving_frames(&[]).unwrap();
    assert_eq!(none.fixed_angles().len(), na);
    let same: Vec<f32> = (0..3).flat_map(|_| q).collect();
    assert_eq!(
        t.fk_batch_moving(&none, &reference, &same, &mut BatchPositions::new(0, 3)),
        Ok(())
    );
    assert_eq!(
        t.fk_batch_moving(&none, &reference, &angles, &mut BatchPositions::new(0, 3)),
        Err(Error::DiffersFromReference { pose: 1, angle: 2 })
    );
    assert_eq!(
        Error::DiffersFromReference { pose: 2, angle: 9 }.to_string(),
        "pose 2: angle 9 drives frames that do not move and differs from the reference"
    );
    assert_eq!(
        Error::TreeMismatch { what: "reference" }.to_string(),
        "reference: made for a tree of another shape"
    );
}
