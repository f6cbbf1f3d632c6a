//! `pileseg info`: what this build is and how many threads it uses.

use super::Global;

pub fn run(_global: &Global) -> pileseg::Result<()> {
    println!("pileseg {}", env!("CARGO_PKG_VERSION"));
    println!("threads {}", pileseg::parallel::threads());
    Ok(())
}
