//! Subcommands. Each returns its exit code (0 success; `run`: 3 not what
//! the world expects, 130 interrupted) or an error whose text goes to stderr with exit
//! code 1; clap's own usage errors exit with 2.

mod check;
mod compare;
mod diff;
mod falsify;
mod inspect;
mod plan;
mod report;
mod risk;
mod run;
mod sweep;

use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use anyhow::{Context, Result};

use clap::{Parser, Subcommand};

/// Simulation-in-the-loop harness for iterative-steering navigation.
#[derive(Debug, Parser)]
#[command(name = "itersteer", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Plan a minimum-time velocity profile with the MTC planner.
    Plan(Box<plan::PlanArgs>),
    /// Validate a world file and print its figures.
    Check(check::CheckArgs),
    /// Run a world in closed loop and judge it against its criteria.
    Run(run::RunArgs),
    /// Show what a recorded MCAP file holds: channels, rates, time span,
    /// the run's summary and verdict.
    Inspect(inspect::InspectArgs),
    /// Run every world × `--set` combination × seed in parallel (or one
    /// shard of them) and write their results as JSON and JUnit, with a table.
    Sweep(sweep::SweepArgs),
    /// Merge the results of sweep shards into one JSON and JUnit file.
    Merge(sweep::MergeArgs),
    /// Draw a recorded run as a self-contained HTML page, or one SVG or PNG.
    Report(report::ReportArgs),
    /// Compare two recordings of the same world as a replanning-behaviour
    /// regression (exit 0 the same within tolerances, 3 not).
    Diff(diff::DiffArgs),
    /// Compare two sweeps (or two variants of one) with statistics: did a
    /// change make the robot worse? (exit 0 nothing regressed, 3 something
    /// did).
    Compare(compare::CompareArgs),
    /// Search a world's distributions for the parameters that break it,
    /// and shrink the failure to a minimal world (exit 3 when found).
    Falsify(falsify::FalsifyArgs),
    /// Estimate the probability that a randomized world's run fails, with
    /// a 95 % interval (exit 3 with `--max P` when it is not below P).
    Risk(risk::RiskArgs),
}

pub fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Plan(args) => plan::run(*args).map(|()| 0),
        Command::Check(args) => check::run(args).map(|()| 0),
        Command::Run(args) => run::run(args),
        Command::Inspect(args) => inspect::run(args).map(|()| 0),
        Command::Sweep(args) => sweep::run(args),
        Command::Merge(args) => sweep::merge(args),
        Command::Report(args) => report::run(args).map(|()| 0),
        Command::Diff(args) => diff::run(args),
        Command::Compare(args) => compare::run(args),
        Command::Falsify(args) => falsify::run(args),
        Command::Risk(args) => risk::run(args),
    };
    match result {
        Ok(code) => ExitCode::from(code),
        Err(err) => {
            eprintln!("error: {err:#}");
            ExitCode::FAILURE
        }
    }
}

/// Writes `text` to stdout. A reader that closed early (`| head`) wants no
/// more: a broken pipe ends the output quietly, not in a panic.
pub fn print_out(text: &str) {
    use std::io::Write as _;
    let mut stdout = std::io::stdout().lock();
    let _ = stdout
        .write_all(text.as_bytes())
        .and_then(|()| stdout.flush());
}

/// The MCAP file of the recording `path`: the file itself, or the file of
/// the ROS 2 bag directory `path`.
pub fn recording_file(path: &std::path::Path) -> Result<std::path::PathBuf> {
    if path.is_dir() {
        Ok(itersteer::record::ros2::bag_file(path)?)
    } else {
        Ok(path.to_path_buf())
    }
}

/// A recorded run (an MCAP file or a ROS 2 bag) read back from `path`;
/// errors name it.
pub fn load_run(path: &std::path::Path) -> Result<itersteer::record::read::RunLog> {
    let name = path.display();
    let file = recording_file(path)?;
    let bytes = std::fs::read(&file).with_context(|| format!("cannot read {name}"))?;
    itersteer::record::read::read(&bytes).with_context(|| name.to_string())
}

/// An error unless recordings `a` and `b` ran the same world; `what`
/// says what needs that (e.g. "diff compares").
pub fn same_world(
    a_path: &std::path::Path,
    a: &itersteer::record::read::RunLog,
    b_path: &std::path::Path,
    b: &itersteer::record::read::RunLog,
    what: &str,
) -> Result<()> {
    let (world_a, world_b) = (a.world(), b.world());
    if world_a != world_b {
        anyhow::bail!(
            "{} is world \"{world_a}\", {} is world \"{world_b}\": {what} two recordings of the same world",
            a_path.display(),
            b_path.display()
        );
    }
    Ok(())
}

/// The worker threads for `--jobs` (default: every core), and how many.
pub fn worker_pool(jobs: Option<usize>) -> Result<(usize, rayon::ThreadPool)> {
    let jobs = jobs.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .context("cannot start the worker threads")?;
    Ok((jobs, pool))
}

/// Exit code of a run stopped by Ctrl-C: 128 + SIGINT, as shells report it.
pub const EXIT_INTERRUPTED: u8 = 130;

/// Sets a flag on the first Ctrl-C (SIGINT); a second one ends the process
/// at once.
fn interrupt_flag() -> Result<Arc<AtomicBool>> {
    let flag = Arc::new(AtomicBool::new(false));
    let handler_flag = flag.clone();
    ctrlc::set_handler(move || {
        if handler_flag.swap(true, Ordering::SeqCst) {
            std::process::exit(i32::from(EXIT_INTERRUPTED));
        }
    })
    .context("cannot install the Ctrl-C handler")?;
    Ok(flag)
}
