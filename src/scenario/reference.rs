//! The scenario-key reference (`docs/scenario-keys.md`): every key of the scenario file with
//! its type, default, unit, allowed range and meaning, read from the JSON Schema that
//! [`super::schema`] derives from the scenario types. [`gaps`] names each key the types leave
//! without a meaning (doc comment) or, for a number, without a unit.

use serde_json::Value;

use super::schema::{non_null, table_of};

/// Where the committed reference sits in the repository.
pub const REFERENCE_FILE: &str = "docs/scenario-keys.md";

/// One key of the scenario file.
#[derive(Debug, Clone, PartialEq)]
pub struct Entry {
    /// Dotted: `time.control_period_s`.
    pub key: String,
    /// `number`, `integer`, `string`, `array of 2 numbers`, `one of "a", "b"`, …
    pub kind: String,
    /// As TOML writes it, `required`, or `none` (left out).
    pub default: String,
    pub unit: Option<&'static str>,
    /// `[1, 30]`, `(0, ∞)`, or empty.
    pub range: String,
    /// The doc comment, on one line; empty when the types give none.
    pub meaning: String,
    /// A number, or an array of numbers: it needs a unit.
    pub numeric: bool,
}

/// A table of the scenario file and its keys (the top level has the empty name).
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    pub name: String,
    /// An array of tables (`[[plant.friction_patches]]`).
    pub array: bool,
    pub meaning: String,
    pub keys: Vec<Entry>,
}

/// Every table of `schema` (as [`super::schema::scenario_schema`] gives it), in key order,
/// each with the keys that hold values.
pub fn tables(schema: &Value) -> Vec<Table> {
    let mut out = Vec::new();
    walk(schema, "", false, "", None, &mut out);
    out
}

fn walk(
    table: &Value,
    name: &str,
    array: bool,
    meaning: &str,
    inherited_default: Option<&Value>,
    out: &mut Vec<Table>,
) {
    let Some(Value::Object(properties)) = table.get("properties") else {
        return;
    };
    let required: Vec<&str> = table
        .get("required")
        .and_then(Value::as_array)
        .map(|r| r.iter().filter_map(Value::as_str).collect())
        .unwrap_or_default();
    let at = out.len();
    out.push(Table {
        name: name.to_string(),
        array,
        meaning: one_line(meaning),
        keys: Vec::new(),
    });
    for (field, property) in properties {
        let key = if name.is_empty() {
            field.clone()
        } else {
            format!("{name}.{field}")
        };
        let default = property
            .get("default")
            .or_else(|| inherited_default.and_then(|d| d.get(field)));
        let description = property
            .get("description")
            .and_then(Value::as_str)
            .unwrap_or("");
        if let Some((sub, is_array)) = table_of(property) {
            let default = if is_array { None } else { default };
            walk(sub, &key, is_array, description, default, out);
            continue;
        }
        let entry = entry(&key, property, default, required.contains(&field.as_str()));
        out[at].keys.push(entry);
    }
}

fn entry(key: &str, property: &Value, default: Option<&Value>, required: bool) -> Entry {
    let p = non_null(property);
    let description = property
        .get("description")
        .or_else(|| p.get("description"))
        .and_then(Value::as_str)
        .unwrap_or("");
    let (kind, numeric, choices) = kind_of(p);
    let mut meaning = one_line(description);
    if !choices.is_empty() {
        let listed: Vec<String> = choices
            .iter()
            .map(|(value, doc)| format!("`{value}`: {}", one_line(doc)))
            .collect();
        if !meaning.is_empty() {
            meaning.push(' ');
        }
        meaning.push_str(&listed.join("; "));
    }
    let bounds = p
        .get("items")
        .filter(|_| p.get("type") == Some(&Value::from("array")))
        .map(non_null)
        .unwrap_or(p);
    Entry {
        key: key.to_string(),
        kind,
        default: if required {
            "required".into()
        } else {
            default.map_or("none".into(), toml_text)
        },
        unit: super::units::of(key).filter(|_| numeric),
        range: range_text(bounds),
        meaning,
        numeric,
    }
}

