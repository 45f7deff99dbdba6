//! One regression test per replanning case of the compliance issue: the
//! least-violation plan, one count per failure episode, no recovery in a
//! nominal run, and the former runaway case held within its limits.

use std::path::Path;

use itersteer::mtc::{
    plan, plan_least_violation, GivenUp, Limits, PlanError, PlanRequest, PlannerSettings, State,
};
use itersteer::scenario::{run, Event, MemoryRecorder, Outcome, RunOptions, RunSummary};
use itersteer::steer::{MtcSupervisor, ReplanOutcome, Supervisor};
use itersteer::world::{Override, World};

fn world(file: &str, overrides: &[&str]) -> World {
    let overrides: Vec<Override> = overrides.iter().map(|o| o.parse().unwrap()).collect();
    World::load_with(Path::new(file), &overrides).unwrap_or_else(|e| panic!("{e}"))
}

fn run_recorded(world: &World, seed: u64) -> (RunSummary, MemoryRecorder) {
    let mut rec = MemoryRecorder::default();
    let summary = run(world, RunOptions { seed: Some(seed) }, &mut rec);
    (summary, rec)
}

/// A supervisor of paper example 1 after its first plan, and a state
/// `distance` m before the goal at `v` m/s: with more than a second of the
/// first plan left, no replan there is skipped.
fn supervisor_at(distance: f64, v: f64) -> (MtcSupervisor, State) {
    let w = world("worlds/paper_example_1.toml", &[]);
    let mut sup = MtcSupervisor::new(&w);
    let first = sup.replan(0, State::at_rest(w.start_s), State::new(0.0, 0.0, 0.0));
    assert!(matches!(first.outcome, ReplanOutcome::Planned { .. }));
    (sup, State::new(w.goal_s - distance, v, 0.0))
}

/// 0.3 m before a goal at rest at full speed: no plan stops in time
/// within 2 000 steps.
fn stop_too_late() -> (PlanRequest, PlannerSettings) {
    let limits = Limits::symmetric(1.0, 0.5, 1.0).with_v_min(0.0);
    let request = PlanRequest::new(
        State::new(0.0, 1.0, 0.0),
        State::new(0.3, 0.0, 0.0),
        limits,
        0.01,
    );
    (request, PlannerSettings::default().max_steps(2000))
}

#[test]
fn least_violation_plan_gives_up_the_goal_before_a_limit() {
    let (request, settings) = stop_too_late();
    assert!(matches!(
        plan(&request, &settings),
        Err(PlanError::NoFeasibleHorizon { .. })
    ));
    let p = plan_least_violation(&request, &settings).unwrap();
    let d = p
        .degradation
        .expect("a degraded plan says what it gives up");
    assert_eq!(d.constraint, GivenUp::GoalPosition);
    let end = p.trajectory.end();
    // It stops past the goal by what it reports, within the limits.
    assert!((end.s - 0.3 - d.amount).abs() < 1e-6, "{end:?} {d:?}");
    assert!(end.v.abs() < 1e-6 && end.a.abs() < 1e-6, "{end:?}");
    let x = p.continuous_extremes();
    assert!(x.v_max <= 1.0 + 1e-6 && x.v_min >= -1e-6, "{x:?}");
    assert!(x.a_max <= 0.5 + 1e-6 && x.a_min >= -0.5 - 1e-6, "{x:?}");
    // Braking from 1 m/s at 0.5 m/s² and 1 m/s³ takes 1.25 m: the overshoot.
    assert!(d.amount > 0.9 && d.amount < 1.0, "{}", d.amount);
}

#[test]
fn least_violation_plan_is_used_and_reported_by_the_supervisor() {
    // 0.3 m before the goal at v_max: neither a head nor a new road plan
    // stops there within the limits, so the least-violation plan is taken,
    // becomes the active plan and says what it gives up.
    let (mut sup, x) = supervisor_at(0.3, 0.65);
    let r = sup.replan(1000, x, State::new(0.0, 0.0, 0.0));
    let ReplanOutcome::Degraded { degradation, .. } = r.outcome else {
        panic!("{:?}", r.outcome);
    };
    assert!(r.relaxed);
    assert_eq!(degradation.constraint, GivenUp::GoalPosition);
    assert!(degradation.amount > 0.0, "{degradation:?}");
    let active = sup.active_plan().unwrap();
    assert_eq!(active.start_step, 1000);
    assert_eq!(active.plan.degradation, Some(degradation));
}

