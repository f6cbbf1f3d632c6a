//! The IR renderer: ambient light plus the projector's dot pattern with shadow rays,
//! Lambertian shading with inverse-square falloff, per-object albedo, stratified
//! supersampling and a sensor model (shot and read noise, exposure, 8-bit output); exact
//! depth and labels for the reference camera; labels-only queries for single objects.

mod ir;
mod pattern;
mod primary;
mod sensor;
mod settings;
mod tiles;

pub use ir::{DepthLabels, Renderer, StereoRender};
pub use pattern::DotPattern;
pub use primary::{
    cast_primary, cast_primary_single_ray, cast_primary_two_level, depth_and_labels, unoccluded_mask,
    unoccluded_pixel_count,
};
pub use sensor::read_pixel;
pub use settings::RenderSettings;
pub use tiles::TILE;
