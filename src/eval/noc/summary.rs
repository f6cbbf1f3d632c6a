//! The NoC report: NoC@t, NoF@t and the mean IoU after k clicks over the samples' traces.

use super::{NocOptions, SampleTrace};
use serde::{Deserialize, Serialize};

/// The click counts k of [`MiouAt`].
pub const MIOU_CLICKS: [usize; 6] = [1, 2, 3, 5, 10, 20];

/// Mean IoU after k clicks, k in [`MIOU_CLICKS`]; in JSON an object keyed `"1"`, `"2"`,
/// `"3"`, `"5"`, `"10"`, `"20"`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct MiouAt {
    /// After 1 click.
    #[serde(rename = "1")]
    pub at1: f64,
    /// After 2 clicks.
    #[serde(rename = "2")]
    pub at2: f64,
    /// After 3 clicks.
    #[serde(rename = "3")]
    pub at3: f64,
    /// After 5 clicks.
    #[serde(rename = "5")]
    pub at5: f64,
    /// After 10 clicks.
    #[serde(rename = "10")]
    pub at10: f64,
    /// After 20 clicks.
    #[serde(rename = "20")]
    pub at20: f64,
}

impl MiouAt {
    /// The mean IoU after `clicks` clicks, `None` unless `clicks` is in [`MIOU_CLICKS`].
    pub fn get(&self, clicks: usize) -> Option<f64> {
        Some(match clicks {
            1 => self.at1,
            2 => self.at2,
            3 => self.at3,
            5 => self.at5,
            10 => self.at10,
            20 => self.at20,
            _ => return None,
        })
    }

    fn from_fn(f: impl Fn(usize) -> f64) -> MiouAt {
        MiouAt { at1: f(1), at2: f(2), at3: f(3), at5: f(5), at10: f(10), at20: f(20) }
    }
}

/// The `"noc"` object of `eval model --protocol noc`. Means over no sample are 0.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct NocSummary {
    /// Clicks at most per sample.
    pub max_clicks: usize,
    /// The IoU at which a sample stops.
    pub target_iou: f64,
    /// Mean NoC@0.80: the 1-based index of the first click with IoU ≥ 0.80, `max_clicks`
    /// if none.
    pub noc80: f64,
    /// Mean NoC@0.85.
    pub noc85: f64,
    /// Mean NoC@0.90.
    pub noc90: f64,
    /// Samples that never reach IoU 0.85 within `max_clicks`.
    pub nof85: usize,
    /// Samples that never reach IoU 0.90 within `max_clicks`.
    pub nof90: usize,
    /// Mean IoU after k clicks (a stopped sample's last IoU carried on).
    pub miou_at: MiouAt,
    /// Samples scored (skipped ones excluded).
    pub instances: usize,
    /// Samples skipped: no GT pixel could be clicked.
    pub skipped: usize,
    /// Seconds in the predictor per click made.
    pub seconds_per_click: f64,
}

/// 1-based index of the first IoU ≥ `t` among `ious`, `None` if there is none.
fn clicks_to_reach(ious: &[f64], t: f64) -> Option<usize> {
    ious.iter().position(|&iou| iou >= t).map(|k| k + 1)
}

/// The report over `traces` scored with `options` (its `max_clicks` and `target_iou`).
///
/// A trace without clicks is skipped. Only a trace's first `max_clicks` IoUs count; a trace
/// that stopped earlier (target reached, or no clickable error left) keeps its last IoU
/// for the clicks it did not make, so it has reached a threshold only if one of the clicks
/// it made reached it: above the target, a threshold may count as not reached although
/// more clicks would have reached it.
pub fn summarize(traces: &[SampleTrace], options: &NocOptions) -> NocSummary {
    let scored: Vec<&[f64]> = traces
        .iter()
        .filter(|t| !t.skipped())
        .map(|t| &t.ious[..t.ious.len().min(options.max_clicks)])
        .collect();
    let n = scored.len();
    let mean = |f: &dyn Fn(&[f64]) -> f64| {
        if n == 0 {
            0.0
        } else {
            scored.iter().map(|s| f(s)).sum::<f64>() / n as f64
        }
    };
    let noc = |t: f64| mean(&|s| clicks_to_reach(s, t).unwrap_or(options.max_clicks) as f64);
    let nof = |t: f64| scored.iter().filter(|s| clicks_to_reach(s, t).is_none()).count();
    let miou = |k: usize| mean(&|s| s[k.min(s.len()) - 1]);
    let clicks: usize = traces.iter().map(|t| t.ious.len()).sum();
    let seconds: f64 = traces.iter().map(|t| t.predict_seconds).sum();
    NocSummary {
        max_clicks: options.max_clicks,
        target_iou: options.target_iou,
        noc80: noc(0.80),
        noc85: noc(0.85),
        noc90: noc(0.90),
        nof85: nof(0.85),
        nof90: nof(0.90),
        miou_at: MiouAt::from_fn(miou),
        instances: n,
        skipped: traces.len() - n,
        seconds_per_click: if clicks == 0 { 0.0 } else { seconds / clicks as f64 },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_json_has_the_report_keys() {
        let s = NocSummary { max_clicks: 20, target_iou: 0.9, ..Default::default() };
        let v = serde_json::to_value(s).unwrap();
        let keys: Vec<&str> = v.as_object().unwrap().keys().map(String::as_str).collect();
        let mut want = vec![
            "max_clicks",
            "target_iou",
            "noc80",
            "noc85",
            "noc90",
            "nof85",
            "nof90",
            "miou_at",
            "instances",
            "skipped",
            "seconds_per_click",
        ];
        let mut keys = keys;
        keys.sort_unstable();
        want.sort_unstable();
        assert_eq!(keys, want);
        let mut at: Vec<&str> = v["miou_at"].as_object().unwrap().keys().map(String::as_str).collect();
        at.sort_unstable();
        assert_eq!(at, ["1", "10", "2", "20", "3", "5"]);
        let back: NocSummary = serde_json::from_value(v).unwrap();
        assert_eq!(back, s);
        let m = MiouAt { at1: 1.0, at2: 2.0, at3: 3.0, at5: 5.0, at10: 10.0, at20: 20.0 };
        assert!(MIOU_CLICKS.iter().all(|&k| m.get(k) == Some(k as f64)));
        assert_eq!(m.get(4), None);
    }
}
