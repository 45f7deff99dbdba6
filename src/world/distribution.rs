//! Parameter distributions in world files.
//!
//! Any numeric field, and any element of a list (a waypoint coordinate, an
//! impulse component), may be a distribution instead of a value:
//!
//! ```toml
//! mass = { uniform = [15.0, 25.0] }                        # kg
//! tyre_friction = { normal = { mean = 0.8, std = 0.1, min = 0.5, max = 1.1 } }
//! impulse = [0.0, { uniform = [4.0, 14.0], nominal = 8.0 }] # N·s
//! kind = { choice = ["mtc", "trapezoid"] }
//! ```
//!
//! - `uniform = [a, b]`: `a < b`; nominal `(a + b) / 2`.
//! - `normal = { mean, std, min?, max? }`: `std > 0`, truncated to
//!   `[min, max]` when given; nominal `mean`.
//! - `choice = [x, ...]`: one of the values, equally likely; nominal the
//!   first.
//! - `nominal = v` sets the nominal value, the point the falsifier starts
//!   from and shrinks back to.
//!
//! Every distribution is a map from a quantile `u ∈ (0, 1)` to a value
//! ([`Distribution::quantile`]), so seeded sampling and the falsifier's
//! search share one parameterisation. A seed samples distribution `k`
//! from its own ChaCha8 stream, keyed by the FNV-1a hash of its field path
//! (`stream_of`): the same seed always gives the same world, and adding
//! a distribution elsewhere in the file does not change the others' draws.
//!
//! This module is pure: text in, text and numbers out.

use rand::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use statrs::distribution::{ContinuousCDF, Normal};
use toml_edit::{DocumentMut, Item, TableLike, Value};

/// The smallest quantile a draw reaches: draws are `(k + ½) / 2⁵²` for a
/// 52-bit `k`, symmetric about ½ and exact in `f64`.
pub const QUANTILE_MIN: f64 = 0.5 / (1u64 << 52) as f64;
/// The largest quantile a draw reaches, `1 − QUANTILE_MIN` exactly.
pub const QUANTILE_MAX: f64 = 1.0 - QUANTILE_MIN;

/// The quantile of 64 random bits: their top 52, centred in their cell.
pub fn quantile_of_bits(bits: u64) -> f64 {
    ((bits >> 12) as f64 + 0.5) / (1u64 << 52) as f64
}

/// A distribution of one field.
#[derive(Clone, Debug)]
pub enum Distribution {
    /// Equally likely over `[low, high]`.
    Uniform {
        /// Lower end.
        low: f64,
        /// Upper end.
        high: f64,
    },
    /// Gaussian, truncated to `[min, max]` where given.
    Normal {
        /// Mean.
        mean: f64,
        /// Standard deviation, > 0.
        std: f64,
        /// Lower truncation.
        min: Option<f64>,
        /// Upper truncation.
        max: Option<f64>,
    },
    /// One of these values, equally likely.
    Choice(Vec<Value>),
}

/// A distributed field of a world file.
#[derive(Clone, Debug)]
pub struct Parameter {
    /// Dotted field path, as `--set` takes it: `robot.mass`,
    /// `disturbances[1].impulse[1]`.
    pub field: String,
    /// What it is drawn from.
    pub distribution: Distribution,
    /// Its nominal quantile.
    pub nominal: f64,
    /// The distribution as written, for messages.
    pub written: String,
}

/// A field's value in one world of the space.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Sampled {
    /// Dotted field path.
    pub field: String,
    /// The value: a number, or a choice's value as text.
    pub value: SampledValue,
    /// Its quantile in the field's distribution, in `(0, 1)`.
    pub quantile: f64,
}

/// The value of a [`Sampled`] field.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum SampledValue {
    /// A number (uniform, normal, or a numeric choice).
    Number(f64),
    /// A choice's string, or any other TOML value as written.
    Text(String),
}

