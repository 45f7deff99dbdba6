//! The certified search (certificates and the continuous-time lower bound
//! first, the LP where they leave a gap) finds the same `kf*` as the paper's
//! LP-only search, on seeded random cases. Any disagreement fails.
//!
//! The LP search is given the certified answer as its bracket hint: it
//! then solves the LPs at the hint and one step below, and only a hint that
//! is not the LP's `kf*` sends it on to its full search, whose answer no
//! hint changes (`bracket_hint::wrong_hints_cost_solves_but_not_the_answer`).
//! So a planned case costs the reference two LPs instead of a search from
//! the continuous-time guess, and the answer compared is still the LP
//! search's.
//!
//! A refused case is decided by the LP at the largest horizon: feasibility
//! only grows with the horizon (the premise of the LP search's own walk up
//! and bisection), so a certified refusal where some horizon is feasible
//! would show there. The certified search reaches `NoFeasibleHorizon` only
//! through that very LP, found infeasible (a feasible one is
//! `BoundContradicted`, which this test counts as a disagreement), and the
//! error carries its violation: the test checks it against the tolerance
//! rather than solving the same LP a second time. Any other refusal
//! (`HorizonTooShort`, where no LP was solved) gets the reference's LP at
//! the largest horizon.

use crate::common;

use common::random_plans::case;
use itersteer::mtc::{plan, Method, PlanError, PlannerSettings, Proof};

/// Cases in CI; `benches/planner.rs` runs 10 000.
const CASES: u64 = 2000;
/// Largest horizon, steps: twice the largest `kf*` estimate of a case.
const MAX_STEPS: usize = 3000;

fn refuses(e: &PlanError) -> bool {
    matches!(
        e,
        PlanError::NoFeasibleHorizon { .. } | PlanError::HorizonTooShort { .. }
    )
}

#[test]
fn certified_search_finds_the_lp_kf_star() {
    let certified = PlannerSettings::default().max_steps(MAX_STEPS);
    let lp = certified.method(Method::Lp).smooth_lp_jerk(false); // kf* only
    let mut disagreements = Vec::new();
    let (mut planned, mut without_lp) = (0, 0);
    for index in 0..CASES {
        let request = case(1, index);
        let ours = plan(&request, &certified);
        let reference = match &ours {
            Ok(p) => plan(&request.with_kf_hint(p.kf_star), &lp),
            Err(e @ PlanError::NoFeasibleHorizon { violation, .. }) => {
                if *violation <= certified.tolerance {
                    disagreements.push(format!(
                        "case {index}: refused at a violation {violation} within the tolerance: {request:?}"
                    ));
                }
                Err(e.clone())
            }
            Err(_) => plan(&request.with_kf_hint(MAX_STEPS), &lp),
        };
        match (&ours, &reference) {
            (Ok(a), Ok(b)) => {
                planned += 1;
                if a.lp_solves() == 0 {
                    without_lp += 1;
                }
                if a.kf_star != b.kf_star {
                    disagreements.push(format!(
                        "case {index}: kf* {} ({:?} / {:?}) against the LP's {}: {request:?}",
                        a.kf_star,
                        a.stats.feasible_by(a.kf_star),
                        a.stats.infeasible_by(),
                        b.kf_star
                    ));
                }
            }
            // Both refuse: no horizon up to the largest is feasible, or
            // the certified search proves earlier that none can be.
            (Err(a), Err(b)) if refuses(a) && refuses(b) => {}
            _ => disagreements.push(format!(
                "case {index}: {:?} against the LP's {:?}: {request:?}",
                ours.as_ref().map(|p| p.kf_star),
                reference.as_ref().map(|p| p.kf_star)
            )),
        }
    }
    assert!(
        disagreements.is_empty(),
        "{} of {CASES} disagree:\n{}",
        disagreements.len(),
        disagreements[..disagreements.len().min(10)].join("\n")
    );
    assert!(planned as u64 > CASES * 9 / 10, "only {planned} planned");
    eprintln!("{without_lp} of {planned} decided without an LP");
}

#[test]
fn certified_plan_of_example_one_needs_no_lp() {
    let request = itersteer::mtc::paper_example(1, 0.01).unwrap();
    let p = plan(&request, &PlannerSettings::default()).unwrap();
    assert_eq!(p.kf_star, 538);
    assert_eq!(p.lp_solves(), 0);
    assert_eq!(p.stats.feasible_by(538), Some(Proof::Certificate));
    assert_eq!(p.stats.infeasible_by(), Some(Proof::LowerBound));
}
