//! Rigid-body simulation for piling objects in a bin.
//!
//! The structure follows parry/rapier and Box2D v3: shapes behind a support-map trait
//! ([`shape`]) → pure GJK/EPA functions ([`gjk`], [`epa`]) → contact manifolds of up to
//! four points ([`clip`], [`collide`], [`manifold`]) → a sequential-impulse solver in
//! named stages ([`solver`]) → one [`SimParams`]. [`World`] runs the fixed-step pipeline;
//! [`drop`](mod@drop) is the successive-drop scenario used to generate piles.
//!
//! ```
//! use pileseg::geom::{Transform, Vec3};
//! use pileseg::sim::{run_drop, DropObject, DropScenario, Shape};
//! use std::sync::Arc;
//! // An L-bracket (a compound of two boxes) and a cylinder, dropped into the default bin.
//! let leg = Shape::cuboid(Vec3::new(0.03, 0.01, 0.005))?;
//! let bracket = Shape::compound(vec![
//!     (Transform::IDENTITY, leg.clone()),
//!     (Transform::from_translation(Vec3::new(0.025, 0.0, 0.0)), Shape::cuboid(Vec3::new(0.005, 0.01, 0.03))?),
//! ])?;
//! let objects = vec![
//!     DropObject { shape: Arc::new(bracket), density: 2700.0, friction: 0.5, restitution: 0.1 },
//!     DropObject { shape: Arc::new(Shape::cylinder(0.02, 0.03)?.scaled(Vec3::new(1.0, 1.0, 1.5))?), density: 500.0, friction: 0.5, restitution: 0.1 },
//! ];
//! let outcome = run_drop(&objects, &DropScenario::default(), 7)?;
//! assert!(outcome.stats.rest_reached && outcome.bodies.iter().all(|b| b.inside_bin));
//! # Ok::<(), pileseg::Error>(())
//! ```

pub mod body;
pub mod broad;
pub mod clip;
pub mod collide;
pub mod drop;
pub mod epa;
pub mod gjk;
pub mod island;
pub mod manifold;
pub mod params;
pub mod shape;
pub mod solver;
pub mod world;

pub use body::{BodyDesc, BodyKind, RigidBody};
#[doc(hidden)] // the benchmarks' object mix (benches/README.md), not part of the API
pub use drop::bench_objects;
pub use drop::{run_drop, BinSpec, BodyOutcome, DropObject, DropOutcome, DropScenario, DropStats};
pub use params::SimParams;
pub use shape::{ConvexHull, ConvexShape, Shape, SupportMap};
pub use world::{BodyId, World};
