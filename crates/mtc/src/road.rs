//! Plans under the speed cap: a speed cap as a function of arc length,
//! `cap(s)`, inside the plan.
//!
//! # The method: legs between cap changes
//! The cap is piecewise constant ([`CapProfile`]; a curvature cap is
//! sampled and rounded down into pieces by the caller). Where the cap
//! changes, the plan crosses the boundary at zero acceleration, at a
//! *boundary velocity* no higher than the cap on either side. Between two
//! boundaries it is an ordinary MTC plan (one *leg*) with `v_max` the
//! piece's cap, so the legs share all of the planner's machinery:
//! certificates, the LP fallback, exact verification of every limit.
//!
//! The boundary velocities come from a reachability sweep in `s`, as in
//! time-optimal path parameterization, but with jerk-limited velocity
//! changes: a backward pass lowers each boundary velocity to the largest
//! from which the time-optimal change into the next boundary's velocity
//! fits in the piece between them, a forward pass lowers it to the largest
//! the previous boundary can reach. Both passes only lower, and the
//! distance of a velocity change between states at rest in acceleration
//! grows with the velocity difference, so after them every leg has a
//! transition that fits, with [`SCHEDULE_SLACK_STEPS`] sampling periods of
//! distance to spare for the discretization. Any longer distance is covered
//! by cruising or by a rise towards the cap, so every leg is feasible in
//! continuous time; a leg the sampled planner still refuses lowers its
//! piece joins its lower neighbour (under the lower cap) and the sweep runs
//! again, down to a single piece, which is the plain MTC plan.
//!
//! A piece longer than [`MAX_LEG_TIME`] at its cap is split into equal
//! legs, so that replanning one leg costs the same on any route.
//!
//! # Legs of varying cap
//! A piece holds its lowest cap over all of it, and every cap change is
//! crossed at rest in acceleration: through a bend, where the cap dips
//! and climbs back over a metre, that costs time the true optimum does not
//! spend. [`tighten`] therefore joins the legs between two peaks of the
//! boundary velocity (where a crossing costs nothing) into one leg whose
//! samples meet the cap at their own arc length, `v_k ≤ cap(s_k)`, planned
//! by the sequential LP of [`windowed`](super::windowed) from the legs it
//! replaces, under a finer cap (the caller's cells rather than the rounded
//! pieces). A group that the LP does not make faster keeps its legs.
//!
//! # What it guarantees
//! - **Caps**: every sample of leg `i` has `v_k ≤ cap_i`, verified like
//!   every other limit (and, with the planner's continuous velocity limit,
//!   between samples too); with `v ≥ 0` the leg stays in its piece, so
//!   `v_k ≤ cap(s_k)`. [`RoadPlan::cap_excess`] checks it against the
//!   profile itself, sample by sample.
//! - **Minimum time, in this sense**: each leg takes the fewest steps from
//!   its boundary state to the next (the MTC guarantee), and the boundary
//!   velocities are the largest the sweep admits. It is the minimum over
//!   plans that cross each cap change at rest in acceleration. A cap
//!   change that the velocity reaches with a plateau is crossed like that
//!   by the true optimum as well; elsewhere the restriction costs time,
//!   which the no-jerk time-optimal bound measures. A road plan is never
//!   slower than the plain MTC plan under the lowest cap, but for one
//!   sampling period per split of a long piece (a crossing at the cap that
//!   a sample must meet): a cap profile that one leg at its lowest cap crosses
//!   within [`MAX_LEG_TIME`] is also planned as that leg, and the faster
//!   kept, since a small cap change crossed at rest in acceleration can
//!   cost a step. `tests/it/road_plans.rs` checks both on random staircases
//!   of caps.
//! - **A safe end at every boundary**: from each boundary state the
//!   remaining legs reach the goal within every cap. A receding horizon
//!   that ends on a boundary state therefore always has a continuation
//!   (see the supervisor). [`tighten`] keeps a subset of the boundary
//!   states, so this holds after it too.
//! - **Legs of varying cap**: every sample meets `cap(s_k)` of the finer
//!   cap, the group is never slower than its legs of constant cap, and its
//!   `kf*` is the local minimum of [`windowed`](super::windowed)
//!   ([`Minimality::Windowed`](super::Minimality)).

