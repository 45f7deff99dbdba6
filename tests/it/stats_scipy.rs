//! `itersteer::stats` against `scipy.stats` on the same numbers: every
//! p-value of the tests `compare` uses, the Wilson interval, Holm's
//! adjustment, and the Hodges–Lehmann intervals checked by inverting
//! scipy's tests at their ends.

use std::io::Write as _;
use std::process::{Command, Stdio};

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::{json, Value};

use crate::common::python::venv_python;
use itersteer::stats;

/// scipy's answers to `problems` (see tests/python/stats_check.py).
fn scipy(problems: &[Value]) -> Vec<Value> {
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/python/stats_check.py");
    let mut child = Command::new(venv_python())
        .arg(script)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let input = serde_json::to_vec(problems).unwrap();
    child.stdin.take().unwrap().write_all(&input).unwrap();
    let o = child.wait_with_output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

fn close(ours: f64, theirs: f64) -> bool {
    (ours - theirs).abs() <= 1e-12 + 1e-8 * theirs.abs()
}

/// `n` normal draws of mean `mean`, rounded to `step` when it is non-zero.
fn sample(rng: &mut ChaCha8Rng, n: usize, mean: f64, step: f64) -> Vec<f64> {
    (0..n)
        .map(|_| {
            let u: f64 = (0..12).map(|_| rng.random::<f64>()).sum::<f64>() - 6.0;
            let x = mean + u;
            if step > 0.0 {
                (x / step).round() * step
            } else {
                x
            }
        })
        .collect()
}

#[test]
fn wilcoxon_p_values_equal_scipys() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    // Exact, sign flips (ties, zeros), and normal (with and without ties).
    let samples: Vec<Vec<f64>> = [
        (5, 0.5, 0.0),
        (12, 0.3, 0.5),
        (13, 0.0, 1.0),
        (30, 0.4, 0.0),
        (50, 0.2, 0.0),
        (51, 0.2, 0.0),
        (200, 0.1, 0.0),
        (200, 0.1, 0.5),
    ]
    .iter()
    .map(|&(n, mean, step)| sample(&mut rng, n, mean, step))
    .collect();
    let problems: Vec<Value> = samples
        .iter()
        .map(|d| json!({"kind": "wilcoxon", "d": d}))
        .collect();
    for (d, answer) in samples.iter().zip(scipy(&problems)) {
        let ours = stats::wilcoxon(d).unwrap();
        let (stat, p) = (
            answer["statistic"].as_f64().unwrap(),
            answer["p"].as_f64().unwrap(),
        );
        assert_eq!(ours.statistic, stat, "n = {}", d.len());
        assert!(
            close(ours.p, p),
            "n = {}: {} against scipy's {p}",
            d.len(),
            ours.p
        );
    }
}

#[test]
fn mann_whitney_p_values_equal_scipys() {
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    let pairs: Vec<(Vec<f64>, Vec<f64>)> = [
        (5, 7, 0.0),
        (6, 200, 0.0),
        (9, 9, 0.0),
        (200, 200, 0.0),
        (30, 40, 0.5),
    ]
    .iter()
    .map(|&(n1, n2, step)| {
        (
            sample(&mut rng, n1, 0.0, step),
            sample(&mut rng, n2, 0.3, step),
        )
    })
    .collect();
    let problems: Vec<Value> = pairs
        .iter()
        .map(|(x, y)| json!({"kind": "mannwhitneyu", "x": x, "y": y}))
        .collect();
    for ((x, y), answer) in pairs.iter().zip(scipy(&problems)) {
        let ours = stats::mann_whitney(x, y).unwrap();
        let (stat, p) = (
            answer["statistic"].as_f64().unwrap(),
            answer["p"].as_f64().unwrap(),
        );
        assert_eq!(ours.statistic, stat, "{} × {}", x.len(), y.len());
        assert!(
            close(ours.p, p),
            "{} × {}: {} against scipy's {p}",
            x.len(),
            y.len(),
            ours.p
        );
    }
}