#[test]
fn a_failure_episode_is_counted_once() {
    // After a degraded replan, a state off the plan triggers no replan
    // until the next replan period.
    let (mut sup, x) = supervisor_at(0.3, 0.65);
    let r = sup.replan(1000, x, State::new(0.0, 0.0, 0.0));
    assert!(matches!(r.outcome, ReplanOutcome::Degraded { .. }));
    let w = world("worlds/paper_example_1.toml", &[]);
    let period = (w.spec.supervisor.replan_period / w.spec.sim.dt).round() as u64;
    let off = State::new(x.s, x.v + 0.3, 0.0);
    for step in 1001..1000 + period {
        assert_eq!(sup.due(step, off), step % period == 0, "step {step}");
    }
}

#[test]
fn nominal_runs_need_no_recovery() {
    for name in [
        "s_curve",
        "figure_eight",
        "corridor",
        "low_friction_curve",
        "paper_example_1",
        "paper_example_2",
        "paper_example_3",
    ] {
        let w = world(&format!("worlds/{name}.toml"), &[]);
        let (summary, rec) = run_recorded(&w, w.spec.sim.seed);
        assert_eq!(summary.recoveries, 0, "{name}");
        assert!(
            !rec.events
                .iter()
                .any(|e| matches!(e, Event::Recovery { .. })),
            "{name}"
        );
        assert_eq!(
            summary.planner_failures + summary.degraded_plans,
            0,
            "{name}"
        );
        for (stat, what) in [
            (&summary.velocity, "v"),
            (&summary.acceleration, "a"),
            (&summary.jerk, "j"),
        ] {
            assert!(
                stat.true_max <= stat.limit * 1.02,
                "{name}: true {what} {} over {} + 2 %",
                stat.true_max,
                stat.limit
            );
        }
    }
}

#[test]
fn road_aware_first_plan_tells_the_arrival_and_needs_no_slowdown() {
    // The first plan knows every bend of the S-curve: the run neither
    // brakes for a cap it did not plan for nor arrives later than 3 % after
    // the first plan's tf, and the true speed keeps the cap at every step.
    let w = world("worlds/s_curve.toml", &[]);
    let (summary, _) = run_recorded(&w, 1);
    assert_eq!(summary.slowdowns, 0);
    assert_eq!(summary.recoveries, 0);
    let tf = summary.first_plan_tf.unwrap();
    let Outcome::GoalReached { time } = summary.outcome else {
        panic!("{:?}", summary.outcome)
    };
    assert!((time / tf - 1.0).abs() <= 0.03, "{time} against {tf}");
    assert!(
        summary.speed_cap_excess <= 0.02,
        "{}",
        summary.speed_cap_excess
    );
}

#[test]
fn former_runaway_case_stays_within_its_limits() {
    // Noisy sensors replanned at 10 Hz with more accelerometer noise: the
    // measured velocity used to climb to 1.5 v_max through one "recovery"
    // after another.
    let w = world(
        "worlds/noisy_sensors.toml",
        &[
            "supervisor.replan_period=0.1",
            "disturbances[0].acceleration_std=0.08",
        ],
    );
    for seed in 1..=4 {
        let (summary, _) = run_recorded(&w, seed);
        assert!(
            summary.velocity.true_max <= 0.8 * 1.02,
            "seed {seed}: v {}",
            summary.velocity.true_max
        );
        assert!(
            summary.acceleration.true_max <= 0.5 * 1.02,
            "seed {seed}: a {}",
            summary.acceleration.true_max
        );
        assert!(
            summary.jerk.true_max <= 1.0 * 1.02,
            "seed {seed}: j {}",
            summary.jerk.true_max
        );
        assert!(
            summary.recoveries <= 2,
            "seed {seed}: {} recoveries",
            summary.recoveries
        );
        assert_eq!(summary.planner_failures, 0, "seed {seed}");
    }
}

#[test]
fn full_horizon_sampling_replans_at_the_worlds_ts() {
    let planned_ts = |overrides: &[&str]| -> (Vec<f64>, RunSummary) {
        let w = world("worlds/s_curve.toml", overrides);
        let (summary, rec) = run_recorded(&w, 1);
        let ts = rec
            .replans
            .iter()
            .filter(|(r, _)| matches!(r.outcome, ReplanOutcome::Planned { .. }))
            .map(|(r, _)| r.ts)
            .collect();
        (ts, summary)
    };
    let world_ts = world("worlds/s_curve.toml", &[]).spec.supervisor.ts;
    let (adaptive, _) = planned_ts(&["supervisor.horizon_sampling=\"adaptive\""]);
    assert!(adaptive.iter().any(|ts| *ts > world_ts), "{adaptive:?}");
    let (full, summary) = planned_ts(&[]);
    assert!(!full.is_empty());
    assert!(full.iter().all(|ts| *ts == world_ts), "{full:?}");
    assert!(
        summary.checks.iter().all(|c| c.passed || c.optional),
        "{:?}",
        summary.checks
    );
}

