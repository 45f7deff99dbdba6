//! One regression test per replanning case of the compliance issue: the
//! least-violation plan, one count per failure episode, no recovery in a
//! nominal run, and the former runaway case held within its limits.

use std::path::Path;

use itersteer::mtc::{
    plan, plan_least_violation, GivenUp, Limits, PlanError, PlanRequest, PlannerSettings, State,
};
use itersteer::scenario::{run, Event, MemoryRecorder, Outcome, RunOptions, RunSummary};
use itersteer::steer::ReplanOutcome;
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

/// The realistic robot at the corner of the supported envelope with 50 ms
/// replans and the adaptive sampling: noise puts some measured states where
/// no horizon of the coarse sampling meets every limit (at the world's `Ts`
/// over the whole horizon, the default, every replan of these seeds finds
/// one).
const ENVELOPE_CORNER: [&str; 11] = [
    "supervisor.horizon_sampling=\"adaptive\"",
    "disturbances[0].position_std=0.05",
    "disturbances[0].heading_std=0.05",
    "disturbances[0].velocity_std=0.05",
    "disturbances[0].acceleration_std=0.2",
    "disturbances[0].delay=0.05",
    "supervisor.replan_period=0.05",
    "disturbances[0].pose_rate=5",
    "disturbances[0].encoder_ticks=256",
    "disturbances[0].velocity_bias=0.02",
    "disturbances[0].acceleration_bias=0.1",
];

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
fn least_violation_plan_is_used_and_reported_in_closed_loop() {
    let w = world("worlds/realistic_robot.toml", &ENVELOPE_CORNER);
    let (summary, rec) = run_recorded(&w, 2);
    assert!(summary.degraded_plans > 0, "no degraded plan");
    assert_eq!(summary.planner_failures, 0);
    let events = rec
        .events
        .iter()
        .filter(|e| matches!(e, Event::DegradedPlan { .. }))
        .count();
    assert_eq!(events as u32, summary.degraded_plans);
    // Each degraded replan became the active plan.
    let degraded: Vec<_> = rec
        .replans
        .iter()
        .filter(|(r, _)| matches!(r.outcome, ReplanOutcome::Degraded { .. }))
        .collect();
    assert_eq!(degraded.len() as u32, summary.degraded_plans);
    assert!(degraded
        .iter()
        .all(|(_, p)| p.as_ref().is_some_and(|p| p.degradation.is_some())));
    let check = summary
        .checks
        .iter()
        .find(|c| c.name == "max_degraded_plans")
        .unwrap();
    assert!(!check.passed);
    assert_eq!(check.actual, summary.degraded_plans.to_string());
    // The limits still hold.
    assert!(
        summary.velocity.true_max <= 0.8 * 1.02,
        "{}",
        summary.velocity.true_max
    );
}

#[test]
fn a_failure_episode_is_counted_once() {
    // After a degraded or failed replan the next replan waits for the
    // replan period: no deviation-triggered replans back to back.
    let w = world("worlds/realistic_robot.toml", &ENVELOPE_CORNER);
    let period = (w.spec.supervisor.replan_period / w.spec.sim.dt).round() as u64;
    let mut episodes = 0;
    for seed in [2, 8, 10] {
        let (_, rec) = run_recorded(&w, seed);
        for pair in rec.replans.windows(2) {
            let (first, next) = (&pair[0].0, &pair[1].0);
            if matches!(
                first.outcome,
                ReplanOutcome::Degraded { .. } | ReplanOutcome::Failed { .. }
            ) {
                episodes += 1;
                assert_eq!(
                    next.step % period,
                    0,
                    "seed {seed}: replan at step {} after {}",
                    next.step,
                    first.step
                );
            }
        }
    }
    assert!(episodes > 0);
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
    let Some(Outcome::GoalReached { time }) = summary.outcome else {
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
    // Paper example 1 near its goal: a replan with the planning margin
    // finds no horizon, the retry with the full limits a certificate.
    let w = world("worlds/paper_example_1.toml", &[]);
    let (summary, rec) = run_recorded(&w, 1);
    let relaxed: Vec<_> = rec.replans.iter().filter(|(r, _)| r.relaxed).collect();
    assert!(!relaxed.is_empty(), "no relaxed replan");
    for (r, plan) in relaxed {
        let ReplanOutcome::Planned { lp_solves, .. } = r.outcome else {
            panic!("{:?}", r.outcome);
        };
        let retry = plan.as_ref().unwrap().lp_solves();
        assert!(
            lp_solves > retry,
            "{lp_solves} LPs against {retry} of the retry"
        );
    }
    assert!(summary.lp_solves_max >= 1);
}
