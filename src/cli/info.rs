//! `pileseg info`: what this build is, how many threads it uses, which kernels run (the
//! instruction-set path, `tensor::simd`) and the tensor cache's cap.

use super::Global;

pub fn run(_global: &Global) -> pileseg::Result<()> {
    println!("pileseg {}", env!("CARGO_PKG_VERSION"));
    println!("threads {}", pileseg::parallel::threads());
    println!("kernels {}", pileseg::tensor::simd::Isa::detected().name());
    println!("tensor cache {} MiB", pileseg::tensor::recycle::cache_limit() >> 20);
    let features: &[&str] = &[
        #[cfg(feature = "cli")]
        "cli",
        #[cfg(feature = "serve")]
        "serve",
    ];
    println!("features {}", features.join(","));
    Ok(())
}
