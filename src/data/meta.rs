//! `scene.json`: what a scene folder records besides its rasters (the camera, the
//! projector, the depth encoding, the seed, and every object with its pose and
//! visibility). Keys exactly as `DESIGN.md` lists them, plus a few extras.

use super::GeneratorConfig;
use crate::geom::{Quat, Transform, Vec3};
use crate::stereo::{Intrinsics, Projector};
use serde::{Deserialize, Serialize};

/// Multi-object scenes draw many types; mono-object scenes many instances of one type.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SceneKind {
    /// Many instances of many types.
    Multi,
    /// Many instances of one type.
    Mono,
}

impl std::str::FromStr for SceneKind {
    type Err = crate::Error;
    fn from_str(s: &str) -> crate::Result<SceneKind> {
        match s {
            "multi" => Ok(SceneKind::Multi),
            "mono" => Ok(SceneKind::Mono),
            other => Err(crate::Error::invalid("kind", format!("{other:?} is not multi or mono"))),
        }
    }
}

/// A rigid pose: `world = rotation · local + position`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PoseMeta {
    /// Position in metres (world frame).
    pub position: [f64; 3],
    /// Rotation as a unit quaternion `[w, x, y, z]`.
    pub quaternion: [f64; 4],
}

impl From<Transform> for PoseMeta {
    fn from(t: Transform) -> Self {
        PoseMeta { position: t.translation.to_array(), quaternion: t.rotation.to_array() }
    }
}

impl From<PoseMeta> for Transform {
    fn from(p: PoseMeta) -> Self {
        let [w, x, y, z] = p.quaternion;
        Transform::new(Quat::new(w, x, y, z), Vec3::from_array(p.position))
    }
}

/// One object of a scene.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ObjectMeta {
    /// Its label in `labels.png` (1..K).
    pub id: u16,
    /// Catalogue type name.
    pub name: String,
    /// Per-axis scale applied to the catalogue type's local frame.
    pub scale: [f64; 3],
    /// Final pose of the object's local frame in the world.
    pub pose: PoseMeta,
    /// Pixels of `labels.png` holding `id`.
    pub visible_px: u64,
    /// `visible_px` over the pixels the object covers when rendered alone (0 if none).
    pub visible_fraction: f64,
    /// Whether the visible pixels form one 8-connected piece.
    pub one_piece: bool,
    /// Whether the object counts as graspable (the rule is in `dataset.json`).
    pub graspable: bool,
    /// IR albedo.
    pub albedo: f64,
    /// Whether the simulation ended with the body at rest.
    pub at_rest: bool,
    /// Whether the body ended inside the bin.
    pub inside_bin: bool,
}

/// The content of `scene.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SceneMeta {
    /// The reference (left) camera's intrinsics; also the size of every raster.
    pub intrinsics: Intrinsics,
    /// Stereo baseline, metres.
    pub baseline_m: f64,
    /// The dot projector.
    pub projector: Projector,
    /// Millimetres per unit of `depth.png` and `depth_gt.png` (default 0.1).
    pub depth_scale_mm: f64,
    /// The scene's own seed (derived from the dataset seed and the scene index).
    pub seed: u64,
    /// Multi- or mono-object.
    pub kind: SceneKind,
    /// Left camera frame (x right, y down, z forward) → world.
    pub camera_pose: PoseMeta,
    /// The objects, by increasing `id`.
    pub objects: Vec<ObjectMeta>,
    /// The complete settings of this scene, when its dataset draws them per scene from a
    /// setup with ranges; absent otherwise (the settings are `dataset.json`'s `config`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub setup: Option<GeneratorConfig>,
}

impl SceneMeta {
    /// The objects flagged graspable.
    pub fn graspable(&self) -> impl Iterator<Item = &ObjectMeta> {
        self.objects.iter().filter(|o| o.graspable)
    }
}
