//! The world's `[criteria]` as a list of checks: each with its name,
//! expected and actual value and verdict; optional checks are reported but
//! do not decide the verdict.

use itersteer::scenario::{run, NullRecorder, RunOptions, RunSummary};
use itersteer::world::{Check, World, CHECK_NAMES};

const BASE: &str = include_str!("../fixtures/base_world.toml");

/// The base world (the S-curve) with lines added to its `[criteria]`.
fn with_criteria(lines: &str) -> World {
    let text = BASE.replacen("[criteria]\n", &format!("[criteria]\n{lines}\n"), 1);
    World::parse(&text, "criteria.toml").unwrap_or_else(|e| panic!("{e}"))
}

fn refused(lines: &str) -> String {
    let text = BASE.replacen("[criteria]\n", &format!("[criteria]\n{lines}\n"), 1);
    World::parse(&text, "bad.toml").unwrap_err().to_string()
}

fn run_world(world: &World) -> RunSummary {
    run(world, RunOptions::default(), &mut NullRecorder)
}

#[test]
fn every_criterion_is_a_named_check_in_the_documented_order() {
    let world = with_criteria(
        "max_rms_cross_track_error = 0.05\nmax_heading_error = 0.2\nmax_time_over_limit = 0.5\nmax_recoveries = 20\nmax_time_over_first_plan = 0.5",
    );
    let s = run_world(&world);
    let names: Vec<&str> = s.checks.iter().map(|c| c.name.name()).collect();
    assert_eq!(names, CHECK_NAMES);
    assert!(s.passed, "{:#?}", s.checks);
    let get = |name: &str| s.checks.iter().find(|c| c.name.name() == name).unwrap();
    assert_eq!(
        get("max_rms_cross_track_error").actual,
        format!("{:.4} m", s.cross_track_rms)
    );
    assert_eq!(
        get("max_heading_error").actual,
        format!("{:.4} rad", s.heading_error_max)
    );
    assert!(s.heading_error_max > 0.0 && s.heading_error_max < 0.2);
    assert_eq!(get("max_recoveries").actual, s.recoveries.to_string());
    let tf = s.first_plan_tf.unwrap();
    assert_eq!(
        get("max_time_over_first_plan").expected,
        format!(
            "goal within {:.3} s (first plan's tf {tf:.3} s + 50 %)",
            tf * 1.5
        )
    );
    let v = get("velocity_limit");
    assert_eq!(
        v.actual,
        format!(
            "{:.4} ({:+.1} % of the limit; above it {:.2} % of the time)",
            s.velocity.true_max,
            (s.velocity.true_max / s.velocity.limit - 1.0) * 100.0,
            s.velocity.share_above * 100.0
        )
    );
}

#[test]
fn unset_criteria_are_not_checked() {
    let s = run_world(&with_criteria(""));
    let names: Vec<&str> = s.checks.iter().map(|c| c.name.name()).collect();
    assert_eq!(
        names,
        [
            "reach_goal",
            "max_cross_track_error",
            "velocity_limit",
            "acceleration_limit",
            "jerk_limit",
            "no_collision",
            "max_planner_failures",
            "max_degraded_plans"
        ]
    );
}

#[test]
fn failed_check_fails_the_run_unless_it_is_optional() {
    // No real run keeps its RMS cross-track error under a micrometre.
    let strict = run_world(&with_criteria("max_rms_cross_track_error = 1e-6"));
    assert!(!strict.passed);
    let rms = strict
        .checks
        .iter()
        .find(|c| c.name.name() == "max_rms_cross_track_error")
        .unwrap();
    assert!(!rms.passed && !rms.optional);

    let lenient = run_world(&with_criteria(
        "max_rms_cross_track_error = 1e-6\noptional = [\"max_rms_cross_track_error\"]",
    ));
    assert!(lenient.passed, "{:#?}", lenient.checks);
    let rms = lenient
        .checks
        .iter()
        .find(|c| c.name.name() == "max_rms_cross_track_error")
        .unwrap();
    assert!(!rms.passed && rms.optional);
}

#[test]
fn time_to_goal_is_judged_against_the_first_plan() {
    // The S-curve's first plan is the plan the run follows; arriving with
    // no slack at all against it is not expected, 50 % is.
    let s = run_world(&with_criteria("max_time_over_first_plan = 0.0"));
    let c = s
        .checks
        .iter()
        .find(|c| c.name.name() == "max_time_over_first_plan")
        .unwrap();
    let tf = s.first_plan_tf.unwrap();
    let time = s.duration;
    assert_eq!(c.passed, time <= tf);
    assert_eq!(
        c.actual,
        format!("{time:.3} s ({:+.1} %)", (time / tf - 1.0) * 100.0)
    );
}

#[test]
fn unknown_optional_check_is_refused_with_its_name() {
    assert_eq!(
        refused("optional = [\"reach_goal\", \"arrive_early\"]"),
        format!(
            "bad.toml:42: criteria.optional[1] = \"arrive_early\": is not a check; expected one of {}",
            CHECK_NAMES.join(", ")
        )
    );
}

