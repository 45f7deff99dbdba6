//! `OUT/runs.parquet`, read by DuckDB (from PyPI, in the test environment):
//! a row per run whose numbers equal `results.json`'s, the same bytes for
//! the same sweep, the same table from merged shards, and a directory of
//! sweeps read as one glob.

use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;

use crate::common::fresh_dir;
use crate::common::python::venv_python;
use itersteer::scenario::compare::FIGURES;
use itersteer::scenario::results::SweepResults;

const COMMIT: &str = "0123456789abcdef0123456789abcdef01234567";
const COMMIT_TIME: &str = "2026-12-20T12:00:00+00:00";

fn p(path: &Path) -> &str {
    path.to_str().unwrap()
}

/// `itersteer ARGS` with the commit given, as a CI job gives it.
fn itersteer(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_itersteer"))
        .args(args)
        .env("ITERSTEER_COMMIT", COMMIT)
        .env("ITERSTEER_COMMIT_TIME", COMMIT_TIME)
        .output()
        .unwrap()
}

/// A sweep of a noisy world, a deterministic one and a drawn one over six
/// seeds, into
/// `dir/name`, with `extra` arguments.
fn sweep(dir: &Path, name: &str, extra: &[&str]) -> PathBuf {
    let out = dir.join(name);
    let mut args = vec![
        "sweep",
        "worlds/noisy_sensors.toml",
        "worlds/s_curve.toml",
        "worlds/randomized_push.toml",
        "--seeds",
        "1..6",
        "--record",
        "none",
        "--quiet",
        "--out",
        p(&out),
    ];
    args.extend_from_slice(extra);
    let o = itersteer(&args);
    assert!(
        matches!(o.status.code(), Some(0 | 3)),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    out
}

/// DuckDB's rows of `sql`.
fn duckdb(sql: &str) -> Vec<Value> {
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/python/runs_query.py");
    let o = Command::new(venv_python())
        .args([script, sql])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

fn results(dir: &Path) -> SweepResults {
    let text = std::fs::read_to_string(dir.join("results.json")).unwrap();
    SweepResults::from_json(&text, "results.json").unwrap()
}

fn number(row: &Value, column: &str) -> Option<f64> {
    row.get(column).and_then(Value::as_f64)
}

#[test]
fn duckdb_reads_the_runs_table_with_the_numbers_of_results_json() {
    let dir = fresh_dir("runs_table/equal");
    let out = sweep(&dir, "sweep", &[]);
    let r = results(&out);
    let rows = duckdb(&format!(
        "SELECT * FROM read_parquet('{}') ORDER BY case_index",
        p(&out.join("runs.parquet"))
    ));
    assert_eq!(rows.len(), r.cases.len());
    assert_eq!(rows.len(), 18);
    for (row, case) in rows.iter().zip(&r.cases) {
        assert_eq!(row["world"], case.world.as_str());
        assert_eq!(row["seed"], case.case.seed);
        assert_eq!(row["case_id"], case.case.id.as_str());
        assert_eq!(row["verdict"], case.verdict.to_string().as_str());
        assert_eq!(row["as_expected"], case.ok);
        assert_eq!(row["seeded"], case.seeded.unwrap());
        assert_eq!(row["world_sha256"], case.world_sha256.as_deref().unwrap());
        assert_eq!(number(row, "duration_s"), Some(case.duration));
        for f in FIGURES {
            assert_eq!(
                number(row, f.name),
                (f.of)(case),
                "{} {}",
                case.case.id,
                f.name
            );
        }
        for check in &case.checks {
            let column = format!("margin_{}", check.name.name());
            assert_eq!(number(row, &column), Some(check.margin), "{column}");
        }
        for drawn in &case.parameters {
            let column = format!("parameter_{}", drawn.field);
            assert_eq!(
                row[&column].to_string(),
                drawn.value.to_string(),
                "{column}"
            );
        }
        assert_eq!(row["itersteer_version"], env!("CARGO_PKG_VERSION"));
        assert_eq!(row["commit"], COMMIT);
        assert_eq!(row["commit_time"], COMMIT_TIME);
    }
    // A world whose seed changes nothing, and one that draws its fields.
    let seeded: Vec<bool> = r.cases.iter().map(|c| c.seeded.unwrap()).collect();
    assert!(
        seeded.contains(&true) && seeded.contains(&false),
        "{seeded:?}"
    );
    assert!(rows[0]
        .as_object()
        .unwrap()
        .keys()
        .any(|k| k.starts_with("parameter_")));
}

#[test]
fn the_same_sweep_writes_the_same_runs_table_and_merged_shards_write_it_too() {
    let dir = fresh_dir("runs_table/same");
    let whole = sweep(&dir, "whole", &[]);
    let again = sweep(&dir, "again", &[]);
    let bytes = |d: &Path| std::fs::read(d.join("runs.parquet")).unwrap();
    assert_eq!(bytes(&whole), bytes(&again));
    let a = sweep(&dir, "a", &["--shard", "1/2"]);
    let b = sweep(&dir, "b", &["--shard", "2/2"]);
    let merged = dir.join("merged.parquet");
    let o = itersteer(&["merge", p(&a), p(&b), "--parquet", p(&merged)]);
    assert!(matches!(o.status.code(), Some(0 | 3)), "{o:?}");
    assert_eq!(std::fs::read(&merged).unwrap(), bytes(&whole));
}

#[test]
fn a_directory_of_sweeps_is_one_glob_for_duckdb() {
    let dir = fresh_dir("runs_table/history");
    sweep(&dir, "one", &[]);
    sweep(&dir, "two", &["--set", "supervisor.gains.k_lateral=1.0"]);
    let rows = duckdb(&format!(
        "SELECT overrides, count(*) AS runs, count(DISTINCT commit) AS commits \
         FROM read_parquet('{}/*/runs.parquet', union_by_name = true) \
         GROUP BY overrides ORDER BY overrides",
        p(&dir)
    ));
    assert_eq!(rows.len(), 2, "{rows:?}");
    assert_eq!(rows[0]["overrides"], "");
    assert_eq!(rows[1]["overrides"], "supervisor.gains.k_lateral=1.0");
    for row in &rows {
        assert_eq!(row["runs"], 18);
        assert_eq!(row["commits"], 1);
    }
}

#[test]
fn compare_reads_runs_parquet_as_it_reads_results_json() {
    let dir = fresh_dir("runs_table/compare");
    let out = dir.join("gains");
    let o = itersteer(&[
        "sweep",
        "worlds/noisy_sensors.toml",
        "--seeds",
        "1..12",
        "--set",
        "supervisor.gains.k_lateral=4.0,1.0",
        "--record",
        "none",
        "--quiet",
        "--out",
        p(&out),
    ]);
    assert_eq!(o.status.code(), Some(0), "{o:?}");
    let rows = |input: &Path, json: &str| {
        let path = dir.join(json);
        let o = itersteer(&[
            "compare",
            p(input),
            "--base-variant",
            "supervisor.gains.k_lateral=4.0",
            "--new-variant",
            "supervisor.gains.k_lateral=1.0",
            "--json",
            p(&path),
        ]);
        assert_eq!(o.status.code(), Some(3), "{o:?}");
        std::fs::read_to_string(path).unwrap()
    };
    let from_json = rows(&out.join("results.json"), "from_json.json");
    let from_parquet = rows(&out.join("runs.parquet"), "from_parquet.json");
    assert!(from_json.contains("\"regressed\""));
    assert_eq!(from_parquet, from_json);
}

#[test]
fn a_truncated_runs_table_is_refused_with_its_name() {
    let dir = fresh_dir("runs_table/truncated");
    let out = sweep(&dir, "sweep", &[]);
    let table = out.join("runs.parquet");
    let bytes = std::fs::read(&table).unwrap();
    let cut = dir.join("cut.parquet");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    let o = itersteer(&["compare", p(&table), p(&cut)]);
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(
        String::from_utf8(o.stderr).unwrap(),
        format!(
            "error: {}: not an itersteer runs table: Parquet error: Invalid Parquet file. Corrupt footer\n",
            cut.display()
        )
    );
}
