//! Start states from which a limit violation is already unavoidable: the
//! planner recovers, reports it, and still ends at the goal.

use crate::common;

use common::assert_reaches_goal;
use itersteer::mtc::outside_limits::proposition1;
use itersteer::mtc::{plan, Limits, Plan, PlanRequest, PlannerSettings, State};

fn request(start: State, goal: State, limits: Limits) -> PlanRequest {
    PlanRequest::new(start, goal, limits, 0.01)
}

/// After the recovery every sample is back within the limits.
fn assert_planned_part_within_limits(r: &PlanRequest, p: &Plan) {
    let from = p.recovery.as_ref().map_or(0, |rec| rec.steps);
    let l = r.limits;
    for x in &p.trajectory.states()[from..] {
        assert!(x.v <= l.v_max + 1e-6 && x.v >= l.v_min - 1e-6, "{x:?}");
        assert!(x.a <= l.a_max + 1e-6 && x.a >= l.a_min - 1e-6, "{x:?}");
    }
}

#[test]
fn unavoidable_overshoot_of_proposition_14_is_recovered_with_minimal_excess() {
    let r = request(
        State::new(0.0, 0.9, 0.5),
        State::at_rest(3.0),
        Limits::symmetric(1.0, 1.0, 1.0),
    );
    let p = plan(&r, &PlannerSettings::default()).unwrap();
    assert!(!p.proposition1.holds);
    let rec = p.recovery.as_ref().expect("recovery reported");
    assert_eq!(rec.cause.condition, "(14)");
    // v0 + a0²/(2 j_max) − v_max = 0.9 + 0.125 − 1 is the least excess possible.
    assert!(rec.excess.v_above_max >= 0.025 - 1e-9, "{:?}", rec.excess);
    assert!(rec.excess.v_above_max <= 0.025 + 1e-3, "{:?}", rec.excess);
    assert!(
        rec.handover.v <= 1.0 && rec.handover.a.abs() < 1e-9,
        "{:?}",
        rec.handover
    );
    assert_reaches_goal(&r, &p, 1e-6);
    assert_planned_part_within_limits(&r, &p);
    assert_eq!(p.steps(), rec.steps + p.kf_star);
}

#[test]
fn start_above_velocity_limit_brakes_back_inside() {
    let r = request(
        State::new(0.0, 1.2, 0.0),
        State::at_rest(5.0),
        Limits::symmetric(1.0, 1.0, 1.0),
    );
    let p = plan(&r, &PlannerSettings::default()).unwrap();
    let rec = p.recovery.as_ref().unwrap();
    assert_eq!(rec.cause.condition, "start.v <= limits.v_max");
    assert!((rec.excess.v_above_max - 0.2).abs() < 1e-12);
    assert_reaches_goal(&r, &p, 1e-6);
    assert_planned_part_within_limits(&r, &p);
}

#[test]
fn start_above_acceleration_limit_ramps_back_at_full_jerk() {
    let r = request(
        State::new(0.0, 0.0, 1.3),
        State::at_rest(5.0),
        Limits::symmetric(2.0, 1.0, 2.0),
    );
    let p = plan(&r, &PlannerSettings::default()).unwrap();
    let rec = p.recovery.as_ref().unwrap();
    assert_eq!(rec.cause.condition, "start.a <= limits.a_max");
    assert!((rec.excess.a_above_max - 0.3).abs() < 1e-12);
    // 0.3 m/s² at 2 m/s³ takes 0.15 s: 15 steps.
    assert_eq!(rec.steps, 15);
    assert!(p.trajectory.jerk()[..15]
        .iter()
        .all(|j| (*j + 2.0).abs() < 1e-9));
    assert_reaches_goal(&r, &p, 1e-6);
    assert_planned_part_within_limits(&r, &p);
}

#[test]
fn reversing_start_of_a_forward_only_robot_is_brought_back_to_forward() {
    let limits = Limits::symmetric(1.0, 1.0, 1.0).with_v_min(0.0);
    let r = request(State::new(0.0, -0.1, 0.0), State::at_rest(2.0), limits);
    let p = plan(&r, &PlannerSettings::default()).unwrap();
    let rec = p.recovery.as_ref().unwrap();
    assert_eq!(rec.cause.condition, "start.v >= limits.v_min");
    assert!((rec.excess.v_below_min - 0.1).abs() < 1e-12);
    assert_reaches_goal(&r, &p, 1e-6);
    assert_planned_part_within_limits(&r, &p);
}

#[test]
fn state_on_the_limit_needs_no_recovery() {
    let r = request(
        State::new(0.0, 1.0, 0.0),
        State::at_rest(3.0),
        Limits::symmetric(1.0, 1.0, 1.0),
    );
    let p = plan(&r, &PlannerSettings::default()).unwrap();
    assert!(p.recovery.is_none());
    assert!(p.proposition1.holds);
    assert_reaches_goal(&r, &p, 1e-6);
}

#[test]
fn goal_side_conditions_16_and_17_are_reported() {
    let limits = Limits::symmetric(1.0, 1.0, 1.0);
    let late = proposition1(State::at_rest(0.0), State::new(5.0, 0.9, -0.5), &limits);
    assert!(!late.holds);
    assert_eq!(late.violations.len(), 1);
    assert_eq!(late.violations[0].condition, "(16)");
    assert!((late.violations[0].value - 1.025).abs() < 1e-12);
    let low = proposition1(State::at_rest(0.0), State::new(5.0, -0.9, 0.5), &limits);
    assert_eq!(low.violations[0].condition, "(17)");
    assert!((low.violations[0].value + 1.025).abs() < 1e-12);
}
