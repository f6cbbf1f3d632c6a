//! Generated scenes (small: 160×120, a few objects): they read back and validate, their
//! contours are the 3×3 rule, hidden objects are not graspable, mono scenes hold one type.

use pileseg::data::{edge_map, read_scene, write_scene, GeneratorConfig, SceneGenerator, SceneKind};
use pileseg::geom::{Quat, Transform, Vec3};
use pileseg::sim::drop::BodyOutcome;
use pileseg::Raster;

fn small(kind: SceneKind, objects: [usize; 2]) -> GeneratorConfig {
    GeneratorConfig {
        kind,
        objects,
        release_interval_s: 0.1,
        settle_limit_s: 2.0,
        ..GeneratorConfig::with_size(160, 120)
    }
}

/// The 3×3 rule written independently: the set of labels in the clipped neighbourhood.
fn rule(labels: &Raster<u16>) -> Raster<u8> {
    let mut out = Raster::filled(labels.width, labels.height, 0u8);
    for y in 0..labels.height as i64 {
        for x in 0..labels.width as i64 {
            let mut seen = std::collections::BTreeSet::new();
            for dy in -1..=1 {
                for dx in -1..=1 {
                    if labels.contains(x + dx, y + dy) {
                        seen.insert(*labels.get((x + dx) as usize, (y + dy) as usize));
                    }
                }
            }
            *out.get_mut(x as usize, y as usize) = u8::from(seen.len() > 1);
        }
    }
    out
}

#[test]
fn a_generated_scene_reads_back_validates_and_follows_the_rules() {
    let generator = SceneGenerator::new(&small(SceneKind::Multi, [5, 6])).unwrap();
    let (scene, _) = generator.generate(11).unwrap();
    let dir = std::env::temp_dir().join(format!("pileseg-scene-{}", std::process::id())).join("scene_000000");
    write_scene(&dir, &scene).unwrap();
    let back = read_scene(&dir).unwrap();
    assert!(back.meta == scene.meta, "scene.json differs after a round trip");
    assert!(back == scene, "a raster differs after a round trip");
    std::fs::remove_dir_all(dir.parent().unwrap()).unwrap();

    assert_eq!(scene.edges, rule(&scene.labels));
    assert_eq!(scene.edges, edge_map(&scene.labels));
    let objects = &scene.meta.objects;
    assert!((5..=6).contains(&objects.len()));
    assert!(objects.iter().filter(|o| o.visible_px > 0).count() >= 2, "objects in view");
    assert!(scene.edges.data.contains(&1));
    // SGM agrees with the exact depth on most valid pixels: within 1 px of disparity
    // (5 cm at 1 m for this small 160-pixel-wide camera).
    let fb = scene.meta.intrinsics.fx * scene.meta.baseline_m;
    let exact = scene.depth_gt_m();
    let valid: Vec<_> = scene.disparity.data.iter().zip(&exact.data).filter(|(d, _)| d.is_finite()).collect();
    assert!(valid.len() > scene.disparity.data.len() / 3, "{} valid disparities", valid.len());
    let close = valid.iter().filter(|(d, z)| (f64::from(**d) - fb / f64::from(**z)).abs() < 1.0).count();
    assert!(close as f64 > 0.8 * valid.len() as f64, "{close} of {} within 1 px", valid.len());
    for o in objects {
        if o.visible_fraction < 0.95 || !o.one_piece || o.visible_px < 20 {
            assert!(!o.graspable, "{o:?}");
        } else {
            assert!(o.graspable, "{o:?}");
        }
    }
}

#[test]
fn an_object_hidden_under_another_is_not_graspable() {
    let generator = SceneGenerator::new(&small(SceneKind::Multi, [1, 1])).unwrap();
    let cat = &generator.catalogue;
    let mut rng = <rand::rngs::StdRng as rand::SeedableRng>::seed_from_u64(1);
    let small_box = cat.index_of("box_cube").unwrap();
    let tray = cat.index_of("box_flat").unwrap();
    let objects = vec![
        cat.types[small_box].instantiate(small_box, &mut rng).unwrap(),
        cat.types[tray].instantiate(tray, &mut rng).unwrap(),
        cat.types[small_box].instantiate(small_box, &mut rng).unwrap(),
    ];
    let at = |x: f64, z: f64| BodyOutcome {
        pose: Transform::new(Quat::IDENTITY, Vec3::new(x, 0.0, z)),
        resting: true,
        sleeping: true,
        inside_bin: true,
    };
    // Object 1 under the flat box 2 (which is larger in x and y); object 3 alone, aside.
    let bodies = vec![at(0.0, 0.03), at(0.0, 0.12), at(0.18, 0.03)];
    let (scene, _) = generator.assemble(5, &objects, &bodies).unwrap();
    let o = &scene.meta.objects;
    assert!(o[0].visible_fraction < 0.5 && !o[0].graspable, "{:?}", o[0]);
    assert!(o[1].graspable, "{:?}", o[1]);
    assert!(o[2].graspable && o[2].visible_fraction > 0.99, "{:?}", o[2]);
}

#[test]
fn mono_scenes_hold_one_type_and_multi_scenes_several() {
    let mono = SceneGenerator::new(&small(SceneKind::Mono, [6, 6])).unwrap();
    let multi = SceneGenerator::new(&small(SceneKind::Multi, [6, 6])).unwrap();
    let mut mono_types = std::collections::BTreeSet::new();
    for seed in 0..4 {
        let objects = mono.draw_objects(seed).unwrap();
        let names: std::collections::BTreeSet<_> = objects.iter().map(|o| o.name.clone()).collect();
        assert_eq!(names.len(), 1, "{names:?}");
        mono_types.extend(names);
        let multi_names: std::collections::BTreeSet<_> =
            multi.draw_objects(seed).unwrap().iter().map(|o| o.name.clone()).collect();
        assert!(multi_names.len() > 1);
    }
    assert!(mono_types.len() > 1, "mono scenes draw their type per scene");
    let (scene, _) = mono.generate(2).unwrap();
    let names: std::collections::BTreeSet<_> = scene.meta.objects.iter().map(|o| &o.name).collect();
    assert_eq!(names.len(), 1);
    assert_eq!(scene.meta.kind, SceneKind::Mono);
}