/// The type as a reader names it, whether it is numeric, and the allowed values of a choice
/// with the doc of each.
fn kind_of(p: &Value) -> (String, bool, Vec<(String, String)>) {
    let choices = choices(p);
    if !choices.is_empty() {
        let values: Vec<String> = choices.iter().map(|(v, _)| format!("`{v}`")).collect();
        let documented = choices.iter().any(|(_, doc)| !doc.is_empty());
        let kept = if documented { choices } else { Vec::new() };
        return (format!("one of {}", values.join(", ")), false, kept);
    }
    let ty = type_name(p);
    match ty.as_str() {
        "number" | "integer" => (ty, true, Vec::new()),
        "array" => {
            let items = p.get("items").map(non_null).unwrap_or(&Value::Null);
            let item_choices = self::choices(items);
            let (item, numeric) = if item_choices.is_empty() {
                let t = type_name(items);
                let numeric = t == "number" || t == "integer";
                (format!("{t}s"), numeric)
            } else {
                let values: Vec<String> =
                    item_choices.iter().map(|(v, _)| format!("`{v}`")).collect();
                (values.join(", "), false)
            };
            let fixed = match (p.get("minItems"), p.get("maxItems")) {
                (Some(a), Some(b)) if a == b => format!("{a} "),
                _ => String::new(),
            };
            (format!("array of {fixed}{item}"), numeric, Vec::new())
        }
        _ => (ty, false, Vec::new()),
    }
}

/// `number`, `string`, …: the schema's type, without `null`.
fn type_name(p: &Value) -> String {
    match p.get("type") {
        Some(Value::String(t)) => t.clone(),
        Some(Value::Array(ts)) => ts
            .iter()
            .filter_map(Value::as_str)
            .find(|t| *t != "null")
            .unwrap_or("null")
            .to_string(),
        _ => "value".into(),
    }
}

/// The values a choice allows (`enum`, or `oneOf` of `const`s with their docs).
fn choices(p: &Value) -> Vec<(String, String)> {
    if let Some(values) = p.get("enum").and_then(Value::as_array) {
        return values
            .iter()
            .filter(|v| !v.is_null())
            .map(|v| (toml_text(v), String::new()))
            .collect();
    }
    let Some(variants) = p.get("oneOf").and_then(Value::as_array) else {
        return Vec::new();
    };
    let mut out = Vec::new();
    for v in variants {
        let doc = v.get("description").and_then(Value::as_str).unwrap_or("");
        if let Some(c) = v.get("const") {
            out.push((toml_text(c), doc.to_string()));
        } else if let Some(values) = v.get("enum").and_then(Value::as_array) {
            out.extend(values.iter().map(|c| (toml_text(c), doc.to_string())));
        } else {
            return Vec::new();
        }
    }
    out
}

/// `[lo, hi]` from the schema's bounds, or empty.
fn range_text(p: &Value) -> String {
    let num = |k: &str| p.get(k).and_then(Value::as_f64);
    let lo = match (num("minimum"), num("exclusiveMinimum")) {
        (Some(v), _) => Some(format!("[{}", short(v))),
        (None, Some(v)) => Some(format!("({}", short(v))),
        (None, None) => None,
    };
    let hi = match (num("maximum"), num("exclusiveMaximum")) {
        (Some(v), _) => Some(format!("{}]", short(v))),
        (None, Some(v)) => Some(format!("{})", short(v))),
        (None, None) => None,
    };
    match (lo, hi) {
        (None, None) => String::new(),
        (lo, hi) => format!(
            "{}, {}",
            lo.unwrap_or_else(|| "(−∞".into()),
            hi.unwrap_or_else(|| "∞)".into())
        ),
    }
}