impl std::fmt::Display for SampledValue {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SampledValue::Number(x) => write!(f, "{x}"),
            SampledValue::Text(t) => write!(f, "{t}"),
        }
    }
}

/// Why a distribution is refused: the field and the reason (the caller
/// adds the file and line).
#[derive(Clone, Debug, PartialEq)]
pub struct ShapeError {
    /// Dotted field path.
    pub field: String,
    /// The distribution as written.
    pub written: String,
    /// Why.
    pub reason: String,
}

impl Distribution {
    /// The value at quantile `u ∈ (0, 1)`.
    pub fn quantile(&self, u: f64) -> Value {
        let u = u.clamp(QUANTILE_MIN, QUANTILE_MAX);
        match self {
            Distribution::Uniform { low, high } => Value::from(low + u * (high - low)),
            Distribution::Normal { .. } => Value::from(self.normal_quantile(u)),
            Distribution::Choice(options) => {
                let k = ((u * options.len() as f64) as usize).min(options.len() - 1);
                options[k].clone().decorated("", "")
            }
        }
    }

    /// The quantile of a numeric value (the inverse of
    /// [`Distribution::quantile`]); `None` for a choice.
    pub fn rank(&self, x: f64) -> Option<f64> {
        let u = match self {
            Distribution::Uniform { low, high } => (x - low) / (high - low),
            Distribution::Normal { .. } => {
                let (n, lo, hi) = self.truncation();
                (n.cdf(x) - lo) / (hi - lo)
            }
            Distribution::Choice(_) => return None,
        };
        Some(u.clamp(QUANTILE_MIN, QUANTILE_MAX))
    }

    /// The values at the ends of the support: where validation probes it.
    pub fn extremes(&self) -> Vec<Value> {
        match self {
            Distribution::Uniform { low, high } => vec![Value::from(*low), Value::from(*high)],
            Distribution::Normal { min, max, .. } => vec![
                Value::from(min.unwrap_or_else(|| self.normal_quantile(QUANTILE_MIN))),
                Value::from(max.unwrap_or_else(|| self.normal_quantile(QUANTILE_MAX))),
            ],
            Distribution::Choice(options) => options
                .iter()
                .map(|o| o.clone().decorated("", ""))
                .collect(),
        }
    }

    /// The standard normal of the mean and std, and the CDF at the
    /// truncation ends.
    fn truncation(&self) -> (Normal, f64, f64) {
        let Distribution::Normal {
            mean,
            std,
            min,
            max,
        } = *self
        else {
            unreachable!("only normals are truncated")
        };
        let n = Normal::new(mean, std).expect("std checked positive");
        let lo = min.map_or(0.0, |m| n.cdf(m));
        let hi = max.map_or(1.0, |m| n.cdf(m));
        (n, lo, hi)
    }

    fn normal_quantile(&self, u: f64) -> f64 {
        let (n, lo, hi) = self.truncation();
        let p = (lo + u * (hi - lo)).clamp(QUANTILE_MIN, QUANTILE_MAX);
        let x = n.inverse_cdf(p);
        match *self {
            Distribution::Normal { min, max, .. } => {
                x.clamp(min.unwrap_or(f64::MIN), max.unwrap_or(f64::MAX))
            }
            _ => x,
        }
    }
}

/// The numeric value of a TOML value, integers included.
fn number(v: &Value) -> Option<f64> {
    match v {
        Value::Float(f) => Some(*f.value()),
        Value::Integer(i) => Some(*i.value() as f64),
        _ => None,
    }
}

/// How a sampled TOML value is reported.
pub fn sampled_value(v: &Value) -> SampledValue {
    match (number(v), v) {
        (Some(x), _) => SampledValue::Number(x),
        (None, Value::String(s)) => SampledValue::Text(s.value().clone()),
        (None, other) => SampledValue::Text(other.to_string().trim().to_string()),
    }
}

