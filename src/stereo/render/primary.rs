//! Primary rays only: closest hits per pixel centre, exact depth, label maps, and the
//! unoccluded pixel count of one object alone.

use super::tiles::{render_blocks, render_pixels, BLOCK};
use crate::geom::Vec3;
use crate::stereo::bvh::{Bvh, Hit, Ray, RayPacket, TwoLevelBvh, LANES};
use crate::stereo::camera::Camera;
use crate::stereo::scene::Scene;
use crate::{Error, Raster, Result};

/// The primary ray through the centre of pixel `(x, y)`, and the ratio depth / `t`
/// (the cosine between the ray and the optical axis).
#[inline]
pub(crate) fn pixel_ray(camera: &Camera, u: f64, v: f64) -> (Ray, f64) {
    let d_cam = camera.intrinsics.direction(u, v);
    let len = d_cam.length();
    let d_world = camera.pose.apply_vector(d_cam) / len;
    (Ray::new(camera.pose.translation, d_world), 1.0 / len)
}

/// The packet of rays through pixel block `(x0, y0)` at pixel offsets `offset(lane)`
/// from the centres (lanes outside the image inactive), and each lane's cosine to the
/// optical axis.
#[inline]
pub(crate) fn block_rays(
    camera: &Camera,
    x0: usize,
    y0: usize,
    mut offset: impl FnMut(usize) -> (f64, f64),
) -> (RayPacket, [f64; LANES]) {
    let k = camera.intrinsics;
    let mut packet = RayPacket::default();
    let mut cos = [0.0; LANES];
    for (lane, cos) in cos.iter_mut().enumerate() {
        let (x, y) = (x0 + lane % BLOCK, y0 + lane / BLOCK);
        if x < k.width && y < k.height {
            let (du, dv) = offset(lane);
            let (ray, c) = pixel_ray(camera, x as f64 + du, y as f64 + dv);
            packet.set(lane, &ray);
            *cos = c;
        }
    }
    (packet, cos)
}

/// Depth (metres along the optical axis) of a hit at parameter `t` of a unit-direction
/// ray whose cosine to the axis is `cos`; `+inf` for no hit.
#[inline]
pub(crate) fn depth_of(hit: Option<&Hit>, cos: f64) -> f32 {
    hit.map_or(f32::INFINITY, |h| (f64::from(h.t) * cos) as f32)
}

/// Pixel-centre packets of every 4×4 block through `trace`, in parallel over tiles.
fn cast_blocks(
    camera: &Camera,
    trace: impl Fn(&RayPacket) -> [Option<Hit>; LANES] + Sync,
) -> Raster<Option<Hit>> {
    let k = camera.intrinsics;
    render_blocks(k.width, k.height, |_| (), |x0, y0, _| trace(&block_rays(camera, x0, y0, |_| (0.0, 0.0)).0))
}

/// The closest hit of every pixel-centre ray, in parallel over tiles, as 4×4 packets.
pub fn cast_primary(bvh: &Bvh, camera: &Camera) -> Raster<Option<Hit>> {
    cast_blocks(camera, |p| bvh.intersect_packet(p))
}

/// [`cast_primary`] through the two-level BVH (kept to compare the two structures).
pub fn cast_primary_two_level(bvh: &TwoLevelBvh, camera: &Camera) -> Raster<Option<Hit>> {
    cast_blocks(camera, |p| bvh.intersect_packet(p))
}

/// [`cast_primary`] one ray at a time (the same hits; kept to measure what packets gain).
pub fn cast_primary_single_ray(bvh: &Bvh, camera: &Camera) -> Raster<Option<Hit>> {
    let k = camera.intrinsics;
    render_pixels(
        k.width,
        k.height,
        |_| (),
        |x, y, _| bvh.intersect(&pixel_ray(camera, x as f64, y as f64).0),
    )
}

/// Exact depth (metres along the optical axis, `+inf` where nothing is hit) and instance
/// labels (`scene` labels; 0 where nothing is hit) at pixel centres.
pub fn depth_and_labels(bvh: &Bvh, scene: &Scene, camera: &Camera) -> (Raster<f32>, Raster<u16>) {
    let k = camera.intrinsics;
    let labels = scene.labels();
    let both = render_blocks(
        k.width,
        k.height,
        |_| (),
        |x0, y0, _| {
            let (packet, cos) = block_rays(camera, x0, y0, |_| (0.0, 0.0));
            let hits = bvh.intersect_packet(&packet);
            std::array::from_fn(|i| {
                (depth_of(hits[i].as_ref(), cos[i]), hits[i].map_or(0, |h| labels[h.instance as usize]))
            })
        },
    );
    (both.map(|p| p.0), both.map(|p| p.1))
}

/// The number of pixels instance `instance` covers when rendered alone (no occluders)
/// from `camera`: only rays inside its projected bounding box are cast.
pub fn unoccluded_pixel_count(scene: &Scene, instance: usize, camera: &Camera) -> Result<usize> {
    let mut count = 0;
    for_each_unoccluded(scene, instance, camera, &mut |_, _| count += 1)?;
    Ok(count)
}

/// The mask (1 inside) of the pixels instance `instance` covers when rendered alone from
/// `camera` (its amodal mask), the camera's size.
pub fn unoccluded_mask(scene: &Scene, instance: usize, camera: &Camera) -> Result<Raster<u8>> {
    let k = camera.intrinsics;
    let mut mask = Raster::filled(k.width, k.height, 0u8);
    for_each_unoccluded(scene, instance, camera, &mut |x, y| mask.data[y * k.width + x] = 1)?;
    Ok(mask)
}

/// Calls `hit(x, y)` for every pixel instance `instance` covers rendered alone.
fn for_each_unoccluded(
    scene: &Scene,
    instance: usize,
    camera: &Camera,
    hit: &mut dyn FnMut(usize, usize),
) -> Result<()> {
    if instance >= scene.instances.len() {
        return Err(Error::invalid(
            "instance index",
            format!("{instance} but the scene has {}", scene.instances.len()),
        ));
    }
    let bvh = scene.build_bvh_of(&[instance])?;
    let Some((lo, hi)) = bvh.bounds() else { return Ok(()) };
    let k = camera.intrinsics;
    let (mut x0, mut y0, mut x1, mut y1) =
        (f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY);
    for corner in 0..8 {
        let pick = |bit: u32, a: f32, b: f32| f64::from(if corner & (1 << bit) == 0 { a } else { b });
        let p = Vec3::new(pick(0, lo.0[0], hi.0[0]), pick(1, lo.0[1], hi.0[1]), pick(2, lo.0[2], hi.0[2]));
        match camera.project(p) {
            Some((u, v)) => (x0, y0, x1, y1) = (x0.min(u), y0.min(v), x1.max(u), y1.max(v)),
            None => (x0, y0, x1, y1) = (0.0, 0.0, k.width as f64, k.height as f64),
        }
    }
    let clamp = |v: f64, n: usize| v.clamp(0.0, n as f64) as usize;
    let (x0, x1) = (clamp(x0.floor() - 1.0, k.width), clamp(x1.ceil() + 2.0, k.width));
    let (y0, y1) = (clamp(y0.floor() - 1.0, k.height), clamp(y1.ceil() + 2.0, k.height));
    for y in y0..y1 {
        for x in x0..x1 {
            if bvh.intersect(&pixel_ray(camera, x as f64, y as f64).0).is_some() {
                hit(x, y);
            }
        }
    }
    Ok(())
}
