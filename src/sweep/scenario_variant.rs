//! Variant scenarios: the user's scenario with swept values set by their TOML path and
//! `robot.urdf` made absolute. Edited with toml_edit, so the user's layout, comments and line
//! numbers survive and a message about a variant names the line of the user's file.

use std::path::Path;

use toml_edit::{DocumentMut, Item, Table, Value};

/// The user's scenario, parsed once.
#[derive(Debug, Clone)]
pub struct ScenarioTemplate {
    doc: DocumentMut,
}

impl ScenarioTemplate {
    pub fn parse(text: &str) -> Result<Self, String> {
        text.parse::<DocumentMut>()
            .map(|doc| Self { doc })
            .map_err(|e| e.to_string())
    }

    /// Names the powder file absolutely (`extinguisher.powder`), as the variants are written
    /// elsewhere than the user's scenario.
    pub fn with_powder(mut self, powder: &Path) -> Result<Self, String> {
        let text = powder
            .to_str()
            .ok_or_else(|| format!("the path {} is not UTF-8", powder.display()))?;
        set(
            &mut self.doc,
            &["extinguisher".into(), "powder".into()],
            Value::from(text),
        )?;
        Ok(self)
    }

    /// The scenario text with each `(path, value)` set, `robot.urdf` = `urdf` and, if given,
    /// `robot.slip_model` = `slip`.
    pub fn render(
        &self,
        values: &[(&[String], f64)],
        urdf: &Path,
        slip: Option<&Path>,
    ) -> Result<String, String> {
        let values: Vec<(&[String], Value)> = values.iter().map(|&(p, v)| (p, number(v))).collect();
        self.render_values(&values, urdf, slip)
    }

    /// [`Self::render`] with any TOML values (a string such as `fire.class`, not only
    /// numbers).
    pub fn render_values(
        &self,
        values: &[(&[String], Value)],
        urdf: &Path,
        slip: Option<&Path>,
    ) -> Result<String, String> {
        let mut doc = self.doc.clone();
        for (path, v) in values {
            set(&mut doc, path, v.clone())?;
        }
        set_robot_path(&mut doc, "urdf", urdf)?;
        if let Some(slip) = slip {
            set_robot_path(&mut doc, "slip_model", slip)?;
        }
        Ok(doc.to_string())
    }
}

/// Sets `robot.KEY` to a file path (which must be UTF-8 to be written into TOML).
fn set_robot_path(doc: &mut DocumentMut, key: &str, path: &Path) -> Result<(), String> {
    let text = path
        .to_str()
        .ok_or_else(|| format!("the path {} is not UTF-8", path.display()))?;
    set(doc, &["robot".into(), key.into()], Value::from(text))
}

/// Whole numbers are written as TOML integers: serde reads an integer into an f64 field, but
/// not a float into an integer one (`fire.rating`, `seed`).
pub fn number(v: f64) -> Value {
    if v.fract() == 0.0 && v.abs() < 2f64.powi(53) {
        Value::from(v as i64)
    } else {
        Value::from(v)
    }
}

/// Sets a value by dotted path, creating missing tables, keeping the old value's comments.
fn set(doc: &mut DocumentMut, path: &[String], value: Value) -> Result<(), String> {
    let (last, parents) = path.split_last().expect("a key has at least one part");
    let mut item: &mut Item = doc.as_item_mut();
    for (depth, part) in parents.iter().enumerate() {
        let table = item
            .as_table_like_mut()
            .ok_or_else(|| format!("{} is a value, not a table", path[..depth].join(".")))?;
        if !table.contains_key(part) {
            let mut t = Table::new();
            t.set_implicit(true);
            table.insert(part, Item::Table(t));
        }
        item = table.get_mut(part).expect("inserted above");
    }
    let table = item
        .as_table_like_mut()
        .ok_or_else(|| format!("{} is a value, not a table", parents.join(".")))?;
    match table.get_mut(last) {
        Some(Item::Value(old)) => {
            let decor = old.decor().clone();
            *old = value;
            *old.decor_mut() = decor;
        }
        Some(Item::None) | None => {
            table.insert(last, Item::Value(value));
        }
        Some(_) => return Err(format!("{} is a table, not a value", path.join("."))),
    }
    Ok(())
}
