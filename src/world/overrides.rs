//! `--set field=value`: overriding any world field by its dotted path
//! (`supervisor.replan_period`, `obstacles[2].radius`,
//! `robot.footprint.length`) before the world is parsed and validated like
//! the file itself.
//!
//! The override edits the TOML document in place (toml_edit keeps every
//! other line where it was), so parse and validation errors still point at
//! the right lines, and a recording attaches the world as it was run.

use std::fmt;
use std::str::FromStr;

use toml_edit::{DocumentMut, InlineTable, Item, Table, TableLike, Value};

use super::WorldError;

/// One override: a dotted field path and its new value, TOML-typed.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Override {
    /// Dotted field path, with `[i]` for array elements.
    pub field: String,
    /// The value as written: a TOML value (`0.2`, `true`, `[1, 2]`,
    /// `"text"`), or else taken as a string.
    pub value: String,
}

impl fmt::Display for Override {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}={}", self.field, self.value)
    }
}

impl FromStr for Override {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        let (field, value) = s
            .split_once('=')
            .ok_or_else(|| format!("`{s}` is not FIELD=VALUE"))?;
        let field = field.trim();
        if field.is_empty() {
            return Err(format!("`{s}` names no field"));
        }
        Ok(Override {
            field: field.to_string(),
            value: value.trim().to_string(),
        })
    }
}

/// One step of a dotted field path: a key or a list index.
pub(super) enum Segment<'a> {
    Key(&'a str),
    Index(usize),
}

/// `robot.footprint.length`, `path.waypoints[3][1]`: the segments, or why
/// the path is malformed. Overrides and validation's line lookup share it.
pub(super) fn segments(field: &str) -> Result<Vec<Segment<'_>>, String> {
    let mut out = Vec::new();
    for part in field.split('.') {
        let (key, mut rest) = part.split_at(part.find('[').unwrap_or(part.len()));
        if key.is_empty() {
            return Err(format!("`{field}` has an empty key"));
        }
        out.push(Segment::Key(key));
        while !rest.is_empty() {
            let close = rest
                .find(']')
                .ok_or_else(|| format!("`{field}` has an unclosed `[`"))?;
            let index = rest[1..close]
                .parse()
                .map_err(|_| format!("`{field}`: `{}` is not an index", &rest[1..close]))?;
            out.push(Segment::Index(index));
            rest = &rest[close + 1..];
            if !rest.is_empty() && !rest.starts_with('[') {
                return Err(format!("`{field}`: unexpected `{rest}`"));
            }
        }
    }
    Ok(out)
}

/// The value as TOML, or as a string when it does not parse as one.
fn typed(value: &str) -> Value {
    format!("v = {value}")
        .parse::<DocumentMut>()
        .ok()
        .and_then(|d| d.get("v").and_then(Item::as_value).cloned())
        .unwrap_or_else(|| Value::from(value))
}

fn join(walked: &str, segment: &Segment) -> String {
    match segment {
        Segment::Key(k) if walked.is_empty() => k.to_string(),
        Segment::Key(k) => format!("{walked}.{k}"),
        Segment::Index(i) => format!("{walked}[{i}]"),
    }
}

/// Sets `value` at `path` below `table`; `walked` is the path so far, for
/// messages.
fn set_in_table(
    table: &mut dyn TableLike,
    path: &[Segment],
    walked: &str,
    value: &Value,
    over: Over,
) -> Result<(), String> {
    let Some((Segment::Key(key), rest)) = path.split_first() else {
        return Err(format!("`{walked}` is a table: name a key below it"));
    };
    if table.get(key).is_none() {
        // A missing field, or a missing table on the way to one (as an
        // inline table, which fits regular and inline parents alike).
        let fresh = if rest.is_empty() {
            value.clone()
        } else {
            Value::InlineTable(InlineTable::new())
        };
        table.insert(key, Item::Value(fresh));
    }
    let item = table.get_mut(key).expect("present or just inserted");
    set_in_item(item, rest, &join(walked, &Segment::Key(key)), value, over)
}

