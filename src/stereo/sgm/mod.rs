//! Semi-global matching (Hirschmüller, PAMI 2008), one file per stage:
//! [`census`] → [`cost`] (Hamming + optional Birchfield–Tomasi) → [`aggregate`] (the path
//! scan) → [`select`] (WTA, texture and uniqueness tests) → [`subpixel`] (parabola) →
//! [`check`] (left-right) → [`filter`] (speckles, median). [`match_pair`] runs them all
//! with one [`SgmParams`].

pub mod aggregate;
pub mod census;
pub mod check;
pub mod cost;
pub mod filter;
mod matcher;
pub mod params;
pub mod select;
pub mod subpixel;

pub use matcher::{
    match_depth, match_pair, match_raw, RawDisparities, BAND_MARGIN, MAX_STEREO_SIDE, MAX_VOLUME_BYTES,
};
pub use params::{Paths, SgmParams};
