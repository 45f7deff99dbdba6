//! Two recordings of the same world compared as a replanning-behaviour
//! regression: did a change alter when the supervisor replanned, what it
//! planned, how the run tracked and kept its limits, and when it arrived?
//!
//! Pure: it compares two [`RunLog`]s read back from MCAP files and says,
//! per quantity, whether the difference is within its [`Tolerances`].

use serde::Serialize;

use super::messages::ReplanKind;
use super::read::RunLog;

/// What [`compare`] lets differ. Builder style; every default is a
/// regression gate for the same binary's behaviour, not for noise.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tolerances {
    /// Replan instants, each replan's `tf` and the time to the end, s.
    /// Default 1e-6.
    pub time: f64,
    /// Each replan's `kf*`, steps. Default 0.
    pub steps: u32,
    /// Counts: replans, recoveries, degraded plans, failures. Default 0.
    pub count: u32,
    /// Tracking errors and limit ratios, relative to the larger of the
    /// two values. Default 1e-6.
    pub relative: f64,
}

impl Default for Tolerances {
    fn default() -> Self {
        Tolerances {
            time: 1e-6,
            steps: 0,
            count: 0,
            relative: 1e-6,
        }
    }
}

impl Tolerances {
    /// Sets [`time`](Self::time), s.
    pub fn time(mut self, seconds: f64) -> Self {
        self.time = seconds;
        self
    }
    /// Sets [`steps`](Self::steps).
    pub fn steps(mut self, steps: u32) -> Self {
        self.steps = steps;
        self
    }
    /// Sets [`count`](Self::count).
    pub fn count(mut self, count: u32) -> Self {
        self.count = count;
        self
    }
    /// Sets [`relative`](Self::relative).
    pub fn relative(mut self, share: f64) -> Self {
        self.relative = share;
        self
    }
}

/// A quantity [`compare`] looks at.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Quantity {
    /// Replans that planned (degraded ones included).
    Replans,
    /// Largest shift of a replan instant, pairing replans in order, s.
    ReplanInstants,
    /// Largest change of a replan's `kf*`, steps.
    KfStar,
    /// Largest change of a replan's time to goal `tf`, s.
    Tf,
    /// Replans that recovered from outside the limits.
    Recoveries,
    /// Degraded (least-violation) plans.
    DegradedPlans,
    /// Planner failures.
    PlannerFailures,
    /// Largest cross-track error, m.
    CrossTrackMax,
    /// Largest heading error, rad.
    HeadingErrorMax,
    /// True max `|v|` over its limit.
    VelocityRatio,
    /// True max `|a|` over its limit.
    AccelerationRatio,
    /// True max `|j|` over its limit.
    JerkRatio,
    /// When the run ended, s.
    EndTime,
}

impl Quantity {
    /// Its name in the text and the JSON.
    pub fn name(self) -> &'static str {
        match self {
            Quantity::Replans => "replans",
            Quantity::ReplanInstants => "replan_instants",
            Quantity::KfStar => "kf_star",
            Quantity::Tf => "tf",
            Quantity::Recoveries => "recoveries",
            Quantity::DegradedPlans => "degraded_plans",
            Quantity::PlannerFailures => "planner_failures",
            Quantity::CrossTrackMax => "cross_track_max",
            Quantity::HeadingErrorMax => "heading_error_max",
            Quantity::VelocityRatio => "velocity_ratio",
            Quantity::AccelerationRatio => "acceleration_ratio",
            Quantity::JerkRatio => "jerk_ratio",
            Quantity::EndTime => "end_time",
        }
    }
}

/// One quantity of both runs.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Finding {
    /// What.
    pub quantity: Quantity,
    /// Its value in the first run; `None` for a largest change over the
    /// paired replans.
    pub a: Option<f64>,
    /// Its value in the second run; `None` as for `a`.
    pub b: Option<f64>,
    /// How far apart they are, in the quantity's unit.
    pub difference: f64,
    /// How far apart they may be.
    pub tolerance: f64,
    /// Whether that holds.
    pub within: bool,
}

/// Every quantity of two runs, and whether they agree.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Comparison {
    /// One per [`Quantity`], in its order.
    pub findings: Vec<Finding>,
    /// Whether every finding is within its tolerance.
    pub same: bool,
}

impl Comparison {
    /// The findings outside their tolerance.
    pub fn differences(&self) -> impl Iterator<Item = &Finding> {
        self.findings.iter().filter(|f| !f.within)
    }
}

