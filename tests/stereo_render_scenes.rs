//! Rendering with known answers: exact depth of a plane, a sphere's mask against the
//! analytic ray–sphere test, projector shadows against an analytic segment–box test, the
//! left/right shift of a fronto-parallel plane, supersampling and determinism.

use pileseg::geom::{cuboid, icosphere, Transform, Vec3};
use pileseg::stereo::render::{depth_and_labels, unoccluded_pixel_count};
use pileseg::stereo::{ground_plane, RenderSettings, Renderer, Scene, StereoRig};
use std::sync::Arc;

fn floor_scene(z: f64, label: u16, albedo: f32) -> Scene {
    let mut scene = Scene::new();
    scene.add(Arc::new(ground_plane(10.0, z)), Transform::IDENTITY, Vec3::splat(1.0), label, albedo);
    scene
}

fn clean() -> RenderSettings {
    RenderSettings { ambient: 0.3, ..RenderSettings::default() }.noiseless()
}

#[test]
fn a_plane_at_known_distance_has_exact_depth_everywhere() {
    let rig = StereoRig::default();
    let scene = floor_scene(0.2, 3, 0.5);
    let bvh = scene.build_bvh().unwrap();
    let (depth, labels) = depth_and_labels(&bvh, &scene, &rig.left());
    assert_eq!(depth.size(), (640, 480));
    for (&z, &l) in depth.data.iter().zip(&labels.data) {
        assert!((z - 0.8).abs() < 2e-6, "depth {z}");
        assert_eq!(l, 3);
    }
    let render = Renderer::new(&scene, &rig, &clean()).unwrap().render_stereo();
    assert_eq!(render.depth_m.data, depth.data);
    assert_eq!(render.labels.data, labels.data);
}

/// Whether the ray from `o` along `d` meets the sphere (centre `c`, radius `r`).
fn ray_meets_sphere(o: Vec3, d: Vec3, c: Vec3, r: f64) -> bool {
    let oc = o - c;
    let b = oc.dot(d);
    b * b - (oc.length_squared() - r * r) >= 0.0 && b < 0.0
}

#[test]
fn a_sphere_mask_matches_the_analytic_projection() {
    let rig = StereoRig::default();
    let (centre, radius) = (Vec3::new(0.04, -0.03, 0.3), 0.05);
    let mut scene = floor_scene(0.0, 0, 0.5);
    scene.add(
        Arc::new(icosphere(radius, 5).unwrap()),
        Transform::from_translation(centre),
        Vec3::splat(1.0),
        1,
        0.7,
    );
    let bvh = scene.build_bvh().unwrap();
    let left = rig.left();
    let (_, labels) = depth_and_labels(&bvh, &scene, &left);
    let (mut inter, mut union) = (0usize, 0usize);
    for y in 0..480 {
        for x in 0..640 {
            let (o, d) = left.ray(x as f64, y as f64);
            let truth = ray_meets_sphere(o, d, centre, radius);
            let mine = *labels.get(x, y) == 1;
            inter += usize::from(truth && mine);
            union += usize::from(truth || mine);
        }
    }
    let iou = inter as f64 / union as f64;
    assert!(union > 5_000 && iou > 0.99, "IoU {iou} over {union} pixels");
    let alone = unoccluded_pixel_count(&scene, 1, &left).unwrap();
    assert_eq!(alone, labels.data.iter().filter(|&&l| l == 1).count());
}

/// Whether the segment from `a` to `b` crosses the box `[lo, hi]` (slab test in f64).
fn segment_meets_box(a: Vec3, b: Vec3, lo: Vec3, hi: Vec3) -> bool {
    let d = b - a;
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for axis in 0..3 {
        let (ta, tb) = ((lo[axis] - a[axis]) / d[axis], (hi[axis] - a[axis]) / d[axis]);
        t0 = t0.max(ta.min(tb));
        t1 = t1.min(ta.max(tb));
    }
    t0 <= t1
}

