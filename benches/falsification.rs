//! The falsification benchmark's table, in the manner of ARCH-COMP's
//! falsification category: for each world of `benches/falsification/` and
//! each search method, the share of 20 seeded searches at budget 200 that
//! find a failing run (the falsification rate, with its Clopper–Pearson
//! interval) and the runs to the first failure, beside uniform random
//! sampling's rate computed from the world's measured failure fraction.
//!
//! `cargo bench --bench falsification` (release), or with
//! `--profile dev` to reuse the test build; `-- WORLD...` for some worlds.

use std::time::Instant;

use itersteer::scenario::falsify::{falsify, Method, Settings};
use itersteer::world::World;

const SEEDS: u64 = 20;
const BUDGET: usize = 200;

/// The worlds and their failure fractions over seeds 1..20 000
/// (benches/falsification/README.md).
const WORLDS: [(&str, u64); 7] = [
    ("corner", 501),
    ("two_regions", 184),
    ("three_way", 173),
    ("flat_margin", 135),
    ("band", 122),
    ("high_dim", 104),
    ("narrow_band", 34),
];
const REFERENCE_SEEDS: u64 = 20_000;

fn main() {
    let only: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with('-'))
        .collect();
    // The portfolio's share of space-filling runs and the methods, to
    // measure other splits and subsets.
    let share: f64 = std::env::var("FALSIFY_SPACE_FILLING_SHARE")
        .map_or(Settings::default().space_filling_share, |s| {
            s.parse().expect("a number")
        });
    let methods = std::env::var("FALSIFY_METHODS").unwrap_or_default();
    println!(
        "| world | method | found | rate [95 % CI] | median runs | mean runs | random, computed |"
    );
    println!("|---|---|---|---|---|---|---|");
    for (name, failing) in WORLDS {
        if !only.is_empty() && !only.iter().any(|o| o == name) {
            continue;
        }
        let world = World::load(format!(
            "{}/falsification/{name}.toml",
            env!("CARGO_MANIFEST_DIR")
        ))
        .expect("a shipped benchmark world");
        let p = failing as f64 / REFERENCE_SEEDS as f64;
        let computed = 1.0 - (1.0 - p).powi(BUDGET as i32);
        for method in Method::ALL {
            if !methods.is_empty() && !methods.split(',').any(|m| m == method.name()) {
                continue;
            }
            let started = Instant::now();
            let runs: Vec<Option<usize>> = (1..=SEEDS)
                .map(|seed| {
                    let settings = Settings::default()
                        .with_budget(BUDGET)
                        .with_seed(seed)
                        .with_method(method)
                        .with_space_filling_share(share)
                        .with_shrink(false);
                    let f = falsify(&world, &settings, &|_, _| {}).expect("a searchable world");
                    f.found.map(|i| i + 1)
                })
                .collect();
            let mut found: Vec<usize> = runs.iter().flatten().copied().collect();
            found.sort_unstable();
            let k = found.len() as u64;
            let (lo, hi) = itersteer::stats::clopper_pearson(k, SEEDS, 0.05);
            let median = match found.len() {
                0 => "–".to_string(),
                n if n % 2 == 1 => found[n / 2].to_string(),
                n => format!("{}", (found[n / 2 - 1] + found[n / 2]) as f64 / 2.0),
            };
            let mean = match found.len() {
                0 => "–".to_string(),
                n => format!("{:.1}", found.iter().sum::<usize>() as f64 / n as f64),
            };
            println!(
                "| {name} | {} | {k}/{SEEDS} | {:.0} % [{:.0}, {:.0}] | {median} | {mean} | {:.0} % |",
                method.name(),
                100.0 * k as f64 / SEEDS as f64,
                100.0 * lo,
                100.0 * hi,
                100.0 * computed
            );
            eprintln!(
                "{name} {}: {:.1} s; runs to the first failure {runs:?}",
                method.name(),
                started.elapsed().as_secs_f64()
            );
        }
    }
}
