//! Legs of varying cap (`mtc::windowed`, `mtc::road::tighten`): every
//! sample under the cap at its own arc length, never slower than the legs
//! of constant cap they replace, a local minimum that its own search cannot
//! lower, above the no-jerk bound, and replans that keep the arrival.

use itersteer::mtc::windowed::{plan_windowed, replan_windowed};
use itersteer::mtc::{
    plan_road, tighten, CapProfile, Leg, LegCap, Limits, Minimality, PlanRequest, PlannerSettings,
    RoadPlan, State,
};
use proptest::prelude::*;

fn limits() -> Limits {
    Limits::symmetric(0.8, 0.5, 1.0).with_v_min(0.0)
}

fn settings() -> PlannerSettings {
    PlannerSettings::default()
        .continuous_velocity_limit(true)
        .max_steps(20_000)
}

/// A route of `length` m with bends at `apexes`: the cap dips to `floor`
/// m/s at each apex over about a metre, sampled every centimetre.
fn bends(length: f64, apexes: &[f64], floor: f64) -> CapProfile {
    let cells = (length / 0.01).round() as usize;
    let cap = |s: f64| {
        apexes.iter().fold(0.8f64, |c, &x| {
            let dip = (-(s - x).powi(2) / 0.18).exp();
            c.min(0.8 - (0.8 - floor) * dip)
        })
    };
    let steps: Vec<(f64, f64)> = (0..cells)
        .map(|i| {
            let s = i as f64 * 0.01;
            (s, cap(s).min(cap(s + 0.01)))
        })
        .collect();
    CapProfile::from_steps(&steps).unwrap()
}

/// The pieces the legs of constant cap plan under: the cells rounded down
/// to 0.05 m/s levels.
fn rounded(cells: &CapProfile) -> CapProfile {
    let mut steps: Vec<(f64, f64)> = Vec::new();
    for (s, cap) in cells.steps() {
        let level = ((cap / 0.05).floor() * 0.05).max(0.05);
        if steps.last().is_none_or(|l| l.1 != level) {
            steps.push((s, level));
        }
    }
    CapProfile::from_steps(&steps).unwrap()
}

fn request(length: f64) -> PlanRequest {
    PlanRequest::new(State::at_rest(0.0), State::at_rest(length), limits(), 0.02)
}

/// The road plan of `length` m under `cells`, before and after `tighten`.
fn plans(length: f64, cells: &CapProfile) -> (RoadPlan, RoadPlan) {
    let r = request(length);
    let road = plan_road(&r, &rounded(cells), &settings()).unwrap();
    let tight = tighten(road.clone(), &r, cells, &settings());
    (road, tight)
}

/// The no-jerk time-optimal bound under `cells` from rest to rest: the
/// forward and backward passes of `v² ≤ v_prev² + 2 a ds` over the cells.
fn no_jerk_bound(length: f64, cells: &CapProfile) -> f64 {
    let n = (length / 0.001).round() as usize;
    let ds = length / n as f64;
    let a = limits().a_max;
    let mut v: Vec<f64> = (0..=n).map(|i| cells.at(i as f64 * ds).min(0.8)).collect();
    v[0] = 0.0;
    v[n] = 0.0;
    for i in 1..=n {
        v[i] = v[i].min((v[i - 1].powi(2) + 2.0 * a * ds).sqrt());
    }
    for i in (0..n).rev() {
        v[i] = v[i].min((v[i + 1].powi(2) + 2.0 * a * ds).sqrt());
    }
    v.windows(2).map(|w| 2.0 * ds / (w[0] + w[1])).sum()
}

/// The first leg of varying cap of `road` (`length` m), with its start and
/// goal states.
fn first_varying_leg(road: &RoadPlan, length: f64) -> (&Leg, State, State) {
    let b = road.boundaries();
    let (i, leg) = road
        .legs
        .iter()
        .enumerate()
        .find(|(_, l)| l.cap == LegCap::Varying)
        .expect("a varying leg");
    let goal = if i + 1 == road.legs.len() {
        State::at_rest(length)
    } else {
        b[i + 1]
    };
    (leg, b[i], goal)
}

/// The request of a leg from `start` to `goal` under `v_max` (m/s).
fn leg_request(start: State, goal: State, v_max: f64) -> PlanRequest {
    PlanRequest {
        start,
        goal,
        limits: Limits { v_max, ..limits() },
        ..request(1.0)
    }
}

