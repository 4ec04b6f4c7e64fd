//! The MakeHuman body mesh: its surface, rest joints and skin weights, read
//! from a folder holding the MakeHuman (MPFB2) `base.obj`, `rig.cmu_mb.json`
//! and `weights.cmu_mb.json` (CC0; `../shared/data/makehuman`).
//!
//! - `base.obj` (decimetres, Y up, facing +Z, the person's left at +X):
//!   only the faces of the group `body` are kept (the helper geometry, such
//!   as `helper-tights`, and the `joint-*` cubes are not drawn); its quads
//!   are split into two triangles each. Vertices become metres.
//! - The rest positions of the rig's bone ends: the centroid of the joint
//!   cube the rig names (`strategy: CUBE`, `cube_name`) or the mean of the
//!   vertices it lists (`strategy: MEAN`, `vertex_indices`). The rig's
//!   `default_position`s are not used: they belong to another body shape
//!   and lie outside this mesh (the left ankle's is 3.9 cm inside of the
//!   cube, past the inner edge of the ankle's vertices).
//! - The skin weights of each body vertex, normalised to sum to 1. A
//!   vertex with no weight is dropped with the triangles that use it, and
//!   counted ([`MeshBody::unweighted_vertices`]; none in the shipped data).

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use glam::DVec3;
use serde_json::Value;

use super::mapping::{lm, Landmarks};
use super::skin;
use crate::Error;

/// Metres per OBJ unit (the MakeHuman base mesh is in decimetres).
pub const MESH_UNIT: f64 = 0.1;
/// The OBJ file of the folder.
pub const MESH_OBJ: &str = "base.obj";
/// The rig file of the folder (CMU bone names).
pub const MESH_RIG: &str = "rig.cmu_mb.json";
/// The skin-weight file of the folder.
pub const MESH_WEIGHTS: &str = "weights.cmu_mb.json";
/// The OBJ group that is the body's surface.
const BODY_GROUP: &str = "body";

/// One bone of the rig: name, parent index, rest head and tail (metres).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct RigBone {
    pub(crate) name: String,
    pub(crate) head: DVec3,
    pub(crate) tail: DVec3,
}

/// The MakeHuman body, loaded and ready to be posed by
/// [`BodySurface::Mesh`](crate::BodySurface).
#[derive(Debug, Clone)]
pub struct MeshBody {
    /// The folder it was read from.
    dir: PathBuf,
    /// Rest vertices, metres.
    pub(crate) rest: Vec<DVec3>,
    /// Triangles, indices into `rest`.
    pub(crate) triangles: Vec<[u32; 3]>,
    /// Per vertex: `(bone, weight)`, weights summing to 1.
    pub(crate) weights: Vec<Vec<(u16, f64)>>,
    /// The rig's bones, in the rig file's order.
    pub(crate) bones: Vec<RigBone>,
    /// The body landmarks of the rest pose.
    pub(crate) rest_landmarks: Landmarks,
    unweighted: usize,
}

impl MeshBody {
    /// Reads the mesh, rig and weights from `dir`.
    pub fn load(dir: &Path) -> Result<MeshBody, Error> {
        let obj_path = dir.join(MESH_OBJ);
        let obj = parse_obj(&read(&obj_path)?, &obj_path)?;
        let rig_path = dir.join(MESH_RIG);
        let bones = parse_rig(&read_json(&rig_path)?, &obj, &rig_path)?;
        if let Some(b) = bones.iter().find(|b| skin::bone_part(&b.name).is_none()) {
            return Err(bad(
                &rig_path,
                format!(
                    "bone {} is not one the skinning maps to the landmarks",
                    b.name
                ),
            ));
        }
        let w_path = dir.join(MESH_WEIGHTS);
        let per_vertex = parse_weights(&read_json(&w_path)?, &bones, obj.vertices.len(), &w_path)?;
        let rest_landmarks = rest_landmarks(&bones, &obj, &rig_path, &obj_path)?;
        Ok(assemble(dir, &obj, bones, per_vertex, rest_landmarks))
    }

