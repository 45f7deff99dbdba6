//! With a step gap the certified search returns the first horizon a
//! certificate shows feasible within the gap of the lower bound, without
//! the LP that would prove the horizon below it infeasible.

use itersteer::mtc::{plan, Limits, Minimality, PlanRequest, PlannerSettings, Proof, State};

/// A figure-eight replan on a long cruise (Ts = 0.02 s, 32 m to go): the
/// continuous-time bound, with its velocity limit widened by
/// `j_max Ts²/8` over the whole cruise, is one step short of `kf*`.
fn long_cruise() -> PlanRequest {
    let limits = Limits {
        v_max: 0.8,
        v_min: 0.0,
        a_max: 0.45,
        a_min: -0.45,
        j_max: 0.9,
    };
    PlanRequest::new(
        State::new(16.934292039383784, 0.7688211379197117, 0.2274954273268902),
        State::at_rest(48.771917798191545),
        limits,
        0.02,
    )
}

fn settings() -> PlannerSettings {
    PlannerSettings::default().continuous_velocity_limit(true)
}

#[test]
fn without_a_gap_the_lp_proves_the_horizon_below_the_certificate() {
    let p = plan(&long_cruise(), &settings()).unwrap();
    assert_eq!(p.kf_star, p.stats.lower_bound + 1);
    assert_eq!(p.stats.feasible_by(p.kf_star), Some(Proof::Certificate));
    assert_eq!(p.stats.infeasible_by(), Some(Proof::Lp));
    assert_eq!(p.stats.minimality, Minimality::Tested);
    assert_eq!(p.lp_solves(), 1);
}

#[test]
fn step_gap_returns_the_certified_horizon_without_an_lp() {
    let exact = plan(&long_cruise(), &settings()).unwrap();
    let p = plan(&long_cruise(), &settings().step_gap(1)).unwrap();
    // Here the horizon within the gap is the minimum; the search only
    // does not prove it.
    assert_eq!(p.kf_star, exact.kf_star);
    assert_eq!(p.lp_solves(), 0);
    assert_eq!(p.stats.minimality, Minimality::WithinGap);
    assert_eq!(p.stats.infeasible_by(), None);
    assert_eq!(p.stats.feasible_by(p.kf_star), Some(Proof::Certificate));
    assert!(p.kf_star <= p.stats.lower_bound + 1);
    assert!((p.trajectory.end().s - 48.771917798191545).abs() < 1e-6);
}

#[test]
fn step_gap_at_the_lower_bound_is_still_a_proof() {
    // Example 1's certificate lands on the bound itself: minimal, proved.
    let r = itersteer::mtc::paper_example(1, 0.01).unwrap();
    let p = plan(&r, &PlannerSettings::default().step_gap(3)).unwrap();
    assert_eq!(p.kf_star, 538);
    assert_eq!(p.stats.minimality, Minimality::BelowLowerBound);
    assert_eq!(p.stats.infeasible_by(), Some(Proof::LowerBound));
}