#[test]
fn exact_binomial_fisher_and_wilson_equal_scipys() {
    let binomial = [(0, 0), (0, 5), (3, 10), (7, 9), (12, 40), (150, 400)];
    let tables = [
        [[3, 1], [1, 3]],
        [[10, 0], [2, 8]],
        [[190, 10], [175, 25]],
        [[0, 5], [0, 7]],
    ];
    let wilson = [(0, 10), (10, 10), (37, 50), (180, 200)];
    let mut problems: Vec<Value> = Vec::new();
    problems.extend(
        binomial
            .iter()
            .map(|&(k, n)| json!({"kind": "binomtest", "k": k, "n": n})),
    );
    problems.extend(tables.iter().map(|t| json!({"kind": "fisher", "table": t})));
    problems.extend(
        wilson
            .iter()
            .map(|&(k, n)| json!({"kind": "wilson", "k": k, "n": n, "alpha": 0.05})),
    );
    // scipy's binomtest refuses n = 0; its p-value is 1 by definition.
    let answers = scipy(&problems[1..]);
    assert_eq!(stats::binomial_test(0, 0), 1.0);
    let mut answers = answers.into_iter();
    for &(k, n) in &binomial[1..] {
        let p = answers.next().unwrap()["p"].as_f64().unwrap();
        assert!(close(stats::binomial_test(k, n), p), "binomtest({k}, {n})");
    }
    for t in &tables {
        let p = answers.next().unwrap()["p"].as_f64().unwrap();
        assert!(close(stats::fisher_exact(*t), p), "fisher_exact({t:?})");
    }
    for &(k, n) in &wilson {
        let a = answers.next().unwrap();
        let (lo, hi) = stats::wilson(k, n, 0.05);
        assert!(
            close(lo, a["lo"].as_f64().unwrap()),
            "wilson({k}, {n}) lo {lo}: {a}"
        );
        assert!(
            close(hi, a["hi"].as_f64().unwrap()),
            "wilson({k}, {n}) hi {hi}: {a}"
        );
    }
}

#[test]
fn clopper_pearson_equals_scipys_exact_interval() {
    // Down to the rare failures a falsification benchmark states: 4 in
    // 20 000 is 0.02 %.
    let cases = [
        (0, 10, 0.05),
        (10, 10, 0.05),
        (3, 20, 0.05),
        (1, 1, 0.05),
        (37, 50, 0.1),
        (10, 2000, 0.05),
        (4, 20_000, 0.05),
        (0, 50_000, 0.05),
        (480, 20_000, 0.01),
    ];
    let problems: Vec<Value> = cases
        .iter()
        .map(|&(k, n, alpha)| json!({"kind": "exact", "k": k, "n": n, "alpha": alpha}))
        .collect();
    for (&(k, n, alpha), a) in cases.iter().zip(scipy(&problems)) {
        let (lo, hi) = stats::clopper_pearson(k, n, alpha);
        let (their_lo, their_hi) = (a["lo"].as_f64().unwrap(), a["hi"].as_f64().unwrap());
        assert!(
            close(lo, their_lo),
            "clopper_pearson({k}, {n}) lo {lo}: {a}"
        );
        assert!(
            close(hi, their_hi),
            "clopper_pearson({k}, {n}) hi {hi}: {a}"
        );
    }
    assert_eq!(stats::clopper_pearson(0, 0, 0.05), (0.0, 1.0));
}

#[test]
fn holm_equals_the_step_down_computed_in_python() {
    let p = [0.001, 0.2, 0.013, 0.04, 0.04, 0.9, 0.0004];
    let answer = scipy(&[json!({"kind": "holm", "p": p})]);
    let theirs = answer[0]["p"].as_array().unwrap();
    for (ours, theirs) in stats::holm(&p).iter().zip(theirs) {
        assert!(close(*ours, theirs.as_f64().unwrap()));
    }
}