use rayon::prelude::*;

use super::continuous::{min_time, run_phases, velocity_transition};
use super::planner::plan;
use super::windowed::plan_windowed;
use super::{Limits, Plan, PlanError, PlanRequest, PlannerSettings, State, Trajectory};

/// Sampling periods of distance, at the faster boundary velocity, that a
/// leg keeps to spare over its continuous-time transition.
pub const SCHEDULE_SLACK_STEPS: f64 = 3.0;
/// Bisection steps of a boundary velocity.
const BISECTIONS: usize = 48;

/// A speed cap that is piecewise constant in arc length: `caps[i]` (m/s)
/// holds from `starts[i]` (m) to the next start, the last one to the end
/// of the route; before the first start there is no cap.
#[derive(Clone, Debug, PartialEq)]
pub struct CapProfile {
    starts: Vec<f64>,
    caps: Vec<f64>,
}

/// One piece of a route: `[s_start, s_end]` (m) under `v_cap` (m/s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Piece {
    /// Where it starts, m.
    pub s_start: f64,
    /// Where it ends, m.
    pub s_end: f64,
    /// Its speed cap, m/s.
    pub v_cap: f64,
}

impl Piece {
    /// Its length, m.
    pub fn length(&self) -> f64 {
        self.s_end - self.s_start
    }
}

impl CapProfile {
    /// A profile from its steps `(s, v_cap)`: each cap holds from its `s`
    /// to the next step's. `s` must be finite and strictly increasing,
    /// `v_cap` positive (`+inf` for no cap).
    pub fn from_steps(steps: &[(f64, f64)]) -> Result<CapProfile, PlanError> {
        for (i, &(s, cap)) in steps.iter().enumerate() {
            if !s.is_finite() {
                return Err(cap_error(i, "s", s, "must be a finite number"));
            }
            if i > 0 && s <= steps[i - 1].0 {
                let reason = format!("must be above the previous step's s = {}", steps[i - 1].0);
                return Err(cap_error(i, "s", s, reason));
            }
            if cap.is_nan() || cap <= 0.0 {
                return Err(cap_error(i, "v_cap", cap, "must be a positive speed"));
            }
        }
        Ok(CapProfile {
            starts: steps.iter().map(|p| p.0).collect(),
            caps: steps.iter().map(|p| p.1).collect(),
        })
    }

    /// The steps `(s, v_cap)`.
    pub fn steps(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.starts.iter().copied().zip(self.caps.iter().copied())
    }

    /// The steps `(s, v_cap)` with `s` in `(s0, s1)`.
    pub fn steps_within(&self, s0: f64, s1: f64) -> impl Iterator<Item = (f64, f64)> + '_ {
        let first = self.starts.partition_point(|&x| x <= s0);
        let last = self.starts.partition_point(|&x| x < s1).max(first);
        self.steps().skip(first).take(last - first)
    }

    /// The cap at `s`, m/s (`+inf` before the first step).
    pub fn at(&self, s: f64) -> f64 {
        match self.starts.partition_point(|&x| x <= s) {
            0 => f64::INFINITY,
            k => self.caps[k - 1],
        }
    }

    /// The lowest cap over `[s0, s1]`, m/s.
    pub fn lowest(&self, s0: f64, s1: f64) -> f64 {
        self.steps_within(s0, s1)
            .map(|c| c.1)
            .fold(self.at(s0), f64::min)
    }

    /// The highest cap over `[s0, s1]`, m/s.
    pub fn highest(&self, s0: f64, s1: f64) -> f64 {
        self.steps_within(s0, s1)
            .map(|c| c.1)
            .fold(self.at(s0), f64::max)
    }

    /// The pieces of `[s0, s1]` under `min(cap, v_max)`, neighbours with
    /// the same cap merged.
    pub fn pieces(&self, s0: f64, s1: f64, v_max: f64) -> Vec<Piece> {
        let mut cuts = vec![s0];
        cuts.extend(self.starts.iter().copied().filter(|&s| s > s0 && s < s1));
        cuts.push(s1);
        let mut pieces: Vec<Piece> = Vec::with_capacity(cuts.len());
        for w in cuts.windows(2) {
            let v_cap = self.at(w[0]).min(v_max);
            match pieces.last_mut() {
                Some(last) if last.v_cap == v_cap => last.s_end = w[1],
                _ => pieces.push(Piece {
                    s_start: w[0],
                    s_end: w[1],
                    v_cap,
                }),
            }
        }
        pieces
    }
}