fn set_in_item(
    item: &mut Item,
    path: &[Segment],
    walked: &str,
    value: &Value,
    over: Over,
) -> Result<(), String> {
    let Some((first, rest)) = path.split_first() else {
        let inline = item.is_inline_table() && over == Over::InlineTables;
        if item.is_table() || item.is_array_of_tables() || (item.is_inline_table() && !inline) {
            return Err(format!("`{walked}` is a table, not a value"));
        }
        return match item.as_value_mut() {
            Some(v) => set_in_value(v, &[], walked, value, over),
            None => {
                *item = Item::Value(value.clone());
                Ok(())
            }
        };
    };
    match first {
        Segment::Key(_) => match item.as_table_like_mut() {
            Some(table) => set_in_table(table, path, walked, value, over),
            None => Err(format!("`{walked}` is not a table")),
        },
        Segment::Index(i) => {
            let here = join(walked, first);
            if let Some(tables) = item.as_array_of_tables_mut() {
                let len = tables.len();
                let table = tables
                    .get_mut(*i)
                    .ok_or_else(|| format!("`{walked}` has {len} elements, no [{i}]"))?;
                return set_in_table(table, rest, &here, value, over);
            }
            match item.as_value_mut() {
                Some(v) => set_in_value(v, path, walked, value, over),
                None => Err(format!("`{walked}` is not an array")),
            }
        }
    }
}

/// Sets `value` at `path` below a value: an array element, or a key of an
/// inline table, at any depth (`path.waypoints[3][1]`).
fn set_in_value(
    target: &mut Value,
    path: &[Segment],
    walked: &str,
    value: &Value,
    over: Over,
) -> Result<(), String> {
    let Some((first, rest)) = path.split_first() else {
        // Keep the field's comment (`mass = 20.0  # kg`).
        let decor = target.decor().clone();
        *target = value.clone();
        *target.decor_mut() = decor;
        return Ok(());
    };
    match first {
        Segment::Key(_) => match target.as_inline_table_mut() {
            Some(table) => set_in_table(table, path, walked, value, over),
            None => Err(format!("`{walked}` is not a table")),
        },
        Segment::Index(i) => {
            let Some(array) = target.as_array_mut() else {
                return Err(format!("`{walked}` is not an array"));
            };
            let len = array.len();
            let element = array
                .get_mut(*i)
                .ok_or_else(|| format!("`{walked}` has {len} elements, no [{i}]"))?;
            set_in_value(element, rest, &join(walked, first), value, over)
        }
    }
}

fn set(root: &mut Table, o: &Override) -> Result<(), String> {
    set_value(root, &o.field, &typed(&o.value), Over::Values)
}

/// What a value may replace.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(super) enum Over {
    /// Only values: an override refuses to turn a table into a value.
    Values,
    /// Inline tables too: a drawn value replaces its distribution.
    InlineTables,
}

/// Sets `value` at the dotted `field` below `root`: what an override and a
/// drawn distribution do.
pub(super) fn set_value(
    root: &mut Table,
    field: &str,
    value: &Value,
    over: Over,
) -> Result<(), String> {
    let path = segments(field)?;
    set_in_table(root, &path, "", value, over)
}

/// `text` with every override applied, in order. `file` names the world in
/// errors.
pub fn apply(text: &str, file: &str, overrides: &[Override]) -> Result<String, WorldError> {
    if overrides.is_empty() {
        return Ok(text.to_string());
    }
    let mut doc = document(text, file)?;
    for o in overrides {
        set(doc.as_table_mut(), o).map_err(|reason| WorldError::Override {
            file: file.to_string(),
            set: o.to_string(),
            reason,
        })?;
    }
    Ok(doc.to_string())
}

/// `text` without the key `table.key` (e.g. `criteria.max_failure_rate`),
/// its comments kept; unchanged when it has none.
pub fn remove(text: &str, file: &str, field: &str) -> Result<String, WorldError> {
    let mut doc = document(text, file)?;
    if let Some((table, key)) = field.split_once('.') {
        if let Some(t) = doc.get_mut(table).and_then(|t| t.as_table_like_mut()) {
            t.remove(key);
        }
    }
    Ok(doc.to_string())
}

fn document(text: &str, file: &str) -> Result<DocumentMut, WorldError> {
    text.parse().map_err(|e: toml_edit::TomlError| {
        let (line, column) = e
            .span()
            .map_or((1, 1), |s| super::line_column(text, s.start));
        WorldError::Syntax {
            file: file.to_string(),
            line,
            column,
            context: String::new(),
            message: e.message().to_string(),
        }
    })
}

/// How a world with overrides is named in errors and results:
/// `worlds/x.toml (with --set a=1 --set b=2)`.
pub fn label(file: &str, overrides: &[Override]) -> String {
    if overrides.is_empty() {
        return file.to_string();
    }
    let sets: Vec<String> = overrides.iter().map(|o| format!("--set {o}")).collect();
    format!("{file} (with {})", sets.join(" "))
}
