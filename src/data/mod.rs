//! Synthetic dataset generation and reading: the object catalogue, one scene (drop →
//! stereo render → SGM → labels, contours and per-instance visibility), scene folders on
//! disk, the dataset root, setups (the settings of a user's cell, with ranges drawn per
//! scene), COCO export, preview sheets and click-seed sampling; and, for real sensors,
//! camera files and depth frames in the sensor's unit.

pub mod bop;
pub mod camera_file;
pub mod catalogue;
pub mod coco;
mod config;
mod contours;
pub mod dataset;
mod depth_code;
pub mod depth_input;
pub mod distance;
pub mod folder;
mod meta;
pub mod preview;
pub mod scene;
pub mod seeds;
pub mod setup;
pub mod verify;
pub mod visibility;

pub use camera_file::{CameraFile, CameraQuery};
pub use catalogue::{Catalogue, ObjectInstance, ObjectType};
pub use config::{GeneratorConfig, MAX_IMAGE_PIXELS, MAX_IMAGE_SIDE, MAX_OBJECTS};
pub use contours::edge_map;
pub use dataset::{generate_dataset, generate_dataset_with_setup, Dataset, DatasetSettings, Shard};
pub use depth_code::{decode_depth, encode_depth};
pub use depth_input::{decode_depth_png, read_depth_m, resolve_depth_scale, DEFAULT_DEPTH_SCALE_MM};
pub use folder::{read_scene, scene_dir, write_scene, Scene};
pub use meta::{ObjectMeta, PoseMeta, SceneKind, SceneMeta};
pub use scene::{mix_seed, SceneGenerator, StageTimes};
pub use setup::Setup;
pub use visibility::{GraspRule, Visibility};
