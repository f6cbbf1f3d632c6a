//! A setup's JSON merged onto the settings it overrides: objects field by field, arrays
//! element by element, every value checked against the type of the field it replaces
//! (read from the settings' own JSON, so any new field of the settings works unchanged).
//! A number may be a range `[lo, hi]`; a derived field may be `"auto"`.

use serde_json::{Map, Number, Value};

/// The value of a derived field that follows its sources (see [`super::derived`]).
pub const AUTO: &str = "auto";

/// What is wrong with one field of a setup, by its JSON path (`render.read_noise_dn`,
/// `bin_inner_m[0]`); an empty path for the setup as a whole.
#[derive(Clone, Debug, PartialEq)]
pub struct FieldError {
    /// The field's JSON path.
    pub path: String,
    /// What is wrong, one line.
    pub msg: String,
}

impl FieldError {
    /// An error at `path`.
    pub fn new(path: &str, msg: impl Into<String>) -> FieldError {
        FieldError { path: path.to_string(), msg: msg.into() }
    }
}

/// `path` extended by the object key `key`.
pub fn join(path: &str, key: &str) -> String {
    if path.is_empty() {
        key.to_string()
    } else {
        format!("{path}.{key}")
    }
}

/// The value at the dotted object path `path` of `tree` (no array indices).
pub fn get<'a>(tree: &'a Value, path: &str) -> Option<&'a Value> {
    path.split('.').try_fold(tree, |v, key| v.as_object()?.get(key))
}

/// Replaces the value at the dotted object path `path` of `tree`, which must exist.
pub fn set(tree: &mut Value, path: &str, value: Value) {
    let slot = path.split('.').try_fold(tree, |v, key| v.as_object_mut()?.get_mut(key));
    if let Some(slot) = slot {
        *slot = value;
    }
}

/// `top` laid over `under`: objects merge key by key, anything else replaces.
pub fn overlay(under: &mut Value, top: &Value) {
    match (under, top) {
        (Value::Object(u), Value::Object(t)) => {
            for (key, value) in t {
                match u.get_mut(key) {
                    Some(slot) => overlay(slot, value),
                    None => {
                        u.insert(key.clone(), value.clone());
                    }
                }
            }
        }
        (under, top) => *under = top.clone(),
    }
}

/// What a JSON value is, for messages.
fn kind(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}

/// `given` merged onto `base` (a complete settings tree) at `path`. `derived(path)` says
/// whether the field at `path` may be `"auto"`. The result has `base`'s shape, with a
/// range left as the array `[lo, hi]` (`lo < hi`; equal ends give the number) and
/// `"auto"` where given.
pub fn merge(
    base: &Value,
    given: &Value,
    path: &str,
    derived: &dyn Fn(&str) -> bool,
) -> Result<Value, FieldError> {
    if derived(path) && given.as_str() == Some(AUTO) {
        return Ok(given.clone());
    }
    match base {
        Value::Object(fields) => {
            let Value::Object(given_fields) = given else {
                return Err(FieldError::new(path, format!("{given} is {}; expected an object", kind(given))));
            };
            let mut out = fields.clone();
            for (key, value) in given_fields {
                let at = join(path, key);
                let Some(field_base) = fields.get(key) else {
                    return Err(unknown_field(&at, key, path, fields));
                };
                out.insert(key.clone(), merge(field_base, value, &at, derived)?);
            }
            Ok(Value::Object(out))
        }
        Value::Array(items) => {
            let Value::Array(given_items) = given else {
                return Err(FieldError::new(
                    path,
                    format!("{given} is {}; expected an array of {} values", kind(given), items.len()),
                ));
            };
            if given_items.len() != items.len() {
                return Err(FieldError::new(
                    path,
                    format!("has {} values; expected {}", given_items.len(), items.len()),
                ));
            }
            let merged = items
                .iter()
                .zip(given_items)
                .enumerate()
                .map(|(i, (b, g))| merge(b, g, &format!("{path}[{i}]"), derived))
                .collect::<Result<Vec<Value>, FieldError>>()?;
            Ok(Value::Array(merged))
        }
        Value::Number(n) => number(is_integer(n), given, path, derived(path)),
        Value::Bool(_) | Value::String(_) => {
            if given.is_array() {
                return Err(FieldError::new(
                    path,
                    format!("cannot be a range: only numbers can; this field is {}", kind(base)),
                ));
            }
            if std::mem::discriminant(base) != std::mem::discriminant(given) {
                return Err(FieldError::new(
                    path,
                    format!("{given} is {}; expected {}", kind(given), kind(base)),
                ));
            }
            Ok(given.clone())
        }
        // An optional field that is unset: its type is only known to the deserialiser.
        Value::Null => Ok(given.clone()),
    }
}

