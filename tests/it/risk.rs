//! `itersteer risk`: a failure probability with a 95 % interval. Importance
//! sampling's interval covers a benchmark world's brute-force fraction with
//! fewer runs than Monte Carlo needs for its precision; Monte Carlo is the
//! sweep's own count; `--max` gates; bad input is refused with exact
//! messages.

use crate::common;
use common::{fresh_dir, itersteer};

use itersteer::scenario::risk::{risk, Method, Phase, Settings};
use itersteer::world::World;

const CORNER: &str = "benches/falsification/corner.toml";
/// `corner`'s failing seeds of 20 000 (benches/falsification/README.md).
const CORNER_FRACTION: f64 = 501.0 / 20_000.0;

fn stderr(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stderr).to_string()
}

#[test]
fn importance_sampling_covers_the_corner_with_fewer_runs_than_monte_carlo_needs() {
    let world = World::load(CORNER).unwrap();
    let r = risk(&world, &Settings::default().with_budget(600), &|_, _| {}).unwrap();
    assert_eq!(r.method, Method::ImportanceSampling);
    assert_eq!(r.runs, 600);
    assert_eq!(r.exploration_runs, 300);
    let [lo, hi] = r.interval;
    assert!(
        lo <= CORNER_FRACTION && CORNER_FRACTION <= hi,
        "{:?}",
        r.interval
    );
    assert!(lo < r.estimate && r.estimate < hi);
    // The proposal draws failures far more often than the world does ...
    let estimation = r.draws.iter().filter(|d| d.phase == Phase::Estimation);
    let failing = estimation.filter(|d| d.failed).count();
    assert_eq!(failing, r.failing_runs);
    assert!(failing as f64 > 5.0 * CORNER_FRACTION * 300.0, "{failing}");
    // ... and its estimate is worth more Monte Carlo runs than it spent.
    assert!(
        r.monte_carlo_runs > 2.0 * r.runs as f64,
        "{}",
        r.monte_carlo_runs
    );
    // The corner: low tyre friction and a large push.
    let mode = &r.modes[0];
    assert!(mode
        .checks
        .contains(&itersteer::world::Check::MaxCrossTrackError));
    assert!(
        mode.spans[0].high < 0.2 && mode.spans[1].low > 0.5,
        "{mode:?}"
    );
}

#[test]
fn monte_carlo_counts_the_failures_of_the_sweep_over_the_same_seeds() {
    let world = World::load(CORNER).unwrap();
    let settings = Settings::default()
        .with_method(Method::MonteCarlo)
        .with_budget(150)
        .with_seed(2);
    let r = risk(&world, &settings, &|_, _| {}).unwrap();
    // Seed 2 of budget 150: seeds 151 to 300, as the sweep runs them.
    let out = fresh_dir("risk_monte_carlo");
    let o = itersteer(&[
        "sweep",
        CORNER,
        "--seeds",
        "151..300",
        "--record",
        "none",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.code().is_some(), "{}", stderr(&o));
    let text = std::fs::read_to_string(out.join("results.json")).unwrap();
    let results: serde_json::Value = serde_json::from_str(&text).unwrap();
    let cases = results["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 150);
    let failed = cases.iter().filter(|c| c["ok"] == false).count();
    assert_eq!(r.failing_runs, failed);
    assert!(failed > 0);
    let (lo, hi) = itersteer::stats::clopper_pearson(failed as u64, 150, 0.05);
    assert_eq!(r.estimate, failed as f64 / 150.0);
    // Monte Carlo's interval is the exact one but for n − 1 trials.
    let (lo_eff, hi_eff) =
        itersteer::stats::clopper_pearson_effective(r.estimate * 149.0, 149.0, 0.05);
    assert!((r.interval[0] - lo_eff).abs() < 1e-12 && (r.interval[1] - hi_eff).abs() < 1e-12);
    assert!(r.interval[0] < lo && r.interval[1] > hi);
}

#[test]
fn same_seed_gives_the_same_estimate_byte_for_byte_whatever_the_jobs() {
    let dir = fresh_dir("risk_determinism");
    let json = |jobs: &str| {
        let path = dir.join(format!("risk_{jobs}.json"));
        let o = itersteer(&[
            "risk",
            CORNER,
            "--budget",
            "200",
            "--seed",
            "4",
            "--jobs",
            jobs,
            "--quiet",
            "--json",
            path.to_str().unwrap(),
        ]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        (std::fs::read(path).unwrap(), o.stdout)
    };
    assert_eq!(json("1"), json("2"));
}

#[test]
fn max_gates_on_the_intervals_upper_end() {
    let run = |max: &str| {
        itersteer(&[
            "risk",
            CORNER,
            "--method",
            "monte-carlo",
            "--budget",
            "200",
            "--max",
            max,
            "--quiet",
        ])
    };
    let below = run("0.2");
    assert_eq!(below.status.code(), Some(0), "{}", stderr(&below));
    let text = String::from_utf8_lossy(&below.stdout);
    assert!(text.contains("--max 0.2: upper end"), "{text}");
    assert!(text.contains("is below it: passes"), "{text}");
    // 200 runs cannot show a 2.5 % rate below 3 %: the upper end is above.
    let above = run("0.03");
    assert_eq!(above.status.code(), Some(3));
    let text = String::from_utf8_lossy(&above.stdout);
    assert!(text.contains("is not below it: fails"), "{text}");
}

#[test]
fn worlds_and_settings_risk_cannot_take_are_refused() {
    let cases: [(&[&str], &str); 7] = [
        (
            &["risk", "worlds/s_curve.toml"],
            "error: worlds/s_curve.toml: has no distribution to estimate a failure probability over: give a field a uniform, normal or choice (see worlds/README.md)\n",
        ),
        (
            &["risk", CORNER, "--set", "criteria.expected_failures=[\"max_cross_track_error\"]"],
            "error: benches/falsification/corner.toml (with --set criteria.expected_failures=[\"max_cross_track_error\"]): criteria.expected_failures = [max_cross_track_error]: risk estimates how often a world expected to pass fails\n",
        ),
        (&["risk", CORNER, "--budget", "50"], "error: budget 50: importance-sampling needs at least 100 runs\n"),
        (&["risk", CORNER, "--method", "monte-carlo", "--budget", "0"], "error: budget 0: monte-carlo needs at least 1 runs\n"),
        (&["risk", CORNER, "--max", "0"], "error: --max 0: must be a probability in (0, 1)\n"),
        (&["risk", CORNER, "--max", "NaN"], "error: --max NaN: must be a probability in (0, 1)\n"),
        (&["risk", CORNER, "--jobs", "0"], "error: --jobs 0: needs at least one job\n"),
    ];
    let dir = fresh_dir("risk_refused");
    let json = dir.join("risk.json");
    for (args, message) in cases {
        let mut args = args.to_vec();
        args.extend(["--quiet", "--json", json.to_str().unwrap()]);
        let o = itersteer(&args);
        assert_eq!(o.status.code(), Some(1), "{args:?}");
        assert_eq!(stderr(&o), message);
        assert!(!json.exists(), "{args:?} wrote output");
    }
}
