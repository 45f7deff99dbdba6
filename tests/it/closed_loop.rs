//! Replanning behaviour in closed loop, on the shipped worlds.

use itersteer::mtc::State;
use itersteer::scenario::{run, Event, MemoryRecorder, Outcome, RunOptions, RunSummary};
use itersteer::steer::ReplanOutcome;
use itersteer::world::World;

fn world(name: &str) -> World {
    World::load(std::path::Path::new(&format!(
        "{}/worlds/{name}.toml",
        env!("CARGO_MANIFEST_DIR")
    )))
    .unwrap_or_else(|e| panic!("{e}"))
}

fn run_recorded(
    world: &World,
    seed: Option<u64>,
    keep_steps: bool,
) -> (RunSummary, MemoryRecorder) {
    let mut recorder = MemoryRecorder {
        keep_steps,
        ..Default::default()
    };
    let summary = run(world, RunOptions { seed }, &mut recorder);
    (summary, recorder)
}

fn failed_checks(s: &RunSummary) -> Vec<String> {
    s.checks
        .iter()
        .filter(|c| !c.passed)
        .map(|c| format!("{}: {} (expected {})", c.name, c.actual, c.expected))
        .collect()
}

#[test]
fn successive_plans_shrink_by_the_elapsed_time_and_start_at_the_measured_state() {
    for name in ["paper_example_1", "corridor"] {
        check_principle_of_optimality(name);
    }
}

fn check_principle_of_optimality(name: &str) {
    let w = world(name);
    let (summary, rec) = run_recorded(&w, None, false);
    assert!(summary.passed, "{:?}", failed_checks(&summary));
    let planned: Vec<_> = rec
        .replans
        .iter()
        .filter_map(|(r, p)| p.as_ref().map(|p| (r, p)))
        .collect();
    assert!(planned.len() >= 10, "{} plans", planned.len());
    for (r, p) in &planned {
        // A plan starts exactly at the state it was asked to start from,
        // which is the measured one unless it was clamped onto a limit.
        assert_eq!(p.start(), r.start);
        if !r.clamped {
            assert_eq!(r.start, r.measured);
        }
    }
    let mut compared = 0;
    for pair in planned.windows(2) {
        let ((r0, _), (r1, _)) = (pair[0], pair[1]);
        // The principle holds for plans under the same limits from states on
        // the previous plan: not across a recovery, a clamp or a plan that gave
        // up the planning margin.
        // A recovery or a slowdown starts a plan with braking steps.
        let braked = |r: &itersteer::steer::Replan| {
            matches!(
                r.outcome,
                ReplanOutcome::Planned {
                    recovery: Some(_),
                    ..
                } | ReplanOutcome::Planned { slowdown: true, .. }
            )
        };
        if braked(r0)
            || braked(r1)
            || r1.clamped
            || r0.relaxed
            || r1.relaxed
            || r0.v_max != r1.v_max
        {
            continue;
        }
        // The time to goal (the head and the road plan's legs after it).
        let to_goal = |r: &itersteer::steer::Replan| match r.outcome {
            ReplanOutcome::Planned { tf, .. } | ReplanOutcome::Degraded { tf, .. } => tf,
            _ => unreachable!("a replan with a plan"),
        };
        let elapsed = (r1.step - r0.step) as f64 * w.spec.sim.dt;
        let shrink = to_goal(r0) - to_goal(r1);
        assert!(
            (shrink - elapsed).abs() <= 2.0 * r1.ts + 1e-9,
            "{name} at step {}: time to goal {} -> {} after {elapsed} s",
            r1.step,
            to_goal(r0),
            to_goal(r1)
        );
        compared += 1;
    }
    assert!(compared >= 8, "{name}: {compared} pairs compared");
}

#[test]
fn nominal_worlds_reach_the_goal_within_limits_and_tracking_criteria() {
    for name in [
        "s_curve",
        "corridor",
        "paper_example_1",
        "paper_example_3",
        "noisy_sensors",
    ] {
        let w = world(name);
        let (summary, rec) = run_recorded(&w, None, false);
        assert!(
            matches!(summary.outcome, Outcome::GoalReached { .. }),
            "{name}: {:?}",
            summary.outcome
        );
        assert!(summary.passed, "{name}: {:?}", failed_checks(&summary));
        // Each world's own tolerance (noise earns the noisy world more).
        let tolerance = 1.0 + w.spec.criteria.limit_tolerance;
        assert!(
            summary.velocity.true_max <= w.limits().v_max * tolerance,
            "{name}: v {}",
            summary.velocity.true_max
        );
        assert!(
            summary.acceleration.true_max <= w.limits().a_abs_max() * tolerance,
            "{name}"
        );
        assert!(
            summary.cross_track_max <= w.spec.criteria.max_cross_track_error,
            "{name}"
        );
        assert!(rec
            .events
            .iter()
            .any(|e| matches!(e, Event::GoalReached { .. })));
        assert_eq!(summary.planner_failures, 0, "{name}");
    }
}

