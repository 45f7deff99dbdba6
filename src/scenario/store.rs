//! A sweep's per-run table as Parquet, `OUT/runs.parquet`: one row per
//! run, which DuckDB, polars and pandas read with no converter, and a
//! directory of many sweeps is one glob for them
//! (`read_parquet('history/*/runs.parquet', union_by_name = true)`).
//!
//! The columns, every one nullable so that files of different sweeps union
//! by name:
//! - the run: `world`, `world_file`, `overrides` (space-separated
//!   `field=value`), `seed`, `case_index`, `case_id`, `verdict`
//!   (`PASS`, `EXPECTED_FAIL`, …), `as_expected`, `outcome`,
//!   `duration_s`, `failed_checks` (comma-separated), `error`, `mcap`,
//!   `world_sha256`, `seeded`;
//! - every figure `compare` knows, under its name there
//!   ([`FIGURES`](super::compare::FIGURES)), and `time_over_first_plan`;
//! - each check's margin, `margin_<check>` (`compare`'s `margin:<check>`);
//! - each drawn distribution field, `parameter_<dotted.field>` (a number,
//!   or the choice's text);
//! - where it comes from: `itersteer_version`, and the project's `commit`
//!   and `commit_time` (ISO 8601) where known.
//!
//! The bytes depend only on the results and the provenance: the same sweep
//! of the same commit writes the same file.

use std::sync::Arc;

use parquet::basic::{LogicalType, Repetition, Type as Physical};
use parquet::data_type::{BoolType, ByteArray, ByteArrayType, DoubleType, Int64Type};
use parquet::file::metadata::KeyValue;
use parquet::file::properties::WriterProperties;
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::types::Type;
use thiserror::Error;

use super::compare::FIGURES;
use super::results::SweepResults;
use super::sweep::CaseResult;
use crate::world::SampledValue;

/// The table's name and version, in the file's key-value metadata
/// (`itersteer.format`).
pub const FORMAT: &str = "itersteer.runs/1";

/// Where a sweep's results come from.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Provenance {
    /// itersteer's version, e.g. `0.1.0`.
    pub version: String,
    /// The project's git commit, in hex; `None` when unknown.
    pub commit: Option<String>,
    /// That commit's time, ISO 8601; `None` when unknown.
    pub commit_time: Option<String>,
}

impl Provenance {
    /// This build's version, and no commit.
    pub fn this_version() -> Self {
        Provenance {
            version: env!("CARGO_PKG_VERSION").to_string(),
            commit: None,
            commit_time: None,
        }
    }
}

/// Why the table could not be written.
#[derive(Debug, Error)]
#[error("runs.parquet: {0}")]
pub struct StoreError(#[from] parquet::errors::ParquetError);

/// One column's values, a row per run.
enum Values {
    Text(Vec<Option<String>>),
    Integer(Vec<Option<i64>>),
    Real(Vec<Option<f64>>),
    Flag(Vec<Option<bool>>),
}

struct Column {
    name: String,
    values: Values,
}

impl Column {
    fn text(name: &str, cases: &[CaseResult], of: impl Fn(&CaseResult) -> Option<String>) -> Self {
        let values = Values::Text(cases.iter().map(of).collect());
        Column::named(name, values)
    }

    fn real(name: &str, cases: &[CaseResult], of: impl Fn(&CaseResult) -> Option<f64>) -> Self {
        Column::named(name, Values::Real(cases.iter().map(of).collect()))
    }

    fn integer(name: &str, cases: &[CaseResult], of: impl Fn(&CaseResult) -> Option<i64>) -> Self {
        Column::named(name, Values::Integer(cases.iter().map(of).collect()))
    }

    fn flag(name: &str, cases: &[CaseResult], of: impl Fn(&CaseResult) -> Option<bool>) -> Self {
        Column::named(name, Values::Flag(cases.iter().map(of).collect()))
    }

    fn named(name: &str, values: Values) -> Self {
        Column {
            name: name.to_string(),
            values,
        }
    }

    fn schema(&self) -> Result<Type, StoreError> {
        let (physical, logical) = match self.values {
            Values::Text(_) => (Physical::BYTE_ARRAY, Some(LogicalType::String)),
            Values::Integer(_) => (Physical::INT64, None),
            Values::Real(_) => (Physical::DOUBLE, None),
            Values::Flag(_) => (Physical::BOOLEAN, None),
        };
        Ok(Type::primitive_type_builder(&self.name, physical)
            .with_repetition(Repetition::OPTIONAL)
            .with_logical_type(logical)
            .build()?)
    }
}

/// The columns of the run itself, before its figures.
fn run_columns(cases: &[CaseResult]) -> Vec<Column> {
    let some = |s: &str| Some(s.to_string());
    vec![
        Column::text("world", cases, |c| some(&c.world)),
        Column::text("world_file", cases, |c| some(&c.case.world_file)),
        Column::text("overrides", cases, |c| Some(c.case.overrides.join(" "))),
        Column::integer("seed", cases, |c| i64::try_from(c.case.seed).ok()),
        Column::integer("case_index", cases, |c| i64::try_from(c.case.index).ok()),
        Column::text("case_id", cases, |c| some(&c.case.id)),
        Column::text("verdict", cases, |c| Some(c.verdict.to_string())),
        Column::flag("as_expected", cases, |c| Some(c.ok)),
        Column::text("outcome", cases, |c| some(&c.outcome)),
        Column::real("duration_s", cases, |c| Some(c.duration)),
        Column::text("failed_checks", cases, |c| {
            let names: Vec<&str> = c.failed_checks.iter().map(|k| k.name()).collect();
            Some(names.join(","))
        }),
        Column::text("error", cases, |c| c.error.clone()),
        Column::text("mcap", cases, |c| c.mcap.clone()),
        Column::text("world_sha256", cases, |c| c.world_sha256.clone()),
        Column::flag("seeded", cases, |c| c.seeded),
    ]
}

/// Every figure, then each check's margin, then each drawn field.
fn figure_columns(cases: &[CaseResult]) -> Vec<Column> {
    let mut columns: Vec<Column> = FIGURES
        .iter()
        .map(|f| Column::real(f.name, cases, f.of))
        .collect();
    columns.push(Column::real("time_over_first_plan", cases, |c| {
        Some(c.metrics.time_over_first_plan)
    }));
    for check in first_seen(
        cases
            .iter()
            .flat_map(|c| c.checks.iter().map(|k| k.name.name())),
    ) {
        columns.push(Column::real(&format!("margin_{check}"), cases, |c| {
            c.checks
                .iter()
                .find(|k| k.name.name() == check)
                .map(|k| k.margin)
        }));
    }
    let fields = first_seen(
        cases
            .iter()
            .flat_map(|c| c.parameters.iter().map(|p| p.field.as_str())),
    );
    for field in fields {
        columns.push(parameter_column(field, cases));
    }
    columns
}

/// A drawn field's column: numbers when every run drew one, else text.
fn parameter_column(field: &str, cases: &[CaseResult]) -> Column {
    let name = format!("parameter_{field}");
    let value = |c: &CaseResult| {
        c.parameters
            .iter()
            .find(|p| p.field == field)
            .map(|p| p.value.clone())
    };
    let numeric = cases
        .iter()
        .filter_map(value)
        .all(|v| matches!(v, SampledValue::Number(_)));
    if numeric {
        Column::real(&name, cases, |c| match value(c) {
            Some(SampledValue::Number(x)) => Some(x),
            _ => None,
        })
    } else {
        Column::text(&name, cases, |c| value(c).map(|v| v.to_string()))
    }
}

/// The distinct names, in the order they first appear.
fn first_seen<'a>(names: impl Iterator<Item = &'a str>) -> Vec<&'a str> {
    let mut out: Vec<&str> = Vec::new();
    for n in names {
        if !out.contains(&n) {
            out.push(n);
        }
    }
    out
}

