//! [`FcnDolConfig`]: the architecture and input encoding of an FCN-DOL model, stored as
//! JSON in the safetensors metadata of its weights so that a file describes itself.

use crate::{Error, Result};
use serde::{Deserialize, Serialize};

/// How the click reaches the network (the ablations of `docs/research-log.md`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ClickEncoding {
    /// The paper's encoding: a copy of the normalised depth (and its validity) translated
    /// so that the click is at the image centre, zero outside, plus a fixed centre-prior
    /// channel (our addition, see [`super::encode`]). The mask is predicted in that
    /// click-centred frame and translated back.
    Translated,
    /// A distance-map channel `max(0, 1 − d / r)` around the click (`r` =
    /// [`DISK_RADIUS_FRACTION`] of the image diagonal); the mask is predicted in the
    /// image frame.
    Disk,
    /// Corrective clicks: the [`ClickEncoding::Disk`] map of the first positive click,
    /// then binary disks of radius [`CLICK_DISK_RADIUS_PX`] working pixels around the other
    /// positive clicks and around the negative clicks, the previous mask (0/1) and the
    /// exclusion mask (1 on the pixels of objects already accepted). Seven channels.
    Clicks,
}

impl ClickEncoding {
    /// Input channels of the network under this encoding.
    pub fn channels(self) -> usize {
        match self {
            ClickEncoding::Translated => 5,
            ClickEncoding::Disk => 3,
            ClickEncoding::Clicks => 7,
        }
    }
}

/// Radius of the [`ClickEncoding::Disk`] distance map, as a fraction of the diagonal.
pub const DISK_RADIUS_FRACTION: f32 = 0.1;

/// Radius, in working pixels, of the disks of the corrective clicks of
/// [`ClickEncoding::Clicks`] (RITM's disks of radius 5 at the network's input scale).
pub const CLICK_DISK_RADIUS_PX: f32 = 5.0;

/// The start of `text` on one line, for messages (a config can be megabytes long).
fn excerpt(text: &str) -> String {
    const MAX_CHARS: usize = 120;
    let one_line: String =
        text.chars().take(MAX_CHARS).map(|c| if c.is_control() { ' ' } else { c }).collect();
    if text.chars().nth(MAX_CHARS).is_some() {
        format!("{one_line}…")
    } else {
        one_line
    }
}

fn is_zero(v: &usize) -> bool {
    *v == 0
}

fn is_zero_f32(v: &f32) -> bool {
    *v == 0.0
}

/// The architecture of [`super::FcnDol`] and the resolution it works at.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FcnDolConfig {
    /// Channels per level, top to bottom; each level below the first halves the size.
    /// Fewer filters at the bottleneck than a U-Net doubling scheme (the paper's future work).
    pub widths: Vec<usize>,
    /// Residual blocks per encoder level.
    pub blocks: usize,
    /// GroupNorm groups (divides every width).
    pub groups: usize,
    /// Click encoding.
    pub click: ClickEncoding,
    /// Channels of the fine level, 0 for none. A fine level works at the full `width ×
    /// height`: it sees the input there and refines the upsampled output of the other
    /// levels, which then work at half that size (see [`super::net`]). Absent in the files
    /// of models without one.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub fine: usize,
    /// Working width in pixels: every depth map is resized to `width × height`.
    pub width: usize,
    /// Working height in pixels.
    pub height: usize,
    /// The metric size of one working pixel at the clicked object's depth, millimetres;
    /// 0 (absent in older files) for a model that sees the whole image resized to the
    /// working size. With a size and the camera's intrinsics, the segmenter resamples the
    /// depth so that every object has the pixel size the model learnt, whatever the
    /// camera's height, field of view or resolution ([`super::window`]).
    #[serde(default, skip_serializing_if = "is_zero_f32")]
    pub pixel_mm: f32,
}

impl Default for FcnDolConfig {
    /// The shipped model's coarse levels: 160×128, five levels of widths 16-32-48-64-64,
    /// one block per level, the disk click encoding (it learned masks about ten times
    /// faster than the translated copy in our ablation, `docs/research-log.md`). The shipped
    /// model adds a fine level of 8 channels to these ([`FcnDol::with_fine`]), so it works
    /// at 320×256. The fifth level doubles the
    /// receptive field of the earlier four levels (16-32-48-48 at 160×120), whose masks faded
    /// towards the far ends of long objects; five levels need a multiple of 16, hence 128.
    ///
    /// [`FcnDol::with_fine`]: super::FcnDol::with_fine
    fn default() -> Self {
        FcnDolConfig {
            widths: vec![16, 32, 48, 64, 64],
            blocks: 1,
            groups: 4,
            click: ClickEncoding::Disk,
            fine: 0,
            width: 160,
            height: 128,
            pixel_mm: 0.0,
        }
    }
}

impl FcnDolConfig {
    /// A very small network for tests (widths 8-8-8, 64×48).
    pub fn tiny() -> Self {
        FcnDolConfig { widths: vec![8, 8, 8], blocks: 1, groups: 2, width: 64, height: 48, ..Self::default() }
    }

    /// Input channels: depth and validity, plus the click channels.
    pub fn in_channels(&self) -> usize {
        self.click.channels()
    }

    /// The factor the working size must be a multiple of: `2^(levels − 1)`, doubled by a
    /// fine level (saturating: [`FcnDolConfig::validate`] rejects more than
    /// [`MAX_LEVELS`](super::MAX_LEVELS) levels).
    pub fn size_multiple(&self) -> usize {
        let below = u32::try_from(self.widths.len().saturating_sub(1)).ok();
        let levels = below.and_then(|n| 1usize.checked_shl(n)).unwrap_or(usize::MAX);
        levels.saturating_mul(if self.fine > 0 { 2 } else { 1 })
    }

    /// The size the coarse levels work at: `width × height`, halved by a fine level.
    pub fn coarse_size(&self) -> (usize, usize) {
        if self.fine > 0 {
            (self.width / 2, self.height / 2)
        } else {
            (self.width, self.height)
        }
    }

    /// The JSON stored under the metadata key `config`.
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).expect("config serializes")
    }

    /// Parses the JSON of [`FcnDolConfig::to_json`] and validates it.
    pub fn from_json(text: &str) -> Result<Self> {
        let c: FcnDolConfig = serde_json::from_str(text)
            .map_err(|e| Error::invalid("fcn-dol config", format!("bad JSON `{}`: {e}", excerpt(text))))?;
        c.validate()?;
        Ok(c)
    }
}