/// Compares run `b` with run `a`; see the module docs.
pub fn compare(a: &RunLog, b: &RunLog, tolerances: &Tolerances) -> Comparison {
    let (fa, fb) = (Figures::of(a), Figures::of(b));
    let mut findings = Vec::new();
    let count = f64::from(tolerances.count);
    let mut push = |quantity, values: Option<(f64, f64)>, difference: f64, tolerance: f64| {
        findings.push(Finding {
            quantity,
            a: values.map(|v| v.0),
            b: values.map(|v| v.1),
            difference,
            tolerance,
            within: difference <= tolerance,
        });
    };
    let (instants, kf, tf) = replan_changes(a, b);
    push(Quantity::ReplanInstants, None, instants, tolerances.time);
    push(Quantity::KfStar, None, kf, f64::from(tolerances.steps));
    push(Quantity::Tf, None, tf, tolerances.time);
    let mut value = |quantity, x: f64, y: f64, tolerance: f64| {
        push(quantity, Some((x, y)), (x - y).abs(), tolerance);
    };
    value(Quantity::Replans, fa.replans, fb.replans, count);
    value(Quantity::Recoveries, fa.recoveries, fb.recoveries, count);
    value(Quantity::DegradedPlans, fa.degraded, fb.degraded, count);
    value(Quantity::PlannerFailures, fa.failures, fb.failures, count);
    let relative = |x: f64, y: f64| tolerances.relative * x.abs().max(y.abs());
    for (quantity, x, y) in [
        (Quantity::CrossTrackMax, fa.cross_track, fb.cross_track),
        (Quantity::HeadingErrorMax, fa.heading, fb.heading),
        (Quantity::VelocityRatio, fa.ratios[0], fb.ratios[0]),
        (Quantity::AccelerationRatio, fa.ratios[1], fb.ratios[1]),
        (Quantity::JerkRatio, fa.ratios[2], fb.ratios[2]),
    ] {
        value(quantity, x, y, relative(x, y));
    }
    value(Quantity::EndTime, fa.end, fb.end, tolerances.time);
    findings.sort_by_key(|f| f.quantity);
    let same = findings.iter().all(|f| f.within);
    Comparison { findings, same }
}

/// The largest shift of a replan instant (s), change of `kf*` (steps) and
/// of `tf` (s) over the planned replans of both runs, paired in order.
fn replan_changes(a: &RunLog, b: &RunLog) -> (f64, f64, f64) {
    a.planned()
        .zip(b.planned())
        .fold((0.0, 0.0, 0.0), |(t, k, tf), (x, y)| {
            (
                f64::max(t, (x.t - y.t).abs()),
                f64::max(k, (f64::from(x.kf_star) - f64::from(y.kf_star)).abs()),
                f64::max(tf, (x.tf - y.tf).abs()),
            )
        })
}

/// The figures of one run that [`compare`] looks at.
struct Figures {
    replans: f64,
    recoveries: f64,
    degraded: f64,
    failures: f64,
    cross_track: f64,
    heading: f64,
    /// True max `|v|`, `|a|`, `|j|` over their limits.
    ratios: [f64; 3],
    end: f64,
}

impl Figures {
    fn of(log: &RunLog) -> Figures {
        let count = |p: &dyn Fn(&super::read::ReplanSample) -> bool| {
            log.replans.iter().filter(|r| p(r)).count() as f64
        };
        // Largest cross-track (0) or heading (1) error.
        let largest = |i: usize| {
            let error = |t: &(f64, f64, f64, f64)| [t.1, t.2][i].abs();
            log.tracking.iter().map(error).fold(0.0, f64::max)
        };
        let mut ratios = [0.0; 3];
        for (i, ratio) in ratios.iter_mut().enumerate() {
            let true_max = log
                .states
                .iter()
                .map(|x| [x.v, x.a, x.j][i][1].abs())
                .fold(0.0, f64::max);
            *ratio = true_max / log.limits[i].max(f64::MIN_POSITIVE);
        }
        Figures {
            replans: log.planned().count() as f64,
            recoveries: count(&|r| r.recovery),
            degraded: count(&|r| r.outcome == Some(ReplanKind::Degraded)),
            failures: count(&|r| r.outcome == Some(ReplanKind::Failed)),
            cross_track: largest(0),
            heading: largest(1),
            ratios,
            end: end_time(log),
        }
    }
}

/// When the run ended (the summary's `end_time_s`), s; else its last state.
fn end_time(log: &RunLog) -> f64 {
    log.metadata
        .get("summary")
        .and_then(|m| m.get("end_time_s"))
        .and_then(|t| t.parse().ok())
        .unwrap_or_else(|| log.states.last().map_or(0.0, |x| x.t))
}
