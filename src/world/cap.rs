//! The route's speed cap as the planner takes it: the world's continuous
//! cap ([`World::speed_cap`]: `v_max`, the lateral-acceleration cap and the
//! speed zones) rounded down into pieces of constant cap
//! ([`CapProfile`]).
//!
//! # Rounding
//! The cap is sampled every [`CAP_SPACING`] m; a cell between two samples
//! takes the lower of its ends, less [`CAP_SAFETY`] for the curvature
//! between them. Each cell's cap is rounded down to a level of the
//! geometric ladder `v_max (1 − ρ)^k`, `ρ` = [`LEVEL_RATIO`], and runs of
//! one level form a piece, whose cap is the lowest of its cells. A piece
//! shorter than [`MIN_PIECE_TIME`] seconds at its cap joins its lower
//! neighbour, taking the lower cap: each cap change is crossed at zero
//! acceleration, and a short piece only adds such crossings (and, being
//! too short to absorb the sampling grid, legs the planner refuses). Every
//! piece's cap is therefore below the true cap over all of it; the ladder
//! keeps the pieces few.

use super::World;
use crate::mtc::{CapProfile, Piece, PlanError, PlanRequest, PlannerSettings, RoadPlan};

/// Sampling of the continuous cap, m.
pub const CAP_SPACING: f64 = 0.01;
/// Share of the cap kept back for the curvature between two samples.
pub const CAP_SAFETY: f64 = 0.002;
/// Ratio of consecutive cap levels.
pub const LEVEL_RATIO: f64 = 0.01;
/// Shortest piece, in seconds at its cap.
pub const MIN_PIECE_TIME: f64 = 0.75;

/// The rounded cap profile of `world` from its start to its goal.
pub fn cap_profile(world: &World) -> CapProfile {
    cap_profile_with(world, LEVEL_RATIO, MIN_PIECE_TIME)
}

/// [`cap_profile`] with the ladder's ratio `ratio` and the shortest
/// piece `min_time` (s at its cap).
pub(crate) fn cap_profile_with(world: &World, ratio: f64, min_time: f64) -> CapProfile {
    let span = (world.start_s, world.goal_s);
    let v_max = world.spec.limits.v_max;
    rounded(|s| world.speed_cap(s), span, v_max, (ratio, min_time))
}

/// A cap profile of its own (a `plan --cap-file`, say) rounded into pieces
/// as [`cap_profile`] rounds a world's, over `[s0, s1]` (m) under `v_max`
/// (m/s).
pub fn round(caps: &CapProfile, (s0, s1): (f64, f64), v_max: f64) -> CapProfile {
    let ladder = (LEVEL_RATIO, MIN_PIECE_TIME);
    rounded(|s| caps.at(s).min(v_max), (s0, s1), v_max, ladder)
}

/// The road plan of `request` under a cap profile of its own (a
/// `plan --cap-file`'s, or Python's `plan(caps=...)`): one leg per piece of
/// `caps` when each lasts [`MIN_PIECE_TIME`] at its cap, else `caps`
/// rounded like a world's ([`round`]), so that a finely sampled profile
/// does not make a leg per row; then, with `join`, the legs between peaks
/// of the boundary velocity joined into legs of varying cap where that is
/// faster ([`tighten`](crate::mtc::tighten): windowed LPs, tens of ms).
/// Every sample meets the profile's own cap either way.
pub fn plan_under(
    request: &PlanRequest,
    caps: &CapProfile,
    settings: &PlannerSettings,
    join: bool,
) -> Result<RoadPlan, PlanError> {
    let (span, v_max) = ((request.start.s, request.goal.s), request.limits.v_max);
    let long = |p: &Piece| p.length() >= MIN_PIECE_TIME * p.v_cap;
    let pieces = if caps.pieces(span.0, span.1, v_max).iter().all(long) {
        caps.clone()
    } else {
        round(caps, span, v_max)
    };
    let road = crate::mtc::plan_road(request, &pieces, settings)?;
    Ok(if join {
        crate::mtc::tighten(road, request, caps, settings)
    } else {
        road
    })
}

/// The cap `at(s)` (m/s) over `[s0, s1]` sampled and rounded into pieces
/// (see the module docs) on the ladder `(ratio, min_time)`.
fn rounded(
    at: impl Fn(f64) -> f64,
    (s0, s1): (f64, f64),
    v_max: f64,
    (ratio, min_time): (f64, f64),
) -> CapProfile {
    let cells = (((s1 - s0) / CAP_SPACING).ceil() as usize).max(1);
    let ds = (s1 - s0) / cells as f64;
    let at = |i: usize| at(s0 + ds * i as f64);
    // (start, end, level, lowest cap)
    let mut runs: Vec<(f64, f64, f64, f64)> = Vec::new();
    let mut left = at(0);
    for i in 0..cells {
        let right = at(i + 1);
        let cap = left.min(right) * (1.0 - CAP_SAFETY);
        let level = level_of(cap, v_max, ratio);
        let s = s0 + ds * i as f64;
        match runs.last_mut() {
            Some(run) if run.2 == level => {
                run.1 = s + ds;
                run.3 = run.3.min(cap);
            }
            _ => runs.push((s, s + ds, level, cap)),
        }
        left = right;
    }
    let mut runs: Vec<(f64, f64, f64)> = runs
        .into_iter()
        .map(|r| (r.0, r.1, if r.2.is_finite() { r.3 } else { r.2 }))
        .collect();
    merge_short(&mut runs, |cap| min_time * cap.min(v_max));
    let steps: Vec<(f64, f64)> = runs.iter().map(|r| (r.0, r.2)).collect();
    CapProfile::from_steps(&steps).expect("rounded caps are positive and ordered")
}

