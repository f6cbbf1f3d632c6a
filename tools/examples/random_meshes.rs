//! Writes N random objects as OBJ files for held-out tests with meshes the network never
//! saw: `cargo run --release --example random_meshes -- DIR N SEED
//! [--family hull|superquadric|compound|thin|all]`.
//!
//! Mesh i is drawn from a seed derived from SEED and i (the same arguments give the same
//! bytes) and written as `DIR/<name>_<i>.obj` in metres, one OBJ group per collider piece,
//! ready for `pileseg generate --mesh-dir DIR`: the loader renders every group and
//! collides with each group's hull, which is the object's own collider, and it scales
//! instances by 0.9–1.1 (0.95–1.05 per axis) as scenes scale random objects.

use pileseg::data::catalogue::RandomFamily;
use pileseg::data::mix_seed;
use pileseg::{Error, Result};
use rand::SeedableRng;
use std::path::PathBuf;

fn usage() -> Error {
    Error::invalid(
        "arguments",
        "usage: random_meshes DIR N SEED [--family hull|superquadric|compound|thin|all]",
    )
}

fn main() {
    if let Err(e) = run() {
        eprintln!("random_meshes: {e}");
        std::process::exit(1);
    }
}

fn run() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (positional, options) = args.split_at(args.len().min(3));
    let [dir, n, seed] = positional else { return Err(usage()) };
    let dir = PathBuf::from(dir);
    let n: u64 = n.parse().map_err(|_| Error::invalid("N", format!("{n:?} is not a count")))?;
    let seed: u64 = seed.parse().map_err(|_| Error::invalid("SEED", format!("{seed:?} is not a seed")))?;
    let family: Option<RandomFamily> = match options {
        [] => None,
        [flag, value] if flag == "--family" && value == "all" => None,
        [flag, value] if flag == "--family" => Some(value.parse()?),
        _ => return Err(usage()),
    };
    std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
    let width = n.saturating_sub(1).to_string().len().max(4);
    for i in 0..n {
        let mut rng = rand::rngs::StdRng::seed_from_u64(mix_seed(seed, i));
        let shape = match family {
            Some(f) => f.draw(&mut rng)?,
            None => RandomFamily::draw_any(&mut rng)?,
        };
        let path = dir.join(format!("{}_{i:0width$}.obj", shape.object.name));
        pileseg::io::write_atomic(&path, shape.to_obj().as_bytes())?;
    }
    eprintln!("{n} meshes written to {}", dir.display());
    Ok(())
}