#[test]
fn push_is_recovered_and_the_robot_rejoins_the_path() {
    let w = world("push_recovery");
    let (summary, rec) = run_recorded(&w, None, true);
    assert!(summary.passed, "{:?}", failed_checks(&summary));
    assert!(summary.recoveries >= 1, "no recovery logged");
    assert!(rec
        .events
        .iter()
        .any(|e| matches!(e, Event::Recovery { .. })));
    // The push moved the robot off the path, and it came back.
    let after_push: Vec<_> = rec.steps.iter().filter(|r| r.t > 4.0).collect();
    let worst = after_push
        .iter()
        .map(|r| r.true_errors.lateral.abs())
        .fold(0.0, f64::max);
    assert!(worst > 0.01, "the push did not move the robot: {worst}");
    let last = rec.steps.last().unwrap();
    assert!(
        last.true_errors.lateral.abs() < 0.01,
        "{}",
        last.true_errors.lateral
    );
}

#[test]
fn low_friction_patch_makes_the_robot_slip_and_the_run_completes() {
    let w = world("low_friction_curve");
    let (summary, rec) = run_recorded(&w, None, true);
    let on_ice = rec
        .steps
        .iter()
        .filter(|r| (3.5..6.5).contains(&r.truth.pose.x) && (-1.0..2.5).contains(&r.truth.pose.y))
        .map(|r| r.truth.v_lateral.abs())
        .fold(0.0, f64::max);
    assert!(on_ice > 0.005, "no slip on the ice: {on_ice}");
    assert!(summary.passed, "{:?}", failed_checks(&summary));
}

#[test]
fn wall_across_the_path_ends_in_a_collision_verdict() {
    let w = world("wall_across_path");
    let (summary, rec) = run_recorded(&w, None, false);
    let Outcome::Collision { time } = summary.outcome else {
        panic!("{:?}", summary.outcome);
    };
    assert!(time < w.spec.goal.timeout);
    assert!(!summary.passed);
    let check = summary
        .checks
        .iter()
        .find(|c| c.name.name() == "no_collision")
        .unwrap();
    assert!(!check.passed);
    assert!(rec
        .events
        .iter()
        .any(|e| matches!(e, Event::Collision { .. })));
}

#[test]
fn same_seed_gives_identical_summaries_and_another_seed_differs_under_noise() {
    let base = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/worlds/paper_example_1.toml"
    ))
    .unwrap();
    let noisy = format!(
        "{base}\n[[disturbances]]\nkind = \"sensor_noise\"\nposition_std = 0.002\nvelocity_std = 0.005\nacceleration_std = 0.01\n"
    );
    let w = World::parse(&noisy, "noisy.toml").unwrap();
    let text = |seed| {
        serde_json::to_string(&run(
            &w,
            RunOptions { seed: Some(seed) },
            &mut itersteer::scenario::NullRecorder,
        ))
        .unwrap()
    };
    let a = text(5);
    assert_eq!(a, text(5));
    assert_ne!(a, text(6));
    // Without noise the seed changes nothing.
    let quiet = world("paper_example_1");
    let plain = |seed| {
        serde_json::to_string(&run(
            &quiet,
            RunOptions { seed: Some(seed) },
            &mut itersteer::scenario::NullRecorder,
        ))
        .unwrap()
    };
    let (p5, p6) = (plain(5), plain(6));
    assert_eq!(p5.replace("\"seed\":5", ""), p6.replace("\"seed\":6", ""));
}

#[test]
fn first_plan_starts_at_rest_at_the_path_start() {
    let w = world("paper_example_1");
    let (_, rec) = run_recorded(&w, None, false);
    let (first, plan) = &rec.replans[0];
    assert_eq!(first.step, 0);
    assert!(matches!(first.outcome, ReplanOutcome::Planned { .. }));
    let start = plan.as_ref().unwrap().start();
    assert!(
        (start.s - w.start_s).abs() < 1e-9 && start.v.abs() < 1e-9,
        "{start:?}"
    );
    assert_eq!(first.start, State::new(start.s, start.v, start.a));
}
