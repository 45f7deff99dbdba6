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
//!   `duration_s`, `failed_checks` and `optional_checks`
//!   (comma-separated), `error`, `mcap`,
//!   `world_sha256`, `seeded`;
//! - every figure `compare` knows, under its name there
//!   ([`FIGURES`]), and `time_over_first_plan`;
//! - each check's margin, `margin_<check>` (`compare`'s `margin:<check>`);
//! - each drawn distribution field, `parameter_<dotted.field>` (a number,
//!   or the choice's text);
//! - where it comes from: `itersteer_version`, and the project's `commit`
//!   and `commit_time` (ISO 8601) where known.
//!
//! The bytes depend only on the results and the provenance: the same sweep
//! of the same commit writes the same file.
//!
//! [`from_parquet`] reads such a table back into the results `compare`
//! needs: every figure, margin and verdict (the checks' texts and the drawn
//! values' quantiles are not in the table).

use std::sync::Arc;

use parquet::basic::{LogicalType, Repetition, Type as Physical};
use parquet::data_type::{BoolType, ByteArray, ByteArrayType, DoubleType, Int64Type};
use parquet::file::metadata::KeyValue;
use parquet::file::properties::WriterProperties;
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::types::Type;
use thiserror::Error;

use super::compare::FIGURES;
use super::results::{SweepResults, FORMAT as RESULTS_FORMAT};
use super::sweep::{Case, CaseMetrics, CaseResult};
use super::CheckResult;
use crate::world::{Check, SampledValue, Verdict};

/// The table's name and version, in the file's key-value metadata
/// (`itersteer.format`). `/2` added the column `max_failure_rate`.
pub const FORMAT: &str = "itersteer.runs/2";

/// The versions this one reads; a column a version lacks reads as null.
pub const READS: [&str; 2] = ["itersteer.runs/1", FORMAT];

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