    /// The folder the mesh was read from.
    #[must_use]
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The number of body vertices kept.
    #[must_use]
    pub fn vertex_count(&self) -> usize {
        self.rest.len()
    }

    /// The number of triangles drawn.
    #[must_use]
    pub fn triangle_count(&self) -> usize {
        self.triangles.len()
    }

    /// Body vertices dropped because no bone weights them.
    #[must_use]
    pub fn unweighted_vertices(&self) -> usize {
        self.unweighted
    }
}

fn read(path: &Path) -> Result<String, Error> {
    std::fs::read_to_string(path).map_err(|e| Error::io(path, e))
}

fn read_json(path: &Path) -> Result<Value, Error> {
    serde_json::from_str(&read(path)?).map_err(|e| bad(path, format!("not JSON: {e}")))
}

fn bad(path: &Path, reason: impl Into<String>) -> Error {
    Error::Mesh {
        path: path.to_path_buf(),
        reason: reason.into(),
    }
}

/// What `parse_obj` keeps: every vertex, the body's faces as triangles, and
/// the vertex indices of every other group (for the joint cubes).
#[derive(Debug, Default)]
struct Obj {
    vertices: Vec<DVec3>,
    body: Vec<[u32; 3]>,
    groups: BTreeMap<String, BTreeSet<u32>>,
}

impl Obj {
    /// The centroid of the group's vertices (OBJ units).
    fn centroid(&self, group: &str) -> Option<DVec3> {
        let set = self.groups.get(group).filter(|s| !s.is_empty())?;
        let sum: DVec3 = set.iter().map(|&i| self.vertices[i as usize]).sum();
        Some(sum / set.len() as f64)
    }
}

fn parse_obj(text: &str, path: &Path) -> Result<Obj, Error> {
    let mut obj = Obj::default();
    let mut group = String::new();
    for (n, line) in text.lines().enumerate() {
        let at = |r: String| bad(path, format!("line {}: {r}", n + 1));
        let mut it = line.split_whitespace();
        match it.next() {
            Some("v") => {
                let c: Vec<f64> = it
                    .take(3)
                    .map(str::parse)
                    .collect::<Result<_, _>>()
                    .map_err(|e| at(format!("bad vertex coordinate: {e}")))?;
                if c.len() != 3 || c.iter().any(|x| !x.is_finite()) {
                    return Err(at("a vertex needs three finite coordinates".into()));
                }
                obj.vertices.push(DVec3::new(c[0], c[1], c[2]));
            }
            Some("g") => group = it.collect::<Vec<_>>().join(" "),
            Some("f") => {
                let idx = it
                    .map(|t| face_index(t, obj.vertices.len()))
                    .collect::<Result<Vec<u32>, String>>()
                    .map_err(at)?;
                if idx.len() < 3 {
                    return Err(at(format!("a face needs 3 vertices, got {}", idx.len())));
                }
                if group == BODY_GROUP {
                    // a fan: quads become two triangles
                    for k in 1..idx.len() - 1 {
                        obj.body.push([idx[0], idx[k], idx[k + 1]]);
                    }
                } else {
                    obj.groups.entry(group.clone()).or_default().extend(idx);
                }
            }
            _ => {}
        }
    }
    if obj.body.is_empty() {
        return Err(bad(
            path,
            format!("no faces in a group named `{BODY_GROUP}`"),
        ));
    }
    Ok(obj)
}

/// A face corner `v`, `v/vt`, `v//vn` or `v/vt/vn` (1-based, or negative
/// from the end) as a 0-based vertex index below `count`.
fn face_index(token: &str, count: usize) -> Result<u32, String> {
    let first = token.split('/').next().unwrap_or("");
    let i: i64 = first
        .parse()
        .map_err(|_| format!("bad face vertex `{token}`"))?;
    let i = if i < 0 { count as i64 + i } else { i - 1 };
    if i < 0 || i >= count as i64 {
        return Err(format!(
            "face vertex {first} is not one of the {count} vertices so far"
        ));
    }
    Ok(i as u32)
}

