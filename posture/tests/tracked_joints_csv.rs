//! `joints.csv` as `posture track` writes it (a sixth column, `confidence`)
//! is read like the ground-truth layout; the old five-column files still are.

use std::fs;

use posture::{read_joints_csv, Error, Joint};

fn temp(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("posture-tracked-csv-{}-{name}", std::process::id()));
    fs::create_dir_all(&d).unwrap();
    d.join("joints.csv")
}

#[test]
fn both_layouts_read_to_the_same_joints() {
    let old = temp("old");
    let new = temp("new");
    fs::write(
        &old,
        "frame,joint,x,y,z\n0,head,0.1,-0.5,2.5\n1,left_hand,0.3,0,2\n",
    )
    .unwrap();
    fs::write(
        &new,
        "\u{feff}frame,joint,x,y,z,confidence\r\n0,head,0.1,-0.5,2.5,0.75\r\n1,left_hand,0.3,0,2,0\r\n",
    )
    .unwrap();
    let a = read_joints_csv(&old).unwrap();
    let b = read_joints_csv(&new).unwrap();
    assert_eq!(a, b);
    assert_eq!(a.len(), 2);
    assert!(a[1].1.get(Joint::LeftHand).is_some());
}

#[test]
fn a_bad_confidence_or_a_missing_column_is_an_error_on_its_line() {
    let p = temp("bad");
    let h = "frame,joint,x,y,z,confidence\n";
    for (body, needle) in [
        ("0,head,1,2,3,1.5\n", "confidence"),
        ("0,head,1,2,3,high\n", "confidence"),
        ("0,head,1,2,3,NaN\n", "confidence"),
        ("0,head,1,2,3\n", "6 columns"),
    ] {
        fs::write(&p, format!("{h}{body}")).unwrap();
        match read_joints_csv(&p) {
            Err(Error::Csv {
                line: 2, reason, ..
            }) => {
                assert!(reason.contains(needle), "{body:?}: {reason}")
            }
            other => panic!("{body:?}: {other:?}"),
        }
    }
    // a five-column file with a sixth value is still refused
    fs::write(&p, "frame,joint,x,y,z\n0,head,1,2,3,0.5\n").unwrap();
    assert!(matches!(
        read_joints_csv(&p),
        Err(Error::Csv { line: 2, .. })
    ));
}