/// Why the table could not be written or read.
#[derive(Debug, Error)]
pub enum StoreError {
    /// The Parquet library's error.
    #[error("runs.parquet: {0}")]
    Parquet(#[from] parquet::errors::ParquetError),
    /// A file that is not an itersteer runs table.
    #[error("{file}: not an itersteer runs table: {reason}")]
    NotATable {
        /// The file.
        file: String,
        /// Why.
        reason: String,
    },
}

/// One column's values, a row per run; `None` is a null.
#[derive(Clone, Debug, PartialEq)]
pub enum Values {
    /// UTF-8 text.
    Text(Vec<Option<String>>),
    /// 64-bit integers.
    Integer(Vec<Option<i64>>),
    /// Doubles, in the column's SI unit.
    Real(Vec<Option<f64>>),
    /// Booleans.
    Flag(Vec<Option<bool>>),
}

/// One column of the runs table.
#[derive(Clone, Debug, PartialEq)]
pub struct Column {
    /// Its name, e.g. `duration_s`.
    pub name: String,
    /// Its values, a row per run.
    pub values: Values,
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
        Column::text("optional_checks", cases, |c| {
            let names: Vec<&str> = c
                .checks
                .iter()
                .filter(|k| k.optional)
                .map(|k| k.name.name())
                .collect();
            Some(names.join(","))
        }),
        Column::text("error", cases, |c| c.error.clone()),
        Column::text("mcap", cases, |c| c.mcap.clone()),
        Column::text("world_sha256", cases, |c| c.world_sha256.clone()),
        Column::flag("seeded", cases, |c| c.seeded),
        Column::real("max_failure_rate", cases, |c| c.max_failure_rate),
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

/// The runs table of `results`, a row per run: what `runs.parquet` holds
/// and Python's `Results.to_pandas()` shows.
pub fn columns(results: &SweepResults, provenance: &Provenance) -> Vec<Column> {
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
    columns
}

/// The table of `results` as a Parquet file's bytes: one row group,
/// uncompressed (a sweep of 3 400 runs is a few hundred kB).
pub fn to_parquet(results: &SweepResults, provenance: &Provenance) -> Result<Vec<u8>, StoreError> {
    let columns = columns(results, provenance);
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

/// One row of a table read back: its non-null values, in column order.
type Record = Vec<(String, parquet::record::Field)>;

fn get<'a>(r: &'a Record, column: &str) -> Option<&'a parquet::record::Field> {
    r.iter().find(|(c, _)| c == column).map(|(_, f)| f)
}

/// The results in the runs table `bytes` (named `file` in errors): what
/// `compare` reads of a sweep.
pub fn from_parquet(bytes: Vec<u8>, file: &str) -> Result<SweepResults, StoreError> {
    use parquet::file::reader::{FileReader, SerializedFileReader};
    let not_a_table = |reason: String| StoreError::NotATable {
        file: file.to_string(),
        reason,
    };
    let reader = SerializedFileReader::new(bytes::Bytes::from(bytes))
        .map_err(|e| not_a_table(e.to_string()))?;
    let format = reader
        .metadata()
        .file_metadata()
        .key_value_metadata()
        .and_then(|kv| kv.iter().find(|k| k.key == "itersteer.format"))
        .and_then(|k| k.value.clone());
    if !format.as_deref().is_some_and(|f| READS.contains(&f)) {
        return Err(not_a_table(format!(
            "its itersteer.format is {format:?}, not one of \"{}\"",
            READS.join("\", \"")
        )));
    }
    let mut cases = Vec::new();
    for row in reader.get_row_iter(None)? {
        let record: Record = row?
            .into_columns()
            .into_iter()
            .filter(|(_, f)| *f != parquet::record::Field::Null)
            .collect();
        cases.push(case_of(&record).map_err(not_a_table)?);
    }
    Ok(SweepResults {
        format: RESULTS_FORMAT.into(),
        total_cases: cases.len(),
        shards: Vec::new(),
        cases,
    })
}

fn text(r: &Record, column: &str) -> Option<String> {
    match get(r, column) {
        Some(parquet::record::Field::Str(s)) => Some(s.clone()),
        _ => None,
    }
}

fn real(r: &Record, column: &str) -> Option<f64> {
    match get(r, column) {
        Some(parquet::record::Field::Double(x)) => Some(*x),
        _ => None,
    }
}

fn integer(r: &Record, column: &str) -> Option<i64> {
    match get(r, column) {
        Some(parquet::record::Field::Long(x)) => Some(*x),
        _ => None,
    }
}

fn flag(r: &Record, column: &str) -> Option<bool> {
    match get(r, column) {
        Some(parquet::record::Field::Bool(x)) => Some(*x),
        _ => None,
    }
}

fn names(r: &Record, column: &str) -> Vec<String> {
    text(r, column)
        .unwrap_or_default()
        .split(',')
        .filter(|s| !s.is_empty())
        .map(str::to_string)
        .collect()
}

fn check_named(name: &str) -> Result<Check, String> {
    name.parse()
        .map_err(|_| format!("\"{name}\" is not a check"))
}

/// A run from its row.
fn case_of(r: &Record) -> Result<CaseResult, String> {
    let required = |column: &str| format!("its {column} column is missing or null");
    let verdict: Verdict = text(r, "verdict")
        .ok_or_else(|| required("verdict"))?
        .parse()
        .map_err(|e| format!("verdict: {e}"))?;
    let optional = names(r, "optional_checks");
    let mut checks = Vec::new();
    for (column, _) in r.iter().filter(|(c, _)| c.starts_with("margin_")) {
        let name = &column["margin_".len()..];
        let margin = real(r, column).ok_or_else(|| required(column))?;
        checks.push(CheckResult {
            name: check_named(name)?,
            expected: String::new(),
            actual: String::new(),
            passed: margin >= 0.0,
            optional: optional.iter().any(|o| o == name),
            margin,
        });
    }
    let failed_checks = names(r, "failed_checks")
        .iter()
        .map(|n| check_named(n))
        .collect::<Result<_, _>>()?;
    let count = |column: &str| real(r, column).map(|x| x as u32);
    Ok(CaseResult {
        case: Case {
            index: integer(r, "case_index").ok_or_else(|| required("case_index"))? as usize,
            id: text(r, "case_id").unwrap_or_default(),
            world_file: text(r, "world_file").unwrap_or_default(),
            overrides: text(r, "overrides")
                .unwrap_or_default()
                .split(' ')
                .filter(|s| !s.is_empty())
                .map(str::to_string)
                .collect(),
            seed: integer(r, "seed").ok_or_else(|| required("seed"))? as u64,
            variant: 0,
        },
        world: text(r, "world").ok_or_else(|| required("world"))?,
        verdict,
        ok: flag(r, "as_expected").ok_or_else(|| required("as_expected"))?,
        outcome: text(r, "outcome").unwrap_or_default(),
        ended: None,
        duration: real(r, "duration_s").unwrap_or(0.0),
        checks,
        failed_checks,
        metrics: CaseMetrics {
            cross_track_max: real(r, "cross_track_max").unwrap_or(0.0),
            cross_track_rms: real(r, "cross_track_rms").unwrap_or(0.0),
            heading_error_max: real(r, "heading_error_max").unwrap_or(0.0),
            v_ratio: real(r, "v_over_limit").unwrap_or(0.0),
            a_ratio: real(r, "a_over_limit").unwrap_or(0.0),
            j_ratio: real(r, "j_over_limit").unwrap_or(0.0),
            recoveries: count("recoveries").unwrap_or(0),
            planner_failures: count("planner_failures").unwrap_or(0),
            time_over_first_plan: real(r, "time_over_first_plan").unwrap_or(0.0),
            margin: real(r, "margin").unwrap_or(0.0),
            time_over_no_jerk_bound: real(r, "time_over_no_jerk_bound"),
            v_time_above: real(r, "v_time_above"),
            a_time_above: real(r, "a_time_above"),
            j_time_above: real(r, "j_time_above"),
            degraded_plans: count("degraded_plans"),
            replans: count("replans"),
            lp_solves_per_replan: real(r, "lp_solves_per_replan"),
        },
        error: text(r, "error"),
        mcap: text(r, "mcap"),
        parameters: Vec::new(),
        world_sha256: text(r, "world_sha256"),
        seeded: flag(r, "seeded"),
        max_failure_rate: real(r, "max_failure_rate"),
    })
}