/// Whether a number of the settings is an integer field.
pub fn is_integer(n: &Number) -> bool {
    n.is_i64() || n.is_u64()
}

/// A number field's value: a number of the field's kind, or a range `[lo, hi]`.
fn number(integer: bool, given: &Value, path: &str, derived: bool) -> Result<Value, FieldError> {
    match given {
        Value::Array(ends) if ends.len() == 2 => {
            let (lo, hi) =
                (scalar(integer, &ends[0], path, derived)?, scalar(integer, &ends[1], path, derived)?);
            let (l, h) = (lo.as_f64().unwrap_or(f64::NAN), hi.as_f64().unwrap_or(f64::NAN));
            let ordered = if integer { as_i128(&lo) <= as_i128(&hi) } else { l <= h };
            if !ordered {
                return Err(FieldError::new(path, format!("the range [{lo}, {hi}] has lo > hi")));
            }
            if lo == hi {
                Ok(Value::Number(lo))
            } else {
                Ok(Value::Array(vec![Value::Number(lo), Value::Number(hi)]))
            }
        }
        Value::Array(ends) => {
            Err(FieldError::new(path, format!("{given} has {} values; a range is [lo, hi]", ends.len())))
        }
        _ => scalar(integer, given, path, derived).map(Value::Number),
    }
}

/// One number of a number field: floats are stored as floats, integers must be whole.
fn scalar(integer: bool, given: &Value, path: &str, derived: bool) -> Result<Number, FieldError> {
    let or_auto = if derived { " or \"auto\"" } else { "" };
    let expected = if integer { "a whole number" } else { "a number" };
    match given {
        Value::Number(n) if integer => {
            if is_integer(n) {
                Ok(n.clone())
            } else {
                Err(FieldError::new(path, format!("{n} is not {expected}")))
            }
        }
        Value::Number(n) => n
            .as_f64()
            .and_then(Number::from_f64)
            .ok_or_else(|| FieldError::new(path, format!("{n} is not a finite number"))),
        Value::String(_) => {
            Err(FieldError::new(path, format!("{given} is a string; expected {expected}{or_auto}")))
        }
        _ => Err(FieldError::new(path, format!("{given} is {}; expected {expected}{or_auto}", kind(given)))),
    }
}

/// An integer number as `i128` (every JSON integer fits).
pub fn as_i128(n: &Number) -> i128 {
    n.as_u64().map(i128::from).or_else(|| n.as_i64().map(i128::from)).unwrap_or(0)
}

/// The unknown-field error, naming the nearest valid name and all of them.
fn unknown_field(at: &str, key: &str, parent: &str, fields: &Map<String, Value>) -> FieldError {
    let names: Vec<&str> = fields.keys().map(String::as_str).collect();
    let nearest = names
        .iter()
        .map(|name| (edit_distance(key, name), *name))
        .min()
        .filter(|&(d, name)| d <= 2.max(name.len() / 3))
        .map(|(_, name)| format!(" (did you mean {name}?)"))
        .unwrap_or_default();
    let owner = if parent.is_empty() { "the settings are".to_string() } else { format!("{parent} has") };
    FieldError::new(at, format!("unknown field{nearest}; {owner}: {}", names.join(", ")))
}

