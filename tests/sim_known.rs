//! Known-answer tests of the rigid-body simulation: resting height, rolling on an incline,
//! stacking, sliding friction, momentum and energy.

use pileseg::geom::{Quat, Transform, Vec3};
use pileseg::sim::{BodyDesc, BodyKind, Shape, SimParams, World};
use std::sync::Arc;

const G: f64 = 9.81;

fn floor(world: &mut World, friction: f64) {
    let shape = Arc::new(Shape::cuboid(Vec3::new(2.0, 2.0, 0.05)).unwrap());
    let mut desc =
        BodyDesc::new(shape, Transform::from_translation(Vec3::new(0.0, 0.0, -0.05)), BodyKind::Static);
    desc.friction = friction;
    world.add_body(&desc).unwrap();
}

fn dynamic(shape: Shape, at: Vec3, friction: f64) -> BodyDesc {
    let mut d = BodyDesc::new(Arc::new(shape), Transform::from_translation(at), BodyKind::Dynamic);
    d.friction = friction;
    d
}

fn run(world: &mut World, seconds: f64) {
    for _ in 0..(seconds / world.params().dt).round() as usize {
        world.step();
    }
}

#[test]
fn box_dropped_on_the_floor_rests_at_half_height_and_flat() {
    let mut world = World::new(SimParams::default()).unwrap();
    floor(&mut world, 0.5);
    let mut d = dynamic(Shape::cuboid(Vec3::new(0.05, 0.04, 0.03)).unwrap(), Vec3::new(0.0, 0.0, 0.1), 0.5);
    d.pose.rotation = Quat::from_axis_angle(Vec3::new(1.0, 1.0, 0.0), 0.05);
    let id = world.add_body(&d).unwrap();
    run(&mut world, 2.0);
    let b = world.body(id);
    assert!((b.center_of_mass().z - 0.03).abs() < 1e-3, "rest height {}", b.center_of_mass().z);
    let up = b.pose().rotation.rotate(Vec3::Z);
    assert!(up.z > (0.5f64).to_radians().cos(), "tilted: up axis {up:?}");
    assert!(b.is_sleeping());
}

#[test]
fn sphere_rolls_down_an_incline_at_five_sevenths_g_sin_theta() {
    let theta = 20f64.to_radians();
    let mut world = World::new(SimParams { sleeping: false, ..SimParams::default() }).unwrap();
    let slope = Quat::from_axis_angle(Vec3::Y, -theta); // surface rises towards +x
    let mut plane = BodyDesc::new(
        Arc::new(Shape::cuboid(Vec3::new(3.0, 1.0, 0.05)).unwrap()),
        Transform::new(slope, slope.rotate(Vec3::new(0.0, 0.0, -0.05))),
        BodyKind::Static,
    );
    plane.friction = 0.8;
    world.add_body(&plane).unwrap();
    let r = 0.05;
    let normal = slope.rotate(Vec3::Z);
    let id = world.add_body(&dynamic(Shape::sphere(r).unwrap(), normal * r, 0.8)).unwrap();
    let start = world.body(id).center_of_mass();
    let t = 0.5;
    run(&mut world, t);
    let down = -slope.rotate(Vec3::X); // downhill along the surface
    let travelled = (world.body(id).center_of_mass() - start).dot(down);
    let expected = 0.5 * (5.0 / 7.0) * G * theta.sin() * t * t;
    assert!((travelled / expected - 1.0).abs() < 0.03, "travelled {travelled}, rolling predicts {expected}");
    // Rolling without slipping: v = ω r.
    let b = world.body(id);
    assert!(
        (b.linear_velocity().length() - b.angular_velocity().length() * r).abs()
            < 0.02 * b.linear_velocity().length()
    );
}

#[test]
fn three_box_stack_stays_standing_for_five_seconds() {
    let mut world = World::new(SimParams::default()).unwrap();
    floor(&mut world, 0.6);
    let h = 0.05;
    let ids: Vec<_> = (0..3)
        .map(|i| {
            let at = Vec3::new(0.0, 0.0, h + 2.0 * h * i as f64 + 0.0005 * i as f64);
            world.add_body(&dynamic(Shape::cuboid(Vec3::splat(h)).unwrap(), at, 0.6)).unwrap()
        })
        .collect();
    run(&mut world, 5.0);
    for (i, &id) in ids.iter().enumerate() {
        let c = world.body(id).center_of_mass();
        assert!(c.x.hypot(c.y) < 1e-3, "box {i} drifted to {c:?}");
        assert!((c.z - (h + 2.0 * h * i as f64)).abs() < 1.5e-3, "box {i} at height {}", c.z);
    }
}

