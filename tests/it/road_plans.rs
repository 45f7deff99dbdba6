//! Plans under the speed cap (`mtc::road`): caps kept at every sample, the
//! boundary velocities the largest the sweep admits, a single piece the
//! plain MTC plan, a continuation from every boundary, and the closed loop
//! on the long routes.

use itersteer::mtc::road::schedule;
use itersteer::mtc::{plan, plan_road, CapProfile, Limits, PlanRequest, PlannerSettings, State};
use itersteer::scenario::{run, NullRecorder, Outcome, RunOptions};
use itersteer::world::World;
use proptest::prelude::*;

fn limits() -> Limits {
    Limits::symmetric(0.8, 0.45, 0.9).with_v_min(0.0)
}

fn settings() -> PlannerSettings {
    PlannerSettings::default()
        .continuous_velocity_limit(true)
        .max_steps(20_000)
}

fn request(goal_s: f64) -> PlanRequest {
    PlanRequest::new(State::at_rest(0.0), State::at_rest(goal_s), limits(), 0.02)
}

#[test]
fn cap_profile_steps_are_validated_with_exact_messages() {
    let err = |steps: &[(f64, f64)]| CapProfile::from_steps(steps).unwrap_err().to_string();
    assert_eq!(
        err(&[(0.0, 0.5), (f64::NAN, 0.3)]),
        "invalid caps[1].s = NaN: must be a finite number"
    );
    assert_eq!(
        err(&[(0.0, 0.5), (2.0, 0.3), (2.0, 0.4)]),
        "invalid caps[2].s = 2: must be above the previous step's s = 2"
    );
    assert_eq!(
        err(&[(0.0, 0.5), (1.0, 0.0)]),
        "invalid caps[1].v_cap = 0: must be a positive speed"
    );
    assert_eq!(
        err(&[(0.0, f64::NAN)]),
        "invalid caps[0].v_cap = NaN: must be a positive speed"
    );
}

#[test]
fn road_requests_must_run_forward_to_a_goal_under_its_cap() {
    let caps = CapProfile::from_steps(&[(0.0, 0.5), (5.0, 0.2)]).unwrap();
    let backward = PlanRequest::new(State::at_rest(3.0), State::at_rest(1.0), limits(), 0.02);
    assert_eq!(
        plan_road(&backward, &caps, &settings())
            .unwrap_err()
            .to_string(),
        "invalid goal.s = 1: must lie ahead of start.s = 3"
    );
    let mut fast = request(8.0);
    fast.goal.v = 0.3;
    assert_eq!(
        plan_road(&fast, &caps, &settings())
            .unwrap_err()
            .to_string(),
        "invalid goal.v = 0.3: exceeds the cap 0.2 m/s at the goal"
    );
}

#[test]
fn one_piece_road_plan_is_the_plain_mtc_plan() {
    let caps = CapProfile::from_steps(&[(0.0, 0.6)]).unwrap();
    let road = plan_road(&request(4.0), &caps, &settings()).unwrap();
    assert_eq!(road.legs.len(), 1);
    let plain = PlanRequest {
        limits: Limits {
            v_max: 0.6,
            ..limits()
        },
        ..request(4.0)
    };
    let p = plan(&plain, &settings()).unwrap();
    assert_eq!(road.steps(), p.kf_star);
}

#[test]
fn boundary_velocities_are_the_largest_the_sweep_admits() {
    // A slow stretch between two fast ones: the velocity at each boundary
    // is at its ceiling or is where the jerk-limited change just fits.
    let caps = CapProfile::from_steps(&[(0.0, 0.8), (3.0, 0.3), (4.0, 0.8)]).unwrap();
    let r = request(7.0);
    let pieces = caps.pieces(0.0, 7.0, 0.8);
    let ceilings = [f64::INFINITY, 0.3, 0.3, f64::INFINITY];
    let w = schedule(r.start, r.goal, &pieces, &r.limits, r.ts, &ceilings);
    assert_eq!(w.len(), 4);
    assert!(
        (w[1] - 0.3).abs() < 1e-12 && (w[2] - 0.3).abs() < 1e-12,
        "{w:?}"
    );
    // A piece too short to brake in lowers the boundary before it.
    let caps = CapProfile::from_steps(&[(0.0, 0.8), (3.0, 0.8), (3.3, 0.1)]).unwrap();
    let pieces = caps.pieces(0.0, 6.0, 0.8);
    assert_eq!(pieces.len(), 2, "equal caps merge");
    let w = schedule(
        r.start,
        State::at_rest(6.0),
        &pieces,
        &r.limits,
        r.ts,
        &[f64::INFINITY, 0.1, f64::INFINITY],
    );
    assert!((w[1] - 0.1).abs() < 1e-12);
    // Raising a boundary that the backward pass lowered breaks its change.
    let caps = CapProfile::from_steps(&[(0.0, 0.8), (2.0, 0.7), (2.4, 0.1)]).unwrap();
    let pieces = caps.pieces(0.0, 5.0, 0.8);
    let ceilings = [f64::INFINITY, 0.7, 0.1, f64::INFINITY];
    let w = schedule(
        r.start,
        State::at_rest(5.0),
        &pieces,
        &r.limits,
        r.ts,
        &ceilings,
    );
    assert!(
        w[1] < 0.7,
        "the 0.4 m piece cannot brake from 0.7 to 0.1: {w:?}"
    );
    let road = plan_road(
        &PlanRequest {
            goal: State::at_rest(5.0),
            ..r
        },
        &caps,
        &settings(),
    )
    .unwrap();
    assert!(road.cap_excess(&caps) <= 1e-6);
}

