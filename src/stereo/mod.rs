//! Active stereo: cameras, the rig and its dot projector, the BVH ray tracer, scenes of
//! mesh instances, the IR renderer (exact depth and labels for the reference camera),
//! semi-global matching of rectified pairs and PFM disparity files.

#[doc(hidden)] // the benchmarks' scene (benches/README.md), not part of the API
pub mod bench_scene;
pub mod bvh;
pub mod camera;
pub mod pfm;
pub mod render;
pub mod scene;
pub mod sgm;

pub use camera::{
    depth_from_disparity, disparity_from_depth, looking_down, Camera, Intrinsics, Projector, StereoRig,
};
pub use render::{RenderSettings, Renderer, StereoRender};
pub use scene::{ground_plane, BinGeometry, Instance, Scene};
