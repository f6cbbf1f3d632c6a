//! The catalogue: every type has a closed, outward render mesh of a plausible size, a
//! collider that covers it, and scaling that stays in range; user meshes load from a folder.

use pileseg::data::catalogue::{procedural_types, Catalogue};
use pileseg::geom::{is_closed_manifold, Transform, Vec3};
use rand::SeedableRng;

#[test]
fn at_least_fifteen_closed_types_with_colliders_that_match_their_meshes() {
    let types = procedural_types().unwrap();
    assert!(types.len() >= 15, "{} types", types.len());
    let mut names: Vec<_> = types.iter().map(|t| t.name.clone()).collect();
    names.dedup();
    assert_eq!(names.len(), types.len());
    let compounds = types.iter().filter(|t| t.shape.pieces().len() > 1).count();
    assert!(compounds >= 6, "{compounds} compounds");
    for t in &types {
        let mesh = &t.render_mesh;
        assert!(is_closed_manifold(mesh), "{} render mesh not closed", t.name);
        let volume = mesh.signed_volume();
        // Between a 1 cm³ and a 2-litre object.
        assert!((1e-6..2e-3).contains(&volume), "{} volume {volume}", t.name);
        let (m, c) = (mesh.aabb(), t.shape.aabb(&Transform::IDENTITY));
        let gap = (m.min - c.min).abs().max_elem().max((m.max - c.max).abs().max_elem());
        assert!(gap < 0.004, "{}: collider box {c:?} vs mesh box {m:?}", t.name);
        let mass = t.shape.mass_properties(1000.0);
        assert!(mass.mass > 0.0 && mass.mass < 2.0, "{}: {} kg of water", t.name, mass.mass);
    }
}

#[test]
fn instances_scale_within_range_and_keep_collider_and_mesh_together() {
    let cat = Catalogue::new(None).unwrap();
    let mut rng = rand::rngs::StdRng::seed_from_u64(7);
    for (i, t) in cat.types.iter().enumerate() {
        for _ in 0..5 {
            let inst = t.instantiate(i, &mut rng).unwrap();
            let lo = t.scale.isotropic[0] * t.scale.anisotropic[0];
            let hi = t.scale.isotropic[1] * t.scale.anisotropic[1];
            for s in inst.scale.to_array() {
                assert!(s >= lo - 1e-12 && s <= hi + 1e-12, "{} scale {s}", t.name);
            }
            assert!(inst.albedo >= t.albedo[0] && inst.albedo <= t.albedo[1]);
            let expected = t.render_mesh.signed_volume() * inst.scale.x * inst.scale.y * inst.scale.z;
            let scaled = inst.render_mesh.scaled(inst.scale);
            assert!((scaled.signed_volume() - expected).abs() < 1e-12 * expected.max(1.0));
            let (m, c) = (scaled.aabb(), inst.shape.aabb(&Transform::IDENTITY));
            let gap = (m.min - c.min).abs().max_elem().max((m.max - c.max).abs().max_elem());
            assert!(gap < 0.006, "{}: scaled collider box {c:?} vs mesh box {m:?}", t.name);
        }
    }
    assert!(cat.index_of("mug").is_ok());
    assert!(cat.index_of("teapot").unwrap_err().to_string().contains("teapot"));
}

#[test]
fn a_mesh_dir_gives_hull_and_compound_types() {
    let dir = std::env::temp_dir().join(format!("pileseg-meshdir-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // Two unit-ish cubes as two groups (an L of two boxes) and a lone tetrahedron.
    let mut obj = String::new();
    for (g, dx) in [("left", 0.0), ("right", 0.05)] {
        obj.push_str(&format!("g {g}\n"));
        for k in 0..8 {
            let c = |b: usize| if k & b == 0 { 0.0 } else { 0.04 };
            obj.push_str(&format!("v {} {} {}\n", c(1) + dx, c(2), c(4) * if dx > 0.0 { 2.0 } else { 1.0 }));
        }
        for f in [[1, 3, 4, 2], [5, 6, 8, 7], [1, 2, 6, 5], [3, 7, 8, 4], [1, 5, 7, 3], [2, 4, 8, 6]] {
            obj.push_str(&format!("f {} {} {} {}\n", f[0] - 9, f[1] - 9, f[2] - 9, f[3] - 9));
        }
    }
    std::fs::write(dir.join("blocks.obj"), obj).unwrap();
    std::fs::write(
        dir.join("tetra.obj"),
        "v 0 0 0\nv 0.05 0 0\nv 0 0.05 0\nv 0 0 0.05\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n",
    )
    .unwrap();
    std::fs::write(dir.join("notes.txt"), "not a mesh").unwrap();
    let cat = Catalogue::new(Some(&dir)).unwrap();
    let n = procedural_types().unwrap().len();
    assert_eq!(cat.types.len(), n + 2);
    let blocks = &cat.types[cat.index_of("blocks").unwrap()];
    assert_eq!(blocks.shape.pieces().len(), 2);
    assert!(is_closed_manifold(&blocks.render_mesh));
    assert!((blocks.render_mesh.signed_volume() - (0.04f64.powi(3) * 3.0)).abs() < 1e-12);
    assert!((blocks.render_mesh.aabb().center() - Vec3::ZERO).length() < 1e-12);
    let tetra = &cat.types[cat.index_of("tetra").unwrap()];
    assert_eq!(tetra.shape.pieces().len(), 1);
    std::fs::write(dir.join("broken.obj"), "v 0 0 0\nv 1 0 0\nf 1 2 3\n").unwrap();
    let e = Catalogue::new(Some(&dir)).unwrap_err().to_string();
    assert!(e.contains("broken.obj:3:"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}