fn cap_error(
    index: usize,
    field: &'static str,
    value: f64,
    reason: impl Into<String>,
) -> PlanError {
    PlanError::InvalidCap {
        index,
        field,
        value,
        reason: reason.into(),
    }
}

/// A plan across a cap profile: one MTC plan per piece.
#[derive(Clone, Debug)]
pub struct RoadPlan {
    /// The legs, in order; each starts where the previous one ends.
    pub legs: Vec<Leg>,
}

/// One leg of a [`RoadPlan`].
#[derive(Clone, Debug)]
pub struct Leg {
    /// The piece it crosses; for a leg of varying cap, its `v_cap` is the
    /// highest cap over it.
    pub piece: Piece,
    /// Its plan, with `v_max` the piece's cap.
    pub plan: Plan,
    /// How its samples keep the cap.
    pub cap: LegCap,
}

/// How a leg's samples keep the cap.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LegCap {
    /// Under the piece's one cap (an ordinary MTC plan).
    Constant,
    /// Under the cap at each sample's own arc length, `v_k ≤ cap(s_k)`
    /// ([`windowed`](super::windowed)); replanning it takes that planner.
    Varying,
}

impl RoadPlan {
    /// Duration, s.
    pub fn tf(&self) -> f64 {
        self.legs.iter().map(|l| l.plan.tf()).sum()
    }
    /// Number of steps.
    pub fn steps(&self) -> usize {
        self.legs.iter().map(|l| l.plan.steps()).sum()
    }
    /// LP solves of all legs.
    pub fn lp_solves(&self) -> usize {
        self.legs.iter().map(|l| l.plan.lp_solves()).sum()
    }
    /// The legs' start states and the last one's end: the boundary states.
    pub fn boundaries(&self) -> Vec<State> {
        let mut b: Vec<State> = self
            .legs
            .iter()
            .map(|l| l.plan.trajectory.start())
            .collect();
        b.extend(self.legs.last().map(|l| l.plan.trajectory.end()));
        b
    }
    /// The road plan as one [`Plan`]: the whole motion, its steps as
    /// `kf_star`, and the first leg's verdicts, search and recovery (what
    /// `plan --cap-file` reports and draws).
    pub fn joined(&self) -> Plan {
        let first = &self.legs[0].plan;
        Plan {
            trajectory: self.trajectory(),
            kf_star: self.steps(),
            ..first.clone()
        }
    }
    /// The whole motion as one trajectory.
    pub fn trajectory(&self) -> Trajectory {
        let mut legs = self.legs.iter().map(|l| l.plan.trajectory.clone());
        let mut t = legs.next().expect("a road plan has a leg");
        legs.for_each(|leg| t.append(leg));
        t
    }
    /// The exact state and jerk at time `t`, s.
    pub fn evaluate(&self, t: f64) -> (State, f64) {
        self.evaluate_from(0, t)
    }
    /// The exact state and jerk at time `t` (s) after the start of leg
    /// `first`; past the last leg its zero-jerk continuation.
    pub fn evaluate_from(&self, first: usize, t: f64) -> (State, f64) {
        let mut t0 = 0.0;
        let last = self.legs.len() - 1;
        for (i, leg) in self.legs.iter().enumerate().skip(first.min(last)) {
            let tf = leg.plan.tf();
            if t < t0 + tf || i == last {
                return leg.plan.evaluate(t - t0);
            }
            t0 += tf;
        }
        unreachable!("a road plan has a leg")
    }
    /// The largest `v_k − cap(s_k)` over every sample, m/s (negative when
    /// every sample is below its cap).
    pub fn cap_excess(&self, caps: &CapProfile) -> f64 {
        self.legs
            .iter()
            .flat_map(|l| l.plan.trajectory.states())
            .map(|x| x.v - caps.at(x.s))
            .fold(f64::NEG_INFINITY, f64::max)
    }
}