#[test]
fn varying_legs_are_faster_than_constant_legs_and_above_the_no_jerk_bound() {
    let cells = bends(12.0, &[3.0, 7.0], 0.55);
    let (road, tight) = plans(12.0, &cells);
    assert!(
        tight.legs.iter().any(|l| l.cap == LegCap::Varying),
        "no leg joined"
    );
    // Each bend's piece holds its lowest cap over the whole dip; a leg of
    // varying cap dips and climbs back.
    assert!(
        tight.tf() < road.tf() - 0.2,
        "{} against {}",
        tight.tf(),
        road.tf()
    );
    assert!(tight.tf() >= no_jerk_bound(12.0, &cells));
}

#[test]
fn varying_legs_chain_on_the_road_plans_boundary_states() {
    let cells = bends(12.0, &[3.0, 7.0], 0.55);
    let (road, tight) = plans(12.0, &cells);
    let kept = road.boundaries();
    let b = tight.boundaries();
    for (leg, next) in tight.legs.iter().zip(&b[1..]) {
        let end = leg.plan.trajectory.end();
        assert!((end.s - next.s).abs() < 1e-6 && (end.v - next.v).abs() < 1e-6);
        assert!((end.a - next.a).abs() < 1e-6);
    }
    // Every boundary of the tightened plan is one of the road plan's, so
    // each has its continuation to the goal.
    for x in &b[..b.len() - 1] {
        assert!(kept.iter().any(|k| k == x), "{x:?} is not a boundary");
    }
    assert!((b.last().unwrap().s - 12.0).abs() < 1e-6);
}

#[test]
fn a_varying_leg_is_a_local_minimum_its_own_search_cannot_lower() {
    let cells = bends(8.0, &[4.0], 0.5);
    let (_, tight) = plans(8.0, &cells);
    let (leg, start, goal) = first_varying_leg(&tight, 8.0);
    assert_eq!(leg.plan.stats.minimality, Minimality::Windowed);
    let r = leg_request(start, goal, leg.piece.v_cap);
    assert!(plan_windowed(&r, &cells, &leg.plan.trajectory, &settings()).is_none());
}

#[test]
fn a_replan_from_a_state_on_the_plan_keeps_its_arrival() {
    let cells = bends(8.0, &[4.0], 0.5);
    let (_, tight) = plans(8.0, &cells);
    let (leg, _, goal) = first_varying_leg(&tight, 8.0);
    let t = leg.plan.trajectory.clone();
    let m = t.steps() / 3;
    let left = (t.steps() - m) as f64 * t.ts();
    let reference = |dt: f64| t.evaluate(m as f64 * t.ts() + dt).0.s;
    let r = leg_request(t.states()[m], goal, leg.piece.v_cap);
    let p = replan_windowed(&r, &cells, &reference, left, &settings()).expect("a replan");
    // The same arrival, not lowered: the first horizon tried is feasible.
    assert!((p.tf() - left).abs() < 1e-9, "{} against {left}", p.tf());
    assert_eq!(p.stats.minimality, Minimality::NotSearched);
    let end = p.trajectory.end();
    assert!((end.s - goal.s).abs() < 1e-6 && (end.v - goal.v).abs() < 1e-6);
    let excess = p
        .trajectory
        .states()
        .iter()
        .map(|x| x.v - cells.at(x.s))
        .fold(f64::NEG_INFINITY, f64::max);
    assert!(excess <= 1e-6, "{excess}");
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 12,
        rng_seed: proptest::test_runner::RngSeed::Fixed(15),
        ..ProptestConfig::default()
    })]
    /// Random bends: every sample of the tightened plan keeps the cap at
    /// its own arc length and every limit, and the plan is no slower than
    /// the legs of constant cap.
    #[test]
    fn varying_legs_keep_the_cap_at_every_sample(
        apexes in prop::collection::vec(2.0f64..10.0, 1..3),
        floor in 0.3f64..0.7,
    ) {
        let cells = bends(12.0, &apexes, floor);
        let (road, tight) = plans(12.0, &cells);
        prop_assert!(tight.cap_excess(&cells) <= 1e-6, "{}", tight.cap_excess(&cells));
        prop_assert!(tight.tf() <= road.tf() + 1e-9);
        let l = limits();
        for leg in &tight.legs {
            let e = leg.plan.trajectory.sampled_extremes();
            prop_assert!(e.v_min >= -1e-6 && e.a_max <= l.a_max + 1e-6 && e.a_min >= l.a_min - 1e-6);
            prop_assert!(e.j_abs_max <= l.j_max + 1e-9);
        }
        let end = tight.legs.last().unwrap().plan.trajectory.end();
        prop_assert!((end.s - 12.0).abs() < 1e-6 && end.v.abs() < 1e-6);
    }
}