proptest! {
    // A fixed seed keeps CI reproducible; PROPTEST_CASES raises the count
    // locally (a random seed found the two-piece case below).
    #![proptest_config(ProptestConfig {
        cases: 48,
        rng_seed: proptest::test_runner::RngSeed::Fixed(15),
        ..ProptestConfig::default()
    })]
    /// Random staircases of caps: every sample keeps its cap, the legs
    /// chain, the plan reaches the goal, and it is no slower than the
    /// plain plan under the lowest cap (but for one `Ts` per split of a
    /// long piece).
    #[test]
    fn road_plans_keep_every_cap_and_chain_their_legs(
        steps in prop::collection::vec((0.5f64..4.0, 0.15f64..0.8), 1..6),
    ) {
        let mut s = 0.0;
        let mut profile = Vec::new();
        for &(length, cap) in &steps {
            profile.push((s, cap));
            s += length;
        }
        let caps = CapProfile::from_steps(&profile).unwrap();
        let r = request(s);
        let road = plan_road(&r, &caps, &settings()).unwrap();
        prop_assert!(road.cap_excess(&caps) <= 1e-6, "{}", road.cap_excess(&caps));
        let b = road.boundaries();
        for (leg, next) in road.legs.iter().zip(&b[1..]) {
            let end = leg.plan.trajectory.end();
            prop_assert!((end.s - next.s).abs() < 1e-6 && (end.v - next.v).abs() < 1e-6);
            prop_assert!(end.a.abs() < 1e-6 || next.s == s);
        }
        prop_assert!((b.last().unwrap().s - s).abs() < 1e-6);
        let lowest = steps.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
        let slow = PlanRequest { limits: Limits { v_max: lowest, ..limits() }, ..r };
        let slow = plan(&slow, &settings()).unwrap();
        // Each split of a piece longer than MAX_LEG_TIME adds a crossing at
        // the cap, which a sample must meet: at most one Ts each.
        let splits = road.legs.len() - caps.pieces(0.0, s, 0.8).len();
        let allowance = splits as f64 * r.ts;
        prop_assert!(road.tf() <= slow.tf() + allowance + 1e-9, "{} > {} + {allowance}", road.tf(), slow.tf());
    }
}

#[test]
fn a_road_of_two_close_caps_is_no_slower_than_one_leg_under_the_lower() {
    // Found by the property test: crossing at rest in acceleration between
    // 0.616 and 0.607 m/s cost a step against the plain plan under 0.607.
    let profile = [(0.0, 0.6157326766366754), (0.5, 0.6072836691122082)];
    let caps = CapProfile::from_steps(&profile).unwrap();
    let r = request(1.0);
    let road = plan_road(&r, &caps, &settings()).unwrap();
    let slow = PlanRequest {
        limits: Limits {
            v_max: 0.6072836691122082,
            ..limits()
        },
        ..r
    };
    let slow = plan(&slow, &settings()).unwrap();
    assert!(
        road.tf() <= slow.tf() + 1e-9,
        "{} > {}",
        road.tf(),
        slow.tf()
    );
    assert!(road.cap_excess(&caps) <= 1e-6);
}

fn nominal_run(file: &str) -> (f64, f64, itersteer::scenario::RunSummary) {
    let w = World::load(file).unwrap();
    let summary = run(&w, RunOptions { seed: Some(1) }, &mut NullRecorder);
    let Outcome::GoalReached { time } = summary.outcome else {
        panic!("{file}: {:?}", summary.outcome)
    };
    (time, summary.first_plan_tf.unwrap(), summary)
}

#[test]
fn long_routes_arrive_when_their_first_plan_says_and_near_the_no_jerk_bound() {
    for file in [
        "worlds/zigzag_route.toml",
        "worlds/long_route.toml",
        "worlds/figure_eight.toml",
    ] {
        let (time, tf, summary) = nominal_run(file);
        assert!(
            (time / tf - 1.0).abs() <= 0.03,
            "{file}: {time} against {tf}"
        );
        assert_eq!(summary.recoveries, 0, "{file}");
        assert_eq!(summary.degraded_plans, 0, "{file}");
        assert!(
            summary.speed_cap_excess <= 0.02,
            "{file}: {}",
            summary.speed_cap_excess
        );
        assert!(
            time >= summary.no_jerk_bound,
            "{file}: the bound is a lower bound"
        );
        assert!(summary.passed, "{file}: {:?}", summary.failed_checks);
        assert!(time <= 1.10 * summary.no_jerk_bound, "{file}: {time}");
    }
}
