//! Rigid-body simulation for piling objects in a bin.
//!
//! The structure follows parry/rapier and Box2D v3: shapes behind a support-map trait
//! ([`shape`]) → pure GJK/EPA functions ([`gjk`], [`epa`]) → contact manifolds of up to
//! four points ([`clip`], [`collide`], [`manifold`]) → a sequential-impulse solver in
//! named stages ([`solver`]) → one [`SimParams`]. [`World`] runs the fixed-step pipeline;
//! [`drop`] is the successive-drop scenario used to generate piles.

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
pub use drop::{run_drop, BinSpec, DropObject, DropOutcome, DropScenario};
pub use params::SimParams;
pub use shape::{ConvexHull, ConvexShape, Shape, SupportMap};
pub use world::{BodyId, World};
