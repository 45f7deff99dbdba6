//! `itersteer falsify WORLD`: search a randomized world for the parameters
//! that break it, shrink the failure, and write what reproduces it.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use clap::{Args, ValueEnum};

use itersteer::record::atomic::write_atomically;
use itersteer::record::RecordSettings;
use itersteer::scenario::falsify::{self, Falsification, Method, Settings};
use itersteer::scenario::search_page;
use itersteer::scenario::{run_to_file, NullRecorder, RunOptions};
use itersteer::world::{Check, Override, SampledValue, World};

/// Search a world's distributions for a failure and shrink it to a minimal
/// one.
///
/// Exit code 3 when a failure was found (its minimal world, its MCAP and
/// the search's results as JSON are written to `--out`), 0 when the budget
/// ran out without one,
/// 1 on an error.
#[derive(Debug, Args)]
pub struct FalsifyArgs {
    /// The world file, with distributions.
    world: PathBuf,
    /// Runs the search may spend (shrinking comes on top).
    #[arg(long, default_value_t = 200)]
    budget: usize,
    /// Minimise this check's margin instead of the smallest one.
    #[arg(long)]
    check: Option<Check>,
    /// Parallel runs (default: every core).
    #[arg(long)]
    jobs: Option<usize>,
    /// Where the minimal world, its MCAP and the search's results go.
    #[arg(long, default_value = "logs/falsify")]
    out: PathBuf,
    /// Seed of the search's own draws.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// The search: the portfolio (a space-filling start, local searches
    /// from its basins, then CMA-ES from the best point), one of its parts
    /// alone, the cross-entropy method, or uniform random draws as a
    /// baseline.
    #[arg(long, value_enum, default_value_t = MethodArg::Portfolio)]
    method: MethodArg,
    /// Draw the search's runs pairwise, coloured by margin, failures marked,
    /// the shrunk failure highlighted, and the margin per generation, as a
    /// self-contained HTML page.
    #[arg(long, value_name = "FILE.html")]
    html: Option<PathBuf>,
    /// Override one field of the world (repeatable).
    #[arg(long = "set", value_name = "FIELD=VALUE")]
    set: Vec<Override>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
enum MethodArg {
    Portfolio,
    #[value(name = "cmaes")]
    CmaEs,
    CrossEntropy,
    SpaceFilling,
    Random,
}

pub fn run(args: FalsifyArgs) -> Result<u8> {
    if args.budget == 0 {
        anyhow::bail!("--budget 0: needs at least one run");
    }
    if args.jobs == Some(0) {
        anyhow::bail!("--jobs 0: needs at least one job");
    }
    let world = World::load_with(&args.world, &args.set)?;
    let settings = Settings::default()
        .with_budget(args.budget)
        .with_check(args.check)
        .with_seed(args.seed)
        .with_method(match args.method {
            MethodArg::Portfolio => Method::Portfolio,
            MethodArg::CmaEs => Method::CmaEs,
            MethodArg::CrossEntropy => Method::CrossEntropy,
            MethodArg::SpaceFilling => Method::SpaceFilling,
            MethodArg::Random => Method::Random,
        });
    let (_, pool) = super::worker_pool(args.jobs)?;
    let bar = super::sweep::progress_bar(args.quiet, args.budget);
    let progress = |runs: usize, best: f64| {
        bar.set_position(runs as u64);
        bar.set_message(format!("best margin {best:+.4}"));
    };
    let found = pool.install(|| falsify::falsify(&world, &settings, &progress))?;
    bar.finish_and_clear();
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create {}", args.out.display()))?;
    let stem = args
        .world
        .file_stem()
        .map_or("world".into(), |s| s.to_string_lossy().to_string());
    let minimal = write_minimal(&world, &found, &args.out, &stem)?;
    let results = args.out.join(format!("{stem}.falsify.json"));
    write_atomically(
        &results,
        (serde_json::to_string_pretty(&found)? + "\n").as_bytes(),
    )?;
    if let Some(path) = &args.html {
        let picture = search_page::Picture::of_falsification(&world.file, &found);
        write_atomically(path, search_page::page(&picture).as_bytes())?;
    }
    super::print_out(&search_text(
        &world.file,
        &found,
        minimal.as_ref(),
        &results,
    ));
    Ok(if found.shrunk.is_some() { 3 } else { 0 })
}

/// Writes the shrunk failure's world and its recording; their paths.
fn write_minimal(
    world: &World,
    found: &Falsification,
    out: &Path,
    stem: &str,
) -> Result<Option<(PathBuf, PathBuf)>> {
    let (Some(shrunk), Some(space)) = (&found.shrunk, &world.space) else {
        return Ok(None);
    };
    let minimal = space.world_at(&shrunk.quantiles, "shrunk")?;
    let seed = minimal.spec.sim.seed;
    let toml = out.join(format!("{stem}.minimal.toml"));
    write_atomically(&toml, minimal.concrete_text(seed)?.as_bytes())?;
    let mcap = out.join(format!("{stem}.minimal.mcap"));
    let options = RunOptions { seed: Some(seed) };
    run_to_file(
        &minimal,
        options,
        &mcap,
        RecordSettings::default(),
        &mut NullRecorder,
        &|| false,
    )?;
    Ok(Some((toml, mcap)))
}

fn search_text(
    file: &str,
    found: &Falsification,
    minimal: Option<&(PathBuf, PathBuf)>,
    results: &Path,
) -> String {
    use std::fmt::Write as _;
    let mut out = String::new();
    let best = found
        .best_per_generation
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);
    let _ = writeln!(
        out,
        "{file}: {} runs in {} generations ({}, objective {}), best margin {best:+.5}",
        found.evaluations.len(),
        found.best_per_generation.len(),
        found.method.name(),
        found.objective
    );
    match (&found.shrunk, found.found, minimal) {
        (Some(s), Some(i), Some((toml, mcap))) => {
            let _ = writeln!(
                out,
                "  failure found at run {i}; the deepest shrunk in {} runs to margin {:+.5}",
                s.runs, s.margin
            );
            for (b, a) in s.before.iter().zip(&s.after) {
                let mark = if s.differing.contains(&a.field) {
                    "≠ nominal"
                } else {
                    "nominal"
                };
                let _ = writeln!(
                    out,
                    "  {:28} {:>11} -> {:<11} {mark}",
                    a.field,
                    short(&b.value),
                    short(&a.value)
                );
            }
            let _ = writeln!(
                out,
                "  minimal world {}\n  its recording {}",
                toml.display(),
                mcap.display()
            );
        }
        _ => {
            let _ = writeln!(out, "  no failure within the budget");
        }
    }
    let _ = writeln!(out, "  results {}", results.display());
    out
}

/// A drawn value for the table: numbers to 5 decimals.
fn short(v: &SampledValue) -> String {
    match v {
        SampledValue::Number(x) => format!("{x:.5}"),
        SampledValue::Text(t) => t.clone(),
    }
}
