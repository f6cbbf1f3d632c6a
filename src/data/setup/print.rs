//! JSON text for people: one field per line, arrays of numbers (ranges, sizes) on one.

use serde_json::Value;

/// `value` as indented JSON text (two spaces), ending in a newline; arrays without
/// objects in them stay on one line (`"bin_inner_m": [[0.3, 0.8], 0.4]`).
pub fn pretty(value: &Value) -> String {
    let mut out = String::new();
    write(value, 0, &mut out);
    out.push('\n');
    out
}

fn write(value: &Value, indent: usize, out: &mut String) {
    let pad = |n: usize, out: &mut String| out.extend(std::iter::repeat_n(' ', n));
    match value {
        Value::Object(fields) if !fields.is_empty() => {
            out.push_str("{\n");
            for (i, (key, v)) in fields.iter().enumerate() {
                pad(indent + 2, out);
                out.push_str(&Value::String(key.clone()).to_string());
                out.push_str(": ");
                write(v, indent + 2, out);
                out.push_str(if i + 1 < fields.len() { ",\n" } else { "\n" });
            }
            pad(indent, out);
            out.push('}');
        }
        Value::Array(items) if items.iter().any(|v| v.is_object()) => {
            out.push_str("[\n");
            for (i, v) in items.iter().enumerate() {
                pad(indent + 2, out);
                write(v, indent + 2, out);
                out.push_str(if i + 1 < items.len() { ",\n" } else { "\n" });
            }
            pad(indent, out);
            out.push(']');
        }
        Value::Array(items) => {
            out.push('[');
            for (i, v) in items.iter().enumerate() {
                if i > 0 {
                    out.push_str(", ");
                }
                write(v, indent, out);
            }
            out.push(']');
        }
        scalar => out.push_str(&scalar.to_string()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn pretty_text_parses_back_and_keeps_number_arrays_on_one_line() {
        let v =
            json!({"a": [[0.3, 0.8], 0.4], "o": {"s": "x\"y", "e": {}, "n": null}, "l": [{"k": 1}], "z": []});
        let text = pretty(&v);
        assert_eq!(serde_json::from_str::<Value>(&text).unwrap(), v);
        assert!(text.contains("\"a\": [[0.3, 0.8], 0.4],\n"), "{text}");
        assert!(text.starts_with("{\n  \"a\"") && text.ends_with("}\n"), "{text}");
        assert!(text.contains("\n    \"s\": \"x\\\"y\""), "{text}");
        assert!(text.contains("\"l\": [\n    {\n      \"k\": 1\n    }\n  ]"), "{text}");
    }
}
