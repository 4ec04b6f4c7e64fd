//! The `serde` feature: the table round-trips through JSON and is validated
//! when read back.
#![cfg(feature = "serde")]

use dh_skeleton::{HumanModel, KinematicTree, RootPose};

#[test]
fn human_table_round_trips_through_json() {
    let model = HumanModel::new();
    let json = serde_json::to_string(model.tree()).unwrap();
    let back: KinematicTree = serde_json::from_str(&json).unwrap();
    assert_eq!(&back, model.tree());
    let (q, l) = (
        [0.3f32; 20],
        HumanModel::default_lengths().map(|v| v as f32),
    );
    let mut a = vec![glam::Vec3A::ZERO; back.frame_count()];
    let mut b = a.clone();
    back.fk_fast(&q, &l, &glam::Affine3A::IDENTITY, &mut a)
        .unwrap();
    model
        .tree()
        .fk_fast(&q, &l, &glam::Affine3A::IDENTITY, &mut b)
        .unwrap();
    assert_eq!(a, b);
    let root = RootPose {
        translation: [1.0, 2.0, 3.0],
        rotation: [0.1, 0.2, 0.3],
    };
    let back: RootPose = serde_json::from_str(&serde_json::to_string(&root).unwrap()).unwrap();
    assert_eq!(back, root);
}

#[test]
fn an_invalid_table_is_rejected_when_read() {
    let model = HumanModel::new();
    let mut value = serde_json::to_value(model.tree()).unwrap();
    value["n_angles"] = serde_json::json!(5);
    let err = serde_json::from_value::<KinematicTree>(value).unwrap_err();
    assert!(err.to_string().contains("angle index"), "{err}");
}
