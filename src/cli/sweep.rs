//! `itersteer sweep` and `itersteer merge`.

use std::path::{Path, PathBuf};
use std::sync::atomic::Ordering;
use std::time::Instant;

use anyhow::{Context, Result};
use clap::{Args, ValueEnum};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use itersteer::record::atomic::write_atomically;
use itersteer::record::ros2::Distro;
use itersteer::scenario::results::{SweepResults, FORMAT};
use itersteer::scenario::store::{to_parquet, Provenance};
use itersteer::scenario::sweep::{
    parse_seeds, parse_set, world_files, Case, CaseResult, Format, RecordPolicy, Shard, Sweep,
};

#[derive(Clone, Copy, Debug, ValueEnum)]
enum Record {
    /// Record nothing.
    None,
    /// Keep the MCAP file of every run that did not do what its world expects.
    Failed,
    /// Keep every run's MCAP file.
    All,
}

/// Run every world × `--set` combination × seed, in parallel, and judge each
/// run against its world's criteria.
///
/// Exit code 0 when every run does what its world expects, 3 when one does
/// not, 130 when interrupted, 1 on an error (a bad world or override stops
/// the sweep before anything runs).
#[derive(Debug, Args)]
pub struct SweepArgs {
    /// World files, or directories of them (their `*.toml`, sorted).
    #[arg(required = true)]
    worlds: Vec<PathBuf>,
    /// Seeds: `A..B` (inclusive), `A..=B` or `1,2,5`; default each world's own.
    #[arg(long)]
    seeds: Option<String>,
    /// Override a world field for every run: `FIELD=V1,V2,...` sweeps its
    /// values (repeatable; all combinations run).
    #[arg(long = "set", value_name = "FIELD=V1,V2")]
    sets: Vec<String>,
    /// Parallel runs; default the number of cores.
    #[arg(long)]
    jobs: Option<usize>,
    /// Run only the K-th of N disjoint parts: `K/N`.
    #[arg(long)]
    shard: Option<String>,
    /// Directory for the MCAP files, `results.json` and `runs.parquet`
    /// (a row per run, for DuckDB, polars or pandas).
    #[arg(long, default_value = "logs/sweep")]
    out: PathBuf,
    /// Also write the JUnit XML here.
    #[arg(long, value_name = "FILE.xml")]
    junit: Option<PathBuf>,
    /// Also write the JSON results here (they always go to OUT/results.json).
    #[arg(long, value_name = "FILE.json")]
    json: Option<PathBuf>,
    /// Which runs keep their recording in OUT.
    #[arg(long, value_enum, default_value = "failed")]
    record: Record,
    /// Record each kept run as a ROS 2 bag directory OUT/<id>/ instead of
    /// OUT/<id>.mcap (`--ros2` Jazzy, `--ros2=humble` Humble; see `run`).
    #[arg(
        long,
        value_name = "DISTRO",
        num_args = 0..=1,
        require_equals = true,
        default_missing_value = "jazzy"
    )]
    ros2: Option<Distro>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
    /// Then compare the sweep against the one in DIR (its results.json), as
    /// `itersteer compare DIR OUT` does: exit 3 when a run missed what its
    /// world expects or a figure regressed, and the last line says which.
    #[arg(long, value_name = "DIR")]
    baseline: Option<PathBuf>,
}

/// Where the results of a sweep or a merge go.
struct Outputs<'a> {
    json: &'a [PathBuf],
    junit: Option<&'a PathBuf>,
    parquet: Option<&'a PathBuf>,
}

fn write_results(results: &SweepResults, out: &Outputs) -> Result<()> {
    for path in out.json {
        write_atomically(path, results.to_json().as_bytes())?;
    }
    if let Some(path) = out.junit {
        write_atomically(path, results.to_junit().as_bytes())?;
    }
    if let Some(path) = out.parquet {
        write_atomically(path, &to_parquet(results, &provenance())?)?;
    }
    Ok(())
}

