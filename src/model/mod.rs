//! The FCN-DOL click-segmentation model (Grard et al., 2018) on [`crate::nn`]: a compact
//! residual encoder-decoder that takes a depth map and a click and returns the clicked
//! object's mask and the image's contours; its training (contour and dual phases,
//! checkpoints) and its inference ([`Segmenter`], no tape, no allocation after warm-up).

mod checkpoint;
mod config;
mod config_limits;
pub mod corrections;
pub mod encode;
pub mod evaluate;
mod fcn_dol;
mod net;
pub mod noc_eval;
pub mod phases;
pub mod samples;
mod segment;
pub mod synthetic;
pub mod train;
mod train_checks;
pub mod validate;
pub mod window;

pub use checkpoint::{checkpoint_from_bytes, load_checkpoint, save_checkpoint, AdamState};
pub use config::{ClickEncoding, FcnDolConfig, CLICK_DISK_RADIUS_PX, DISK_RADIUS_FRACTION};
pub use config_limits::{
    MAX_BLOCKS, MAX_FEATURE_MAP, MAX_GROUPS, MAX_LEVELS, MAX_PARAMETERS, MAX_WIDTH, MAX_WORKING_SIDE,
};
pub use evaluate::{ContourEvaluation, ContourReport, Evaluation, ModelReport, SeedProtocol};
pub use fcn_dol::{FcnDol, SHIPPED_WEIGHTS};
pub use net::{Network, NetworkBuffers, OUT_CHANNELS};
pub use phases::Phases;
pub use samples::{Augment, TrainScene};
pub use segment::{
    segment, Query, Segmentation, Segmenter, SegmenterBuilder, DEFAULT_THRESHOLD, DEFAULT_ZOOM_IN,
    MAX_ZOOM_IN, ZOOM_EXPANSION,
};
pub use train::{EpochReport, LrScheduleKind, Phase, TrainEvent, TrainOptions, TrainState, Trainer};
pub use train_checks::{MAX_BATCH, MAX_EPOCHS, MAX_LOSS_WEIGHT, MAX_LR, MAX_SEEDS_PER_INSTANCE};
pub use validate::{iou, Validation};
