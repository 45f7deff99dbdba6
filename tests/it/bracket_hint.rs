//! Replanning with the previous plan's `kf*` minus the elapsed steps.

//! The LP-only search ([`Method::Lp`]) uses the hint as its first guess;
//! the certified search starts at its rigorous bound, or at the hint when
//! the hint lies above it.

use itersteer::mtc::{
    paper_example, plan, GuessSource, Method, Minimality, PlanRequest, PlannerSettings, Proof,
};

#[test]
fn replan_from_own_trajectory_keeps_the_remaining_steps_with_two_lp_solves() {
    let settings = PlannerSettings::default()
        .method(Method::Lp)
        .smooth_lp_jerk(false); // the search's solves only
    for n in 1..=3 {
        let first_request = paper_example(n, 0.01).unwrap();
        let first = plan(&first_request, &settings).unwrap();
        for elapsed in [50, 150, 300] {
            let state = first.trajectory.states()[elapsed];
            let hint = first.kf_star - elapsed;
            let request = PlanRequest {
                start: state,
                ..first_request
            }
            .with_kf_hint(hint);
            let replan = plan(&request, &settings).unwrap();
            assert_eq!(replan.kf_star, hint, "example {n} after {elapsed} steps");
            // Two solves (hint and hint - 1), or one when the hint sits on
            // the rigorous lower bound.
            let expected = if hint == replan.stats.lower_bound {
                1
            } else {
                2
            };
            assert_eq!(
                replan.lp_solves(),
                expected,
                "example {n} after {elapsed} steps"
            );
            assert_eq!(replan.stats.guess_source, GuessSource::Hint);
            let minimality = if expected == 1 {
                Minimality::BelowLowerBound
            } else {
                Minimality::Tested
            };
            assert_eq!(replan.stats.minimality, minimality);
        }
    }
}

#[test]
fn wrong_hints_cost_solves_but_not_the_answer() {
    let settings = PlannerSettings::default().method(Method::Lp);
    let r = paper_example(1, 0.01).unwrap();
    let exact = plan(&r, &settings).unwrap().kf_star;
    for hint in [0, 1, exact - 40, exact + 40, 10 * exact] {
        let p = plan(&r.with_kf_hint(hint), &settings).unwrap();
        assert_eq!(p.kf_star, exact, "hint {hint}");
        assert_eq!(p.stats.minimality, Minimality::Tested, "hint {hint}");
    }
}

#[test]
fn certified_replan_from_own_trajectory_keeps_the_remaining_steps() {
    // Example 1's replans are all certified. Example 3 after 150 steps
    // needs a profile whose junction sits at the fold of its branch of
    // roots (where the stretch over the junction's acceleration turns
    // back), and after 300 steps the rest of the optimum is one bang, a
    // shape on a switch that no stretched family reaches: one LP each.
    let settings = PlannerSettings::default().smooth_lp_jerk(false);
    for (n, lp_solves) in [(1, [0, 0, 0]), (3, [0, 1, 1])] {
        let first_request = paper_example(n, 0.01).unwrap();
        let first = plan(&first_request, &settings).unwrap();
        for (elapsed, lp_solves) in [50, 150, 300].into_iter().zip(lp_solves) {
            let request = PlanRequest {
                start: first.trajectory.states()[elapsed],
                ..first_request
            }
            .with_kf_hint(first.kf_star - elapsed);
            let replan = plan(&request, &settings).unwrap();
            let at = format!("example {n} after {elapsed} steps");
            assert_eq!(replan.kf_star, first.kf_star - elapsed, "{at}");
            assert_eq!(replan.lp_solves(), lp_solves, "{at}");
            let by = if lp_solves == 0 {
                Proof::Certificate
            } else {
                Proof::Lp
            };
            assert_eq!(replan.stats.feasible_by(replan.kf_star), Some(by), "{at}");
            assert_eq!(
                replan.stats.infeasible_by(),
                Some(Proof::LowerBound),
                "{at}"
            );
        }
    }
}

#[test]
fn certified_search_ignores_wrong_hints() {
    let settings = PlannerSettings::default();
    let r = paper_example(1, 0.01).unwrap();
    let exact = plan(&r, &settings).unwrap().kf_star;
    for hint in [0, 1, exact - 40, exact + 40, 10 * exact] {
        let p = plan(&r.with_kf_hint(hint), &settings).unwrap();
        assert_eq!(p.kf_star, exact, "hint {hint}");
    }
}

#[test]
fn sequential_and_parallel_probes_give_identical_plans() {
    let r = paper_example(2, 0.01).unwrap();
    let a = plan(&r, &PlannerSettings::default()).unwrap();
    let b = plan(&r, &PlannerSettings::default().parallel_probes(false)).unwrap();
    assert_eq!(a, b);
}
