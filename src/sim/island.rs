//! Islands and sleeping: bodies joined by touching contacts (static bodies do not join)
//! form islands by union–find; an island sleeps when all its bodies have been still for
//! `time_to_sleep`, and wakes as soon as one of them moves or is touched by a moving body.

use super::body::{BodyKind, RigidBody};
use super::manifold::Manifold;

fn find(parent: &mut [usize], mut i: usize) -> usize {
    while parent[i] != i {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    i
}

/// Sets every dynamic body's `asleep` flag from its island, zeroing the velocities of
/// bodies that fall asleep.
pub fn update_sleep(bodies: &mut [RigidBody], manifolds: &[Manifold], time_to_sleep: f64, enabled: bool) {
    let n = bodies.len();
    let mut parent: Vec<usize> = (0..n).collect();
    for m in manifolds {
        let (a, b) = (m.body_a, m.body_b);
        if bodies[a].kind != BodyKind::Dynamic || bodies[b].kind != BodyKind::Dynamic {
            continue;
        }
        if m.points.iter().all(|p| p.separation > 0.0) && m.points.iter().all(|p| p.normal_impulse == 0.0) {
            continue;
        }
        let (ra, rb) = (find(&mut parent, a), find(&mut parent, b));
        if ra != rb {
            parent[ra.max(rb)] = ra.min(rb);
        }
    }
    // The stillest-time minimum of every island.
    let mut island_min = vec![f64::INFINITY; n];
    for (i, body) in bodies.iter().enumerate() {
        if body.kind == BodyKind::Dynamic {
            let r = find(&mut parent, i);
            island_min[r] = island_min[r].min(body.sleep_time);
        }
    }
    for (i, body) in bodies.iter_mut().enumerate() {
        if body.kind != BodyKind::Dynamic {
            continue;
        }
        let r = find(&mut parent, i);
        let sleep = enabled && island_min[r] >= time_to_sleep;
        if sleep && !body.asleep {
            body.linear_velocity = crate::geom::Vec3::ZERO;
            body.angular_velocity = crate::geom::Vec3::ZERO;
        }
        body.asleep = sleep;
    }
}
