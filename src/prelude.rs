//! The names most programs need, in one import: `use pileseg::prelude::*;`.
//!
//! ```
//! use pileseg::prelude::*;
//!
//! // A 320×240 depth map in metres: the floor 1 m away, a box 12 cm tall on it.
//! let mut depth = Raster::filled(320, 240, 1.0f32);
//! for y in 90..150 {
//!     for x in 120..200 {
//!         *depth.get_mut(x, y) = 0.88;
//!     }
//! }
//! // The camera that saw it (45° horizontal field of view) and the shipped weights.
//! let camera = Intrinsics::centred(320, 240, 160.0 / 22.5f64.to_radians().tan());
//! let mut segmenter = Segmenter::builder(FcnDol::shipped()).camera(Some(camera)).build()?;
//! let clicks = [Click::positive(160, 120)];
//! let out = segmenter.segment_query(&Query::new(&depth, &clicks))?;
//! assert_eq!(out.mask.size(), (320, 240));
//! assert_eq!(*out.mask.get(160, 120), 1);
//! // A second click, negative, with the previous mask: the corrective loop.
//! let mask: Mask = out.mask.clone();
//! let clicks = [Click::positive(160, 120), Click::negative(20, 20)];
//! let again = segmenter.segment_query(&Query::new(&depth, &clicks).with_prev_mask(Some(&mask)))?;
//! assert_eq!(*again.mask.get(20, 20), 0);
//! # Ok::<(), pileseg::Error>(())
//! ```

pub use crate::data::{read_depth_m, CameraFile};
pub use crate::model::{FcnDol, Phases, Query, Segmentation, Segmenter, SegmenterBuilder};
pub use crate::stereo::Intrinsics;
pub use crate::{Click, Error, Mask, Raster, Result};