/// Shifts just inside and just outside each end of an interval.
fn around(lo: f64, hi: f64) -> [f64; 4] {
    let e = 1e-9 * (1.0 + lo.abs().max(hi.abs()));
    [lo - e, lo + e, hi - e, hi + e]
}

/// Outside, scipy rejects at 5 %; inside, it does not.
fn assert_inverts(p: &[Value], what: &str) {
    let p: Vec<f64> = p.iter().map(|v| v.as_f64().unwrap()).collect();
    assert!(
        p[0] < 0.05 && p[3] < 0.05,
        "{what}: outside the interval {p:?}"
    );
    assert!(
        p[1] >= 0.05 && p[2] >= 0.05,
        "{what}: inside the interval {p:?}"
    );
}

#[test]
fn hodges_lehmann_intervals_invert_scipys_tests() {
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let paired: Vec<Vec<f64>> = [20, 50, 200]
        .iter()
        .map(|&n| sample(&mut rng, n, 0.2, 0.0))
        .collect();
    let unpaired: Vec<(Vec<f64>, Vec<f64>)> = [(6, 30), (40, 60)]
        .iter()
        .map(|&(n1, n2)| {
            (
                sample(&mut rng, n1, 0.0, 0.0),
                sample(&mut rng, n2, 0.5, 0.0),
            )
        })
        .collect();
    let mut problems = Vec::new();
    for d in &paired {
        let s = stats::paired_shift(d, 0.05).unwrap();
        assert!(s.lo < s.estimate && s.estimate < s.hi, "{s:?}");
        problems.push(json!({"kind": "wilcoxon_at", "d": d, "thetas": around(s.lo, s.hi)}));
    }
    for (x, y) in &unpaired {
        let s = stats::unpaired_shift(x, y, 0.05).unwrap();
        assert!(s.lo < s.estimate && s.estimate < s.hi, "{s:?}");
        problems
            .push(json!({"kind": "mannwhitneyu_at", "x": x, "y": y, "thetas": around(s.lo, s.hi)}));
    }
    for (i, answer) in scipy(&problems).iter().enumerate() {
        assert_inverts(answer["p"].as_array().unwrap(), &format!("problem {i}"));
    }
}

#[test]
fn risk_interval_equals_scipys_beta_interval_of_the_effective_counts() {
    // Importance-sampling samples `1[fail] / q`: plain 0/1 draws, weighted
    // draws of a proposal that concentrates, and none failing.
    let plain: Vec<f64> = (0..200)
        .map(|i| if i % 40 == 3 { 1.0 } else { 0.0 })
        .collect();
    let weighted: Vec<f64> = (0..500)
        .map(|i| match i % 7 {
            0 => 0.02 + 0.001 * (i % 13) as f64,
            3 if i % 5 == 0 => 4.5,
            _ => 0.0,
        })
        .collect();
    let none = vec![0.0; 300];
    let cases = [(plain, 0.05, 1.0), (weighted, 0.05, 0.1), (none, 0.05, 0.1)];
    let problems: Vec<Value> = cases
        .iter()
        .map(|(y, alpha, defensive)| {
            json!({"kind": "weighted", "y": y, "alpha": alpha, "defensive": defensive})
        })
        .collect();
    for ((y, alpha, defensive), a) in cases.iter().zip(scipy(&problems)) {
        let (mean, [lo, hi], n_eff) =
            itersteer::scenario::risk::weighted_interval(y, 1.0 - alpha, *defensive);
        assert!(close(mean, a["mean"].as_f64().unwrap()), "mean {mean}: {a}");
        assert!(close(lo, a["lo"].as_f64().unwrap()), "lo {lo}: {a}");
        assert!(close(hi, a["hi"].as_f64().unwrap()), "hi {hi}: {a}");
        assert!(
            close(n_eff, a["n_eff"].as_f64().unwrap()),
            "n_eff {n_eff}: {a}"
        );
    }
}