/// The distance (m) of the time-optimal velocity change from `(v0, a0)`
/// to `(v1, a1)`.
fn change_distance(from: (f64, f64), to: (f64, f64), limits: &Limits) -> f64 {
    let phases = velocity_transition(from, to, limits.a_min, limits.a_max, limits.j_max);
    run_phases(State::new(0.0, from.0, from.1), &phases).0.s
}

/// The largest `v` in `[lo, hi]` with `fits(v)`, for a `fits` that holds
/// at `lo` and, above some velocity, no more; `lo` when it fails there.
fn largest(lo: f64, hi: f64, fits: impl Fn(f64) -> bool) -> f64 {
    if hi <= lo || fits(hi) {
        return hi.max(lo);
    }
    let (mut a, mut b) = (lo, hi);
    for _ in 0..BISECTIONS {
        let m = 0.5 * (a + b);
        if fits(m) {
            a = m;
        } else {
            b = m;
        }
    }
    a
}

/// The boundary velocities of `pieces` from `start` to `goal` (see the
/// module docs); `ceilings` bounds each one (m/s).
pub fn schedule(
    start: State,
    goal: State,
    pieces: &[Piece],
    limits: &Limits,
    ts: f64,
    ceilings: &[f64],
) -> Vec<f64> {
    let n = pieces.len();
    let mut w: Vec<f64> = (0..=n).map(|i| ceilings[i]).collect();
    w[0] = start.v;
    w[n] = goal.v;
    let acc = |i: usize| match i {
        0 => start.a,
        i if i == n => goal.a,
        _ => 0.0,
    };
    let budget = |i: usize, v: f64| pieces[i].length() - SCHEDULE_SLACK_STEPS * ts * v;
    for i in (1..n).rev() {
        let to = (w[i + 1], acc(i + 1));
        let fits = |v: f64| change_distance((v, 0.0), to, limits) <= budget(i, v.max(to.0));
        w[i] = largest(to.0.min(w[i]), w[i], fits);
    }
    for i in 1..n {
        let from = (w[i - 1], acc(i - 1));
        let coast = from.0 + from.1 * from.1.abs() / (2.0 * limits.j_max);
        let fits = |v: f64| change_distance(from, (v, 0.0), limits) <= budget(i - 1, v.max(from.0));
        w[i] = largest(coast.clamp(0.0, w[i]), w[i], fits);
    }
    w
}

/// Plans `request` across `caps`: its start and goal, its limits with
/// `v_max` capped piece by piece, and `settings` for every leg. The goal
/// must lie ahead of the start and both velocities must be non-negative.
pub fn plan_road(
    request: &PlanRequest,
    caps: &CapProfile,
    settings: &PlannerSettings,
) -> Result<RoadPlan, PlanError> {
    let (start, goal) = (request.start, request.goal);
    if goal.s <= start.s {
        return Err(road_error(
            "goal.s",
            goal.s,
            format!("must lie ahead of start.s = {}", start.s),
        ));
    }
    if start.v < 0.0 {
        return Err(road_error(
            "start.v",
            start.v,
            "must not be negative on a road plan",
        ));
    }
    let goal_cap = caps.at(goal.s).min(request.limits.v_max);
    if goal.v > goal_cap {
        return Err(road_error(
            "goal.v",
            goal.v,
            format!("exceeds the cap {goal_cap} m/s at the goal"),
        ));
    }
    let mut pieces = split_long(caps.pieces(start.s, goal.s, request.limits.v_max));
    loop {
        let w = schedule(
            start,
            goal,
            &pieces,
            &request.limits,
            request.ts,
            &ceilings_of(&pieces),
        );
        match plan_legs(request, &pieces, &w, settings) {
            Ok(legs) => return Ok(one_leg_if_faster(request, RoadPlan { legs }, settings)),
            Err((i, _)) if pieces.len() > 1 => merge_into_lower(&mut pieces, i),
            Err((_, e)) => return Err(e),
        }
    }
}

