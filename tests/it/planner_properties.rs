//! Property tests over random boundary conditions inside the limits that
//! satisfy Proposition 1 (so a solution is known to exist).

use crate::common;

use common::{assert_minimal, assert_reaches_goal, assert_sampled_limits};
use itersteer::mtc::outside_limits::proposition1;
use itersteer::mtc::{plan, Limits, PlanRequest, PlannerSettings, State};
use proptest::prelude::*;

fn request() -> impl Strategy<Value = PlanRequest> {
    (
        0.3f64..2.0,
        0.3f64..2.0,
        0.3f64..3.0,
        prop_oneof![Just(0.02), Just(0.05)],
    )
        .prop_flat_map(|(v, a, j, ts)| {
            (
                Just(Limits::symmetric(v, a, j)),
                Just(ts),
                (-v..v, -a..a),
                (-v..v, -a..a),
                -3.0f64..5.0,
            )
        })
        .prop_map(|(limits, ts, (v0, a0), (vf, af), ds)| {
            PlanRequest::new(State::new(0.0, v0, a0), State::new(ds, vf, af), limits, ts)
        })
        .prop_filter("Proposition 1 must hold", |r| {
            proposition1(r.start, r.goal, &r.limits).holds
        })
}

proptest! {
    // A fixed seed keeps CI reproducible; PROPTEST_CASES raises the count locally.
    #![proptest_config(ProptestConfig {
        cases: 256,
        failure_persistence: None,
        rng_seed: proptest::test_runner::RngSeed::Fixed(2009),
        ..ProptestConfig::default()
    })]

    #[test]
    fn plan_reaches_goal_within_sampled_limits_and_is_minimal(r in request()) {
        let settings = PlannerSettings::default().max_steps(5_000);
        let p = plan(&r, &settings).unwrap();
        assert_reaches_goal(&r, &p, 1e-6);
        assert_sampled_limits(&r, &p, 1e-6);
        assert_minimal(&r, &p, &settings);
        // Between samples the velocity overshoots by at most j_max Ts²/8.
        let bump = r.limits.j_max * r.ts * r.ts / 8.0;
        let e = p.continuous_extremes();
        prop_assert!(e.v_max <= r.limits.v_max + bump + 1e-6, "{} > {}", e.v_max, r.limits.v_max + bump);
        prop_assert!(e.v_min >= r.limits.v_min - bump - 1e-6, "{} < {}", e.v_min, r.limits.v_min - bump);
        // Evaluation between samples is continuous with the samples.
        let (mid, _) = p.evaluate(0.5 * p.tf());
        prop_assert!(mid.v <= e.v_max + 1e-12 && mid.v >= e.v_min - 1e-12);
    }
}