/// The continuous cap of `world` sampled every [`CAP_SPACING`] m: each
/// cell takes the lower of its ends, less [`CAP_SAFETY`]: the finer cap
/// that [`tracking_cap`] lowers for legs of varying cap.
pub fn cap_cells(world: &World) -> CapProfile {
    let (s0, s1) = (world.start_s, world.goal_s);
    let cells = (((s1 - s0) / CAP_SPACING).ceil() as usize).max(1);
    let ds = (s1 - s0) / cells as f64;
    let at = |i: usize| world.speed_cap(s0 + ds * i as f64);
    let mut steps: Vec<(f64, f64)> = Vec::with_capacity(cells);
    let mut left = at(0);
    for i in 0..cells {
        let right = at(i + 1);
        let cap = left.min(right) * (1.0 - CAP_SAFETY);
        if steps.last().is_none_or(|last| last.1 != cap) {
            steps.push((s0 + ds * i as f64, cap));
        }
        left = right;
    }
    CapProfile::from_steps(&steps).expect("sampled caps are positive and ordered")
}

/// [`cap_cells`] lowered to what the command shaper lets the robot track:
/// at each cell, no more than the [`BrakingCeiling`] anywhere within
/// `lead` seconds of travel at the cell's cap, since the shaper holds the
/// forward speed under the ceiling that far ahead. A plan above it would
/// be braked by the shaper, not followed. `lead` in s.
pub fn tracking_cap(world: &World, lead: f64) -> CapProfile {
    let cells = cap_cells(world);
    let ceiling = BrakingCeiling::of(world);
    let steps: Vec<(f64, f64)> = cells
        .steps()
        .map(|(s, cap)| {
            let reach = cap.min(world.spec.limits.v_max) * lead;
            let n = (reach / CAP_SPACING).ceil() as usize;
            let lowest = (0..=n)
                .map(|i| ceiling.at(s + reach * i as f64 / n.max(1) as f64))
                .fold(cap, f64::min);
            (s, lowest)
        })
        .collect();
    CapProfile::from_steps(&steps).expect("sampled caps are positive and ordered")
}

/// The ladder level at or below `cap`; `+inf` at or above `v_max`.
fn level_of(cap: f64, v_max: f64, ratio: f64) -> f64 {
    if cap >= v_max {
        return f64::INFINITY;
    }
    let q = 1.0 - ratio;
    let k = ((cap / v_max).ln() / q.ln()).ceil();
    v_max * q.powf(k)
}

/// Joins every run `(start, end, cap)` shorter than `min_length(cap)` (m)
/// to its lower neighbour.
fn merge_short(runs: &mut Vec<(f64, f64, f64)>, min_length: impl Fn(f64) -> f64) {
    while runs.len() > 1 {
        let short = |r: &(f64, f64, f64)| r.1 - r.0 < min_length(r.2);
        let Some(i) = runs.iter().position(short) else {
            return;
        };
        let lower_left = i > 0 && (i + 1 == runs.len() || runs[i - 1].2 <= runs[i + 1].2);
        let j = if lower_left { i - 1 } else { i + 1 };
        let (a, b) = (i.min(j), i.max(j));
        runs[a] = (runs[a].0, runs[b].1, runs[a].2.min(runs[b].2));
        runs.remove(b);
        // Neighbours of one level join too.
        if a + 1 < runs.len() && runs[a + 1].2 == runs[a].2 {
            runs[a].1 = runs[a + 1].1;
            runs.remove(a + 1);
        }
        if a > 0 && runs[a - 1].2 == runs[a].2 {
            runs[a - 1].1 = runs[a].1;
            runs.remove(a);
        }
    }
}

/// Deceleration that [`BrakingCeiling`] assumes, as a share of `|a_min|`:
/// the rest is left for the jerk limit's ramp into it.
pub const CEILING_BRAKING: f64 = 0.5;

/// The highest forward speed at each arc length from which the robot can
/// still brake to the cap ahead at [`CEILING_BRAKING`]` · |a_min|`: the
/// backward pass of [`super::bound`] over the world's continuous cap
/// ([`World::speed_cap`]) on a [`CAP_SPACING`] grid. The command shaper
/// keeps the forward speed under it, where the plan keeps only the path
/// speed under the cap.
#[derive(Clone, Debug)]
pub struct BrakingCeiling {
    s_start: f64,
    ds: f64,
    speed: Vec<f64>,
}

impl BrakingCeiling {
    /// The ceiling of `world` from its start to its goal.
    pub fn of(world: &World) -> Self {
        let (s0, s1) = (world.start_s, world.goal_s);
        let cells = (((s1 - s0) / CAP_SPACING).ceil() as usize).max(1);
        let ds = (s1 - s0) / cells as f64;
        let brake = 2.0 * CEILING_BRAKING * world.limits().a_min.abs() * ds;
        let mut squared: Vec<f64> = (0..=cells)
            .map(|i| world.speed_cap(s0 + ds * i as f64).powi(2))
            .collect();
        for i in (0..cells).rev() {
            squared[i] = squared[i].min(squared[i + 1] + brake);
        }
        BrakingCeiling {
            s_start: s0,
            ds,
            speed: squared.into_iter().map(f64::sqrt).collect(),
        }
    }

    /// The ceiling at arc length `s` (m), m/s: interpolated on the grid,
    /// its end values beyond it.
    pub fn at(&self, s: f64) -> f64 {
        let x = ((s - self.s_start) / self.ds).max(0.0);
        let i = (x.floor() as usize).min(self.speed.len() - 1);
        let j = (i + 1).min(self.speed.len() - 1);
        let f = (x - i as f64).clamp(0.0, 1.0);
        self.speed[i] + f * (self.speed[j] - self.speed[i])
    }
}