fn parse_rig(rig: &Value, obj: &Obj, path: &Path) -> Result<Vec<RigBone>, Error> {
    let map = rig
        .as_object()
        .ok_or_else(|| bad(path, "expected an object of bones"))?;
    let mut bones = Vec::with_capacity(map.len());
    for (name, bone) in map {
        let end = |which: &str| -> Result<DVec3, Error> {
            let e = bone
                .get(which)
                .ok_or_else(|| bad(path, format!("bone {name} has no `{which}`")))?;
            bone_end(e, obj)
                .map(|p| p * MESH_UNIT)
                .map_err(|r| bad(path, format!("bone {name}, {which}: {r}")))
        };
        bones.push(RigBone {
            name: name.clone(),
            head: end("head")?,
            tail: end("tail")?,
        });
    }
    if bones.is_empty() || bones.len() > usize::from(u16::MAX) {
        return Err(bad(path, format!("{} bones", bones.len())));
    }
    Ok(bones)
}

/// The rest position (OBJ units) of one bone end.
fn bone_end(e: &Value, obj: &Obj) -> Result<DVec3, String> {
    match e.get("strategy").and_then(Value::as_str) {
        Some("CUBE") => {
            let cube = e
                .get("cube_name")
                .and_then(Value::as_str)
                .ok_or("a CUBE end without a `cube_name`")?;
            obj.centroid(cube)
                .ok_or_else(|| format!("the OBJ has no group `{cube}`"))
        }
        Some("MEAN") => {
            let list = e
                .get("vertex_indices")
                .and_then(Value::as_array)
                .filter(|l| !l.is_empty())
                .ok_or("a MEAN end without `vertex_indices`")?;
            let mut sum = DVec3::ZERO;
            for v in list {
                let i = v
                    .as_u64()
                    .filter(|&i| (i as usize) < obj.vertices.len())
                    .ok_or_else(|| format!("vertex index {v} is not a vertex of the OBJ"))?;
                sum += obj.vertices[i as usize];
            }
            Ok(sum / list.len() as f64)
        }
        other => Err(format!("unknown strategy {other:?} (CUBE or MEAN)")),
    }
}

/// Per OBJ vertex, its `(bone, weight)` pairs as the file gives them.
fn parse_weights(
    w: &Value,
    bones: &[RigBone],
    vertices: usize,
    path: &Path,
) -> Result<Vec<Vec<(u16, f64)>>, Error> {
    let map = w
        .get("weights")
        .and_then(Value::as_object)
        .ok_or_else(|| bad(path, "no object `weights`"))?;
    let mut out = vec![Vec::new(); vertices];
    for (name, list) in map {
        let b = bones.iter().position(|b| &b.name == name).ok_or_else(|| {
            bad(
                path,
                format!("weights for bone {name}, which the rig lacks"),
            )
        })?;
        let list = list
            .as_array()
            .ok_or_else(|| bad(path, format!("bone {name}: expected a list")))?;
        for pair in list {
            let (i, x) = pair
                .as_array()
                .filter(|p| p.len() == 2)
                .and_then(|p| Some((p[0].as_u64()?, p[1].as_f64()?)))
                .ok_or_else(|| bad(path, format!("bone {name}: {pair} is not [vertex, weight]")))?;
            if i as usize >= vertices || !x.is_finite() || x < 0.0 {
                return Err(bad(path, format!("bone {name}: bad entry {pair}")));
            }
            if x > 0.0 {
                out[i as usize].push((b as u16, x));
            }
        }
    }
    Ok(out)
}

