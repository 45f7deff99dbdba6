//! The no-jerk time-optimal bound along a world's path: the
//! one-dimensional time-optimal path parameterization (TOPP) under the
//! velocity cap `c(s) = min(v_max, sqrt(a_lat_max / |κ(s)|), zones)`
//! ([`World::speed_cap`]) and `a_min ≤ dv/dt ≤ a_max`, from the start
//! velocity to the goal velocity.
//!
//! # Method
//! In `x(s) = v²` the acceleration limits read `2 a_min ≤ dx/ds ≤ 2 a_max`,
//! so on a grid `s_0 < … < s_N` every forward motion that keeps the limits
//! has `v(s_i)² ≤ f_i` and `≤ b_i`, where the forward pass
//! `f_0 = v_start²`, `f_{i+1} = min(c(s_{i+1})², f_i + 2 a_max Δs)` and the
//! backward pass `b_N = v_goal²`, `b_i = min(c(s_i)², b_{i+1} − 2 a_min Δs)`
//! follow from `dx/ds` by induction. Between two grid points the same
//! argument bounds `v(s)²` by `min(f_i + 2 a_max (s − s_i),
//! b_{i+1} − 2 a_min (s_{i+1} − s), v_max²)`, and
//! [`NoJerkBound::time`] integrates `ds / v` under that bound exactly
//! (each piece is `1/sqrt` of a linear function). So the time is a lower
//! bound on the time to goal of every motion that keeps the velocity, the
//! curvature cap at the grid points and the acceleration limits, jerk
//! limited or not; it converges to the no-jerk optimum as the grid is
//! refined (the cap between grid points is what the bound leaves out).
//!
//! The jerk limit makes the true optimum longer. This is the yardstick
//! the plans are measured against (`itersteer check` prints it), checked
//! against `toppra` in `tests/it/no_jerk_bound.rs`.

use serde::Serialize;

use super::World;
use crate::mtc::Limits;

/// Default grid spacing of [`no_jerk_bound`], m.
pub const GRID_SPACING: f64 = 0.001;

/// The no-jerk bound of a world: its time and its speed profile.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct NoJerkBound {
    /// Lower bound on the time from start to goal, s.
    pub time: f64,
    /// Grid spacing, m.
    pub spacing: f64,
    /// Arc length of the first grid point (the start), m.
    pub s_start: f64,
    /// The cap `c(s_i)` at each grid point, m/s.
    pub cap: Vec<f64>,
    /// The bound's speed `sqrt(min(f_i, b_i))` at each grid point, m/s.
    pub speed: Vec<f64>,
}

/// The no-jerk bound of `world` from its start to its goal on a grid of
/// `spacing` m (at least one cell; [`GRID_SPACING`] is the default).
pub fn no_jerk_bound(world: &World, spacing: f64) -> NoJerkBound {
    let limits = world.limits();
    let (s0, s1) = (world.start_s, world.goal_s);
    let cells = (((s1 - s0) / spacing).ceil() as usize).max(1);
    let ds = (s1 - s0) / cells as f64;
    let cap: Vec<f64> = (0..=cells)
        .map(|i| world.speed_cap(s0 + ds * i as f64))
        .collect();
    let v0 = world.spec.start.v.max(0.0);
    let v1 = world.spec.goal.v.max(0.0);
    bound_under_caps(&cap, ds, s0, v0, v1, &limits)
}

/// The bound from the caps `cap` (m/s) on a grid of `ds` m that starts at
/// `s_start`, from `v_start` to `v_goal` (m/s, ≥ 0), under `limits`'
/// `v_max`, `a_max` and `a_min` (its jerk and `v_min` play no part).
pub fn bound_under_caps(
    cap: &[f64],
    ds: f64,
    s_start: f64,
    v_start: f64,
    v_goal: f64,
    limits: &Limits,
) -> NoJerkBound {
    let n = cap.len();
    let cap2: Vec<f64> = cap.iter().map(|c| c * c).collect();
    let (up, down) = (2.0 * limits.a_max * ds, -2.0 * limits.a_min * ds);
    let mut forward = vec![0.0; n];
    forward[0] = (v_start * v_start).min(cap2[0]);
    for i in 1..n {
        forward[i] = cap2[i].min(forward[i - 1] + up);
    }
    let mut backward = vec![0.0; n];
    backward[n - 1] = (v_goal * v_goal).min(cap2[n - 1]);
    for i in (0..n - 1).rev() {
        backward[i] = cap2[i].min(backward[i + 1] + down);
    }
    let time = (0..n - 1)
        .map(|i| cell_time(forward[i], backward[i + 1], ds, limits))
        .sum();
    let speed = forward
        .iter()
        .zip(&backward)
        .map(|(f, b)| f.min(*b).sqrt())
        .collect();
    NoJerkBound {
        time,
        spacing: ds,
        s_start,
        cap: cap.to_vec(),
        speed,
    }
}