#[test]
fn box_launched_sideways_slows_at_mu_g() {
    let mu = 0.4;
    let mut world = World::new(SimParams { sleeping: false, ..SimParams::default() }).unwrap();
    floor(&mut world, mu);
    let id = world
        .add_body(&dynamic(
            Shape::cuboid(Vec3::new(0.05, 0.05, 0.02)).unwrap(),
            Vec3::new(0.0, 0.0, 0.02),
            mu,
        ))
        .unwrap();
    run(&mut world, 0.1); // settle the contact
    let v0 = 2.0;
    world.set_velocity(id, Vec3::new(v0, 0.0, 0.0), Vec3::ZERO);
    let t = 0.3;
    run(&mut world, t);
    let v = world.body(id).linear_velocity().x;
    let expected = v0 - mu * G * t;
    assert!((v - expected).abs() < 0.02 * v0, "speed {v} after {t} s, Coulomb predicts {expected}");
    run(&mut world, 0.5);
    assert!(world.body(id).linear_velocity().length() < 1e-3, "should have stopped");
    let stop = v0 * v0 / (2.0 * mu * G);
    let x = world.body(id).center_of_mass().x;
    assert!((x - stop).abs() < 0.02 * stop, "stopped at {x}, expected {stop}");
}

fn zero_g() -> SimParams {
    SimParams { gravity: Vec3::ZERO, sleeping: false, ..SimParams::default() }
}

#[test]
fn frictionless_collision_conserves_momentum() {
    let mut world = World::new(zero_g()).unwrap();
    let mut a = dynamic(Shape::cuboid(Vec3::new(0.05, 0.03, 0.04)).unwrap(), Vec3::new(-0.2, 0.0, 0.0), 0.0);
    a.linear_velocity = Vec3::new(1.0, 0.05, 0.0);
    a.pose.rotation = Quat::from_uniform(0.2, 0.3, 0.4);
    let mut b = dynamic(Shape::cylinder(0.04, 0.05).unwrap(), Vec3::new(0.2, 0.01, 0.0), 0.0);
    b.linear_velocity = Vec3::new(-0.5, 0.0, 0.02);
    b.density = 700.0;
    b.pose.rotation = Quat::from_uniform(0.7, 0.1, 0.9);
    world.add_body(&a).unwrap();
    world.add_body(&b).unwrap();
    let p0 = world.momentum();
    let mut touched = false;
    for _ in 0..240 {
        world.step();
        touched |= world.manifolds().iter().any(|m| m.points.iter().any(|p| p.normal_impulse > 0.0));
    }
    assert!(touched, "the bodies never collided");
    let p1 = world.momentum();
    assert!((p1 - p0).length() < 1e-9 * p0.length().max(1.0), "momentum {p0:?} -> {p1:?}");
    // They did exchange momentum.
    assert!((world.body(0).linear_velocity() - Vec3::new(1.0, 0.05, 0.0)).length() > 0.1);
}

#[test]
fn energy_never_grows_in_a_closed_box() {
    // Five walls and a lid around bodies thrown about with restitution 0.5 under gravity.
    let mut world = World::new(SimParams { sleeping: false, ..SimParams::default() }).unwrap();
    let slabs = [
        (Vec3::new(0.2, 0.2, 0.01), Vec3::new(0.0, 0.0, -0.01)),
        (Vec3::new(0.2, 0.2, 0.01), Vec3::new(0.0, 0.0, 0.31)),
        (Vec3::new(0.01, 0.2, 0.15), Vec3::new(0.21, 0.0, 0.15)),
        (Vec3::new(0.01, 0.2, 0.15), Vec3::new(-0.21, 0.0, 0.15)),
        (Vec3::new(0.2, 0.01, 0.15), Vec3::new(0.0, 0.21, 0.15)),
        (Vec3::new(0.2, 0.01, 0.15), Vec3::new(0.0, -0.21, 0.15)),
    ];
    for (h, c) in slabs {
        let mut d = BodyDesc::new(
            Arc::new(Shape::cuboid(h).unwrap()),
            Transform::from_translation(c),
            BodyKind::Static,
        );
        d.restitution = 0.5;
        world.add_body(&d).unwrap();
    }
    let shapes = [
        Shape::cuboid(Vec3::new(0.03, 0.02, 0.025)).unwrap(),
        Shape::cylinder(0.025, 0.03).unwrap(),
        Shape::sphere(0.03).unwrap(),
    ];
    for i in 0..6 {
        let mut d = dynamic(
            shapes[i % 3].clone(),
            Vec3::new(-0.1 + 0.04 * i as f64, 0.05 * (i % 2) as f64, 0.1 + 0.02 * i as f64),
            0.3,
        );
        d.restitution = 0.5;
        d.pose.rotation = Quat::from_uniform(0.1 * i as f64, 0.3, 0.17 * i as f64);
        d.linear_velocity = Vec3::new(1.0 - 0.3 * i as f64, 0.5, 0.8);
        d.angular_velocity = Vec3::new(3.0, -2.0, 1.0);
        world.add_body(&d).unwrap();
    }
    // Position correction may lift a body by at most its penetration: allow m g · 1 mm.
    let slack: f64 = world.bodies().iter().map(|b| b.mass() * G * 1e-3).sum();
    let mut peak = world.energy();
    let e0 = peak;
    for _ in 0..720 {
        world.step();
        let e = world.energy();
        assert!(e <= peak + slack, "energy grew from {peak} to {e}");
        peak = peak.max(e);
    }
    assert!(world.energy() < e0, "collisions should have dissipated energy");
}