/// The rest-pose landmarks from the rig's bone ends (and, for the hand tip,
/// the middle finger's second-knuckle cube). The table is in
/// [`crate::BodySurface`]'s docs.
fn rest_landmarks(
    bones: &[RigBone],
    obj: &Obj,
    rig_path: &Path,
    obj_path: &Path,
) -> Result<Landmarks, Error> {
    let bone = |name: &str| {
        bones
            .iter()
            .find(|b| b.name == name)
            .ok_or_else(|| bad(rig_path, format!("no bone {name}")))
    };
    let mut p = [DVec3::ZERO; lm::COUNT];
    p[lm::PELVIS] = bone("Hips")?.head;
    p[lm::WAIST] = bone("Spine")?.head;
    p[lm::CHEST] = bone("Spine1")?.head;
    p[lm::NECK] = bone("Neck")?.head;
    let head = bone("Head")?;
    p[lm::HEAD_BASE] = head.head;
    p[lm::HEAD] = head.head.lerp(head.tail, 0.5);
    for (s, side) in ["Left", "Right"].into_iter().enumerate() {
        p[lm::SHOULDER + s] = bone(&format!("{side}Arm"))?.head;
        p[lm::ELBOW + s] = bone(&format!("{side}ForeArm"))?.head;
        p[lm::WRIST + s] = bone(&format!("{side}Hand"))?.head;
        p[lm::HIP + s] = bone(&format!("{side}UpLeg"))?.head;
        p[lm::KNEE + s] = bone(&format!("{side}Leg"))?.head;
        p[lm::ANKLE + s] = bone(&format!("{side}Foot"))?.head;
        p[lm::TOE + s] = bone(&format!("{side}ToeBase"))?.head;
        let cube = format!("joint-{}-finger-3-2", ["l", "r"][s]);
        p[lm::HAND_TIP + s] = obj
            .centroid(&cube)
            .ok_or_else(|| bad(obj_path, format!("no group `{cube}`")))?
            * MESH_UNIT;
    }
    Ok(Landmarks {
        p,
        head_up: DVec3::Y,
        head_forward: DVec3::Z,
    })
}

/// The kept body: vertices with weights, renumbered, and the triangles
/// whose corners all have them.
fn assemble(
    dir: &Path,
    obj: &Obj,
    bones: Vec<RigBone>,
    mut per_vertex: Vec<Vec<(u16, f64)>>,
    rest_landmarks: Landmarks,
) -> MeshBody {
    let used: BTreeSet<u32> = obj.body.iter().flatten().copied().collect();
    let mut index = vec![u32::MAX; obj.vertices.len()];
    let (mut rest, mut weights) = (Vec::new(), Vec::new());
    let mut unweighted = 0;
    for &i in &used {
        let w = std::mem::take(&mut per_vertex[i as usize]);
        let total: f64 = w.iter().map(|p| p.1).sum();
        if total <= 0.0 {
            unweighted += 1;
            continue;
        }
        index[i as usize] = rest.len() as u32;
        rest.push(obj.vertices[i as usize] * MESH_UNIT);
        weights.push(w.into_iter().map(|(b, x)| (b, x / total)).collect());
    }
    let triangles = obj
        .body
        .iter()
        .map(|t| t.map(|i| index[i as usize]))
        .filter(|t| t.iter().all(|&i| i != u32::MAX))
        .collect();
    MeshBody {
        dir: dir.to_path_buf(),
        rest,
        triangles,
        weights,
        bones,
        rest_landmarks,
        unweighted,
    }
}