/// `∫ ds / v` over one cell of length `ds` under
/// `v² ≤ min(f + 2 a_max σ, b + 2 |a_min| (ds − σ), v_max²)`, `σ ∈ [0, ds]`.
fn cell_time(f: f64, b: f64, ds: f64, limits: &Limits) -> f64 {
    let (ka, kd) = (2.0 * limits.a_max, -2.0 * limits.a_min);
    let top = limits.v_max * limits.v_max;
    // The rising line meets the falling one at σ*; the plateau cuts both.
    let cross = ((b + kd * ds - f) / (ka + kd)).clamp(0.0, ds);
    let rise_end = ((top - f) / ka).clamp(0.0, cross);
    let fall_start = (ds - (top - b) / kd).clamp(cross, ds);
    rising(f, ka, rise_end)
        + (fall_start - rise_end).max(0.0) / limits.v_max.max(f64::MIN_POSITIVE)
        + rising(b, kd, ds - fall_start)
}

/// `∫_0^len dσ / sqrt(x0 + k σ)`, `k > 0`.
fn rising(x0: f64, k: f64, len: f64) -> f64 {
    if len <= 0.0 {
        return 0.0;
    }
    2.0 * ((x0 + k * len).sqrt() - x0.max(0.0).sqrt()) / k
}

#[cfg(test)]
mod tests {
    use super::*;

    const LIMITS: Limits = Limits {
        v_max: 1.0,
        v_min: 0.0,
        a_max: 0.5,
        a_min: -0.25,
        j_max: 1.0,
    };

    #[test]
    fn straight_rest_to_rest_is_the_trapezoid() {
        // 4 m from rest to rest: up 2 s (1 m), cruise, down 4 s (2 m).
        let n = 4001;
        let bound = bound_under_caps(&vec![1.0; n], 4.0 / (n - 1) as f64, 0.0, 0.0, 0.0, &LIMITS);
        let expected = 2.0 + 1.0 + 4.0;
        assert!((bound.time - expected).abs() < 1e-9, "{}", bound.time);
    }

    #[test]
    fn short_move_is_the_triangle() {
        // 0.75 m: the peak v² = 2·0.5·x = 2·0.25·(0.75 − x) at x = 0.25, v = 0.5.
        let n = 7;
        let bound = bound_under_caps(&vec![1.0; n], 0.75 / (n - 1) as f64, 0.0, 0.0, 0.0, &LIMITS);
        let expected = 0.5 / 0.5 + 0.5 / 0.25;
        assert!((bound.time - expected).abs() < 1e-12, "{}", bound.time);
    }

    #[test]
    fn a_cap_slows_the_cells_under_it() {
        // A 0.5 m/s zone over the middle metre of 10 m: the bound drops to it.
        let ds = 0.01;
        let cap: Vec<f64> = (0..=1000)
            .map(|i| {
                let s = i as f64 * ds;
                if (4.5..=5.5).contains(&s) {
                    0.5
                } else {
                    1.0
                }
            })
            .collect();
        let free = bound_under_caps(&vec![1.0; 1001], ds, 0.0, 1.0, 1.0, &LIMITS);
        let capped = bound_under_caps(&cap, ds, 0.0, 1.0, 1.0, &LIMITS);
        assert!((free.time - 10.0).abs() < 1e-12);
        assert!(capped.speed[500] <= 0.5 + 1e-12);
        // At least the zone at 0.5 m/s instead of 1: +1 s, and the
        // braking into it and the speed-up out of it on top.
        assert!(capped.time > 11.0, "{}", capped.time);
    }
}