#[test]
fn a_failed_search_reports_the_lps_it_solved() {
    // Every horizon up to 2 000 steps is tested, and the LPs that proved
    // them infeasible are the failed search's cost.
    let (request, settings) = stop_too_late();
    let err = plan(&request, &settings).unwrap_err();
    assert!(err.lp_solves() >= 1, "{err:?}");
    // Not part of the message.
    assert!(!err.to_string().contains("LP"), "{err}");
}

#[test]
fn a_relaxed_replan_counts_the_lps_of_its_failed_attempt() {
    // Nearer and nearer the goal at 0.4 m/s: first states that stop within
    // the planning margin, then one that stops only with the full limits.
    // Its LPs include those that showed the margin infeasible.
    let relaxed = (0..60).map(|k| 0.45 - 0.005 * k as f64).find_map(|d| {
        let (mut sup, x) = supervisor_at(d, 0.4);
        let r = sup.replan(1000, x, State::new(0.0, 0.0, 0.0));
        let planned = matches!(r.outcome, ReplanOutcome::Planned { .. });
        (r.relaxed && planned).then(|| (r, sup.active_plan().unwrap().plan.clone()))
    });
    let (r, plan) = relaxed.expect("no state needs the full limits");
    let ReplanOutcome::Planned { lp_solves, .. } = r.outcome else {
        unreachable!()
    };
    assert!(
        lp_solves > plan.lp_solves(),
        "{lp_solves} LPs against {} of the retry",
        plan.lp_solves()
    );
}

/// The push-recovery run with its shove replaced by one of `impulse` N·s
/// at `time` s.
fn pushed(time: f64, impulse: [f64; 2], angular: f64) -> World {
    world(
        "worlds/push_recovery.toml",
        &[
            &format!("disturbances[0].time={time}"),
            &format!("disturbances[0].impulse=[{}, {}]", impulse[0], impulse[1]),
            &format!("disturbances[0].angular={angular}"),
        ],
    )
}

#[test]
fn a_shock_in_the_measured_acceleration_is_a_recovery_not_a_planner_failure() {
    // What `itersteer falsify` shrank a failure of the randomized push world
    // to: 0.06 N·s backwards, just before the 4.6 s replan. The
    // accelerometer reads the one-step shock, −2.9 m/s², and no plan starts
    // from it; the head starts from the acceleration limit instead.
    let (summary, rec) = run_recorded(&pushed(4.598_640_266, [-0.063_458_968, 0.0], 0.0), 1);
    assert_eq!(summary.planner_failures, 0);
    assert_eq!(summary.degraded_plans, 0);
    assert_eq!(summary.recoveries, 1);
    let cause = rec.events.iter().find_map(|e| match e {
        Event::Recovery { t, cause, .. } => Some((*t, cause.clone())),
        _ => None,
    });
    let (t, cause) = cause.expect("a recovery event");
    assert!((t - 4.6).abs() < 1e-9, "{t}");
    assert_eq!(cause, "start.a >= limits.a_min");
    assert!(summary.passed, "{:?}", summary.failed_checks);
}

#[test]
fn a_shock_that_would_overshoot_the_speed_limit_holds_what_still_stops_at_it() {
    // A sideways shove with a twist at 2.07 s on a lighter robot (a draw of
    // the randomized push world): the accelerometer reads
    // +1.8 m/s² at 0.78 m/s, above a_max, and from a_max the speed would
    // still overshoot v_max: the planner's own recovery (Proposition 1,
    // (14)) takes the head on from the acceleration limit.
    let mut w = pushed(
        2.070_709_380_578_086,
        [0.0, 4.937_387_089_544_476],
        0.299_681_912_680_689_1,
    );
    w = World::parse_with(
        &w.source,
        &w.file,
        &[
            "robot.mass=17.317915604122227".parse().unwrap(),
            "robot.tyre_friction=0.8330257431392855".parse().unwrap(),
            "start.y=-0.006722688288962761".parse().unwrap(),
        ],
    )
    .unwrap();
    let (summary, _) = run_recorded(&w, 1);
    assert_eq!(summary.planner_failures, 0);
    assert!(summary.recoveries >= 1);
    assert!(summary.passed, "{:?}", summary.failed_checks);
}
