//! Seeded random planning requests for the agreement of the certified
//! search with the LP-only search: both regimes (cruise or not), asymmetric
//! limits, non-zero boundary velocities and accelerations, starts that need
//! a recovery, and sampling periods from 1 ms to 100 ms.

use itersteer::mtc::{Limits, PlanRequest, State};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Largest `kf*` estimate a case may have, so that the LP-only search of
/// every case stays cheap.
pub const MAX_STEPS_ESTIMATE: f64 = 1500.0;

/// The `index`-th case of the sequence seeded by `seed`.
pub fn case(seed: u64, index: u64) -> PlanRequest {
    let mut rng = ChaCha8Rng::seed_from_u64(seed.wrapping_mul(1_000_003).wrapping_add(index));
    loop {
        if let Some(r) = attempt(&mut rng) {
            return r;
        }
    }
}

fn attempt(rng: &mut ChaCha8Rng) -> Option<PlanRequest> {
    let v_max = rng.random_range(0.2..3.0);
    let a_max = rng.random_range(0.1..2.0);
    let j_max = rng.random_range(0.1..5.0);
    let mut limits = Limits::symmetric(v_max, a_max, j_max);
    if rng.random_bool(0.3) {
        limits = limits.with_a_min(-a_max * rng.random_range(0.5..2.0));
    }
    let forward_only = rng.random_bool(0.3);
    if forward_only {
        limits = limits.with_v_min(0.0);
    } else if rng.random_bool(0.2) {
        limits = limits.with_v_min(-v_max * rng.random_range(0.2..1.0));
    }
    let ts = 10f64.powf(rng.random_range(-3.0..-1.0));
    let start = boundary_state(rng, 0.0, &limits, true);
    let distance = if forward_only {
        rng.random_range(0.0..8.0)
    } else {
        rng.random_range(-3.0..8.0)
    };
    let goal = boundary_state(rng, start.s + distance, &limits, false);
    if forward_only && goal.v < 0.0 {
        return None;
    }
    // A rough duration: the distance at half the top speed, plus changes.
    let rough = distance.abs() / (0.5 * v_max) + 2.0 * a_max / j_max + v_max / a_max;
    (rough / ts <= MAX_STEPS_ESTIMATE).then(|| PlanRequest::new(start, goal, limits, ts))
}

/// A state within the limits; for a start, sometimes one that breaks
/// Proposition 1 or lies a little outside, so that it needs a recovery.
fn boundary_state(rng: &mut ChaCha8Rng, s: f64, l: &Limits, start: bool) -> State {
    let a = match rng.random_range(0..5) {
        0 => 0.0,
        1 => l.a_max,
        2 => l.a_min,
        _ => rng.random_range(l.a_min..l.a_max),
    };
    let v = rng.random_range(l.v_min..l.v_max);
    if start && rng.random_bool(0.1) {
        // Outside: over the velocity limit, or unable to stop the acceleration in time.
        return State::new(s, l.v_max * rng.random_range(0.9..1.05), l.a_max);
    }
    let reach = a * a.abs() / (2.0 * l.j_max);
    // Keep Proposition 1 for the state as it is (start) or arriving (goal).
    let stop = if start { v + reach } else { v - reach };
    if stop > l.v_max || stop < l.v_min {
        return State::new(s, 0.5 * (l.v_min.max(-l.v_max) + l.v_max), 0.0);
    }
    State::new(s, v, a)
}
