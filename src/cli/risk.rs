//! `itersteer risk WORLD`: the probability that a run of a randomized world
//! does not do what the world expects, with a 95 % interval; with `--max`,
//! a gate on it.

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::Result;
use clap::{Args, ValueEnum};

use itersteer::record::atomic::write_atomically;
use itersteer::scenario::rate::RateVerdict;
use itersteer::scenario::risk::{self, FailureMode, Method, Risk, Settings};
use itersteer::scenario::search_page;
use itersteer::world::{Override, World};

/// Estimate how likely a randomized world's run fails, with a 95 %
/// interval.
///
/// Exit code 0, or 3 with `--max P` when the interval's upper end exceeds
/// `P` (the rate is not shown to be below it); 1 on an error.
#[derive(Debug, Args)]
pub struct RiskArgs {
    /// The world file, with distributions.
    world: PathBuf,
    /// Runs the estimate may spend, exploration included.
    #[arg(long, default_value_t = 2000)]
    budget: usize,
    /// Fail (exit 3) unless the interval's upper end is at most this
    /// probability, in (0, 1).
    #[arg(long, value_name = "P")]
    max: Option<f64>,
    /// The estimator: adaptive importance sampling, or plain Monte Carlo
    /// over the seeds a sweep would run.
    #[arg(long, value_enum, default_value_t = MethodArg::ImportanceSampling)]
    method: MethodArg,
    /// Seed of the estimate's draws (Monte Carlo: seeds
    /// `(seed − 1)·budget + 1 ..= seed·budget`).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Importance sampling: the weight the world's own distributions keep
    /// in the proposal, in (0, 1]; no draw weighs more than its inverse.
    #[arg(long, default_value_t = Settings::default().defensive)]
    defensive: f64,
    /// Write the estimate, its failure modes and every draw as JSON.
    #[arg(long, value_name = "FILE.json")]
    json: Option<PathBuf>,
    /// Draw every draw's parameters pairwise, coloured by margin, failures
    /// marked, as a self-contained HTML page.
    #[arg(long, value_name = "FILE.html")]
    html: Option<PathBuf>,
    /// Parallel runs (default: every core).
    #[arg(long)]
    jobs: Option<usize>,
    /// Override one field of the world (repeatable).
    #[arg(long = "set", value_name = "FIELD=VALUE")]
    set: Vec<Override>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
enum MethodArg {
    ImportanceSampling,
    MonteCarlo,
}

pub fn run(args: RiskArgs) -> Result<u8> {
    if let Some(max) = args.max {
        if !(max > 0.0 && max < 1.0) {
            anyhow::bail!("--max {max}: must be a probability in (0, 1)");
        }
    }
    if args.jobs == Some(0) {
        anyhow::bail!("--jobs 0: needs at least one job");
    }
    let world = World::load_with(&args.world, &args.set)?;
    let settings = Settings::default()
        .with_budget(args.budget)
        .with_seed(args.seed)
        .with_defensive(args.defensive)
        .with_method(match args.method {
            MethodArg::ImportanceSampling => Method::ImportanceSampling,
            MethodArg::MonteCarlo => Method::MonteCarlo,
        });
    let (_, pool) = super::worker_pool(args.jobs)?;
    let bar = super::sweep::progress_bar(args.quiet, args.budget);
    let progress = |runs: usize, failed: usize| {
        bar.set_position(runs as u64);
        bar.set_message(format!("{failed} failing"));
    };
    let estimate = pool.install(|| risk::risk(&world, &settings, &progress))?;
    bar.finish_and_clear();
    if let Some(path) = &args.json {
        let text = serde_json::to_string_pretty(&estimate)? + "\n";
        write_atomically(path, text.as_bytes())?;
    }
    if let Some(path) = &args.html {
        let page = search_page::page(&search_page::Picture::of_risk(&estimate));
        write_atomically(path, page.as_bytes())?;
    }
    let gate = args.max.map(|max| (max, gate(&estimate, max)));
    super::print_out(&text(&estimate, gate));
    Ok(match gate {
        Some((_, RateVerdict::Below)) | None => 0,
        Some(_) => 3,
    })
}

/// Where the interval lies against `max`: only wholly below passes.
fn gate(estimate: &Risk, max: f64) -> RateVerdict {
    let [lo, hi] = estimate.interval;
    RateVerdict::of((lo, hi), max)
}

fn percent(p: f64) -> String {
    format!("{:.3}", 100.0 * p)
}

fn text(r: &Risk, gate: Option<(f64, RateVerdict)>) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{}: P(fail) = {} % [{}, {}] ({:.0} % interval), {}",
        r.world,
        percent(r.estimate),
        percent(r.interval[0]),
        percent(r.interval[1]),
        100.0 * r.confidence,
        r.method.name()
    );
    let _ = writeln!(
        out,
        "  {} runs: {} exploring, {} estimating; {} failing, effective sample size {:.1}",
        r.runs,
        r.exploration_runs,
        r.runs - r.exploration_runs,
        r.failing_runs,
        r.effective_sample_size
    );
    if r.estimate > 0.0 {
        let _ = writeln!(
            out,
            "  plain Monte Carlo needs {:.0} runs for this precision ({:.1}× these)",
            r.monte_carlo_runs,
            r.monte_carlo_runs / r.runs as f64
        );
    }
    for m in &r.modes {
        let _ = writeln!(out, "{}", mode_line(m));
    }
    if let Some((max, verdict)) = gate {
        let _ = writeln!(
            out,
            "  --max {max}: upper end {} % {}",
            percent(r.interval[1]),
            match verdict {
                RateVerdict::Below => "is below it: passes",
                _ => "is not below it: fails",
            }
        );
    }
    out
}

/// A failure mode: what fails, its share, and the parameters it narrows.
fn mode_line(m: &FailureMode) -> String {
    let mut line = format!(
        "  failure mode {}: {:.0} % of the estimate, {} failing draws",
        m.name(),
        100.0 * m.share,
        m.draws
    );
    let narrow: Vec<String> = m
        .spans
        .iter()
        .filter(|s| s.high - s.low < 0.8)
        .map(|s| format!("{} in quantiles {:.3}–{:.3}", s.field, s.low, s.high))
        .collect();
    if !narrow.is_empty() {
        let _ = write!(line, "; {}", narrow.join(", "));
    }
    line
}