/// This build's version and the project's commit: `ITERSTEER_COMMIT` (and
/// `ITERSTEER_COMMIT_TIME`) where set, as a CI job without `.git` sets
/// them, else what git says of the current directory, else unknown.
fn provenance() -> Provenance {
    let git = |args: &[&str]| {
        let out = std::process::Command::new("git").args(args).output().ok()?;
        let text = String::from_utf8(out.stdout).ok()?;
        (out.status.success() && !text.trim().is_empty()).then(|| text.trim().to_string())
    };
    let env = |name: &str| std::env::var(name).ok().filter(|v| !v.is_empty());
    let mut p = Provenance::this_version();
    p.commit = env("ITERSTEER_COMMIT").or_else(|| git(&["rev-parse", "HEAD"]));
    p.commit_time = env("ITERSTEER_COMMIT_TIME").or_else(|| {
        let commit = p.commit.as_deref()?;
        git(&["show", "-s", "--format=%cI", commit])
    });
    p
}

pub fn run(args: SweepArgs) -> Result<u8> {
    let (sweep, shard) = plan_sweep(&args)?;
    // A bad baseline is refused before anything runs or is written.
    let baseline = args
        .baseline
        .as_deref()
        .map(super::compare::load)
        .transpose()?;
    let cases: Vec<_> = sweep
        .cases
        .iter()
        .filter(|c| shard.is_none_or(|s| s.holds(c.index)))
        .collect();
    let policy = match args.record {
        Record::None => RecordPolicy::None,
        Record::Failed => RecordPolicy::Failed,
        Record::All => RecordPolicy::All,
    };
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create {}", args.out.display()))?;

    let (jobs, pool) = super::worker_pool(args.jobs)?;
    let bar = progress_bar(args.quiet, cases.len());
    let interrupted = super::interrupt_flag()?;
    let stop = || interrupted.load(Ordering::SeqCst);
    let started = Instant::now();
    let record = (policy, args.ros2.map_or(Format::Mcap, Format::Ros2));
    let cases_run = pool.install(|| run_cases(&sweep, &cases, record, &args.out, &stop, &bar));
    bar.finish_and_clear();
    let wall = started.elapsed().as_secs_f64();
    let results = SweepResults {
        format: FORMAT.into(),
        total_cases: sweep.cases.len(),
        shards: shard.into_iter().collect(),
        cases: cases_run,
    };
    let mut json = vec![args.out.join("results.json")];
    json.extend(args.json.clone());
    let parquet = args.out.join("runs.parquet");
    let outputs = Outputs {
        json: &json,
        junit: args.junit.as_ref(),
        parquet: Some(&parquet),
    };
    write_results(&results, &outputs)?;
    super::print_out(&results.table());
    rate_warnings(&results);
    speed_line(&results, wall, jobs, &args.out);
    if stop() {
        return Ok(super::EXIT_INTERRUPTED);
    }
    match baseline {
        Some(base) => gate(&base, &results, &args.out),
        None => Ok(if results.ok() { 0 } else { 3 }),
    }
}

/// `--baseline`: the comparison against the baseline, and the exit code
/// with its reason.
fn gate(
    base: &(String, SweepResults),
    results: &SweepResults,
    out: &std::path::Path,
) -> Result<u8> {
    let name = out.join("results.json").display().to_string();
    let comparison = itersteer::scenario::compare::compare(
        (&base.0, &base.1),
        (&name, results),
        &itersteer::scenario::compare::Settings::default(),
    )?;
    super::print_out(&format!(
        "\nagainst the baseline {}:\n{}",
        base.0,
        comparison.table()
    ));
    let regressed = comparison
        .rows
        .iter()
        .filter(|r| r.class == itersteer::scenario::compare::Class::Regressed)
        .count();
    let parts: Vec<String> = [
        (
            results.missed(),
            "run(s) did not do what their world expects",
        ),
        (
            results.rates_above(),
            "failure rate(s) lie above their world's bound",
        ),
        (regressed, "figure(s) regressed against the baseline"),
    ]
    .iter()
    .filter(|(n, _)| *n > 0)
    .map(|(n, what)| format!("{n} {what}"))
    .collect();
    if parts.is_empty() {
        return Ok(0);
    }
    let reason = parts.join(", and ");
    super::print_out(&format!("exit 3: {reason}\n"));
    Ok(3)
}

/// A `warning:` on stderr for each declared failure rate that the runs
/// cannot tell from its bound.
pub(super) fn rate_warnings(results: &SweepResults) {
    use itersteer::scenario::rate::RateVerdict;
    for r in results.rates() {
        if r.verdict == Some(RateVerdict::TooFewSeeds) {
            eprintln!(
                "warning: {}: too few seeds to tell whether its failure rate is within {:.2} %; more seeds narrow the interval",
                r.label(),
                100.0 * r.declared.unwrap_or_default()
            );
        }
    }
}