#[test]
fn points_the_projector_cannot_see_get_no_pattern() {
    let rig = StereoRig::default();
    let (lo, hi) = (Vec3::new(0.02, -0.1, 0.5), Vec3::new(0.12, 0.1, 0.52));
    let mut scene = floor_scene(0.0, 0, 0.5);
    let occluder = cuboid((hi - lo) * 0.5).unwrap();
    scene.add(Arc::new(occluder), Transform::from_translation((lo + hi) * 0.5), Vec3::splat(1.0), 1, 0.5);
    let settings = clean();
    let render = Renderer::new(&scene, &rig, &settings).unwrap().render_stereo();
    let projector = rig.projector_camera().unwrap().pose.translation;
    let left = rig.left();
    let ambient_only = (0.5 * 0.3 * 255.0f64).round() as u8;
    let (mut shadowed, mut lit_dots) = (0, 0);
    for y in 0..480 {
        for x in 0..640 {
            if *render.labels.get(x, y) != 0 {
                continue;
            }
            let (o, d) = left.ray(x as f64, y as f64);
            let floor_point = o + d * (-o.z / d.z);
            // Stay clear of the shadow's edge: test a small neighbourhood of the point.
            let blocked =
                |dx: f64, dy: f64| segment_meets_box(floor_point + Vec3::new(dx, dy, 0.0), projector, lo, hi);
            let around = [(0.0, 0.0), (2e-3, 0.0), (-2e-3, 0.0), (0.0, 2e-3), (0.0, -2e-3)];
            let v = *render.left.get(x, y);
            if around.iter().all(|&(dx, dy)| blocked(dx, dy)) {
                assert_eq!(v, ambient_only, "shadowed pixel ({x}, {y})");
                shadowed += 1;
            } else if around.iter().all(|&(dx, dy)| !blocked(dx, dy)) && v > ambient_only {
                lit_dots += 1;
            }
        }
    }
    assert!(shadowed > 5_000 && lit_dots > 10_000, "{shadowed} shadowed, {lit_dots} lit dot pixels");
    // Without shadows, the same pixels do get dots.
    let no_shadows = RenderSettings { shadows: false, ..settings };
    let flat = Renderer::new(&scene, &rig, &no_shadows).unwrap().render_stereo();
    assert!(flat.left.data.iter().filter(|&&v| v > ambient_only).count() > lit_dots + shadowed / 10);
}

#[test]
fn left_and_right_views_of_a_fronto_parallel_plane_shift_by_the_disparity() {
    let rig = StereoRig::default();
    let disparity = 32usize;
    let depth = rig.depth_from_disparity(disparity as f64);
    let scene = floor_scene(1.0 - depth, 0, 0.6);
    let render = Renderer::new(&scene, &rig, &clean()).unwrap().render_stereo();
    let (l, r) = (&render.left, &render.right);
    let sad = |shift: usize| -> u64 {
        let mut total = 0u64;
        for y in 0..480 {
            for x in 64..600 {
                total += u64::from(l.get(x, y).abs_diff(*r.get(x - shift, y)));
            }
        }
        total
    };
    let best = (16..48).min_by_key(|&s| sad(s)).unwrap();
    assert_eq!(best, disparity);
    let (mut same, mut worst) = (0, 0);
    for y in 0..480 {
        for x in disparity..640 {
            let diff = l.get(x, y).abs_diff(*r.get(x - disparity, y));
            same += usize::from(diff == 0);
            worst = worst.max(diff);
        }
    }
    let total = 480 * (640 - disparity);
    assert!(same as f64 > 0.99 * total as f64 && worst <= 2, "{same} of {total} equal, worst {worst}");
}

#[test]
fn supersampling_and_noise_are_seeded() {
    let rig = StereoRig::default();
    let scene = floor_scene(0.0, 0, 0.5);
    let noisy = RenderSettings { samples_per_pixel: 4, ..RenderSettings::default() };
    let a = Renderer::new(&scene, &rig, &noisy).unwrap().render_stereo();
    let b = Renderer::new(&scene, &rig, &noisy).unwrap().render_stereo();
    assert_eq!(a.left.data, b.left.data);
    assert_eq!(a.right.data, b.right.data);
    let c = Renderer::new(&scene, &rig, &RenderSettings { seed: 1, ..noisy }).unwrap().render_stereo();
    assert_ne!(a.left.data, c.left.data);
    // The mean brightness does not depend on the sample count (same light, same pattern).
    let one = Renderer::new(&scene, &rig, &RenderSettings { samples_per_pixel: 1, ..noisy })
        .unwrap()
        .render_stereo();
    let mean = |v: &[u8]| v.iter().map(|&p| f64::from(p)).sum::<f64>() / v.len() as f64;
    assert!((mean(&a.left.data) - mean(&one.left.data)).abs() < 1.0);
    assert!(Renderer::new(&scene, &rig, &RenderSettings { samples_per_pixel: 0, ..noisy }).is_err());
}
