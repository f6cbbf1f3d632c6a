//! Runs the `drop/*` bench mix of N objects with a seed (arguments: N SEED) and prints
//! the drop figures: steps, rest, bodies outside, deepest penetration, state hash.

use pileseg::sim::{bench_objects, run_drop, DropScenario};

fn main() -> pileseg::Result<()> {
    let mut args = std::env::args().skip(1).map(|a| a.parse::<u64>().unwrap_or(0));
    let n = args.next().unwrap_or(30) as usize;
    let seed = args.next().unwrap_or(0);
    let objects = bench_objects(n, seed)?;
    let start = std::time::Instant::now();
    let out = run_drop(&objects, &DropScenario::default(), seed)?;
    let s = &out.stats;
    println!(
        "n {n} seed {seed}: {:.2} s, {} steps, rest {}, outside {}, max penetration {:.3} mm, hash {:016x}",
        start.elapsed().as_secs_f64(),
        s.steps,
        s.rest_reached,
        s.bodies_outside,
        s.max_penetration * 1e3,
        out.state_hash
    );
    Ok(())
}
