//! Drops the benchmark object mix into the bin and writes the final poses as JSON.
//!
//! `cargo run --release --example 04_drop -- [N] [SEED] [OUT.json]` (defaults 10, 12345,
//! `drop_poses.json`), then prints a one-line summary.

use pileseg::sim::drop::bench_objects;
use pileseg::sim::{run_drop, DropScenario};
use std::time::Instant;

fn main() -> pileseg::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let parse = |i: usize, default: u64| -> pileseg::Result<u64> {
        args.get(i).map_or(Ok(default), |s| {
            s.parse().map_err(|_| pileseg::Error::invalid("argument", format!("not an integer: {s}")))
        })
    };
    let n = parse(0, 10)? as usize;
    let seed = parse(1, 12345)?;
    let out = args.get(2).cloned().unwrap_or_else(|| "drop_poses.json".to_string());
    let start = Instant::now();
    let objects = bench_objects(n, seed)?;
    let outcome = run_drop(&objects, &DropScenario::default(), seed)?;
    let wall = start.elapsed().as_secs_f64();
    let bodies: Vec<serde_json::Value> = outcome
        .bodies
        .iter()
        .map(|b| {
            serde_json::json!({
                "translation": b.pose.translation.to_array(),
                "rotation_wxyz": b.pose.rotation.to_array(),
                "resting": b.resting,
                "sleeping": b.sleeping,
                "inside_bin": b.inside_bin,
            })
        })
        .collect();
    let s = &outcome.stats;
    let json = serde_json::json!({
        "n": n, "seed": seed, "bodies": bodies,
        "steps": s.steps, "simulated_seconds": s.simulated_seconds, "rest_reached": s.rest_reached,
        "time_to_rest": s.time_to_rest, "max_penetration_m": s.max_penetration,
        "pile_height_m": s.pile_height, "bodies_outside": s.bodies_outside,
        "state_hash": format!("{:016x}", outcome.state_hash),
    });
    let text =
        serde_json::to_string_pretty(&json).map_err(|e| pileseg::Error::invalid("json", e.to_string()))?;
    pileseg::io::write_atomic(&out, text.as_bytes())?;
    println!(
        "drop N={n} seed={seed}: {wall:.3} s wall, {} steps, {:.3} s simulated, rest {} (at {}), max penetration {:.3} mm, pile height {:.1} cm, {} outside, {} sleeping -> {out}",
        s.steps,
        s.simulated_seconds,
        s.rest_reached,
        s.time_to_rest.map_or("-".to_string(), |t| format!("{t:.3} s")),
        s.max_penetration * 1e3,
        s.pile_height * 100.0,
        s.bodies_outside,
        outcome.bodies.iter().filter(|b| b.sleeping).count(),
    );
    Ok(())
}
