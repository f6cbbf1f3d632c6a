//! Active stereo: cameras, the rig and its dot projector, the BVH ray tracer and the IR
//! renderer (exact depth and labels for the reference camera).

pub mod camera;

pub use camera::{
    depth_from_disparity, disparity_from_depth, looking_down, Camera, Intrinsics, Projector, StereoRig,
};