/// `road`, or the plain plan under its lowest cap as one leg when that is
/// faster. Crossing cap changes at rest in acceleration can cost a step
/// against it where the caps differ little (two 0.5 m pieces at 0.616 and
/// 0.607 m/s: 3.56 s against 3.54 s), and one leg under the lowest cap
/// keeps every cap. Only a cap profile that one leg at its lowest cap crosses
/// within [`MAX_LEG_TIME`] is tried, so the cost stays one leg's.
fn one_leg_if_faster(
    request: &PlanRequest,
    road: RoadPlan,
    settings: &PlannerSettings,
) -> RoadPlan {
    let lowest = road
        .legs
        .iter()
        .map(|l| l.piece.v_cap)
        .fold(f64::INFINITY, f64::min);
    let length = request.goal.s - request.start.s;
    if road.legs.len() < 2 || length / lowest > MAX_LEG_TIME {
        return road;
    }
    let one = PlanRequest {
        limits: Limits {
            v_max: lowest,
            ..request.limits
        },
        kf_hint: None,
        ..*request
    };
    match plan(&one, &leg_settings(&one, settings)) {
        Ok(plan) if plan.tf() < road.tf() - 1e-9 => RoadPlan {
            legs: vec![Leg {
                piece: Piece {
                    s_start: request.start.s,
                    s_end: request.goal.s,
                    v_cap: lowest,
                },
                plan,
                cap: LegCap::Constant,
            }],
        },
        _ => road,
    }
}

/// Steps a leg may take beyond its continuous-time bound before it is
/// refused: a leg that no horizon near the bound fits is one whose piece
/// is too short to absorb the sampling grid, and is better joined to its
/// neighbour than searched for up to `settings.max_steps`.
pub const LEG_EXTRA_STEPS: usize = 50;

/// `settings` with `max_steps` bounded for one leg (see [`LEG_EXTRA_STEPS`]).
fn leg_settings(leg: &PlanRequest, settings: &PlannerSettings) -> PlannerSettings {
    let steps = 2 * (leg_bound(leg) / leg.ts).ceil() as usize + LEG_EXTRA_STEPS;
    settings.max_steps(settings.max_steps.min(steps))
}

/// A bound on a leg's duration, s: its continuous-time minimum. A leg
/// without one (a start outside its limits, above a lower cap it was
/// merged into, or a start that overshoots the leg's goal) is bounded by
/// that from its start clamped onto the limits, or by [`MAX_LEG_TIME`],
/// plus a recovery's own time (the excess braked at `a_max` between two
/// jerk ramps). Without a bound such a leg searched horizons up to the
/// caller's `max_steps` (100 000 by default: 8 s of LPs for a leg of a
/// few steps) before it could be merged with its neighbour.
fn leg_bound(leg: &PlanRequest) -> f64 {
    if let Some(bound) = min_time(leg.start, leg.goal, &leg.limits) {
        return bound;
    }
    let (x, l) = (leg.start, &leg.limits);
    let clamped = State::new(
        x.s,
        x.v.clamp(l.v_min, l.v_max),
        x.a.clamp(l.a_min, l.a_max),
    );
    let excess_v = (x.v - clamped.v).abs();
    let excess_a = (x.a - clamped.a).abs();
    let recovery = excess_v / l.a_max + (excess_a + 2.0 * l.a_max) / l.j_max;
    min_time(clamped, leg.goal, l).unwrap_or(MAX_LEG_TIME) + recovery
}

/// Longest leg, in seconds at its piece's cap: a longer piece is split
/// into equal ones, so that a replan of one leg (the supervisor's head)
/// costs the same however long the straight it is on.
pub const MAX_LEG_TIME: f64 = 10.0;

