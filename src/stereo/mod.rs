//! Active stereo: cameras, the rig and its dot projector, the BVH ray tracer, scenes of
//! mesh instances, and the IR renderer (exact depth and labels for the reference camera).

pub mod bvh;
pub mod camera;
pub mod scene;

pub use camera::{
    depth_from_disparity, disparity_from_depth, looking_down, Camera, Intrinsics, Projector, StereoRig,
};
pub use scene::{ground_plane, BinGeometry, Instance, Scene};