/// The ChaCha8 stream of a field's draws: FNV-1a of its path.
pub(crate) fn stream_of(field: &str) -> u64 {
    field.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

/// The quantile a seed draws for `field`.
pub fn draw(seed: u64, field: &str) -> f64 {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(stream_of(field));
    quantile_of_bits(rng.next_u64())
}

const KEYS: [&str; 4] = ["uniform", "normal", "choice", "nominal"];

/// Whether an inline table is written as a distribution.
fn is_distribution(table: &dyn TableLike) -> bool {
    KEYS[..3].iter().any(|k| table.contains_key(k))
}

/// Every distribution in `doc`, in document order.
pub fn find(doc: &DocumentMut) -> Result<Vec<Parameter>, ShapeError> {
    let mut found = Vec::new();
    walk_table(doc.as_table(), "", &mut found)?;
    Ok(found)
}

fn join(walked: &str, key: &str) -> String {
    if walked.is_empty() {
        key.to_string()
    } else {
        format!("{walked}.{key}")
    }
}

fn walk_table(
    table: &dyn TableLike,
    walked: &str,
    found: &mut Vec<Parameter>,
) -> Result<(), ShapeError> {
    for (key, item) in table.iter() {
        walk_item(item, &join(walked, key), found)?;
    }
    Ok(())
}

fn walk_item(item: &Item, here: &str, found: &mut Vec<Parameter>) -> Result<(), ShapeError> {
    match item {
        Item::Table(t) => walk_table(t, here, found),
        Item::ArrayOfTables(tables) => tables
            .iter()
            .enumerate()
            .try_for_each(|(i, t)| walk_table(t, &format!("{here}[{i}]"), found)),
        Item::Value(v) => walk_value(v, here, found),
        Item::None => Ok(()),
    }
}

fn walk_value(value: &Value, here: &str, found: &mut Vec<Parameter>) -> Result<(), ShapeError> {
    match value {
        Value::InlineTable(t) if is_distribution(t) => {
            found.push(parameter(t, here)?);
            Ok(())
        }
        Value::InlineTable(t) => walk_table(t, here, found),
        Value::Array(a) => a
            .iter()
            .enumerate()
            .try_for_each(|(i, v)| walk_value(v, &format!("{here}[{i}]"), found)),
        _ => Ok(()),
    }
}

/// One distribution, checked.
fn parameter(table: &toml_edit::InlineTable, field: &str) -> Result<Parameter, ShapeError> {
    let written = Value::InlineTable(table.clone())
        .decorated("", "")
        .to_string();
    let refuse = |reason: String| ShapeError {
        field: field.to_string(),
        written: written.clone(),
        reason,
    };
    if let Some(key) = table.iter().map(|(k, _)| k).find(|k| !KEYS.contains(k)) {
        return Err(refuse(format!(
            "`{key}` is not a distribution key (uniform, normal, choice, nominal)"
        )));
    }
    let kinds: Vec<&str> = KEYS[..3]
        .iter()
        .copied()
        .filter(|k| table.contains_key(k))
        .collect();
    if kinds.len() > 1 {
        return Err(refuse(format!("names both {} and {}", kinds[0], kinds[1])));
    }
    let body = table.get(kinds[0]).expect("found above");
    let distribution = match kinds[0] {
        "uniform" => uniform(body),
        "normal" => normal(body),
        _ => choice(body),
    }
    .map_err(refuse)?;
    let nominal = nominal(&distribution, table.get("nominal")).map_err(refuse)?;
    Ok(Parameter {
        field: field.to_string(),
        distribution,
        nominal,
        written,
    })
}

fn finite(v: &Value, what: &str) -> Result<f64, String> {
    let x = number(v).ok_or_else(|| format!("{what} must be a number"))?;
    if x.is_finite() {
        Ok(x)
    } else {
        Err(format!("{what} must be finite"))
    }
}

fn uniform(body: &Value) -> Result<Distribution, String> {
    let ends = body
        .as_array()
        .filter(|a| a.len() == 2)
        .ok_or("uniform takes a range [low, high]")?;
    let low = finite(ends.get(0).expect("two"), "the range's low end")?;
    let high = finite(ends.get(1).expect("two"), "the range's high end")?;
    if low == high {
        return Err(format!("the range [{low}, {high}] is empty"));
    }
    if low > high {
        return Err(format!("the range [{low}, {high}] is reversed"));
    }
    Ok(Distribution::Uniform { low, high })
}

fn normal(body: &Value) -> Result<Distribution, String> {
    let t = body
        .as_inline_table()
        .ok_or("normal takes { mean, std, min?, max? }")?;
    if let Some(key) = t
        .iter()
        .map(|(k, _)| k)
        .find(|k| !["mean", "std", "min", "max"].contains(k))
    {
        return Err(format!("normal has no key `{key}` (mean, std, min, max)"));
    }
    let get = |key: &str| t.get(key).map(|v| finite(v, key)).transpose();
    let mean = get("mean")?.ok_or("normal needs a mean")?;
    let std = get("std")?.ok_or("normal needs a std")?;
    if std < 0.0 {
        return Err(format!("std = {std} is negative"));
    }
    if std == 0.0 {
        return Err("std = 0 is no spread: write the value itself".into());
    }
    let (min, max) = (get("min")?, get("max")?);
    if let (Some(lo), Some(hi)) = (min, max) {
        if lo >= hi {
            return Err(format!("the truncation [{lo}, {hi}] is empty or reversed"));
        }
    }
    if min.is_some_and(|lo| mean < lo) || max.is_some_and(|hi| mean > hi) {
        return Err(format!("the mean {mean} lies outside its truncation"));
    }
    Ok(Distribution::Normal {
        mean,
        std,
        min,
        max,
    })
}

fn choice(body: &Value) -> Result<Distribution, String> {
    let options = body
        .as_array()
        .filter(|a| !a.is_empty())
        .ok_or("choice takes a non-empty list of values")?;
    Ok(Distribution::Choice(options.iter().cloned().collect()))
}

/// The nominal quantile: `nominal = v` when given (inside the support),
/// else the midpoint, the mean or the first choice.
fn nominal(d: &Distribution, given: Option<&Value>) -> Result<f64, String> {
    if let Distribution::Choice(options) = d {
        let k = match given {
            None => 0,
            Some(v) => options
                .iter()
                .position(|o| o.to_string().trim() == v.to_string().trim())
                .ok_or_else(|| format!("nominal = {} is not one of the choices", v))?,
        };
        return Ok((k as f64 + 0.5) / options.len() as f64);
    }
    let x = match (given, d) {
        (Some(v), _) => finite(v, "nominal")?,
        (None, Distribution::Uniform { low, high }) => 0.5 * (low + high),
        (None, Distribution::Normal { mean, .. }) => *mean,
        (None, Distribution::Choice(_)) => unreachable!("handled above"),
    };
    let inside = match *d {
        Distribution::Uniform { low, high } => (low..=high).contains(&x),
        Distribution::Normal { min, max, .. } => {
            min.is_none_or(|lo| x >= lo) && max.is_none_or(|hi| x <= hi)
        }
        Distribution::Choice(_) => true,
    };
    if !inside {
        return Err(format!("nominal = {x} lies outside the support"));
    }
    Ok(d.rank(x).expect("numeric"))
}

/// `text` with each parameter's field set to `values[k]`; the document
/// keeps every other byte, so lines stay where they were.
pub fn substitute(doc: &DocumentMut, parameters: &[Parameter], values: &[Value]) -> String {
    let mut doc = doc.clone();
    for (p, v) in parameters.iter().zip(values) {
        set(doc.as_table_mut(), &p.field, v);
    }
    doc.to_string()
}

/// Sets the value at a path [`find`] produced (so it exists).
fn set(root: &mut toml_edit::Table, field: &str, value: &Value) {
    use super::overrides::{set_value, Over};
    set_value(root, field, value, Over::InlineTables).expect("find makes paths that exist");
}
