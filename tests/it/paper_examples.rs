//! The paper's three examples (Section V).

use crate::common;

use common::{assert_minimal, assert_reaches_goal, assert_sampled_limits};
use itersteer::mtc::{paper_example, plan, Formulation, Method, PlannerSettings, Proof};

const TS: f64 = 0.01;

fn check_example(number: u8) -> usize {
    let request = paper_example(number, TS).unwrap();
    let certified = PlannerSettings::default();
    let sparse = certified.method(Method::Lp);
    let dense = sparse.formulation(Formulation::Dense);
    let a = plan(&request, &sparse).unwrap();
    let b = plan(&request, &dense).unwrap();
    let c = plan(&request, &certified).unwrap();
    for p in [&a, &b, &c] {
        assert_reaches_goal(&request, p, 1e-6);
        assert_sampled_limits(&request, p, 1e-6);
        assert!(p.proposition1.holds);
        assert!(p.recovery.is_none());
    }
    assert_eq!(a.kf_star, b.kf_star, "sparse and dense disagree on kf*");
    assert_eq!(
        a.kf_star, c.kf_star,
        "the certified search disagrees on kf*"
    );
    assert_minimal(&request, &a, &sparse);
    assert_minimal(&request, &c, &certified);
    assert_minimal(&request, &b, &dense);
    a.kf_star
}

#[test]
fn example_1_rest_to_rest_matches_closed_form_time() {
    let kf = check_example(1);
    let tf = kf as f64 * TS;
    assert!((5.3769..=5.3769 + TS).contains(&tf), "tf = {tf}");
    assert_eq!(kf, 538);
}

#[test]
fn example_2_nonzero_final_velocity_and_acceleration() {
    let kf = check_example(2);
    // The figure's time axis runs to 3.5 s.
    assert!(kf as f64 * TS <= 3.5 + 1e-9, "kf = {kf}");
}

#[test]
fn example_3_nonzero_initial_and_final_state() {
    let kf = check_example(3);
    // The figure's time axis runs to 4 s; the discrete optimum is one step past it.
    assert!(kf as f64 * TS <= 4.0 + TS + 1e-9, "kf = {kf}");
}

#[test]
fn examples_plan_with_two_lp_solves_from_the_continuous_time_guess() {
    for n in 1..=3 {
        let request = paper_example(n, TS).unwrap();
        let lp = PlannerSettings::default().method(Method::Lp);
        let p = plan(&request, &lp.smooth_lp_jerk(false)).unwrap();
        assert_eq!(p.lp_solves(), 2, "example {n}: {:?}", p.stats.probes);
    }
}

#[test]
fn certified_examples_are_decided_without_lp() {
    for n in 1..=3 {
        let request = paper_example(n, TS).unwrap();
        let certified = plan(&request, &PlannerSettings::default()).unwrap();
        let lp = plan(&request, &PlannerSettings::default().method(Method::Lp)).unwrap();
        assert_eq!(certified.kf_star, lp.kf_star, "example {n}");
        assert_eq!(certified.lp_solves(), 0, "example {n}");
        assert_eq!(
            certified.stats.feasible_by(certified.kf_star),
            Some(Proof::Certificate)
        );
        assert_eq!(certified.stats.infeasible_by(), Some(Proof::LowerBound));
    }
}

#[test]
fn trivial_bound_search_agrees_with_guided_search() {
    for n in 1..=3 {
        let request = paper_example(n, 0.05).unwrap();
        let lp = PlannerSettings::default().method(Method::Lp);
        let guided = plan(&request, &lp).unwrap();
        let blind = plan(&request, &lp.continuous_time_hint(false)).unwrap();
        assert_eq!(guided.kf_star, blind.kf_star);
        assert!(blind.lp_solves() > guided.lp_solves());
    }
}
