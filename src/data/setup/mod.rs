//! Setups: the generator settings of a user's cell, with ranges drawn per scene.
//!
//! A setup file is a JSON object holding any fields of [`GeneratorConfig`] (the names and
//! units of `dataset.json`'s `config`); nested objects (`render`, `projector`, `grasp`)
//! merge field by field and unspecified fields keep their defaults. Any number may
//! instead be a range `[lo, hi]`, drawn uniformly per scene from the scene's seed
//! (integers in `[lo, hi]`, floats in `[lo, hi)`); in an array field such as
//! `bin_inner_m` each element may be a range (`objects: [lo, hi]` stays the object-count
//! range). Booleans, strings and enums cannot be ranges. Fields derived from others
//! (the projector's pattern size, offset and field of view, see [`derived`]) follow their
//! sources unless given; one that follows a range shows as `"auto"`.
//!
//! ```
//! use pileseg::data::setup::Setup;
//! use serde_json::json;
//! let setup = Setup::from_json(&json!({"camera_height_m": [0.8, 1.2], "render": {"read_noise_dn": 2}}))?;
//! let config = setup.draw(42)?; // the concrete settings of the scene of seed 42
//! assert!((0.8..1.2).contains(&config.camera_height_m) && config.render.read_noise_dn == 2.0);
//! assert_eq!(config.render.full_well_electrons, 4000.0); // unspecified: the default
//! # Ok::<(), pileseg::Error>(())
//! ```

pub mod derived;
mod draw;
mod print;
mod tree;

use self::draw::{pick, range_paths, Pick};
use self::tree::{merge, overlay, FieldError};
use super::{GeneratorConfig, SceneGenerator};
use crate::{Error, Result};
use serde_json::{Map, Value};
use std::path::Path;

/// Generator settings with ranges: a complete base ([`GeneratorConfig::default`] or one
/// given), the fields a setup gives over it, and the merged result.
#[derive(Clone, Debug)]
pub struct Setup {
    /// The complete settings the setup overrides, as JSON.
    base: Value,
    /// The fields given, as given.
    given: Value,
    /// The effective setup: `base` with `given` merged in, ranges as `[lo, hi]`.
    tree: Value,
}

impl Default for Setup {
    /// The default settings, no ranges.
    fn default() -> Self {
        Setup::from_config(&GeneratorConfig::default())
    }
}

impl Setup {
    /// The settings of `config`, no ranges (draws give `config` back).
    pub fn from_config(config: &GeneratorConfig) -> Setup {
        // Through text, so that `f32` fields read as written (0.1, not 0.10000000149011612).
        let text = serde_json::to_string(config).expect("the settings serialise to JSON");
        let base: Value = serde_json::from_str(&text).expect("JSON text parses");
        Setup { tree: base.clone(), base, given: Value::Object(Map::new()) }
    }

    /// A setup from its JSON over the default settings. Errors name the field.
    pub fn from_json(json: &Value) -> Result<Setup> {
        Setup::default().with(json)
    }

    /// Reads a setup file. Errors name the file and the field.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Setup> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        let json: Value = serde_json::from_str(&text)
            .map_err(|e| Error::format_at(path, e.line(), format!("not JSON: {e}")))?;
        let base = Setup::default();
        base.layered(&json).map_err(|e| Error::format(path, describe(&e)))
    }

    /// This setup with the fields of `json` laid over the ones it gives (objects merge
    /// field by field; a value or range replaces). For command-line overrides and for
    /// building setups in code, e.g. `.with(&json!({"bin_inner_m": [[0.3, 0.8], 0.4]}))`.
    pub fn with(&self, json: &Value) -> Result<Setup> {
        self.layered(json).map_err(|e| match e.path.as_str() {
            "" => Error::invalid("setup", e.msg),
            path => Error::invalid(format!("setup field {path}"), e.msg),
        })
    }

    /// This setup with the number field at the dotted `path` (e.g. `"render.read_noise_dn"`)
    /// drawn from `[lo, hi]`.
    pub fn with_range(&self, path: &str, lo: impl Into<Value>, hi: impl Into<Value>) -> Result<Setup> {
        self.with(&nested(path, Value::Array(vec![lo.into(), hi.into()])))
    }

    /// The effective setup: every field of the settings, each range as `[lo, hi]`, each
    /// derived field that follows a range as `"auto"`. Read back by
    /// [`Setup::from_json`], it gives the same setup.
    pub fn effective(&self) -> &Value {
        &self.tree
    }

    /// [`Setup::effective`] as JSON text for people: one field per line, ranges and
    /// other arrays of numbers on one line, a final newline.
    pub fn to_json_pretty(&self) -> String {
        print::pretty(&self.tree)
    }

    /// The JSON paths of the fields drawn per scene (`camera_height_m`, `bin_inner_m[0]`).
    pub fn ranges(&self) -> Vec<String> {
        range_paths(&self.base, &self.tree)
    }

    /// Whether any field is drawn per scene.
    pub fn has_ranges(&self) -> bool {
        !self.ranges().is_empty()
    }

    /// The settings of the scene of `scene_seed`: every range drawn from it (each field
    /// from its own stream), derived fields following. Deterministic; errors if the drawn
    /// settings are not valid together.
    pub fn draw(&self, scene_seed: u64) -> Result<GeneratorConfig> {
        concrete(&self.base, &self.tree, Pick::Draw(scene_seed)).map_err(|e| {
            Error::invalid("setup", format!("the values drawn for the scene of seed {scene_seed}: {e}"))
        })
    }

    /// The settings with every range at its middle: what `dataset.json` records as its
    /// `config` next to the setup.
    pub fn nominal(&self) -> Result<GeneratorConfig> {
        concrete(&self.base, &self.tree, Pick::Middle).map_err(|e| Error::invalid("setup", e.to_string()))
    }

    /// `json` laid over the given fields, merged and checked.
    fn layered(&self, json: &Value) -> std::result::Result<Setup, FieldError> {
        if !json.is_object() {
            return Err(FieldError::new("", format!("a setup is a JSON object of settings, not {json}")));
        }
        let mut given = self.given.clone();
        overlay(&mut given, json);
        let tree = build(&self.base, &given)?;
        Ok(Setup { base: self.base.clone(), given, tree })
    }
}

