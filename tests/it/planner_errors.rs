//! Every refused request, with its exact message.

use itersteer::mtc::{
    paper_example, plan, Limits, Method, PlanError, PlanRequest, PlannerSettings, RecoveryPolicy,
    State,
};

fn base() -> PlanRequest {
    PlanRequest::new(
        State::at_rest(0.0),
        State::at_rest(2.0),
        Limits::symmetric(1.0, 0.5, 0.5),
        0.01,
    )
}

fn message(request: PlanRequest, settings: PlannerSettings) -> String {
    plan(&request, &settings).unwrap_err().to_string()
}

fn refused(edit: impl FnOnce(&mut PlanRequest)) -> String {
    let mut r = base();
    edit(&mut r);
    message(r, PlannerSettings::default())
}

#[test]
fn zero_sampling_period_is_refused() {
    assert_eq!(refused(|r| r.ts = 0.0), "invalid ts = 0: must be positive");
}

#[test]
fn nan_sampling_period_is_refused() {
    assert_eq!(
        refused(|r| r.ts = f64::NAN),
        "invalid ts = NaN: must be a finite number"
    );
}

#[test]
fn negative_velocity_limit_is_refused() {
    assert_eq!(
        refused(|r| r.limits.v_max = -1.0),
        "invalid limits.v_max = -1: must be positive"
    );
}

#[test]
fn zero_acceleration_limit_is_refused() {
    assert_eq!(
        refused(|r| r.limits.a_max = 0.0),
        "invalid limits.a_max = 0: must be positive"
    );
}

#[test]
fn infinite_jerk_limit_is_refused() {
    assert_eq!(
        refused(|r| r.limits.j_max = f64::INFINITY),
        "invalid limits.j_max = inf: must be a finite number"
    );
}

#[test]
fn positive_lower_acceleration_bound_is_refused() {
    assert_eq!(
        refused(|r| r.limits.a_min = 0.1),
        "invalid limits.a_min = 0.1: must be negative (the motion must be able to slow down)"
    );
}

#[test]
fn lower_velocity_bound_above_upper_is_refused() {
    assert_eq!(
        refused(|r| r.limits.v_min = 2.0),
        "invalid limits.v_min = 2: must be below limits.v_max = 1"
    );
}

#[test]
fn nan_start_position_is_refused() {
    assert_eq!(
        refused(|r| r.start.s = f64::NAN),
        "invalid start.s = NaN: must be a finite number"
    );
}

#[test]
fn infinite_goal_acceleration_is_refused() {
    assert_eq!(
        refused(|r| r.goal.a = f64::NEG_INFINITY),
        "invalid goal.a = -inf: must be a finite number"
    );
}

#[test]
fn goal_velocity_above_limit_is_refused() {
    assert_eq!(
        refused(|r| r.goal.v = 1.5),
        "invalid goal.v = 1.5: is above limits.v_max = 1"
    );
}

#[test]
fn goal_acceleration_below_limit_is_refused() {
    assert_eq!(
        refused(|r| r.goal.a = -0.7),
        "invalid goal.a = -0.7: is below limits.a_min = -0.5"
    );
}

#[test]
fn goal_behind_start_without_reversing_is_refused() {
    assert_eq!(
        refused(|r| {
            r.limits.v_min = 0.0;
            r.goal.s = -1.0;
        }),
        "invalid goal.s = -1: lies behind start.s = 0 while limits.v_min = 0 forbids reversing"
    );
}

#[test]
fn goal_behind_start_with_reversing_is_planned() {
    let mut r = base();
    r.goal.s = -1.0;
    let p = plan(&r, &PlannerSettings::default()).unwrap();
    assert!((p.trajectory.end().s + 1.0).abs() < 1e-6);
    assert!(p.sampled_extremes().v_min < -0.1);
}

#[test]
fn zero_tolerance_is_refused() {
    assert_eq!(
        message(base(), PlannerSettings::default().tolerance(0.0)),
        "invalid settings.tolerance = 0: must be a positive finite number"
    );
}

#[test]
fn zero_max_steps_is_refused() {
    assert_eq!(
        message(base(), PlannerSettings::default().max_steps(0)),
        "invalid settings.max_steps = 0: must be at least 1"
    );
}

#[test]
fn horizon_below_the_trivial_bound_is_refused_without_lp() {
    let r = paper_example(1, 0.01).unwrap();
    // 2 m at 0.65 m/s need at least 308 steps of 0.01 s.
    assert_eq!(
        message(
            r,
            PlannerSettings::default().method(Method::Lp).max_steps(100)
        ),
        "no feasible horizon: settings.max_steps = 100 steps (1 s at Ts = 0.01 s) \
         is below the 308 steps that the limits need at least"
    );
}

#[test]
fn horizon_below_the_continuous_time_bound_is_refused_without_lp() {
    let r = paper_example(1, 0.01).unwrap();
    // The continuous-time optimum, 5.377 s, needs 538 steps of 0.01 s.
    let err = plan(&r, &PlannerSettings::default().max_steps(300)).unwrap_err();
    assert_eq!(
        err.to_string(),
        "no feasible horizon: settings.max_steps = 300 steps (3 s at Ts = 0.01 s) \
         is below the 538 steps that the limits need at least"
    );
}

#[test]
fn horizon_cap_below_optimum_fails_with_the_smallest_violation() {
    // Between the trivial bound (308) and the continuous-time one (538) the
    // certified search solves the LP at the cap for the figure, as the LP
    // search does at the end of its walk.
    for method in [Method::Lp, Method::Certified] {
        let r = paper_example(1, 0.01).unwrap();
        let err = plan(
            &r,
            &PlannerSettings::default().method(method).max_steps(400),
        )
        .unwrap_err();
        let PlanError::NoFeasibleHorizon { violation, .. } = err else {
            panic!("unexpected {err:?}");
        };
        assert!(violation > 1e-3, "{violation}");
        assert_eq!(
            err.to_string(),
            format!(
                "no feasible horizon up to settings.max_steps = 400 steps (4 s at Ts = 0.01 s): \
                 the smallest violation there is {violation:.3e}, above the tolerance 1e-6"
            )
        );
    }
}

#[test]
fn continuous_limit_with_too_long_period_is_refused() {
    let mut r = base();
    r.limits = Limits::symmetric(0.01, 0.5, 0.5);
    r.ts = 1.0;
    r.goal.s = 0.1;
    r.goal.v = 0.0;
    assert_eq!(
        message(
            r,
            PlannerSettings::default().continuous_velocity_limit(true)
        ),
        "invalid ts = 1: is too long for settings.continuous_velocity_limit: \
         j_max Ts^2/8 = 0.0625 leaves no velocity range"
    );
}

#[test]
fn start_beyond_proposition_one_is_refused_when_recovery_is_off() {
    let mut r = base();
    r.limits = Limits::symmetric(1.0, 1.0, 1.0);
    r.start = State::new(0.0, 0.9, 0.5);
    assert_eq!(
        message(
            r,
            PlannerSettings::default().recovery(RecoveryPolicy::Reject)
        ),
        "start state violates (14): v0 + a0^2/(2 j_max) = 1.025 exceeds its bound 1, \
         and recovery is disabled"
    );
}

#[test]
fn start_above_velocity_limit_is_refused_when_recovery_is_off() {
    let mut r = base();
    r.start = State::new(0.0, 1.2, 0.0);
    assert_eq!(
        message(
            r,
            PlannerSettings::default().recovery(RecoveryPolicy::Reject)
        ),
        "start state violates start.v <= limits.v_max: v0 = 1.2 exceeds its bound 1, \
         and recovery is disabled"
    );
}
