//! `itersteer compare` on two 3 400-run results files, the size of the 17
//! shipped worlds × 200 seeds: generated results (each run's figures
//! drawn, seeded), read from JSON and compared, as the CLI does. `cargo
//! bench --bench compare`.

use criterion::{criterion_group, criterion_main, Criterion};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::{json, Value};

use itersteer::scenario::compare::{compare, Settings};
use itersteer::scenario::dashboard::dashboard;
use itersteer::scenario::results::SweepResults;

/// The results of 17 worlds × 200 seeds, its figures drawn with `seed`: every
/// figure and margin varies, the dashboard's largest case.
fn results(seed: u64, worse: f64) -> String {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let checks = [
        "reach_goal",
        "max_cross_track_error",
        "velocity_limit",
        "acceleration_limit",
        "jerk_limit",
        "no_collision",
        "max_planner_failures",
        "max_degraded_plans",
        "max_recoveries",
    ];
    let mut cases = Vec::new();
    for w in 0..17 {
        for s in 0..200u64 {
            let x: f64 = 0.002 * (1.0 + rng.random::<f64>()) * (1.0 + worse * f64::from(w % 2));
            let checks: Vec<Value> = checks
                .iter()
                .map(|c| {
                    json!({"name": c, "expected": "", "actual": "", "passed": true,
                                "margin": rng.random::<f64>()})
                })
                .collect();
            cases.push(json!({
                "index": cases.len(), "id": format!("w{w}__seed{s}"),
                "world_file": format!("worlds/w{w}.toml"), "overrides": [], "seed": s,
                "world": format!("w{w}"), "verdict": "PASS", "ok": rng.random_bool(0.98),
                "outcome": "goal reached", "duration": 18.0, "checks": checks,
                "failed_checks": [],
                "metrics": {
                    "cross_track_max": 2.0 * x, "cross_track_rms": x,
                    "heading_error_max": rng.random::<f64>() * 0.01,
                    "v_ratio": 0.99 + 0.01 * rng.random::<f64>(), "a_ratio": 0.9 + 0.05 * rng.random::<f64>(),
                    "j_ratio": 1.0 + 0.01 * rng.random::<f64>(),
                    "recoveries": rng.random_range(0..3), "planner_failures": 0,
                    "time_over_first_plan": 1.0, "margin": rng.random::<f64>(),
                    "time_over_no_jerk_bound": 1.08 + 0.01 * rng.random::<f64>(),
                    "v_time_above": 0.01 * rng.random::<f64>(),
                    "a_time_above": 0.01 * rng.random::<f64>(),
                    "j_time_above": 0.02 * rng.random::<f64>(),
                    "degraded_plans": rng.random_range(0..2), "replans": rng.random_range(14..18),
                    "lp_solves_per_replan": 0.6 + 0.1 * rng.random::<f64>()
                },
                "error": null, "mcap": null, "world_sha256": "ab", "seeded": true
            }));
        }
    }
    json!({"format": "itersteer.sweep/2", "total_cases": cases.len(), "shards": [], "cases": cases})
        .to_string()
}

fn bench(c: &mut Criterion) {
    let (base, new) = (results(1, 0.0), results(2, 0.05));
    let mut group = c.benchmark_group("compare");
    group.sample_size(10);
    group.bench_function("two_3400_run_results", |b| {
        b.iter(|| {
            let base = SweepResults::from_json(&base, "base").unwrap();
            let new = SweepResults::from_json(&new, "new").unwrap();
            let c = compare(("base", &base), ("new", &new), &Settings::default()).unwrap();
            assert_eq!(c.groups.len(), 17);
            c.table().len()
        })
    });
    let parse = |text: &str| SweepResults::from_json(text, "results.json").unwrap();
    let (b, n) = (parse(&base), parse(&new));
    let comparison = compare(("base", &b), ("new", &n), &Settings::default()).unwrap();
    let link = |m: &str| m.to_string();
    let page = dashboard(&comparison, ["base", "new"], &link);
    eprintln!(
        "dashboard of two 3400-run results: {} bytes ({:.2} MB), {} panels",
        page.len(),
        page.len() as f64 / 1e6,
        page.matches("<figure>").count()
    );
    group.bench_function("dashboard_of_two_3400_run_results", |b| {
        b.iter(|| dashboard(&comparison, ["base", "new"], &link).len())
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