/// A setup error as one line: `path: what`.
fn describe(e: &FieldError) -> String {
    if e.path.is_empty() {
        e.msg.clone()
    } else {
        format!("{}: {}", e.path, e.msg)
    }
}

/// The merged tree of `given` over `base`, its derived fields marked, checked valid at
/// both ends and the middle of its ranges. A check failure is put on the first field
/// that fails alone.
fn build(base: &Value, given: &Value) -> std::result::Result<Value, FieldError> {
    let tree = merged(base, given)?;
    let Err((pick, e)) = check_ends(base, &tree) else { return Ok(tree) };
    for path in field_paths(base, given, "") {
        let alone = nested(&path, tree::get(given, &path).cloned().unwrap_or(Value::Null));
        let single = merged(base, &alone)?;
        if let Err((pick, e)) = check_ends(base, &single) {
            let (field, msg) = pinpoint(&path, &e);
            let msg = if range_paths(base, &single).is_empty() {
                msg
            } else {
                format!("{} of the range: {msg}", end_name(pick))
            };
            return Err(FieldError::new(&field, msg));
        }
    }
    let at =
        if range_paths(base, &tree).is_empty() { String::new() } else { format!(" ({})", end_name(pick)) };
    Err(FieldError::new("", format!("the values do not go together{at}: {e}")))
}

/// `given` merged onto `base` with its derived fields marked and resolved.
fn merged(base: &Value, given: &Value) -> std::result::Result<Value, FieldError> {
    let mut tree = merge(base, given, "", &derived::is_derived)?;
    derived::mark(&mut tree, given);
    derived::resolve(&mut tree);
    Ok(tree)
}

/// Checks the settings at the lower ends, upper ends and middles of the ranges (once if
/// there are none).
fn check_ends(base: &Value, tree: &Value) -> std::result::Result<(), (Pick, Error)> {
    let picks: &[Pick] = if range_paths(base, tree).is_empty() {
        &[Pick::Middle]
    } else {
        &[Pick::Lower, Pick::Upper, Pick::Middle]
    };
    for &p in picks {
        concrete(base, tree, p).map_err(|e| (p, e))?;
    }
    Ok(())
}

/// The settings with every range picked and derived fields following, checked.
fn concrete(base: &Value, tree: &Value, how: Pick) -> Result<GeneratorConfig> {
    let mut picked = pick(base, tree, how);
    derived::resolve(&mut picked);
    let config: GeneratorConfig =
        serde_json::from_value(picked).map_err(|e| Error::invalid("settings", e.to_string()))?;
    SceneGenerator::check(&config)?;
    Ok(config)
}

/// The field and message of the error `e` of the field at `path` checked alone: the
/// check's own name for it when that is `path` or inside it (`bin_inner_m[0]`), so the
/// name is not repeated.
fn pinpoint(path: &str, e: &Error) -> (String, String) {
    let text = e.to_string();
    if let Some((what, msg)) = text.strip_prefix("invalid ").and_then(|rest| rest.split_once(": ")) {
        let inside =
            what == path || what.starts_with(&format!("{path}[")) || what.starts_with(&format!("{path}."));
        if inside {
            return (what.to_string(), msg.to_string());
        }
        if what == "settings" {
            return (path.to_string(), msg.to_string());
        }
    }
    (path.to_string(), text)
}

fn end_name(pick: Pick) -> &'static str {
    match pick {
        Pick::Lower => "lower end",
        Pick::Upper => "upper end",
        _ => "middle",
    }
}

/// The dotted paths of the fields `given` sets, objects of `base` opened field by field.
fn field_paths(base: &Value, given: &Value, path: &str) -> Vec<String> {
    let (Value::Object(b), Value::Object(g)) = (base, given) else { return vec![path.to_string()] };
    g.keys()
        .flat_map(|key| match b.get(key) {
            Some(bv) => field_paths(bv, &g[key], &tree::join(path, key)),
            None => vec![tree::join(path, key)],
        })
        .collect()
}

/// `value` nested at the dotted `path`.
fn nested(path: &str, value: Value) -> Value {
    path.rsplit('.').fold(value, |inner, key| {
        let mut object = Map::new();
        object.insert(key.to_string(), inner);
        Value::Object(object)
    })
}
