//! What the planner is asked: boundary states, limits, sampling period.

use serde::{Deserialize, Serialize};

/// A point of the chain of integrators `s' = v`, `v' = a`, `a' = j`.
///
/// `s` is arc length along the path in m, `v` the velocity along it in m/s,
/// `a` the acceleration in m/s².
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct State {
    /// Arc length, m.
    pub s: f64,
    /// Velocity, m/s.
    pub v: f64,
    /// Acceleration, m/s².
    pub a: f64,
}

impl State {
    /// A state from its arc length (m), velocity (m/s) and acceleration (m/s²).
    pub const fn new(s: f64, v: f64, a: f64) -> Self {
        Self { s, v, a }
    }

    /// At rest at arc length `s` (m).
    pub const fn at_rest(s: f64) -> Self {
        Self { s, v: 0.0, a: 0.0 }
    }
}

/// Velocity, acceleration and jerk bounds.
///
/// The paper's bounds are symmetric (`|v| ≤ v_max`, `|a| ≤ a_max`,
/// `|j| ≤ j_max`); [`Limits::symmetric`] builds those. The lower bounds may be
/// set apart: `v_min = 0` says "never reverse", and a vehicle that brakes
/// harder than it accelerates has `a_min < -a_max`. The jerk bound stays
/// symmetric.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Limits {
    /// Largest velocity, m/s (> 0).
    pub v_max: f64,
    /// Smallest velocity, m/s (< `v_max`). Default `-v_max`.
    pub v_min: f64,
    /// Largest acceleration, m/s² (> 0).
    pub a_max: f64,
    /// Smallest acceleration, m/s² (< 0). Default `-a_max`.
    pub a_min: f64,
    /// Largest jerk magnitude, m/s³ (> 0).
    pub j_max: f64,
}

impl Limits {
    /// Symmetric bounds as in the paper: `v_min = -v_max`, `a_min = -a_max`.
    pub fn symmetric(v_max: f64, a_max: f64, j_max: f64) -> Self {
        Self {
            v_max,
            v_min: -v_max,
            a_max,
            a_min: -a_max,
            j_max,
        }
    }

    /// Sets the smallest velocity, m/s.
    pub fn with_v_min(mut self, v_min: f64) -> Self {
        self.v_min = v_min;
        self
    }

    /// Sets the smallest acceleration, m/s².
    pub fn with_a_min(mut self, a_min: f64) -> Self {
        self.a_min = a_min;
        self
    }

    /// The largest magnitude of acceleration either way, m/s².
    pub fn a_abs_max(&self) -> f64 {
        self.a_max.max(-self.a_min)
    }
}

/// One planning problem: from `start` to `goal` within `limits`, with the
/// jerk held over periods of `ts` seconds.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlanRequest {
    /// Where the motion starts (the paper's `x0`).
    pub start: State,
    /// Where it must end (the paper's `xf`); must lie inside the limits.
    pub goal: State,
    /// Velocity, acceleration and jerk bounds.
    pub limits: Limits,
    /// Sampling period `Ts`, s (> 0).
    pub ts: f64,
    /// A guess of the optimal number of steps, for instance the previous
    /// plan's `kf*` minus the steps elapsed since. The answer does not
    /// depend on it, only the number of LP solves does.
    pub kf_hint: Option<usize>,
}

impl PlanRequest {
    /// A request without a bracket hint.
    pub fn new(start: State, goal: State, limits: Limits, ts: f64) -> Self {
        Self {
            start,
            goal,
            limits,
            ts,
            kf_hint: None,
        }
    }

    /// Sets the bracket hint (steps).
    pub fn with_kf_hint(mut self, kf_hint: usize) -> Self {
        self.kf_hint = Some(kf_hint);
        self
    }
}

/// The three examples of Section V of the paper, at sampling period `ts`.
///
/// `number` is 1, 2 or 3; anything else gives `None`.
pub fn paper_example(number: u8, ts: f64) -> Option<PlanRequest> {
    let (start, goal, limits) = match number {
        1 => (
            State::new(0.0, 0.0, 0.0),
            State::new(2.0, 0.0, 0.0),
            Limits::symmetric(0.65, 0.5, 0.5),
        ),
        2 => (
            State::new(0.0, 0.0, 0.0),
            State::new(2.0, 1.0, 0.25),
            Limits::symmetric(1.5, 0.6, 0.5),
        ),
        3 => (
            State::new(0.0, 1.0, -0.5),
            State::new(2.167, 0.5, 0.5),
            Limits::symmetric(1.0, 0.5, 0.5),
        ),
        _ => return None,
    };
    Some(PlanRequest::new(start, goal, limits, ts))
}
