//! The closed-form rest-to-rest optimum as an oracle: the discrete optimum
//! is never faster by more than the solver's tolerance, and never slower
//! by more than one period.

use crate::common;

use common::{assert_minimal, assert_reaches_goal, assert_sampled_limits};
use itersteer::mtc::continuous::{rest_to_rest_min_time, RestToRestRegime};
use itersteer::mtc::{plan, Limits, PlanRequest, PlannerSettings, State};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A random rest-to-rest case in the wanted regime, with at most ~1500 steps.
fn case(rng: &mut ChaCha8Rng, regime: RestToRestRegime) -> (f64, f64, f64, f64, f64) {
    loop {
        let v = rng.random_range(0.2..2.0);
        let a = rng.random_range(0.2..2.0);
        let j = rng.random_range(0.2..5.0);
        let d = rng.random_range(0.05..6.0);
        let ts = [0.005, 0.01, 0.02][rng.random_range(0..3)];
        let r = rest_to_rest_min_time(d, v, a, j);
        if r.regime == regime && r.time / ts < 1500.0 && r.time / ts > 10.0 {
            return (d, v, a, j, ts);
        }
    }
}

#[test]
fn discrete_optimum_is_within_one_period_of_closed_form_over_200_cases() {
    let mut rng = ChaCha8Rng::seed_from_u64(20090624);
    let regimes = [
        RestToRestRegime::VelocityLimited,
        RestToRestRegime::AccelerationLimited,
        RestToRestRegime::JerkLimited,
    ];
    let settings = PlannerSettings::default();
    let mut counts = [0usize; 3];
    for i in 0..201 {
        let regime = regimes[i % 3];
        let (d, v, a, j, ts) = case(&mut rng, regime);
        let oracle = rest_to_rest_min_time(d, v, a, j);
        let request = PlanRequest::new(
            State::at_rest(0.0),
            State::at_rest(d),
            Limits::symmetric(v, a, j),
            ts,
        );
        let p = plan(&request, &settings).unwrap();
        let gap = p.tf() - oracle.time;
        assert!(
            (-1e-6..=ts).contains(&gap),
            "case {i} ({regime:?}: d={d} v={v} a={a} j={j} ts={ts}): tf = {} vs T* = {}",
            p.tf(),
            oracle.time
        );
        assert_reaches_goal(&request, &p, 1e-6);
        assert_sampled_limits(&request, &p, 1e-6);
        assert_minimal(&request, &p, &settings);
        counts[i % 3] += 1;
    }
    assert_eq!(counts, [67, 67, 67]);
}

#[test]
fn closed_form_regimes_switch_where_the_limits_are_reached() {
    // v = 1, a = 1, j = 1: a_max is reached when the peak is ≥ a²/j = 1,
    // so just below v_max the profile is acceleration-limited.
    let cruise = rest_to_rest_min_time(10.0, 1.0, 1.0, 1.0);
    assert_eq!(cruise.regime, RestToRestRegime::VelocityLimited);
    assert!((cruise.time - (2.0 + 10.0)).abs() < 1e-12);
    let pulse = rest_to_rest_min_time(0.02, 1.0, 1.0, 1.0);
    assert_eq!(pulse.regime, RestToRestRegime::JerkLimited);
    assert!((pulse.time - 4.0 * 0.01f64.cbrt()).abs() < 1e-12);
    let acc = rest_to_rest_min_time(3.0, 10.0, 1.0, 1.0);
    assert_eq!(acc.regime, RestToRestRegime::AccelerationLimited);
    // vp² + vp − 3 = 0; T = 2 (vp + 1).
    let vp = (-1.0 + 13f64.sqrt()) / 2.0;
    assert!((acc.time - 2.0 * (vp + 1.0)).abs() < 1e-12);
}
