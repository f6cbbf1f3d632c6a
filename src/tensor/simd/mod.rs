//! The instruction-set layer of the kernels: which vector path a convolution runs on,
//! chosen once and passed down.
//!
//! Every kernel has a generic version, always compiled, that runs on any CPU. On x86-64
//! the hottest ones (the Winograd tile transforms, the direct 3×3 convolution and their
//! gradients) also have AVX2 + FMA versions ([`winograd`], [`direct3x3`]). Those take an
//! [`Avx2Fma`] token as their first argument; only [`Avx2Fma::detect`] makes one, after
//! the CPU said it has both extensions, so calling them is safe by construction: there
//! is no safe function whose soundness rests on a caller having checked something.
//!
//! [`Isa::detected`] runs the detection once per process. The environment variable
//! `PILESEG_SIMD=generic` (read at that moment) forces the generic kernels, which is how
//! the test suite is run a second time without SIMD. A [`super::Workspace`] carries the
//! path its convolutions take ([`super::Workspace::with_isa`]), so tests choose one
//! explicitly instead of flipping a process-wide switch.
//!
//! Results are the same bytes for the same inputs on one path and any thread count; the
//! two paths differ in the last bits (fused multiply-adds round once, the generic code
//! twice), so "same seed, same bytes" holds per path.

#[cfg(target_arch = "x86_64")]
pub(crate) mod direct3x3;
#[cfg(target_arch = "x86_64")]
pub(crate) mod winograd;

use std::sync::OnceLock;

/// The environment variable that forces the generic kernels (`generic`).
pub const SIMD_ENV: &str = "PILESEG_SIMD";

/// Proof that this CPU runs AVX2 and FMA instructions: only [`Avx2Fma::detect`] makes
/// one (the field is private).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Avx2Fma(());

impl Avx2Fma {
    /// The token, if this CPU has AVX2 and FMA (never off x86-64).
    pub fn detect() -> Option<Avx2Fma> {
        #[cfg(target_arch = "x86_64")]
        if is_x86_feature_detected!("avx2") && is_x86_feature_detected!("fma") {
            return Some(Avx2Fma(()));
        }
        None
    }
}

/// The vector path of the kernels.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Isa {
    /// Portable code only (what the compiler makes of it for the build's target).
    #[default]
    Generic,
    /// The AVX2 + FMA kernels where there are some, the generic ones elsewhere.
    Avx2Fma(Avx2Fma),
}

impl Isa {
    /// The best path this CPU runs, detected once per process; [`Isa::Generic`] if
    /// `PILESEG_SIMD=generic` was set then.
    pub fn detected() -> Isa {
        static DETECTED: OnceLock<Isa> = OnceLock::new();
        *DETECTED.get_or_init(|| {
            if std::env::var(SIMD_ENV).is_ok_and(|v| v.eq_ignore_ascii_case("generic")) {
                return Isa::Generic;
            }
            Avx2Fma::detect().map_or(Isa::Generic, Isa::Avx2Fma)
        })
    }

    /// Every path this CPU runs, the generic one first (what tests compare).
    pub fn all() -> Vec<Isa> {
        std::iter::once(Isa::Generic).chain(Avx2Fma::detect().map(Isa::Avx2Fma)).collect()
    }

    /// The AVX2 + FMA token, on that path.
    pub fn avx2_fma(self) -> Option<Avx2Fma> {
        match self {
            Isa::Avx2Fma(t) => Some(t),
            Isa::Generic => None,
        }
    }

    /// A short name: `generic` or `avx2+fma`.
    pub fn name(self) -> &'static str {
        match self {
            Isa::Generic => "generic",
            Isa::Avx2Fma(_) => "avx2+fma",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn detection_is_stable_and_generic_is_always_there() {
        assert_eq!(Isa::detected(), Isa::detected());
        let all = Isa::all();
        assert_eq!(all[0], Isa::Generic);
        assert_eq!(all.len(), 1 + usize::from(Avx2Fma::detect().is_some()));
        if std::env::var(SIMD_ENV).is_ok_and(|v| v.eq_ignore_ascii_case("generic")) {
            assert_eq!(Isa::detected(), Isa::Generic);
        } else {
            assert_eq!(Isa::detected(), *all.last().unwrap());
        }
    }
}