/// Levenshtein distance between two ASCII-ish names (by chars).
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diagonal = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let substitute = diagonal + usize::from(ca != cb);
            diagonal = row[j + 1];
            row[j + 1] = substitute.min(row[j] + 1).min(row[j + 1] + 1);
        }
    }
    row[b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn never(_: &str) -> bool {
        false
    }

    #[test]
    fn edit_distance_counts_single_character_edits() {
        assert_eq!(edit_distance("kitten", "sitting"), 3);
        assert_eq!(edit_distance("", "abc"), 3);
        assert_eq!(edit_distance("read_nois_dn", "read_noise_dn"), 1);
        assert_eq!(edit_distance("same", "same"), 0);
    }

    #[test]
    fn merge_keeps_unspecified_fields_and_types_each_value() {
        let base = json!({"a": 1, "b": 0.5, "o": {"x": true, "y": "s"}, "v": [1.0, 2.0], "n": null});
        let given = json!({"b": 2, "o": {"y": "t"}, "v": [[0.5, 1.5], 3]});
        let merged = merge(&base, &given, "", &never).unwrap();
        assert_eq!(
            merged,
            json!({"a": 1, "b": 2.0, "o": {"x": true, "y": "t"}, "v": [[0.5, 1.5], 3.0], "n": null})
        );
        // Equal ends collapse to the number; integer fields stay integers.
        assert_eq!(merge(&base, &json!({"a": [4, 4]}), "", &never).unwrap()["a"], json!(4));
        let e = merge(&base, &json!({"a": 1.5}), "", &never).unwrap_err();
        assert_eq!((e.path.as_str(), e.msg.as_str()), ("a", "1.5 is not a whole number"));
        let e = merge(&base, &json!({"o": {"x": [true, false]}}), "", &never).unwrap_err();
        assert_eq!(e.path, "o.x");
        assert!(e.msg.contains("cannot be a range"), "{}", e.msg);
        let e = merge(&base, &json!({"v": [1.0]}), "", &never).unwrap_err();
        assert_eq!((e.path.as_str(), e.msg.as_str()), ("v", "has 1 values; expected 2"));
        let e = merge(&base, &json!({"b": [2.0, 1.0]}), "", &never).unwrap_err();
        assert_eq!((e.path.as_str(), e.msg.as_str()), ("b", "the range [2.0, 1.0] has lo > hi"));
        let e = merge(&base, &json!({"o": {"zzzz": 1}}), "", &never).unwrap_err();
        assert_eq!(e.path, "o.zzzz");
        assert!(e.msg.starts_with("unknown field; o has: x, y"), "{}", e.msg);
        // "auto" only where the field is derived.
        let derived = |p: &str| p == "a";
        assert_eq!(merge(&base, &json!({"a": "auto"}), "", &derived).unwrap()["a"], json!("auto"));
        let e = merge(&base, &json!({"b": "auto"}), "", &derived).unwrap_err();
        assert_eq!(e.msg, "\"auto\" is a string; expected a number");
    }

    #[test]
    fn overlay_merges_objects_and_replaces_the_rest() {
        let mut under = json!({"a": 1, "o": {"x": 1, "y": 2}, "v": [1, 2]});
        overlay(&mut under, &json!({"o": {"y": 3, "z": 4}, "v": [5, 6, 7]}));
        assert_eq!(under, json!({"a": 1, "o": {"x": 1, "y": 3, "z": 4}, "v": [5, 6, 7]}));
        assert_eq!(get(&under, "o.z"), Some(&json!(4)));
        set(&mut under, "o.x", json!("s"));
        assert_eq!(under["o"]["x"], json!("s"));
    }
}