/// The mesh folder for tests: `$POSTURE_DATA_DIR/makehuman`, else
/// `<workspace>/../shared/data/makehuman`; `None` (with a notice) when it
/// is absent.
#[cfg(test)]
pub(crate) fn test_mesh() -> Option<MeshBody> {
    let dir = std::env::var_os("POSTURE_DATA_DIR").map_or_else(
        || Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data"),
        PathBuf::from,
    );
    let dir = dir.join("makehuman");
    if !dir.join(MESH_OBJ).exists() {
        eprintln!(
            "NOTICE: no MakeHuman mesh at {}; test skipped",
            dir.display()
        );
        return None;
    }
    Some(MeshBody::load(&dir).expect("the shipped mesh loads"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_shipped_mesh_loads_with_joints_inside_it() {
        let Some(m) = test_mesh() else { return };
        assert_eq!(m.vertex_count(), 13_380);
        assert_eq!(m.triangle_count(), 2 * 13_378);
        assert_eq!(m.unweighted_vertices(), 0);
        assert_eq!(m.bones.len(), 31);
        for w in &m.weights {
            let s: f64 = w.iter().map(|p| p.1).sum();
            assert!((s - 1.0).abs() < 1e-9);
        }
        let lo = m.rest.iter().fold(DVec3::MAX, |a, b| a.min(*b));
        let hi = m.rest.iter().fold(DVec3::MIN, |a, b| a.max(*b));
        let height = hi.y - lo.y;
        assert!((1.5..1.9).contains(&height), "{height}");
        let l = &m.rest_landmarks.p;
        assert!(l[lm::HEAD].y > l[lm::NECK].y && l[lm::NECK].y > l[lm::PELVIS].y);
        assert!(
            l[lm::SHOULDER].x > 0.1 && l[lm::SHOULDER + 1].x < -0.1,
            "left is +x"
        );
        assert!(l[lm::ANKLE].y < l[lm::KNEE].y && l[lm::KNEE].y < l[lm::HIP].y);
    }

    #[test]
    fn malformed_files_name_the_file_and_the_fault() {
        let p = Path::new("x.obj");
        let e = parse_obj("v 1 2\n", p).unwrap_err().to_string();
        assert!(e.contains("x.obj") && e.contains("line 1"), "{e}");
        let e = parse_obj("v 0 0 0\ng body\nf 1 2 3\n", p)
            .unwrap_err()
            .to_string();
        assert!(e.contains("face vertex 2"), "{e}");
        let e = parse_obj("v 0 0 0\n", p).unwrap_err().to_string();
        assert!(e.contains("no faces"), "{e}");
        let obj = parse_obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\ng body\nf 1 2 4 3\n", p).unwrap();
        assert_eq!(obj.body, vec![[0, 1, 3], [0, 3, 2]]);
        let rig: Value = serde_json::json!({"Hips": {"head": {"strategy": "CUBE", "cube_name": "joint-x"},
            "tail": {"strategy": "MEAN", "vertex_indices": [0, 1]}}});
        let e = parse_rig(&rig, &obj, Path::new("rig.json"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("rig.json") && e.contains("joint-x"), "{e}");
        let bones = vec![RigBone {
            name: "Hips".into(),
            head: DVec3::ZERO,
            tail: DVec3::Y,
        }];
        let w = serde_json::json!({"weights": {"Spine": [[0, 1.0]]}});
        let e = parse_weights(&w, &bones, 4, Path::new("w.json"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("w.json") && e.contains("Spine"), "{e}");
        let w = serde_json::json!({"weights": {"Hips": [[9, 1.0]]}});
        assert!(parse_weights(&w, &bones, 4, Path::new("w.json")).is_err());
        let missing = MeshBody::load(Path::new("/nonexistent/mesh")).unwrap_err();
        assert!(matches!(missing, Error::Io { .. }), "{missing}");
    }

    #[test]
    fn unweighted_vertices_are_dropped_and_counted() {
        let p = Path::new("x.obj");
        let obj = parse_obj(
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\ng body\nf 1 2 3\nf 2 4 3\n",
            p,
        )
        .unwrap();
        let bones = vec![RigBone {
            name: "Hips".into(),
            head: DVec3::ZERO,
            tail: DVec3::Y,
        }];
        let per = vec![vec![(0, 2.0)], vec![(0, 1.0)], vec![(0, 0.5)], vec![]];
        let l = Landmarks {
            p: [DVec3::ZERO; lm::COUNT],
            head_up: DVec3::Y,
            head_forward: DVec3::Z,
        };
        let m = assemble(p, &obj, bones, per, l);
        assert_eq!(m.unweighted_vertices(), 1);
        assert_eq!(m.vertex_count(), 3);
        assert_eq!(m.triangles, vec![[0, 1, 2]]);
        assert_eq!(m.weights[0], vec![(0, 1.0)]);
    }
}
