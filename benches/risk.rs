//! `itersteer risk` on the falsification benchmark: for each world of
//! `benches/falsification/`, 40 seeded estimates at budget 1000, how many
//! of their 95 % intervals cover the world's fraction over 20 000 seeds,
//! and the runs plain Monte Carlo needs for the same relative half-width.
//!
//! `cargo bench --bench risk` (release), or with `--profile dev` to reuse
//! the test build; `-- WORLD...` for some worlds; `RISK_SEEDS` and
//! `RISK_BUDGET` change the count and the budget (default 1000).

use std::time::Instant;

use itersteer::scenario::risk::{risk, Settings};
use itersteer::world::World;

/// The worlds, their failing seeds and the seeds swept
/// (benches/falsification/README.md): 20 000 each, 50 000 for the rarest.
const WORLDS: [(&str, u64, u64); 7] = [
    ("corner", 501, 20_000),
    ("two_regions", 184, 20_000),
    ("three_way", 173, 20_000),
    ("flat_margin", 135, 20_000),
    ("band", 122, 20_000),
    ("high_dim", 104, 20_000),
    ("narrow_band", 90, 50_000),
];

fn env(name: &str, default: usize) -> usize {
    std::env::var(name).map_or(default, |s| s.parse().expect("a whole number"))
}

fn main() {
    let only: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with('-'))
        .collect();
    let (seeds, budget) = (env("RISK_SEEDS", 40) as u64, env("RISK_BUDGET", 1000));
    println!("| world (fraction) | covered | mean estimate | median relative half-width | Monte Carlo runs for it | ratio | mean s per estimate |");
    println!("|---|---|---|---|---|---|---|");
    for (name, failing, swept) in WORLDS {
        if !only.is_empty() && !only.iter().any(|o| o == name) {
            continue;
        }
        let world = World::load(format!(
            "{}/falsification/{name}.toml",
            env!("CARGO_MANIFEST_DIR")
        ))
        .expect("a shipped benchmark world");
        let p = failing as f64 / swept as f64;
        let started = Instant::now();
        let estimates: Vec<_> = (1..=seeds)
            .map(|seed| {
                let settings = Settings::default().with_budget(budget).with_seed(seed);
                risk(&world, &settings, &|_, _| {}).expect("an estimable world")
            })
            .collect();
        let seconds = started.elapsed().as_secs_f64() / seeds as f64;
        let covered = estimates
            .iter()
            .filter(|r| r.interval[0] <= p && p <= r.interval[1])
            .count();
        let mean = estimates.iter().map(|r| r.estimate).sum::<f64>() / seeds as f64;
        let mut widths: Vec<f64> = estimates.iter().map(|r| r.relative_half_width()).collect();
        widths.sort_by(f64::total_cmp);
        let h = widths[widths.len() / 2];
        // Monte Carlo's runs for a relative half-width `h` at the true `p`:
        // the normal interval's `z·sqrt(p(1 − p)/n) = h·p`.
        let z = 1.959_963_984_540_054;
        let monte_carlo = (z / h).powi(2) * (1.0 - p) / p;
        println!(
            "| {name} ({:.3} %) | {covered}/{seeds} | {:.3} % | {h:.3} | {monte_carlo:.0} | {:.1} | {seconds:.1} |",
            100.0 * p,
            100.0 * mean,
            budget as f64 / monte_carlo,
        );
        for r in &estimates {
            eprintln!(
                "{name}: {:.4} % [{:.4}, {:.4}] ess {:.1}",
                100.0 * r.estimate,
                100.0 * r.interval[0],
                100.0 * r.interval[1],
                r.effective_sample_size
            );
        }
    }
}
