//! The sampled LP lets the velocity overshoot between samples by up to
//! `j_max Ts²/8`; the continuous-time setting removes that for about one step.

use crate::common;

use common::assert_reaches_goal;
use itersteer::mtc::{paper_example, plan, Method, PlannerSettings};

#[test]
fn continuous_velocity_limit_holds_between_samples_for_at_most_one_step() {
    for n in 1..=3 {
        let r = paper_example(n, 0.05).unwrap();
        let loose = plan(&r, &PlannerSettings::default()).unwrap();
        let tight = plan(
            &r,
            &PlannerSettings::default().continuous_velocity_limit(true),
        )
        .unwrap();
        let bump = r.limits.j_max * r.ts * r.ts / 8.0;
        let loose_peak = loose.continuous_extremes().v_abs_max();
        let tight_peak = tight.continuous_extremes().v_abs_max();
        assert!(
            loose_peak <= r.limits.v_max + bump + 1e-6,
            "example {n}: {loose_peak}"
        );
        assert!(
            tight_peak <= r.limits.v_max + 1e-6,
            "example {n}: {tight_peak}"
        );
        assert!(
            tight.kf_star >= loose.kf_star && tight.kf_star <= loose.kf_star + 1,
            "example {n}: {} vs {}",
            tight.kf_star,
            loose.kf_star
        );
        assert_reaches_goal(&r, &tight, 1e-6);
    }
}

#[test]
fn sampled_plan_of_example_one_overshoots_between_samples() {
    // Why the setting exists: the LP's cruise at v_max is entered with the
    // acceleration crossing zero inside a period.
    let r = paper_example(1, 0.05).unwrap();
    let p = plan(&r, &PlannerSettings::default().method(Method::Lp)).unwrap();
    let sampled = p.sampled_extremes().v_max;
    let continuous = p.continuous_extremes().v_max;
    assert!(sampled <= r.limits.v_max + 1e-6);
    assert!(continuous > sampled, "{continuous} vs {sampled}");
}
