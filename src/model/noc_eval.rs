//! The NoC protocol ([`crate::eval::noc`]) run with a [`Segmenter`]: each graspable
//! instance of a scene is one sample; each click's mask is the segmenter's answer to all
//! the clicks so far with the previous mask. A model without corrective-click inputs
//! takes the latest positive click alone (it forgets the earlier ones, and negative
//! clicks change nothing), as a user of a one-click model would click again.

use super::{ClickEncoding, Query, Segmenter, TrainScene};
use crate::eval::noc::{run_sample, NocOptions, SampleTrace};
use crate::model::encode::is_valid_depth;
use crate::{Click, Raster, Result};

/// The NoC traces of every graspable instance of `scene`; `first_index` numbers the first
/// sample (the realistic clicks' draws depend on it).
pub fn noc_scene(
    seg: &mut Segmenter,
    scene: &TrainScene,
    options: &NocOptions,
    first_index: u64,
) -> Result<Vec<SampleTrace>> {
    seg.set_camera(scene.intrinsics)?;
    let clickable = scene.depth.map(|&d| u8::from(is_valid_depth(d)));
    let corrective = seg.model().config().click == ClickEncoding::Clicks;
    let mut traces = Vec::with_capacity(scene.graspable.len());
    for (k, &id) in scene.graspable.iter().enumerate() {
        let gt = scene.mask(id);
        let mut prev: Option<Raster<u8>> = None;
        let trace =
            run_sample(&gt, Some(&clickable), options, first_index + k as u64, |clicks: &[Click]| {
                let latest = clicks.iter().rev().find(|c| c.positive).copied();
                let own: Vec<Click> = match (corrective, latest) {
                    (true, _) => clicks.to_vec(),
                    (false, Some(c)) => vec![c],
                    (false, None) => Vec::new(),
                };
                let query = Query::new(&scene.depth, &own).with_prev_mask(if corrective {
                    prev.as_ref()
                } else {
                    None
                });
                let mask = seg.segment_query(&query)?.mask.clone();
                prev = Some(mask.clone());
                Ok(mask)
            })?;
        traces.push(trace);
    }
    Ok(traces)
}