/// `pieces` with every piece longer than [`MAX_LEG_TIME`] at its cap split.
fn split_long(pieces: Vec<Piece>) -> Vec<Piece> {
    let mut out = Vec::with_capacity(pieces.len());
    for p in pieces {
        let parts = (p.length() / (p.v_cap * MAX_LEG_TIME)).ceil().max(1.0) as usize;
        let step = p.length() / parts as f64;
        out.extend((0..parts).map(|k| Piece {
            s_start: if k == 0 {
                p.s_start
            } else {
                p.s_start + step * k as f64
            },
            s_end: if k + 1 == parts {
                p.s_end
            } else {
                p.s_start + step * (k + 1) as f64
            },
            v_cap: p.v_cap,
        }));
    }
    out
}

/// Joins piece `i` to its lower neighbour, under the lower cap.
fn merge_into_lower(pieces: &mut Vec<Piece>, i: usize) {
    let left = i > 0 && (i + 1 == pieces.len() || pieces[i - 1].v_cap <= pieces[i + 1].v_cap);
    let (a, b) = if left { (i - 1, i) } else { (i, i + 1) };
    pieces[a] = Piece {
        s_start: pieces[a].s_start,
        s_end: pieces[b].s_end,
        v_cap: pieces[a].v_cap.min(pieces[b].v_cap),
    };
    pieces.remove(b);
}

fn road_error(field: &'static str, value: f64, reason: impl Into<String>) -> PlanError {
    PlanError::InvalidInput {
        field,
        value,
        reason: reason.into(),
    }
}

/// The ceiling of each boundary velocity: the cap on either side.
fn ceilings_of(pieces: &[Piece]) -> Vec<f64> {
    let n = pieces.len();
    (0..=n)
        .map(|i| {
            let before = if i > 0 {
                pieces[i - 1].v_cap
            } else {
                f64::INFINITY
            };
            let after = pieces.get(i).map_or(f64::INFINITY, |p| p.v_cap);
            before.min(after)
        })
        .collect()
}

/// The request of one leg of `request` from `from` to `to` under the cap
/// `v_max` (m/s).
fn leg_request(request: &PlanRequest, (from, to): (State, State), v_max: f64) -> PlanRequest {
    PlanRequest {
        start: from,
        goal: to,
        limits: Limits {
            v_max,
            ..request.limits
        },
        ts: request.ts,
        kf_hint: None,
    }
}

/// One MTC plan per piece between the boundary velocities `w`; a refused
/// leg gives its index with the error.
fn plan_legs(
    request: &PlanRequest,
    pieces: &[Piece],
    w: &[f64],
    settings: &PlannerSettings,
) -> Result<Vec<Leg>, (usize, PlanError)> {
    let n = pieces.len();
    let mut legs = Vec::with_capacity(n);
    let mut from = request.start;
    for (i, piece) in pieces.iter().enumerate() {
        let to = if i + 1 == n {
            request.goal
        } else {
            State::new(piece.s_end, w[i + 1], 0.0)
        };
        let leg = leg_request(request, (from, to), piece.v_cap);
        let plan = plan(&leg, &leg_settings(&leg, settings)).map_err(|e| (i, e))?;
        // The next leg starts on the boundary state itself, which the
        // plan meets within the tolerance.
        from = to;
        legs.push(Leg {
            piece: *piece,
            plan,
            cap: LegCap::Constant,
        });
    }
    Ok(legs)
}

