//! Which body surface a scene draws around the landmarks: the capsules or
//! the skinned MakeHuman mesh.

use std::sync::Arc;

use glam::Vec3;

use super::body::{capsules, Capsule, CapsuleF};
use super::mapping::Landmarks;
use super::mesh::MeshBody;
use super::raster::rasterise;
use super::render::Rays;
use super::skin;
use posture::Intrinsics;

/// The body surface that a [`SyntheticScene`](crate::SyntheticScene)
/// renders. Either way the ground truth is the landmarks' joints, so the
/// surface changes the depth images and nothing else.
///
/// - [`BodySurface::Capsules`] (the default): 20 capsules along the bones,
///   see [`BodyShape`](crate::BodyShape).
/// - [`BodySurface::Mesh`]: the MakeHuman base mesh ([`MeshBody`]), posed
///   by linear blend skinning from the landmarks (the bone table is in
///   `skin.rs`) and z-buffered triangle by triangle. Its girth is the
///   mesh's own, scaled with the subject's size (the leg + trunk length of
///   the motion's frames, median over the frames, against the mesh's); the
///   [`BodyShape::girth_scale`](crate::BodyShape) does not apply to it.
///
/// The mesh's rest landmarks, from its rig (`rig.cmu_mb.json`, bone ends
/// at their joint cubes' centroids):
///
/// | landmark | rest position |
/// |---|---|
/// | pelvis | `Hips` head |
/// | waist, chest | `Spine`, `Spine1` heads |
/// | neck, skull base | `Neck`, `Head` heads |
/// | head centre | midway between the `Head` bone's head and tail |
/// | shoulder, elbow, wrist | `LeftArm`, `LeftForeArm`, `LeftHand` heads |
/// | hand tip | the middle finger's second-knuckle cube, `joint-l-finger-3-2` |
/// | hip, knee, ankle, ball of the foot | `LeftUpLeg`, `LeftLeg`, `LeftFoot`, `LeftToeBase` heads |
///
/// (and the same on the right).
#[derive(Debug, Clone, Default)]
pub enum BodySurface {
    /// The capsule body.
    #[default]
    Capsules,
    /// The skinned MakeHuman mesh.
    Mesh(Arc<MeshBody>),
}

impl BodySurface {
    /// A short description for the sequence's provenance.
    #[must_use]
    pub fn describe(&self) -> String {
        match self {
            BodySurface::Capsules => "capsule body".into(),
            BodySurface::Mesh(m) => format!(
                "MakeHuman mesh body from {} ({} triangles, skinned by linear blend skinning)",
                m.dir().display(),
                m.triangle_count()
            ),
        }
    }

    /// The scale of the rest mesh for a motion whose frames are `frames`:
    /// the median over the frames of their leg + trunk length over the
    /// mesh's (1 for the capsules).
    pub(crate) fn scale_for(&self, frames: &[Landmarks]) -> f64 {
        let BodySurface::Mesh(m) = self else {
            return 1.0;
        };
        let rest = skin::size(&m.rest_landmarks);
        let mut r: Vec<f64> = frames
            .iter()
            .map(|l| skin::size(l) / rest)
            .filter(|x| x.is_finite() && *x > 0.0)
            .collect();
        if r.is_empty() || rest <= 0.0 {
            return 1.0;
        }
        r.sort_by(f64::total_cmp);
        r[r.len() / 2]
    }

    /// The lowest y of the posed surface (Y-up world); `radius_scale`
    /// applies to capsules, `mesh_scale` to the mesh.
    pub(crate) fn lowest(&self, l: &Landmarks, radius_scale: f64, mesh_scale: f64) -> f64 {
        match self {
            BodySurface::Capsules => capsules(l, radius_scale)
                .iter()
                .map(Capsule::lowest_y)
                .fold(f64::INFINITY, f64::min),
            BodySurface::Mesh(m) => skin::pose(m, l, mesh_scale)
                .iter()
                .map(|v| f64::from(v.y))
                .fold(f64::INFINITY, f64::min),
        }
    }

    /// Draws the body of camera-frame landmarks `l` into the depth buffer
    /// `z` (nearest wins).
    pub(crate) fn draw(
        &self,
        l: &Landmarks,
        radius_scale: f64,
        mesh_scale: f64,
        rays: &Rays,
        k: &Intrinsics,
        z: &mut [f32],
    ) {
        match self {
            BodySurface::Capsules => {
                let caps: Vec<CapsuleF> = capsules(l, radius_scale)
                    .iter()
                    .map(|c| c.map(|p| p))
                    .collect();
                rays.capsules(&caps, z);
            }
            BodySurface::Mesh(m) => {
                let v: Vec<Vec3> = skin::pose(m, l, mesh_scale);
                rasterise(k, &v, &m.triangles, z);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::test_mesh;
    use crate::{Bvh, NoiseModel, RenderConfig, SyntheticScene, EXAMPLE_BVH};

    #[test]
    fn the_mesh_body_renders_a_person_where_the_joints_are() {
        let Some(m) = test_mesh() else { return };
        let bvh = Bvh::parse(EXAMPLE_BVH).unwrap();
        let cfg = RenderConfig {
            noise: NoiseModel::none(),
            ..RenderConfig::default()
        };
        let caps = SyntheticScene::new(&bvh, &cfg).unwrap();
        let mesh =
            SyntheticScene::with_surface(&bvh, &cfg, BodySurface::Mesh(Arc::new(m))).unwrap();
        let k = mesh.intrinsics();
        for i in [0, mesh.frame_count() - 1] {
            // the same joints, but for the floor each body stands on: one
            // shift of all of them, under 3 cm
            let (jc, jm) = (caps.joints(i).unwrap(), mesh.joints(i).unwrap());
            let shift = jm.joints[0].unwrap() - jc.joints[0].unwrap();
            assert!(shift.length() < 0.03, "{shift}");
            for (a, b) in jc.joints.iter().zip(&jm.joints) {
                assert!((b.unwrap() - a.unwrap() - shift).length() < 1e-5);
            }
            let (zc, zm) = (caps.render_exact(i).unwrap(), mesh.render_exact(i).unwrap());
            let nearer = zm
                .iter()
                .zip(&zc)
                .filter(|(m, c)| (*m - *c).abs() > 1e-6)
                .count();
            assert!(
                nearer > 100,
                "frame {i}: the mesh draws what the capsules do"
            );
            // every joint projects onto the body, within 25 cm of its depth
            for p in mesh.joints(i).unwrap().joints.iter().flatten() {
                let (u, v) = k.project(*p).unwrap();
                let z = zm[v as usize * k.width as usize + u as usize];
                assert!(
                    (z - p.z).abs() < 0.25,
                    "frame {i}: joint {p} over depth {z}"
                );
            }
        }
        let t = std::time::Instant::now();
        for i in 0..mesh.frame_count() {
            mesh.render_exact(i).unwrap();
        }
        eprintln!(
            "mesh body: {:.2} ms a frame (exact depth)",
            t.elapsed().as_secs_f64() * 1e3 / mesh.frame_count() as f64
        );
    }
}