#[test]
fn share_of_time_above_one_is_refused() {
    assert_eq!(
        refused("max_time_over_limit = 1.5"),
        "bad.toml:42: criteria.max_time_over_limit = 1.5: is a fraction of the run and must not exceed 1"
    );
}

#[test]
fn negative_heading_bound_is_refused() {
    assert_eq!(
        refused("max_heading_error = -0.1"),
        "bad.toml:42: criteria.max_heading_error = -0.1: must not be negative"
    );
}

#[test]
fn unknown_expected_failure_is_refused_with_its_name() {
    assert_eq!(
        refused("expected_failures = [\"collide\"]"),
        format!(
            "bad.toml:42: criteria.expected_failures[0] = \"collide\": is not a check; expected one of {}",
            CHECK_NAMES.join(", ")
        )
    );
}

#[test]
fn run_failing_exactly_its_expected_checks_is_as_expected() {
    let s = run_world(&with_criteria(
        "max_rms_cross_track_error = 1e-6\nexpected_failures = [\"max_rms_cross_track_error\"]",
    ));
    assert!(!s.passed);
    assert_eq!(s.failed_checks, [Check::MaxRmsCrossTrackError]);
    assert!(s.as_expected);
}

#[test]
fn check_lines_align_the_actual_values_in_one_column() {
    // `pass ` or `FAIL `, the name padded to 25, a space: the actual value
    // starts at column 31 on every line.
    let s = run_world(&with_criteria("max_rms_cross_track_error = 1e-6"));
    for c in &s.checks {
        let line = c.line();
        let head = format!(
            "{} {:<25} ",
            if c.passed { "pass" } else { "FAIL" },
            c.name.name()
        );
        assert!(line.starts_with(&head), "{line:?}");
        assert!(!line[head.len()..].starts_with(' '), "{line:?}");
    }
}

#[test]
fn every_check_has_a_margin_of_the_sign_of_its_verdict_and_in_its_unit() {
    // Every criterion set, some tight enough to fail.
    let world = with_criteria(
        "max_rms_cross_track_error = 0.0001\nmax_heading_error = 0.2\nmax_time_over_limit = 0.5\nmax_recoveries = 0\nmax_time_over_first_plan = 0.001\noptional = [\"max_rms_cross_track_error\", \"max_time_over_first_plan\"]",
    );
    let s = run_world(&world);
    assert_eq!(s.checks.len(), CHECK_NAMES.len());
    for c in &s.checks {
        assert_eq!(c.passed, c.margin >= 0.0, "{c:?}");
        assert!(c.margin.is_finite(), "{c:?}");
    }
    let get = |check: Check| s.checks.iter().find(|c| c.name == check).unwrap();
    let c = &world.spec.criteria;
    // Shares of the bound left, from the summary's own figures.
    let share = |value: f64, bound: f64| (bound - value) / bound;
    assert_eq!(
        get(Check::MaxCrossTrackError).margin,
        share(s.cross_track_max, c.max_cross_track_error)
    );
    assert_eq!(
        get(Check::MaxRmsCrossTrackError).margin,
        share(s.cross_track_rms, 0.0001)
    );
    assert!(get(Check::MaxRmsCrossTrackError).margin < 0.0);
    let v_bound = s.velocity.limit * (1.0 + c.limit_tolerance);
    assert_eq!(
        get(Check::VelocityLimit).margin,
        share(s.velocity.true_max, v_bound)
    );
    let reached = s.duration;
    assert_eq!(
        get(Check::ReachGoal).margin,
        share(reached, world.spec.goal.timeout)
    );
    // Counts: allowed − count + ½.
    assert_eq!(
        get(Check::MaxRecoveries).margin,
        0.5 - f64::from(s.recoveries)
    );
    assert_eq!(get(Check::NoCollision).margin, 1.0);
    // The run's margin is the smallest of the checks that decide it.
    let deciding = s.checks.iter().filter(|c| !c.optional);
    let smallest = deciding.map(|c| c.margin).fold(f64::INFINITY, f64::min);
    assert_eq!(s.margin(), smallest);
    assert!(s.margin() >= 0.0 && s.passed);
}

#[test]
fn a_goal_not_reached_has_minus_the_share_of_the_route_left() {
    let world = with_criteria("");
    let mut short = world.spec.clone();
    short.goal.timeout = 5.0;
    let text = toml::to_string(&short).unwrap();
    let world = World::parse(&text, "short.toml").unwrap();
    let s = run_world(&world);
    let goal = s
        .checks
        .iter()
        .find(|c| c.name == Check::ReachGoal)
        .unwrap();
    assert!(!goal.passed);
    let route = world.goal_s - world.start_s;
    assert!(s.goal_distance > 0.0 && s.goal_distance < route);
    assert_eq!(goal.margin, -s.goal_distance / route);
}
