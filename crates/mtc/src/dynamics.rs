//! The chain of three integrators and its exact zero-order-hold
//! discretization, equations (24)–(27) of the paper.

use super::State;

/// Integrates `state` exactly over `dt` seconds of constant jerk `jerk`
/// (m/s³): cubic `s`, quadratic `v`, linear `a`.
#[inline]
pub fn integrate(state: State, jerk: f64, dt: f64) -> State {
    let dt2 = dt * dt;
    State {
        s: state.s + state.v * dt + state.a * dt2 / 2.0 + jerk * dt2 * dt / 6.0,
        v: state.v + state.a * dt + jerk * dt2 / 2.0,
        a: state.a + jerk * dt,
    }
}

/// `Ad^n Bd` for the period `ts`: the response of `(s, v, a)` at step
/// `k + 1 + n` to a unit jerk held over step `k`.
///
/// From `Ad^n = [[1, nT, n²T²/2], [0, 1, nT], [0, 0, 1]]` and
/// `Bd = [T³/6, T²/2, T]`.
#[inline]
pub fn impulse_response(n: usize, ts: f64) -> [f64; 3] {
    let n = n as f64;
    let t2 = ts * ts;
    [
        t2 * ts * (1.0 / 6.0 + n / 2.0 + n * n / 2.0),
        t2 * (0.5 + n),
        ts,
    ]
}

/// `Ad^n x`: where `x` drifts in `n` steps with zero jerk.
#[inline]
pub fn free_response(x: State, n: usize, ts: f64) -> State {
    integrate(x, 0.0, n as f64 * ts)
}

/// The extreme values of the velocity over one period that starts in
/// `state` with jerk `jerk` held for `dt`: `(min, max)`, including the ends
/// and the interior stationary point where the acceleration crosses zero.
#[inline]
pub fn velocity_range(state: State, jerk: f64, dt: f64) -> (f64, f64) {
    let end = integrate(state, jerk, dt).v;
    let mut lo = state.v.min(end);
    let mut hi = state.v.max(end);
    if jerk != 0.0 {
        let tau = -state.a / jerk;
        if tau > 0.0 && tau < dt {
            let v = state.v + state.a * tau + jerk * tau * tau / 2.0;
            lo = lo.min(v);
            hi = hi.max(v);
        }
    }
    (lo, hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stepping_matches_superposition_of_impulse_responses() {
        let ts = 0.01;
        let x0 = State::new(0.3, -0.2, 0.4);
        let jerks = [0.5, -0.25, 0.1, 0.0, -0.5];
        let mut x = x0;
        for &j in &jerks {
            x = integrate(x, j, ts);
        }
        let k = jerks.len();
        let free = free_response(x0, k, ts);
        let mut sum = [free.s, free.v, free.a];
        for (i, &j) in jerks.iter().enumerate() {
            let g = impulse_response(k - 1 - i, ts);
            for c in 0..3 {
                sum[c] += g[c] * j;
            }
        }
        assert!((sum[0] - x.s).abs() < 1e-15);
        assert!((sum[1] - x.v).abs() < 1e-15);
        assert!((sum[2] - x.a).abs() < 1e-15);
    }

    #[test]
    fn velocity_range_finds_interior_peak() {
        // a goes from +0.5 to -0.5 over 1 s: peak at 0.5 s, 0.125 above v0.
        let (lo, hi) = velocity_range(State::new(0.0, 1.0, 0.5), -1.0, 1.0);
        assert!((hi - 1.125).abs() < 1e-12);
        assert!((lo - 1.0).abs() < 1e-12);
    }
}
