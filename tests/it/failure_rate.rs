//! A seeded world that declares `criteria.max_failure_rate` is judged by
//! its rate over a sweep's runs, not by each run: failed when the rate's
//! exact 95 % interval lies wholly above the declared rate, passed when it
//! lies wholly below, passed with a warning when it holds it. Its failing
//! runs are still listed.

use std::path::Path;

use crate::common::{fresh_dir, itersteer};
use itersteer::scenario::rate::failure_rates;
use itersteer::scenario::results::SweepResults;

/// A benchmark world whose corner fails a few per cent of its draws.
const WORLD: &str = "benches/falsification/corner.toml";

fn results(dir: &Path) -> SweepResults {
    let text = std::fs::read_to_string(dir.join("results.json")).unwrap();
    SweepResults::from_json(&text, "results.json").unwrap()
}

/// The line the table gives a variant, from its runs as counted here and
/// the Clopper–Pearson interval (checked against scipy in `stats_scipy`).
fn expected_line(r: &SweepResults, rate: &str, judgment: &str) -> String {
    let set = format!("criteria.max_failure_rate={rate}");
    let runs: Vec<_> = r
        .cases
        .iter()
        .filter(|c| c.case.overrides == [set.clone()])
        .collect();
    let failed = runs.iter().filter(|c| !c.ok).count() as u64;
    let (lo, hi) = itersteer::stats::clopper_pearson(failed, runs.len() as u64, 0.05);
    let declared: f64 = rate.parse().unwrap();
    format!(
        "  bench-corner {set}: {failed} of {} runs failed: {:.2} %, exact 95 % interval [{:.2} %, {:.2} %]; declared at most {:.2} %: {judgment}",
        runs.len(),
        100.0 * failed as f64 / runs.len() as f64,
        100.0 * lo,
        100.0 * hi,
        100.0 * declared
    )
}

/// A sweep of seeds 1–100 of [`WORLD`] into `out`, with the declared
/// rates `rates` as `--set` values.
fn sweep(out: &Path, rates: &str, more: &[&str]) -> std::process::Output {
    let set = format!("criteria.max_failure_rate={rates}");
    let mut args = vec![
        "sweep", WORLD, "--seeds", "1..100", "--quiet", "--record", "none",
    ];
    args.extend(["--set", &set, "--out", out.to_str().unwrap()]);
    args.extend(more);
    itersteer(&args)
}

#[test]
fn sweep_judges_a_declared_failure_rate_below_within_and_above_its_interval() {
    let out = fresh_dir("failure_rate_three");
    let junit = out.join("junit.xml");
    let o = sweep(
        &out,
        "0.001,0.05,0.5",
        &["--junit", junit.to_str().unwrap()],
    );
    let stdout = String::from_utf8_lossy(&o.stdout);
    // Only the rate wholly above its bound fails the sweep.
    assert_eq!(o.status.code(), Some(3), "{stdout}");
    let r = results(&out);
    let lines: Vec<&str> = stdout.lines().collect();
    for (rate, judgment) in [
        ("0.001", "above it (fails)"),
        ("0.05", "too few seeds to tell (passes, with a warning)"),
        ("0.5", "below it (passes)"),
    ] {
        let line = expected_line(&r, rate, judgment);
        assert!(lines.contains(&line.as_str()), "{line}\nnot in\n{stdout}");
    }
    // The failing runs are still listed, marked as judged by the rate.
    let failing = r.cases.iter().filter(|c| !c.ok).count();
    assert!(
        failing >= 3,
        "{failing} failing runs: the corner must fail in every variant"
    );
    let marked = stdout
        .matches("[the world is judged by its failure rate]")
        .count();
    assert_eq!(marked, failing);
    assert_eq!(r.missed(), 0);
    assert_eq!(r.rates_above(), 1);
    // The JSON carries the same rates, and JUnit fails the one rate alone.
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("results.json")).unwrap()).unwrap();
    assert_eq!(json["format"], "itersteer.sweep/3");
    let verdicts: Vec<&str> = json["rates"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x["verdict"].as_str().unwrap())
        .collect();
    assert_eq!(verdicts, ["above", "too_few_seeds", "below"]);
    assert_eq!(
        serde_json::to_value(failure_rates(&r.cases, true)).unwrap(),
        json["rates"]
    );
    let xml = std::fs::read_to_string(&junit).unwrap();
    assert!(
        xml.contains(
            "<testsuites name=\"itersteer sweep\" tests=\"303\" failures=\"1\" errors=\"0\">"
        ),
        "{xml}"
    );
    assert_eq!(xml.matches("<failure ").count(), 1, "{xml}");
    assert!(xml.contains("type=\"failure_rate\""));
}