/// The cases on the current pool, the bar counting them.
fn run_cases(
    sweep: &Sweep,
    cases: &[&Case],
    record: (RecordPolicy, Format),
    out: &std::path::Path,
    stop: &(dyn Fn() -> bool + Sync),
    bar: &ProgressBar,
) -> Vec<CaseResult> {
    let failed = std::sync::atomic::AtomicUsize::new(0);
    let done = |r: &CaseResult| {
        if !r.ok {
            failed.fetch_add(1, Ordering::Relaxed);
        }
        bar.set_message(format!(
            "{} not as expected",
            failed.load(Ordering::Relaxed)
        ));
        bar.inc(1);
    };
    itersteer::scenario::sweep::run_cases(sweep, cases, record, out, stop, &done)
}

/// The sweep the arguments describe, and the shard of it to run.
fn plan_sweep(args: &SweepArgs) -> Result<(Sweep, Option<Shard>)> {
    let mut files = Vec::new();
    for path in &args.worlds {
        files.extend(world_files(path)?);
    }
    let seeds = args.seeds.as_deref().map(parse_seeds).transpose()?;
    let sets = args
        .sets
        .iter()
        .map(|s| parse_set(s))
        .collect::<Result<Vec<_>, _>>()?;
    let shard = args.shard.as_deref().map(Shard::parse).transpose()?;
    if args.jobs == Some(0) {
        anyhow::bail!("--jobs 0: needs at least one job");
    }
    let sweep = Sweep::new(&files, &sets, seeds.as_deref())?;
    Ok((sweep, shard))
}

/// A progress bar of `len` runs on stderr, hidden when `quiet`.
pub(super) fn progress_bar(quiet: bool, len: usize) -> ProgressBar {
    if quiet {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(Some(len as u64), ProgressDrawTarget::stderr());
    bar.set_style(
        ProgressStyle::with_template("{elapsed_precise} [{bar:40}] {pos}/{len} runs, {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    bar
}

/// The closing line on stderr: runs, wall time and speed.
fn speed_line(results: &SweepResults, wall: f64, jobs: usize, out: &std::path::Path) {
    let simulated: f64 = results
        .cases
        .iter()
        .map(|c| c.duration)
        .fold(0.0, |t, d| t + d);
    eprintln!(
        "{} runs in {wall:.1} s on {jobs} jobs: {:.1} runs per minute, {:.0} s simulated ({:.1}x real time); results in {}",
        results.cases.len(),
        results.cases.len() as f64 / wall.max(1e-9) * 60.0,
        simulated,
        simulated / wall.max(1e-9),
        out.join("results.json").display()
    );
}

/// Merge the results of sweep shards into one `results.json`, JUnit file and `runs.parquet`.
///
/// Exit code 0 when every run did what its world expects, 3 when one did
/// not, 1 when the shards do not make up one whole sweep.
#[derive(Debug, Args)]
pub struct MergeArgs {
    /// Shard output directories (their `results.json`) or JSON result files.
    #[arg(required = true)]
    inputs: Vec<PathBuf>,
    /// Write the merged JSON here.
    #[arg(long, value_name = "FILE.json")]
    json: Option<PathBuf>,
    /// Write the merged JUnit XML here.
    #[arg(long, value_name = "FILE.xml")]
    junit: Option<PathBuf>,
    /// Write the merged per-run table as Parquet here, as a sweep writes
    /// OUT/runs.parquet.
    #[arg(long, value_name = "FILE.parquet")]
    parquet: Option<PathBuf>,
}

fn results_file(input: &Path) -> PathBuf {
    if input.is_dir() {
        input.join("results.json")
    } else {
        input.to_path_buf()
    }
}

pub fn merge(args: MergeArgs) -> Result<u8> {
    let mut shards = Vec::new();
    for input in &args.inputs {
        let file = results_file(input);
        let name = file.display().to_string();
        let text = std::fs::read_to_string(&file).with_context(|| format!("cannot read {name}"))?;
        shards.push((name.clone(), SweepResults::from_json(&text, &name)?));
    }
    let merged = SweepResults::merge(&shards)?;
    let outputs = Outputs {
        json: args.json.as_slice(),
        junit: args.junit.as_ref(),
        parquet: args.parquet.as_ref(),
    };
    write_results(&merged, &outputs)?;
    super::print_out(&merged.table());
    rate_warnings(&merged);
    Ok(if merged.ok() { 0 } else { 3 })
}