/// `road` with its legs between peaks of the boundary velocity joined into
/// legs of varying cap where that is faster: each group, at most
/// [`MAX_LEG_TIME`] long, is planned by [`plan_windowed`] under `caps`
/// (the cap its samples meet, finer than the pieces), seeded by its legs
/// of constant cap. The boundary states kept are the road plan's, so every
/// boundary still has a continuation to the goal; a group that finds
/// nothing faster keeps its legs. `request` is the road plan's.
pub fn tighten(
    road: RoadPlan,
    request: &PlanRequest,
    caps: &CapProfile,
    settings: &PlannerSettings,
) -> RoadPlan {
    let mut boundaries = road.boundaries();
    // The last boundary is the goal itself, which the plan meets within
    // the tolerance.
    *boundaries.last_mut().expect("a road plan has a leg") = request.goal;
    let groups = groups(&road, &boundaries);
    let n = road.legs.len();
    // The last group stays as it is: its final braking onto the goal runs
    // at the limits, where a leg of constant cap keeps being replanned
    // from the measured state and a leg of varying cap would not be.
    let joined: Vec<Option<Leg>> = groups
        .par_iter()
        .map(|&(i, j)| {
            let ends = (boundaries[i], boundaries[j]);
            (j < n).then(|| join(&road.legs[i..j], ends, request, caps, settings))?
        })
        .collect();
    let mut legs = Vec::with_capacity(road.legs.len());
    for (&(i, j), leg) in groups.iter().zip(joined) {
        match leg {
            Some(leg) => legs.push(leg),
            None => legs.extend_from_slice(&road.legs[i..j]),
        }
    }
    RoadPlan { legs }
}

/// The groups `[i, j)` of legs that [`tighten`] joins: cut at every
/// boundary whose velocity is at least its neighbours' (a crossing there
/// costs no time), and before a group would last over [`MAX_LEG_TIME`].
fn groups(road: &RoadPlan, boundaries: &[State]) -> Vec<(usize, usize)> {
    let n = road.legs.len();
    let mut groups = Vec::new();
    let (mut first, mut length) = (0, 0.0);
    for i in 1..n {
        length += road.legs[i - 1].plan.tf();
        let v = boundaries[i].v;
        let peak = v >= boundaries[i - 1].v && v >= boundaries[i + 1].v;
        if peak || length + road.legs[i].plan.tf() > MAX_LEG_TIME {
            groups.push((first, i));
            (first, length) = (i, 0.0);
        }
    }
    groups.push((first, n));
    groups
}

/// One leg of varying cap across `legs` from `from` to `to`, when
/// [`plan_windowed`] finds one faster than they are.
fn join(
    legs: &[Leg],
    (from, to): (State, State),
    request: &PlanRequest,
    caps: &CapProfile,
    settings: &PlannerSettings,
) -> Option<Leg> {
    // A leg that starts outside the limits keeps its recovery.
    if legs[0].plan.recovery.is_some() {
        return None;
    }
    let mut seed = legs[0].plan.trajectory.clone();
    legs[1..]
        .iter()
        .for_each(|l| seed.append(l.plan.trajectory.clone()));
    let piece = Piece {
        s_start: legs[0].piece.s_start,
        s_end: legs[legs.len() - 1].piece.s_end,
        v_cap: legs.iter().map(|l| l.piece.v_cap).fold(0.0, f64::max),
    };
    let leg = leg_request(request, (from, to), piece.v_cap);
    let plan = plan_windowed(&leg, caps, &seed, settings)?;
    Some(Leg {
        piece,
        plan,
        cap: LegCap::Varying,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A leg whose start overshoots its goal has no continuous-time bound:
    /// its search is bounded all the same, so that refusing it (and merging
    /// it into its neighbour) costs a few LPs, not a search to 100 000 steps.
    #[test]
    fn a_leg_that_overshoots_its_goal_searches_a_bounded_horizon() {
        let limits = Limits::symmetric(0.793, 0.5, 1.0).with_v_min(0.0);
        let leg = PlanRequest::new(
            State::new(0.0, 0.752, 0.289),
            State::new(0.845, 0.623, 0.0),
            limits,
            0.02,
        );
        assert!(min_time(leg.start, leg.goal, &leg.limits).is_none());
        let settings = leg_settings(&leg, &PlannerSettings::default());
        let bound = MAX_LEG_TIME + 2.0 * 0.5 / 1.0;
        assert_eq!(
            settings.max_steps,
            2 * (bound / 0.02).ceil() as usize + LEG_EXTRA_STEPS
        );
        assert!(plan(&leg, &settings).is_err());
    }
}
