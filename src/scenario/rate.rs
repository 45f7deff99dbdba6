//! A seeded world's failure rate over a sweep's runs, with its exact
//! (Clopper–Pearson) interval, and the judgment of a world that declares
//! `criteria.max_failure_rate`.
//!
//! A randomized world may be meant to fail now and then: its failing region
//! is what it is for. Judging each of its runs would make every sweep of it
//! red, and a regression could not be told from its usual draws. Such a
//! world declares the rate it allows, and the sweep judges the rate: the
//! interval says whether the runs it has are enough to tell.

use std::collections::BTreeMap;
use std::fmt;

use serde::{Deserialize, Serialize};

use super::sweep::CaseResult;
use super::Verdict;

/// The confidence of the interval a rate is judged by.
pub const CONFIDENCE: f64 = 0.95;

/// Where a failure rate's interval lies against the declared rate.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RateVerdict {
    /// Wholly below the declared rate: the world passes.
    Below,
    /// The interval holds the declared rate: too few seeds to tell; the
    /// world passes, with a warning.
    TooFewSeeds,
    /// Wholly above the declared rate: the world fails.
    Above,
}

impl RateVerdict {
    /// Of an interval `(lower, upper)` against the declared `rate`.
    pub fn of(interval: (f64, f64), rate: f64) -> RateVerdict {
        if interval.1 < rate {
            RateVerdict::Below
        } else if interval.0 > rate {
            RateVerdict::Above
        } else {
            RateVerdict::TooFewSeeds
        }
    }

    /// Whether the world passes.
    pub fn passes(self) -> bool {
        self != RateVerdict::Above
    }
}

impl fmt::Display for RateVerdict {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            RateVerdict::Below => "below it (passes)",
            RateVerdict::TooFewSeeds => "too few seeds to tell (passes, with a warning)",
            RateVerdict::Above => "above it (fails)",
        })
    }
}

/// The failure rate of one world (and `--set` variant) over a sweep's
/// runs of it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FailureRate {
    /// The world's name.
    pub world: String,
    /// Its `--set` overrides.
    pub overrides: Vec<String>,
    /// Runs that finished or failed to (interrupted ones left out).
    pub runs: u64,
    /// Of those, the runs that did not do what the world expects.
    pub failed: u64,
    /// `failed / runs`.
    pub estimate: f64,
    /// Its exact interval at [`CONFIDENCE`], `[lower, upper]`.
    pub interval: [f64; 2],
    /// The world's `criteria.max_failure_rate`, if it declares one.
    pub declared: Option<f64>,
    /// Where the interval lies against the declared rate.
    pub verdict: Option<RateVerdict>,
}

impl FailureRate {
    /// One line: the rate, its interval and, if declared, the judgment.
    pub fn line(&self) -> String {
        let pct = |x: f64| format!("{:.2} %", 100.0 * x);
        let mut line = format!(
            "{}: {} of {} runs failed: {}, exact {:.0} % interval [{}, {}]",
            self.label(),
            self.failed,
            self.runs,
            pct(self.estimate),
            100.0 * CONFIDENCE,
            pct(self.interval[0]),
            pct(self.interval[1]),
        );
        match (self.declared, self.verdict) {
            (Some(rate), Some(verdict)) => {
                line.push_str(&format!("; declared at most {}: {verdict}", pct(rate)));
            }
            (Some(rate), None) => line.push_str(&format!(
                "; declared at most {}: judged once the shards are merged",
                pct(rate)
            )),
            _ => {}
        }
        line
    }

    /// The world's name and its `--set` overrides.
    pub fn label(&self) -> String {
        std::iter::once(self.world.as_str())
            .chain(self.overrides.iter().map(String::as_str))
            .collect::<Vec<_>>()
            .join(" ")
    }
}

/// Whether a case's world is judged by its rate rather than by each run.
/// Only a run that finished is judged by the rate: an error (a run that
/// could not be made or broke) and an interrupted run are still judged
/// each by itself.
pub fn judged_by_rate(c: &CaseResult) -> bool {
    c.max_failure_rate.is_some() && counted(c)
}

/// Whether a run counts toward its world's rate: its seed matters and it
/// finished, as a pass or a failure of the world's criteria.
fn counted(c: &CaseResult) -> bool {
    c.seeded == Some(true)
        && c.error.is_none()
        && !matches!(c.verdict, Verdict::Interrupted | Verdict::Error)
}

/// The failure rate of every seeded world file (and variant) among
/// `cases`, in the order of their files. `judged` false (a part of a
/// sweep, such as one shard) leaves every verdict out: a rate is judged
/// on the whole sweep, once its shards are merged.
pub fn failure_rates(cases: &[CaseResult], judged: bool) -> Vec<FailureRate> {
    let mut groups: BTreeMap<(&str, &[String]), Vec<&CaseResult>> = BTreeMap::new();
    for c in cases.iter().filter(|c| counted(c)) {
        groups
            .entry((c.case.world_file.as_str(), c.case.overrides.as_slice()))
            .or_default()
            .push(c);
    }
    groups
        .into_values()
        .map(|cases| {
            let (world, overrides) = (&cases[0].world, &cases[0].case.overrides);
            let runs = cases.len() as u64;
            let failed = cases.iter().filter(|c| !c.ok).count() as u64;
            let (lower, upper) = crate::stats::clopper_pearson(failed, runs, 1.0 - CONFIDENCE);
            let declared = cases.iter().find_map(|c| c.max_failure_rate);
            FailureRate {
                world: world.to_string(),
                overrides: overrides.to_vec(),
                runs,
                failed,
                estimate: failed as f64 / runs as f64,
                interval: [lower, upper],
                declared,
                verdict: declared
                    .filter(|_| judged)
                    .map(|rate| RateVerdict::of((lower, upper), rate)),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rate_verdict_is_by_the_whole_interval() {
        assert_eq!(RateVerdict::of((0.001, 0.009), 0.01), RateVerdict::Below);
        assert_eq!(RateVerdict::of((0.011, 0.05), 0.01), RateVerdict::Above);
        assert_eq!(
            RateVerdict::of((0.001, 0.05), 0.01),
            RateVerdict::TooFewSeeds
        );
        // A bound on the declared rate is not wholly on either side.
        assert_eq!(
            RateVerdict::of((0.01, 0.05), 0.01),
            RateVerdict::TooFewSeeds
        );
        assert_eq!(
            RateVerdict::of((0.001, 0.01), 0.01),
            RateVerdict::TooFewSeeds
        );
        assert!(!RateVerdict::Above.passes() && RateVerdict::TooFewSeeds.passes());
    }
}
