//! Derived fields: settings that follow others the way the default settings are built,
//! unless a setup gives them. When a setup gives a source (a value or a range) and not
//! its derived field, the field is `"auto"` and follows the source's value in every
//! scene:
//! - `projector.pattern_width` / `pattern_height` = 2 × `width` / `height`, the rule of
//!   [`GeneratorConfig::with_size`] (the same dots per image pixel);
//! - `projector.offset_m` = `[baseline_m / 2, 0, 0]`, the projector midway between the
//!   cameras as [`crate::stereo::StereoRig::looking_down_at`] places it;
//! - `projector.hfov_deg` keeps the default ratio of the half-angle tangents of the
//!   projector and the cameras (55° over 45°), so the pattern still covers the image with
//!   the same margin and, with the pattern rule, the same dots per image pixel.

use super::tree::{get, set, AUTO};
use crate::data::GeneratorConfig;
use serde_json::{json, Value};

/// One derived field.
struct Rule {
    /// Its dotted path.
    target: &'static str,
    /// The fields it follows.
    sources: &'static [&'static str],
    /// Its value from the sources' values, in order.
    derive: fn(&[f64]) -> Value,
}

/// Every derived field.
const RULES: &[Rule] = &[
    Rule { target: "projector.pattern_width", sources: &["width"], derive: twice },
    Rule { target: "projector.pattern_height", sources: &["height"], derive: twice },
    Rule { target: "projector.offset_m", sources: &["baseline_m"], derive: midway },
    Rule { target: "projector.hfov_deg", sources: &["hfov_deg"], derive: projector_hfov },
];

fn twice(v: &[f64]) -> Value {
    json!(2 * v[0] as u64)
}

fn midway(v: &[f64]) -> Value {
    json!([v[0] / 2.0, 0.0, 0.0])
}

fn projector_hfov(v: &[f64]) -> Value {
    let d = GeneratorConfig::default();
    let half_tan = |deg: f64| (deg.to_radians() / 2.0).tan();
    let ratio = half_tan(d.projector.hfov_deg) / half_tan(d.hfov_deg);
    json!(2.0 * (half_tan(v[0]) * ratio).atan().to_degrees())
}

/// Whether the field at `path` is derived (may be `"auto"`).
pub fn is_derived(path: &str) -> bool {
    RULES.iter().any(|r| r.target == path)
}

/// Marks `"auto"` in `tree` every derived field that `given` leaves out while giving one
/// of its sources.
pub fn mark(tree: &mut Value, given: &Value) {
    for rule in RULES {
        let source_given = rule.sources.iter().any(|s| get(given, s).is_some());
        if get(given, rule.target).is_none() && source_given {
            set(tree, rule.target, Value::String(AUTO.into()));
        }
    }
}

/// Replaces every `"auto"` field of `tree` whose sources are all plain numbers (not
/// ranges) by its derived value.
pub fn resolve(tree: &mut Value) {
    for rule in RULES {
        if get(tree, rule.target).and_then(Value::as_str) != Some(AUTO) {
            continue;
        }
        let values: Option<Vec<f64>> =
            rule.sources.iter().map(|s| get(tree, s).and_then(Value::as_f64)).collect();
        if let Some(values) = values {
            set(tree, rule.target, (rule.derive)(&values));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_rules_reproduce_the_default_settings() {
        let d = GeneratorConfig::default();
        let mut tree = serde_json::to_value(&d).unwrap();
        let given =
            json!({"width": d.width, "height": d.height, "baseline_m": d.baseline_m, "hfov_deg": d.hfov_deg});
        mark(&mut tree, &given);
        for rule in RULES {
            assert_eq!(get(&tree, rule.target), Some(&json!(AUTO)), "{}", rule.target);
        }
        resolve(&mut tree);
        let back: GeneratorConfig = serde_json::from_value(tree).unwrap();
        assert_eq!((back.projector.pattern_width, back.projector.pattern_height), (1280, 960));
        assert_eq!(back.projector.offset_m, d.projector.offset_m);
        assert!((back.projector.hfov_deg - d.projector.hfov_deg).abs() < 1e-9);
    }

    #[test]
    fn a_given_target_or_a_range_source_is_left_alone() {
        let mut tree = serde_json::to_value(GeneratorConfig::default()).unwrap();
        set(&mut tree, "width", json!([320, 640]));
        set(&mut tree, "projector.offset_m", json!([0.0, 0.0, 0.0]));
        mark(
            &mut tree,
            &json!({"width": [320, 640], "baseline_m": 0.05, "projector": {"offset_m": [0.0, 0.0, 0.0]}}),
        );
        resolve(&mut tree);
        assert_eq!(tree["projector"]["pattern_width"], json!(AUTO), "follows a range: stays auto");
        assert_eq!(tree["projector"]["pattern_height"], json!(960), "its source is not given");
        assert_eq!(tree["projector"]["offset_m"], json!([0.0, 0.0, 0.0]), "given: not derived");
        // A wider camera gets a wider projector: the tangent ratio 55° / 45° is kept.
        let mut t = serde_json::to_value(GeneratorConfig::default()).unwrap();
        set(&mut t, "hfov_deg", json!(87.0));
        mark(&mut t, &json!({"hfov_deg": 87.0}));
        resolve(&mut t);
        let p = t["projector"]["hfov_deg"].as_f64().unwrap();
        let ratio = (p.to_radians() / 2.0).tan() / (87f64.to_radians() / 2.0).tan();
        let default_ratio = (55f64.to_radians() / 2.0).tan() / (45f64.to_radians() / 2.0).tan();
        assert!((ratio - default_ratio).abs() < 1e-12 && p > 87.0 && p < 179.0, "{p}");
    }
}
