//! Lower bounds set apart from the upper ones: forward-only motion and
//! braking harder than accelerating.

use crate::common;

use common::{assert_minimal, assert_reaches_goal, assert_sampled_limits};
use itersteer::mtc::{plan, Limits, PlanRequest, PlannerSettings, State};

#[test]
fn harder_braking_is_used_and_never_slower() {
    let symmetric = Limits::symmetric(1.0, 0.5, 1.0).with_v_min(0.0);
    let strong_brakes = symmetric.with_a_min(-1.0);
    let settings = PlannerSettings::default();
    let request =
        |limits| PlanRequest::new(State::new(0.0, 0.8, 0.0), State::at_rest(1.5), limits, 0.01);
    let slow = plan(&request(symmetric), &settings).unwrap();
    let fast = plan(&request(strong_brakes), &settings).unwrap();
    for (limits, p) in [(symmetric, &slow), (strong_brakes, &fast)] {
        assert_reaches_goal(&request(limits), p, 1e-6);
        assert_sampled_limits(&request(limits), p, 1e-6);
        assert_minimal(&request(limits), p, &settings);
        assert!(
            p.sampled_extremes().v_min >= -1e-6,
            "a forward-only plan reverses"
        );
    }
    assert!(
        fast.sampled_extremes().a_min < -0.5 - 1e-3,
        "the stronger brake is not used"
    );
    assert!(
        fast.kf_star < slow.kf_star,
        "{} vs {}",
        fast.kf_star,
        slow.kf_star
    );
}
