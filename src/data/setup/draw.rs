//! The ranges of a setup: finding them and replacing each by one value, drawn from a
//! scene's seed or taken at an end or the middle of the range.
//!
//! A draw is uniform: integers in `[lo, hi]` inclusive, floats in `[lo, hi)`. Each range
//! has its own random stream, seeded from the scene's seed and a hash of the field's JSON
//! path, so a field's draw does not depend on which other fields are ranges or on their
//! order.

use super::tree::{as_i128, is_integer, join};
use crate::data::mix_seed;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use serde_json::{Number, Value};

/// Which value of every range to take.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Pick {
    /// `lo`.
    Lower,
    /// `hi`.
    Upper,
    /// The middle (rounded down for integers).
    Middle,
    /// A uniform draw from the scene seed.
    Draw(u64),
}

impl Pick {
    /// The value of the range `[lo, hi]` at `path`.
    fn value(self, path: &str, integer: bool, lo: &Number, hi: &Number) -> Value {
        if integer {
            let (lo, hi) = (as_i128(lo), as_i128(hi));
            let v = match self {
                Pick::Lower => lo,
                Pick::Upper => hi,
                Pick::Middle => lo + (hi - lo) / 2,
                Pick::Draw(seed) => stream(seed, path).random_range(lo..=hi),
            };
            return integer_value(v);
        }
        let (lo, hi) = (lo.as_f64().unwrap_or(0.0), hi.as_f64().unwrap_or(0.0));
        let v = match self {
            Pick::Lower => lo,
            Pick::Upper => hi,
            Pick::Middle => lo + (hi - lo) / 2.0,
            Pick::Draw(seed) => {
                let mut rng = stream(seed, path);
                // lo + (hi - lo)·u can round up to hi; draw again then (rarely needed).
                (0..64).map(|_| lo + (hi - lo) * rng.random::<f64>()).find(|&v| v < hi).unwrap_or(lo)
            }
        };
        Number::from_f64(v).map(Value::Number).unwrap_or(Value::Null)
    }
}

/// The tag that separates the setup's random streams from a scene's others.
const SETUP_STREAM: u64 = 0x7365_7475_7000;

/// The random stream of the range at `path` in the scene of `seed`.
fn stream(seed: u64, path: &str) -> StdRng {
    StdRng::seed_from_u64(mix_seed(mix_seed(seed, SETUP_STREAM), fnv1a(path.as_bytes())))
}

/// FNV-1a, 64 bits: a fixed hash of a field path (stable across builds and platforms).
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3))
}

/// An integer as a JSON number (unsigned when it can be).
fn integer_value(v: i128) -> Value {
    match (u64::try_from(v), i64::try_from(v)) {
        (Ok(u), _) => Value::from(u),
        (_, Ok(i)) => Value::from(i),
        _ => Value::Null,
    }
}

/// `tree` (a merged setup, typed by the complete settings `base`) with every range
/// replaced by its `pick` value.
pub fn pick(base: &Value, tree: &Value, how: Pick) -> Value {
    map_ranges(base, tree, "", &mut |path, integer, lo, hi| how.value(path, integer, lo, hi))
}

/// The JSON paths of the ranges of `tree`, in order.
pub fn range_paths(base: &Value, tree: &Value) -> Vec<String> {
    let mut paths = Vec::new();
    map_ranges(base, tree, "", &mut |path, _, lo, _| {
        paths.push(path.to_string());
        Value::Number(lo.clone())
    });
    paths
}

/// `tree` with every range (a two-number array where `base` holds a number) replaced by
/// `f(path, integer, lo, hi)`.
fn map_ranges(
    base: &Value,
    tree: &Value,
    path: &str,
    f: &mut dyn FnMut(&str, bool, &Number, &Number) -> Value,
) -> Value {
    match (base, tree) {
        (Value::Object(b), Value::Object(t)) => Value::Object(
            t.iter()
                .map(|(key, v)| {
                    let mapped = match b.get(key) {
                        Some(bv) => map_ranges(bv, v, &join(path, key), f),
                        None => v.clone(),
                    };
                    (key.clone(), mapped)
                })
                .collect(),
        ),
        (Value::Array(b), Value::Array(t)) if b.len() == t.len() => Value::Array(
            b.iter()
                .zip(t)
                .enumerate()
                .map(|(i, (bv, v))| map_ranges(bv, v, &format!("{path}[{i}]"), f))
                .collect(),
        ),
        (Value::Number(n), Value::Array(ends)) => match ends.as_slice() {
            [Value::Number(lo), Value::Number(hi)] => f(path, is_integer(n), lo, hi),
            _ => tree.clone(),
        },
        _ => tree.clone(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn picks_take_the_ends_the_middle_or_a_seeded_draw() {
        let base = json!({"n": 1, "x": 0.5, "v": [1.0, 2.0], "o": {"y": 3}});
        let tree = json!({"n": [2, 5], "x": [1.0, 2.0], "v": [[0.0, 4.0], 2.0], "o": {"y": 3}});
        assert_eq!(range_paths(&base, &tree), vec!["n", "v[0]", "x"]);
        assert_eq!(
            pick(&base, &tree, Pick::Lower),
            json!({"n": 2, "x": 1.0, "v": [0.0, 2.0], "o": {"y": 3}})
        );
        assert_eq!(
            pick(&base, &tree, Pick::Upper),
            json!({"n": 5, "x": 2.0, "v": [4.0, 2.0], "o": {"y": 3}})
        );
        assert_eq!(
            pick(&base, &tree, Pick::Middle),
            json!({"n": 3, "x": 1.5, "v": [2.0, 2.0], "o": {"y": 3}})
        );
        let a = pick(&base, &tree, Pick::Draw(7));
        assert_eq!(a, pick(&base, &tree, Pick::Draw(7)), "same seed, same values");
        assert_ne!(a, pick(&base, &tree, Pick::Draw(8)));
        // A field's draw is the same whether or not another field is a range.
        let alone = json!({"n": 1, "x": [1.0, 2.0], "v": [1.0, 2.0], "o": {"y": 3}});
        for seed in 0..20 {
            assert_eq!(pick(&base, &alone, Pick::Draw(seed))["x"], pick(&base, &tree, Pick::Draw(seed))["x"]);
        }
    }

    #[test]
    fn streams_differ_by_path_and_seed() {
        let draw = |seed, path: &str| stream(seed, path).random::<u64>();
        assert_ne!(draw(1, "width"), draw(1, "height"));
        assert_ne!(draw(1, "width"), draw(2, "width"));
        assert_eq!(fnv1a(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a(b"a"), 0xaf63_dc4c_8601_ec8c, "the published FNV-1a 64 test vector");
    }
}