/// A number as a person reads it: `1e-4`, `0.01`, `3600`.
fn short(v: f64) -> String {
    if v != 0.0 && !(1e-3..1e6).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// A value as TOML writes it.
fn toml_text(v: &Value) -> String {
    match v {
        Value::Null => "none".into(),
        Value::String(s) => format!("\"{s}\""),
        Value::Number(n) => n
            .as_f64()
            .filter(|_| n.is_f64())
            .map_or(n.to_string(), short),
        Value::Array(items) => {
            let items: Vec<String> = items.iter().map(toml_text).collect();
            format!("[{}]", items.join(", "))
        }
        Value::Object(map) if map.is_empty() => "{}".into(),
        other => other.to_string(),
    }
}

/// A doc comment on one line, its intra-doc links (``[`x`]``) as plain code.
fn one_line(text: &str) -> String {
    let joined = text.split_whitespace().collect::<Vec<_>>().join(" ");
    let mut out = String::with_capacity(joined.len());
    let mut chars = joined.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '[' if chars.peek() == Some(&'`') => {}
            ']' if out.ends_with('`') && chars.peek() != Some(&'(') => {}
            _ => out.push(c),
        }
    }
    out
}

/// Each key that lacks what the reference must say: a meaning, and a unit for a number.
pub fn gaps(tables: &[Table]) -> Vec<String> {
    let mut out = Vec::new();
    for entry in tables.iter().flat_map(|t| &t.keys) {
        if entry.meaning.is_empty() {
            out.push(format!(
                "{}: no meaning; give its field a doc comment",
                entry.key
            ));
        }
        if entry.numeric && entry.unit.is_none() {
            out.push(format!(
                "{}: a number without a unit; end its name with one (scenario::units::SUFFIXES) \
                 or list it in scenario::units::NAMED",
                entry.key
            ));
        }
    }
    out
}

/// The reference as Markdown.
pub fn to_markdown(tables: &[Table]) -> String {
    let mut out = String::new();
    out.push_str(
        "# Scenario keys\n\n\
         Every key of the scenario file, generated from the scenario types (`src/scenario/` \
         and the tables they embed) by\n\n    \
         firetwin reference scenario --markdown docs/scenario-keys.md\n\n\
         Do not edit it by hand: a test fails when it differs from what the binary writes. \
         The meanings are the fields' doc comments; the units come from the key names \
         (`scenario::units`); the ranges are those of the type (a count ≥ 0, a number > 0) \
         and of the scenario's own checks (`scenario::validate::RANGES`). Keys without a \
         range here are checked by the layer they configure (the plant, the camera, the \
         gains, the fire calibrations), which names the key and its bound when it refuses a \
         value. A default of `none` means the key is unset unless given (its meaning says \
         what is used then); a `required` key has no default. How the keys fit together, \
         with examples: [scenario-file.md](scenario-file.md). The same facts as a JSON \
         Schema, for editors: `schema/scenario.schema.json`.\n",
    );
    for table in tables {
        let heading = match (table.name.as_str(), table.array) {
            ("", _) => "Top level".to_string(),
            (name, true) => format!("`[[{name}]]`"),
            (name, false) => format!("`[{name}]`"),
        };
        out.push_str(&format!("\n## {heading}\n\n"));
        if !table.meaning.is_empty() {
            out.push_str(&format!("{}\n\n", table.meaning));
        }
        if table.keys.is_empty() {
            out.push_str("Its keys are in the tables below.\n");
            continue;
        }
        out.push_str("| key | type | default | unit | range | meaning |\n");
        out.push_str("|---|---|---|---|---|---|\n");
        for e in &table.keys {
            let cells = [
                format!("`{}`", e.key),
                e.kind.clone(),
                e.default.clone(),
                e.unit.unwrap_or("").to_string(),
                e.range.clone(),
                e.meaning.clone(),
            ];
            let cells: Vec<String> = cells.iter().map(|c| c.replace('|', "\\|")).collect();
            out.push_str(&format!("| {} |\n", cells.join(" | ")));
        }
    }
    out
}
