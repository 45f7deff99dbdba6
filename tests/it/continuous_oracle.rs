//! The continuous-time minimum time against an independent oracle: Ruckig,
//! the official C++ library (built by cargo through the `ruckig` crate), on
//! seeded random cases with non-zero boundary velocities and accelerations.
//! Ruckig's bounds are symmetric, so these cases are too; asymmetric ones
//! are covered by the planner's agreement with the LP.

use itersteer::mtc::continuous::{min_time, min_time_profile};
use itersteer::mtc::{Limits, State};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Ruckig's minimum time for one degree of freedom.
fn ruckig_time(start: State, goal: State, l: &Limits) -> Option<f64> {
    let mut input = ruckig::InputParameter::new(1);
    input.current_position = vec![start.s];
    input.current_velocity = vec![start.v];
    input.current_acceleration = vec![start.a];
    input.target_position = vec![goal.s];
    input.target_velocity = vec![goal.v];
    input.target_acceleration = vec![goal.a];
    input.max_velocity = vec![l.v_max];
    input.max_acceleration = vec![l.a_max];
    input.max_jerk = vec![l.j_max];
    let mut planner = ruckig::Ruckig::new_direct_and_offline(1);
    let mut trajectory = ruckig::Trajectory::new_direct(1);
    let result = planner.calculate(&mut input, &mut trajectory);
    matches!(result, ruckig::Result::Working | ruckig::Result::Finished)
        .then(|| trajectory.get_duration())
}

/// A state strictly inside the limits that can stop its acceleration
/// without crossing a velocity limit (Proposition 1).
fn state_within(rng: &mut ChaCha8Rng, s: f64, l: &Limits) -> State {
    loop {
        let v = rng.random_range(-l.v_max..l.v_max);
        let a = rng.random_range(-l.a_max..l.a_max);
        let stop = v + a * a.abs() / (2.0 * l.j_max);
        if stop.abs() < l.v_max {
            return State::new(s, v, a);
        }
    }
}

fn random_case(rng: &mut ChaCha8Rng) -> (State, State, Limits) {
    let l = Limits::symmetric(
        rng.random_range(0.2..3.0),
        rng.random_range(0.1..2.0),
        rng.random_range(0.1..5.0),
    );
    let start = state_within(rng, 0.0, &l);
    let distance = rng.random_range(-3.0..6.0);
    let goal = state_within(rng, distance, &l);
    (start, goal, l)
}

#[test]
fn min_time_matches_ruckig_on_random_cases() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let mut compared = 0;
    let mut mismatches = Vec::new();
    let n: usize = std::env::var("ORACLE_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(20000);
    for case in 0..n {
        let (start, goal, l) = random_case(&mut rng);
        let Some(oracle) = ruckig_time(start, goal, &l) else {
            continue;
        };
        compared += 1;
        let ours = min_time(start, goal, &l);
        let agree = ours.is_some_and(|t| (t - oracle).abs() <= 1e-6 * (1.0 + oracle));
        if !agree {
            mismatches.push(format!(
                "case {case}: {start:?} -> {goal:?} {l:?}: ours {ours:?}, ruckig {oracle}"
            ));
        }
    }
    assert!(compared > n * 9 / 10, "only {compared} cases compared");
    assert!(
        mismatches.is_empty(),
        "{} of {compared} disagree:\n{}",
        mismatches.len(),
        mismatches[..mismatches.len().min(10)].join("\n")
    );
}

/// A state at an edge: acceleration at a bound or zero, velocity at the
/// largest that the acceleration still lets stop within the limit.
fn state_at_an_edge(rng: &mut ChaCha8Rng, s: f64, l: &Limits) -> State {
    let a = match rng.random_range(0..4) {
        0 => l.a_max,
        1 => -l.a_max,
        2 => 0.0,
        _ => rng.random_range(-l.a_max..l.a_max),
    };
    let reach = a * a.abs() / (2.0 * l.j_max);
    let v = match rng.random_range(0..3) {
        0 => l.v_max - reach.max(0.0) - 1e-9,
        1 => -l.v_max - reach.min(0.0) + 1e-9,
        _ => rng.random_range(-l.v_max..l.v_max),
    };
    State::new(s, v.clamp(-l.v_max, l.v_max), a)
}

#[test]
fn min_time_matches_ruckig_at_the_limits() {
    let mut rng = ChaCha8Rng::seed_from_u64(13);
    let mut mismatches = Vec::new();
    let mut compared = 0;
    for case in 0..20_000 {
        let l = Limits::symmetric(
            rng.random_range(0.2..3.0),
            rng.random_range(0.1..2.0),
            rng.random_range(0.1..5.0),
        );
        let start = state_at_an_edge(&mut rng, 0.0, &l);
        let distance = match rng.random_range(0..3) {
            0 => rng.random_range(-0.01..0.01),
            1 => rng.random_range(10.0..50.0),
            _ => rng.random_range(-3.0..6.0),
        };
        let goal = state_at_an_edge(&mut rng, distance, &l);
        if (start.v + start.a * start.a.abs() / (2.0 * l.j_max)).abs() > l.v_max
            || (goal.v - goal.a * goal.a.abs() / (2.0 * l.j_max)).abs() > l.v_max
        {
            continue;
        }
        let Some(oracle) = ruckig_time(start, goal, &l) else {
            continue;
        };
        compared += 1;
        let ours = min_time(start, goal, &l);
        if !ours.is_some_and(|t| (t - oracle).abs() <= 1e-6 * (1.0 + oracle)) {
            mismatches.push(format!(
                "case {case}: {start:?} -> {goal:?} {l:?}: ours {ours:?}, ruckig {oracle}"
            ));
        }
    }
    assert!(compared > 5_000, "only {compared} cases compared");
    assert!(
        mismatches.is_empty(),
        "{} of {compared} disagree:\n{}",
        mismatches.len(),
        mismatches[..mismatches.len().min(10)].join("\n")
    );
}

#[test]
fn min_time_profile_lands_on_the_goal_within_the_limits() {
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    for _ in 0..500 {
        let (start, goal, l) = random_case(&mut rng);
        let Some(p) = min_time_profile(start, goal, &l) else {
            continue;
        };
        let end = p.end();
        assert!(
            (end.s - goal.s).abs() < 1e-7
                && (end.v - goal.v).abs() < 1e-7
                && (end.a - goal.a).abs() < 1e-7,
            "{start:?} -> {goal:?}: ends at {end:?}"
        );
        for &(dt, j) in &p.phases {
            assert!(dt > 0.0 && j.abs() <= l.j_max, "{:?}", p.phases);
        }
    }
}
