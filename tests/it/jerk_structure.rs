//! A plan that a certificate decides has the structure of the continuous
//! optimum: constant-jerk segments and at most two transition samples per
//! switch, and, for example 1, the optimum's total variation of the jerk;
//! so does an LP's plan once its total variation is minimized.

use itersteer::mtc::continuous::min_time_profile;
use itersteer::mtc::{paper_example, plan, Method, PlanRequest, PlannerSettings, Proof};

/// Total variation of a jerk sequence that starts and ends at zero, m/s³.
fn total_variation(jerk: &[f64]) -> f64 {
    let mut padded = vec![0.0];
    padded.extend_from_slice(jerk);
    padded.push(0.0);
    padded.windows(2).map(|w| (w[1] - w[0]).abs()).sum()
}

/// Maximal runs of equal jerk (to 1e-12) of at least three samples (the
/// segments), and the transition samples between consecutive ones.
fn segments(jerk: &[f64]) -> (Vec<f64>, Vec<usize>) {
    let mut runs: Vec<(usize, usize)> = Vec::new();
    let mut start = 0;
    for k in 1..=jerk.len() {
        if k == jerk.len() || (jerk[k] - jerk[start]).abs() > 1e-12 {
            if k - start >= 3 {
                runs.push((start, k));
            }
            start = k;
        }
    }
    let levels = runs.iter().map(|r| jerk[r.0]).collect();
    let gaps = runs.windows(2).map(|w| w[1].0 - w[0].1).collect();
    (levels, gaps)
}

#[test]
fn certified_plans_have_the_continuous_optimums_segments() {
    for n in 1..=3 {
        let request = paper_example(n, 0.01).unwrap();
        let p = plan(&request, &PlannerSettings::default()).unwrap();
        assert_eq!(
            p.stats.feasible_by(p.kf_star),
            Some(Proof::Certificate),
            "example {n}"
        );
        let jerk = p.trajectory.jerk();
        let (levels, gaps) = segments(jerk);
        // Each segment's jerk is a bound or zero.
        for level in &levels {
            let j = request.limits.j_max;
            assert!(
                level.abs() < 1e-12 || (level.abs() - j).abs() < 1e-12,
                "example {n}: segment at {level}"
            );
        }
        assert!(gaps.iter().all(|g| *g <= 2), "example {n}: gaps {gaps:?}");
        // At most seven segments (two velocity changes of three phases and a
        // cruise), and at most two transition samples at either end.
        assert!(levels.len() <= 7, "example {n}: {} segments", levels.len());
        let (first, last) = runs_span(jerk);
        assert!(
            first <= 2,
            "example {n}: starts with {first} transition samples"
        );
        assert!(
            last + 2 >= jerk.len(),
            "example {n}: ends with {} transition samples",
            jerk.len() - last
        );
    }
}

/// Where the first run of constant jerk starts and the last ends.
fn runs_span(jerk: &[f64]) -> (usize, usize) {
    let mut start = 0;
    let mut spans = Vec::new();
    for k in 1..=jerk.len() {
        if k == jerk.len() || (jerk[k] - jerk[start]).abs() > 1e-12 {
            if k - start >= 3 {
                spans.push((start, k));
            }
            start = k;
        }
    }
    (
        spans.first().map_or(0, |s| s.0),
        spans.last().map_or(0, |s| s.1),
    )
}

/// Total variation of the jerk of the continuous optimum, m/s³.
fn optimum_total_variation(request: &PlanRequest) -> f64 {
    let optimum = min_time_profile(request.start, request.goal, &request.limits).unwrap();
    let levels: Vec<f64> = optimum.phases.iter().map(|p| p.1).collect();
    total_variation(&levels)
}

#[test]
fn example_one_total_variation_of_the_jerk_is_the_optimums() {
    let request = paper_example(1, 0.01).unwrap();
    let continuous = optimum_total_variation(&request);
    let certified = plan(&request, &PlannerSettings::default()).unwrap();
    let tv = total_variation(certified.trajectory.jerk());
    assert!(
        (tv - continuous).abs() <= 0.05 * continuous,
        "{tv} against the optimum's {continuous}"
    );
}

#[test]
fn lp_plans_are_smoothed_to_the_optimums_total_variation() {
    let request = paper_example(1, 0.01).unwrap();
    let continuous = optimum_total_variation(&request);
    let lp = PlannerSettings::default().method(Method::Lp);
    let smoothed = plan(&request, &lp).unwrap();
    let smoothing = smoothed.stats.smoothing.as_ref().expect("a smoothing LP");
    assert!(smoothing.feasible, "{smoothing:?}");
    let tv = total_variation(smoothed.trajectory.jerk());
    assert!(
        (tv - continuous).abs() <= 0.05 * continuous,
        "{tv} against the optimum's {continuous}"
    );
    // The feasibility LP's own sequence chatters.
    let raw = plan(&request, &lp.smooth_lp_jerk(false)).unwrap();
    assert!(raw.stats.smoothing.is_none());
    assert_eq!(raw.kf_star, smoothed.kf_star);
    assert!(total_variation(raw.trajectory.jerk()) > 1.05 * continuous);
}