/// The table of `results` as a Parquet file's bytes: one row group,
/// uncompressed (a sweep of 3 400 runs is a few hundred kB).
pub fn to_parquet(results: &SweepResults, provenance: &Provenance) -> Result<Vec<u8>, StoreError> {
    let cases = &results.cases;
    let mut columns = run_columns(cases);
    columns.extend(figure_columns(cases));
    columns.push(Column::text("itersteer_version", cases, |_| {
        Some(provenance.version.clone())
    }));
    columns.push(Column::text("commit", cases, |_| provenance.commit.clone()));
    columns.push(Column::text("commit_time", cases, |_| {
        provenance.commit_time.clone()
    }));
    let fields = columns
        .iter()
        .map(|c| c.schema().map(Arc::new))
        .collect::<Result<Vec<_>, _>>()?;
    let schema = Type::group_type_builder("run")
        .with_fields(fields)
        .build()?;
    let properties = WriterProperties::builder()
        .set_key_value_metadata(Some(vec![KeyValue::new(
            "itersteer.format".to_string(),
            FORMAT.to_string(),
        )]))
        .build();
    let mut writer = SerializedFileWriter::new(Vec::new(), Arc::new(schema), Arc::new(properties))?;
    let mut group = writer.next_row_group()?;
    for column in &columns {
        let mut out = group
            .next_column()?
            .expect("the schema has a column for each");
        write_values(&mut out, &column.values)?;
        out.close()?;
    }
    group.close()?;
    Ok(writer.into_inner()?)
}

/// The present values and the definition levels (1 present, 0 null).
fn split<T: Clone>(values: &[Option<T>]) -> (Vec<T>, Vec<i16>) {
    let present = values.iter().flatten().cloned().collect();
    let levels = values.iter().map(|v| i16::from(v.is_some())).collect();
    (present, levels)
}

fn write_values(
    out: &mut parquet::file::writer::SerializedColumnWriter<'_>,
    values: &Values,
) -> Result<(), StoreError> {
    match values {
        Values::Text(v) => {
            let (present, levels) = split(v);
            let bytes: Vec<ByteArray> = present
                .into_iter()
                .map(|s| ByteArray::from(s.into_bytes()))
                .collect();
            out.typed::<ByteArrayType>()
                .write_batch(&bytes, Some(&levels), None)?;
        }
        Values::Integer(v) => {
            let (present, levels) = split(v);
            out.typed::<Int64Type>()
                .write_batch(&present, Some(&levels), None)?;
        }
        Values::Real(v) => {
            let (present, levels) = split(v);
            out.typed::<DoubleType>()
                .write_batch(&present, Some(&levels), None)?;
        }
        Values::Flag(v) => {
            let (present, levels) = split(v);
            out.typed::<BoolType>()
                .write_batch(&present, Some(&levels), None)?;
        }
    }
    Ok(())
}