#[test]
fn sweep_passes_with_a_warning_when_its_seeds_cannot_tell_the_rate_from_its_bound() {
    let out = fresh_dir("failure_rate_straddle");
    let o = sweep(&out, "0.05", &[]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.starts_with("warning: bench-corner criteria.max_failure_rate=0.05: too few seeds to tell whether its failure rate is within 5.00 %; more seeds narrow the interval\n"),
        "{stderr}"
    );
    let r = results(&out);
    assert!(
        r.cases.iter().any(|c| !c.ok),
        "the corner fails some of its draws"
    );
    assert!(r.ok());
    // A run that broke, or was interrupted, is judged by itself, not
    // absorbed into the rate.
    let mut broken = r.clone();
    let passed = broken.cases.iter().position(|c| c.ok).unwrap();
    broken.cases[passed].verdict = itersteer::world::Verdict::Error;
    broken.cases[passed].error = Some("the draw is no world".into());
    broken.cases[passed].ok = false;
    let other = broken.cases.iter().rposition(|c| c.ok).unwrap();
    broken.cases[other].verdict = itersteer::world::Verdict::Interrupted;
    broken.cases[other].ok = false;
    assert_eq!(broken.missed(), 2);
    assert!(!broken.ok());
    assert_eq!(broken.rates()[0].runs, r.rates()[0].runs - 2);
    assert_eq!(broken.rates()[0].failed, r.rates()[0].failed);
}

#[test]
fn shards_leave_the_rate_to_their_merge() {
    // Each shard holds a part of the seeds: judging each would be one test
    // per shard at 95 %. Only the merged whole is judged.
    let base = fresh_dir("failure_rate_shards");
    let mut dirs = Vec::new();
    for k in 1..=2 {
        let out = base.join(format!("shard{k}"));
        let shard = format!("{k}/2");
        let o = sweep(&out, "0.001", &["--shard", &shard]);
        let stdout = String::from_utf8_lossy(&o.stdout);
        assert_eq!(o.status.code(), Some(0), "{stdout}");
        assert!(
            stdout.contains("; declared at most 0.10 %: judged once the shards are merged\n"),
            "{stdout}"
        );
        dirs.push(out);
    }
    let o = itersteer(&[
        "merge",
        dirs[0].to_str().unwrap(),
        dirs[1].to_str().unwrap(),
    ]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(3), "{stdout}");
    let whole = sweep(&base.join("whole"), "0.001", &[]);
    let expected = expected_line(&results(&base.join("whole")), "0.001", "above it (fails)");
    assert!(
        stdout.lines().any(|l| l == expected),
        "{expected}\nnot in\n{stdout}"
    );
    assert_eq!(whole.status.code(), Some(3));
}

#[test]
fn failure_rates_are_refused_where_they_mean_nothing() {
    for (set, message) in [
        (
            "criteria.max_failure_rate=0.1",
            "error: worlds/s_curve.toml (with --set criteria.max_failure_rate=0.1):43: criteria.max_failure_rate = 0.1: the world draws nothing and has no sensor noise, so every seed runs the same world: give a field a distribution (see worlds/README.md)\n",
        ),
        (
            "criteria.max_failure_rate=1.5",
            "error: worlds/s_curve.toml (with --set criteria.max_failure_rate=1.5):43: criteria.max_failure_rate = 1.5: is a share of the seeds and must lie between 0 and 1, both excluded\n",
        ),
        (
            "criteria.max_failure_rate=0",
            "error: worlds/s_curve.toml (with --set criteria.max_failure_rate=0):43: criteria.max_failure_rate = 0: is a share of the seeds and must lie between 0 and 1, both excluded\n",
        ),
        (
            "criteria.max_failure_rate=nan",
            "error: worlds/s_curve.toml (with --set criteria.max_failure_rate=nan):43: criteria.max_failure_rate = NaN: must be a finite number\n",
        ),
    ] {
        let o = itersteer(&["run", "worlds/s_curve.toml", "--set", set]);
        assert_eq!(o.status.code(), Some(1), "{set}");
        assert_eq!(String::from_utf8_lossy(&o.stderr), message);
    }
}

#[test]
fn a_drawn_world_written_out_leaves_the_rate_behind() {
    // The concrete file of one draw is one world: the same run at every
    // seed, which a failure rate cannot judge.
    let world = itersteer::world::World::load("worlds/randomized_s_curve.toml").unwrap();
    assert_eq!(world.spec.criteria.max_failure_rate, Some(0.011));
    let text = world.concrete_text(7).unwrap();
    assert!(!text.contains("max_failure_rate"), "{text}");
    let concrete = itersteer::world::World::parse(&text, "drawn.toml").unwrap();
    assert_eq!(concrete.spec.criteria.max_failure_rate, None);
}
