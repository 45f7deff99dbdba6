//! `itersteer compare`: runs paired by world, overrides and seed; a sweep
//! against itself is unchanged; a known degradation regresses the figure
//! it worsens (and improves it the other way round); worlds whose seed
//! changes nothing are compared once; different seed sets are compared
//! unpaired and say so; false regressions on disjoint seeds stay within
//! the level's binomial bound; and each bad input has its message.

use std::path::{Path, PathBuf};

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::{json, Value};

use crate::common::{fresh_dir, itersteer};
use itersteer::scenario::compare::{compare, Class, Pairing, Settings, PASS_RATE};
use itersteer::scenario::results::SweepResults;

fn p(path: &Path) -> &str {
    path.to_str().unwrap()
}

/// Runs `itersteer sweep` into a fresh directory and returns it.
fn sweep(name: &str, args: &[&str]) -> PathBuf {
    let out = fresh_dir(&format!("compare/{name}"));
    let mut all = vec!["sweep"];
    all.extend_from_slice(args);
    all.extend(["--record", "none", "--quiet", "--out", p(&out)]);
    let o = itersteer(&all);
    assert!(
        matches!(o.status.code(), Some(0 | 3)),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    out
}

fn results(dir: &Path) -> SweepResults {
    let text = std::fs::read_to_string(dir.join("results.json")).unwrap();
    SweepResults::from_json(&text, "results.json").unwrap()
}

#[test]
fn a_sweep_compared_with_itself_is_unchanged_in_every_row() {
    let dir = sweep("itself", &["worlds/noisy_sensors.toml", "--seeds", "1..8"]);
    let o = itersteer(&["compare", p(&dir), p(&dir)]);
    let out = String::from_utf8(o.stdout).unwrap();
    assert_eq!(o.status.code(), Some(0), "{out}");
    let r = results(&dir);
    let c = compare(("a", &r), ("b", &r), &Settings::default()).unwrap();
    assert!(c.rows.len() > 20, "{out}");
    for row in &c.rows {
        assert_eq!(row.class, Class::Unchanged, "{row:?}");
        assert_eq!(row.pairing, Pairing::Paired);
        assert_eq!(row.shift, 0.0);
    }
    assert!(
        out.starts_with("noisy-sensors: paired runs, as expected 8/8"),
        "{out}"
    );
}

#[test]
fn a_weaker_lateral_gain_regresses_cross_track_and_the_reverse_improves_it() {
    let dir = sweep(
        "gains",
        &[
            "worlds/noisy_sensors.toml",
            "--seeds",
            "1..20",
            "--set",
            "supervisor.gains.k_lateral=4.0,1.0",
        ],
    );
    let r = results(&dir);
    let (strong, weak) = (
        "supervisor.gains.k_lateral=4.0",
        "supervisor.gains.k_lateral=1.0",
    );
    let run = |base: &str, new: &str| {
        let settings = Settings::default().with_variants(
            itersteer::scenario::compare::Variant(base.into()),
            itersteer::scenario::compare::Variant(new.into()),
        );
        compare(("sweep", &r), ("sweep", &r), &settings).unwrap()
    };
    let worse = run(strong, weak);
    let row = |c: &itersteer::scenario::compare::Comparison, figure: &str| {
        c.rows.iter().find(|r| r.figure == figure).unwrap().clone()
    };
    for figure in ["cross_track_max", "cross_track_rms"] {
        let r = row(&worse, figure);
        assert_eq!(r.class, Class::Regressed, "{r:?}");
        assert!(r.interval[0] > 0.0, "the interval excludes zero: {r:?}");
        assert!(r.p_holm.unwrap() < 0.05);
    }
    assert!(worse.regressed());
    let better = run(weak, strong);
    for figure in ["cross_track_max", "cross_track_rms"] {
        let r = row(&better, figure);
        assert_eq!(r.class, Class::Improved, "{r:?}");
        assert!(r.interval[1] < 0.0, "{r:?}");
    }
    // The same through the CLI: exit 3, the regressions printed first,
    // and one JUnit failure per regressed row of the JSON.
    let (json, junit) = (dir.join("compare.json"), dir.join("compare.xml"));
    let o = itersteer(&[
        "compare",
        p(&dir),
        "--base-variant",
        strong,
        "--new-variant",
        weak,
        "--json",
        p(&json),
        "--junit",
        p(&junit),
    ]);
    assert_eq!(o.status.code(), Some(3));
    let rows: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let rows = rows["rows"].as_array().unwrap();
    let regressed = rows.iter().filter(|r| r["class"] == "regressed").count();
    let xml = std::fs::read_to_string(&junit).unwrap();
    assert_eq!(xml.matches("<testcase ").count(), rows.len());
    assert_eq!(
        xml.matches("<failure type=\"regression\"").count(),
        regressed
    );
    assert!(xml.contains(&format!("failures=\"{regressed}\"")));
    let out = String::from_utf8(o.stdout).unwrap();
    let first = out
        .lines()
        .find(|l| l.starts_with("regressed") || l.starts_with("unchanged"))
        .unwrap();
    assert!(first.starts_with("regressed"), "{out}");
}

#[test]
fn a_world_whose_seed_changes_nothing_is_compared_once() {
    let base = sweep(
        "once_base",
        &["worlds/paper_example_1.toml", "--seeds", "1..5"],
    );
    let new = sweep(
        "once_new",
        &[
            "worlds/paper_example_1.toml",
            "--seeds",
            "1..5",
            "--set",
            "criteria.max_cross_track_error=0.06",
        ],
    );
    // Different overrides: different variants, nothing in common.
    let o = itersteer(&["compare", p(&base), p(&new)]);
    assert_eq!(o.status.code(), Some(1));
    let c = compare(
        ("a", &results(&base)),
        ("b", &results(&base)),
        &Settings::default(),
    )
    .unwrap();
    assert_eq!(c.groups[0].pairing, Pairing::SingleRun);
    for row in &c.rows {
        assert_eq!(row.runs, [1, 1], "{row:?}");
        assert_eq!(row.p, None);
        assert_eq!(row.class, Class::Unchanged);
    }
}

/// A synthetic case of world `world`, seed `seed` and cross-track RMS `x`.
fn case(index: usize, world: &str, seed: u64, x: f64, ok: bool) -> Value {
    json!({
        "index": index, "id": format!("{world}__seed{seed}"),
        "world_file": format!("worlds/{world}.toml"), "overrides": [], "seed": seed,
        "world": world, "verdict": if ok { "PASS" } else { "FAIL" }, "ok": ok,
        "outcome": "goal reached", "duration": 10.0, "checks": [], "failed_checks": [],
        "metrics": {
            "cross_track_max": 2.0 * x, "cross_track_rms": x, "heading_error_max": 0.1,
            "v_ratio": 0.99, "a_ratio": 0.9, "j_ratio": 0.9, "recoveries": 0,
            "planner_failures": 0, "time_over_first_plan": 1.0, "margin": 0.1
        },
        "error": null, "mcap": null, "seeded": true
    })
}

fn synthetic(cases: Vec<Value>) -> SweepResults {
    let doc = json!({
        "format": "itersteer.sweep/1", "total_cases": cases.len(), "shards": [], "cases": cases
    });
    SweepResults::from_json(&doc.to_string(), "synthetic").unwrap()
}

#[test]
fn different_seed_sets_are_compared_unpaired_and_say_so() {
    let base = synthetic(
        (0..30)
            .map(|i| case(i, "w", i as u64, 0.01, true))
            .collect(),
    );
    // Disjoint seeds, and overlapping ones of another count.
    let disjoint = synthetic(
        (0..30)
            .map(|i| case(i, "w", 100 + i as u64, 0.02, true))
            .collect(),
    );
    let longer = synthetic(
        (0..40)
            .map(|i| case(i, "w", i as u64, 0.01 + 0.0001 * i as f64, true))
            .collect(),
    );
    for new in [disjoint, longer] {
        let c = compare(("base", &base), ("new", &new), &Settings::default()).unwrap();
        assert_eq!(c.groups[0].pairing, Pairing::Unpaired);
        let rms = c
            .rows
            .iter()
            .find(|r| r.figure == "cross_track_rms")
            .unwrap();
        assert_eq!(rms.test, "mann-whitney");
        assert_eq!(
            c.rows.iter().find(|r| r.figure == PASS_RATE).unwrap().test,
            "fisher"
        );
        assert!(
            c.table()
                .contains("w: unpaired (the seed sets differ) runs"),
            "{}",
            c.table()
        );
    }
}

#[test]
fn a_changed_world_file_is_still_paired_and_named() {
    let with_hash = |hash: &str| {
        let cases = (0..10)
            .map(|i| {
                let mut c = case(i, "w", i as u64, 0.01, true);
                c["world_sha256"] = json!(hash);
                c
            })
            .collect();
        synthetic(cases)
    };
    let (base, new) = (with_hash("aa"), with_hash("bb"));
    let c = compare(("base", &base), ("new", &new), &Settings::default()).unwrap();
    assert!(c.groups[0].world_changed);
    assert_eq!(c.groups[0].pairing, Pairing::Paired);
    assert!(c.table().starts_with("w: paired runs, as expected 10/10"));
    assert!(c
        .table()
        .lines()
        .next()
        .unwrap()
        .ends_with("; the world file changed"));
    let same = compare(("base", &base), ("new", &base), &Settings::default()).unwrap();
    assert!(!same.groups[0].world_changed);
}

#[test]
fn a_world_on_one_side_only_is_listed_as_unmatched() {
    let mut cases: Vec<Value> = (0..10)
        .map(|i| case(i, "a", i as u64, 0.01, true))
        .collect();
    let base = synthetic(cases.clone());
    cases.extend((0..10).map(|i| case(10 + i, "b", i as u64, 0.01, true)));
    let new = synthetic(cases);
    let c = compare(("base", &base), ("new", &new), &Settings::default()).unwrap();
    assert_eq!(c.unmatched, [Vec::<String>::new(), vec!["b".to_string()]]);
    assert!(c.table().contains("unmatched: b only in the new results"));
    assert!(!c.regressed());
}

#[test]
fn false_regressions_on_disjoint_seeds_stay_within_the_levels_binomial_bound() {
    // One pool of 400 runs of one configuration, skewed and with failures,
    // split into 20 disjoint pairs of sets of 10: every difference is
    // chance.
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let pool: Vec<(f64, bool)> = (0..400)
        .map(|_| {
            (
                0.01 * (1.0 + rng.random::<f64>().powi(3)),
                rng.random_bool(0.9),
            )
        })
        .collect();
    let part = |k: usize, side: usize| {
        let cases = (0..10)
            .map(|i| {
                let seed = 20 * k + 10 * side + i;
                let (x, ok) = pool[seed];
                case(i, "w", seed as u64, x, ok)
            })
            .collect();
        synthetic(cases)
    };
    let false_regressions = (0..20)
        .filter(|&k| {
            let c = compare(
                ("base", &part(k, 0)),
                ("new", &part(k, 1)),
                &Settings::default(),
            );
            c.unwrap().regressed()
        })
        .count();
    // Holm holds each comparison's family-wise level at 5 %: the
    // comparisons that falsely regress are at most Binomial(20, 0.05),
    // whose 99th percentile is 4.
    eprintln!("{false_regressions} of 20 comparisons falsely regressed");
    assert!(false_regressions <= 4, "{false_regressions} of 20");
}

#[test]
fn bad_inputs_are_refused_with_their_reasons() {
    let dir = fresh_dir("compare/bad");
    let bad = dir.join("results.json");
    std::fs::write(
        &bad,
        "{\"format\": \"itersteer.sweep/2\", \"total_cases\": 1",
    )
    .unwrap();
    let cases = [
        (
            vec!["compare", p(&dir), p(&dir)],
            format!(
                "error: {}: not the results of an itersteer sweep: EOF while parsing an object at line 1 column 48\n",
                bad.display()
            ),
        ),
        (
            vec!["compare", "worlds", "worlds"],
            "error: worlds: no results.json or runs.parquet in it\n".to_string(),
        ),
    ];
    for (args, message) in cases {
        let o = itersteer(&args);
        assert_eq!(o.status.code(), Some(1));
        assert_eq!(String::from_utf8_lossy(&o.stderr), message);
    }
    let base = synthetic(
        (0..10)
            .map(|i| case(i, "a", i as u64, 0.01, true))
            .collect(),
    );
    let other = synthetic(
        (0..10)
            .map(|i| case(i, "b", i as u64, 0.01, true))
            .collect(),
    );
    let refused = |settings: Settings, new: &SweepResults| {
        compare(("base.json", &base), ("new.json", new), &settings)
            .unwrap_err()
            .to_string()
    };
    assert_eq!(
        refused(Settings::default(), &other),
        "base.json and new.json have no runs in common (paired by world, overrides and seed)"
    );
    assert_eq!(
        refused(Settings::default().with_alpha(1.5), &base),
        "--alpha = 1.5: must lie strictly between 0 and 1"
    );
    assert_eq!(
        refused(Settings::default().with_min_effect(f64::NAN), &base),
        "--min-effect = NaN: must be a finite share, at least 0"
    );
    assert!(refused(
        Settings::default().with_metrics(vec!["speed".into()]),
        &base
    )
    .starts_with(
        "--metric speed: not a figure; expected one of time_over_no_jerk_bound, cross_track_max,"
    ));
    let settings = Settings::default().with_variants(
        itersteer::scenario::compare::Variant("supervisor.kind=mtc".into()),
        itersteer::scenario::compare::Variant("supervisor.kind=trapezoid".into()),
    );
    assert_eq!(
        refused(settings, &base),
        "--base-variant supervisor.kind=mtc: no run of base.json has that override"
    );
}

#[test]
fn sweep_with_a_baseline_gates_on_regressions_and_says_why() {
    let base = sweep(
        "gate_base",
        &["worlds/noisy_sensors.toml", "--seeds", "1..10"],
    );
    let same = fresh_dir("compare/gate_same");
    let o = itersteer(&[
        "sweep",
        "worlds/noisy_sensors.toml",
        "--seeds",
        "1..10",
        "--record",
        "none",
        "--quiet",
        "--out",
        p(&same),
        "--baseline",
        p(&base),
    ]);
    let out = String::from_utf8(o.stdout).unwrap();
    assert_eq!(o.status.code(), Some(0), "{out}");
    assert!(out.contains(&format!(
        "against the baseline {}",
        base.join("results.json").display()
    )));
    // The same world, its lateral gain weakened in the file itself: the
    // runs pair, the world is said to have changed, and the gate fails.
    let dir = fresh_dir("compare/gate_weak");
    let text = std::fs::read_to_string("worlds/noisy_sensors.toml").unwrap();
    let weak = text.replace("k_lateral = 4.0", "k_lateral = 1.0");
    assert_ne!(weak, text);
    let file = dir.join("noisy_sensors.toml");
    std::fs::write(&file, weak).unwrap();
    let out_dir = dir.join("out");
    let o = itersteer(&[
        "sweep",
        p(&file),
        "--seeds",
        "1..10",
        "--record",
        "none",
        "--quiet",
        "--out",
        p(&out_dir),
        "--baseline",
        p(&base),
    ]);
    let out = String::from_utf8(o.stdout).unwrap();
    assert_eq!(o.status.code(), Some(3), "{out}");
    assert!(
        out.contains("noisy-sensors: paired runs, as expected 10/10"),
        "{out}"
    );
    assert!(out.contains("; the world file changed"), "{out}");
    let last = out.lines().last().unwrap();
    assert!(
        last.starts_with("exit 3: ") && last.ends_with(" figure(s) regressed against the baseline"),
        "{last}"
    );
    // A baseline that is not one: refused before anything runs.
    let nothing = fresh_dir("compare/gate_bad");
    let o = itersteer(&[
        "sweep",
        "worlds/noisy_sensors.toml",
        "--quiet",
        "--out",
        p(&nothing),
        "--baseline",
        "worlds",
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(
        String::from_utf8_lossy(&o.stderr),
        "error: worlds: no results.json or runs.parquet in it\n"
    );
    assert!(!nothing.join("results.json").exists());
}

#[test]
fn seeds_needed_give_the_stated_power_in_simulation() {
    // Paired differences N(effect, 1): with the seeds `seeds_needed` asks
    // for, the signed-rank test at 5 % rejects in about 80 % of 500
    // simulated sweeps (its standard error is 1.8 points).
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for effect in [0.3, 0.5] {
        let n = itersteer::stats::paired_seeds_needed(effect, 1.0, 0.05, 0.8).unwrap() as usize;
        let rejected = (0..500)
            .filter(|_| {
                let d: Vec<f64> = (0..n)
                    .map(|_| {
                        let u: f64 = (0..12).map(|_| rng.random::<f64>()).sum::<f64>() - 6.0;
                        effect + u
                    })
                    .collect();
                itersteer::stats::wilcoxon(&d).unwrap().p < 0.05
            })
            .count();
        let power = rejected as f64 / 500.0;
        eprintln!("effect {effect}: {n} paired seeds, power {power}");
        assert!(
            (0.73..=0.87).contains(&power),
            "effect {effect}: {n} seeds, power {power}"
        );
    }
}
