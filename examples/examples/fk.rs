//! Forward kinematics of the human model for given angles, lengths and root
//! pose, printed as one JSON object.
//!
//! ```text
//! cargo run --release -p posture-examples --example fk -- \
//!     --angles q1,...,q20 --lengths l1,...,l8 [--root tx,ty,tz,rx,ry,rz]
//! ```
//!
//! Angles in radians (`q1..q20` as in `docs/human-model.md`), lengths in
//! metres (`l1` neck to head, `l2` half shoulder width, `l3` upper arm, `l4`
//! forearm, `l5` torso, `l6` half hip width, `l7` thigh, `l8` shank), root
//! translation in metres and rotation `[rx, ry, rz]` in radians with
//! `R = Rz(rz) Ry(ry) Rx(rx)` (default: identity).
//!
//! Output keys: `"joints"` (name -> `[x, y, z]` in the camera frame, for the
//! 15 joints and `head`), `"frames"` (per frame in table order: `"parent"`,
//! -1 for the root, and `"fixed"`: the 4x4 row-major local transform, or
//! `"dh"`: the resolved `[theta, d, a, alpha]`), `"joint_frames"` (name ->
//! frame index) and `"root"` (the root transform, 4x4 row-major). Bad
//! arguments print a message and exit with status 2.

use dh_skeleton::nalgebra::Matrix4;
use dh_skeleton::{HumanModel, Joint, ResolvedFrame, RootPose};
use serde_json::{json, Map, Value};

/// Forward kinematics of the human model, printed as one JSON object.
#[derive(Debug, clap::Parser)]
#[command(name = "fk")]
struct Cli {
    /// The 20 joint angles q1,...,q20, radians, comma-separated.
    #[arg(long, allow_hyphen_values = true)]
    angles: String,
    /// The 8 link lengths l1,...,l8, metres, comma-separated.
    #[arg(long, allow_hyphen_values = true)]
    lengths: String,
    /// The root pose tx,ty,tz,rx,ry,rz (metres, radians; R = Rz(rz) Ry(ry)
    /// Rx(rx)) [default: identity].
    #[arg(long, allow_hyphen_values = true)]
    root: Option<String>,
}

/// The parsed command line.
struct Args {
    angles: Vec<f64>,
    lengths: Vec<f64>,
    root: RootPose,
}

/// A comma-separated list of exactly `n` finite numbers.
fn parse_list(flag: &str, text: &str, n: usize) -> Result<Vec<f64>, String> {
    let values = text
        .split(',')
        .map(|s| {
            let s = s.trim();
            match s.parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(v),
                Ok(_) => Err(format!("{flag}: {s:?} is not a finite number")),
                Err(_) => Err(format!("{flag}: {s:?} is not a number")),
            }
        })
        .collect::<Result<Vec<f64>, String>>()?;
    if values.len() != n {
        return Err(format!(
            "{flag} needs {n} comma-separated values, got {}",
            values.len()
        ));
    }
    Ok(values)
}

fn parse_args(cli: &Cli) -> Result<Args, String> {
    let angles = parse_list("--angles", &cli.angles, HumanModel::N_ANGLES)?;
    let lengths = parse_list("--lengths", &cli.lengths, HumanModel::N_LENGTHS)?;
    let root = match &cli.root {
        None => RootPose::IDENTITY,
        Some(text) => {
            let p = parse_list("--root", text, 6)?;
            RootPose::from_array([p[0], p[1], p[2], p[3], p[4], p[5]])
        }
    };
    Ok(Args {
        angles,
        lengths,
        root,
    })
}

fn rows(m: &Matrix4<f64>) -> Value {
    json!((0..4)
        .map(|i| (0..4).map(|j| m[(i, j)]).collect::<Vec<f64>>())
        .collect::<Vec<_>>())
}

fn run(args: &Args) -> Result<Value, String> {
    let model = HumanModel::new();
    let tree = model.tree();
    let root = args.root.matrix();
    let mut world = vec![Matrix4::zeros(); tree.frame_count()];
    tree.fk_reference(&args.angles, &args.lengths, &root, &mut world)
        .map_err(|e| e.to_string())?;
    let mut joints = Map::new();
    let mut joint_frames = Map::new();
    for j in Joint::ALL {
        let f = model.joint_frame(j);
        let o = world[f].column(3);
        joints.insert(j.name().to_owned(), json!([o[0], o[1], o[2]]));
        joint_frames.insert(j.name().to_owned(), json!(f));
    }
    let mut frames = Vec::with_capacity(tree.frame_count());
    for (i, spec) in tree.frames().iter().enumerate() {
        let parent = spec.parent.map_or(-1, |p| p as i64);
        let entry = match tree
            .resolve(i, &args.angles, &args.lengths)
            .map_err(|e| e.to_string())?
        {
            ResolvedFrame::Fixed(m) => json!({ "parent": parent, "fixed": rows(&m) }),
            ResolvedFrame::Dh(dh) => json!({ "parent": parent, "dh": dh }),
        };
        frames.push(entry);
    }
    Ok(json!({
        "joints": joints,
        "frames": frames,
        "joint_frames": joint_frames,
        "root": rows(&root),
    }))
}

fn main() {
    let cli = <Cli as clap::Parser>::parse();
    let parsed = match parse_args(&cli) {
        Ok(a) => a,
        Err(msg) => {
            eprintln!("fk: {msg}");
            std::process::exit(2);
        }
    };
    match run(&parsed) {
        Ok(v) => match serde_json::to_string_pretty(&v) {
            Ok(s) => println!("{s}"),
            Err(e) => {
                eprintln!("fk: {e}");
                std::process::exit(1);
            }
        },
        Err(msg) => {
            eprintln!("fk: {msg}");
            std::process::exit(2);
        }
    }
}
