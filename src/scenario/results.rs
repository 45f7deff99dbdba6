//! A sweep's results as JSON and JUnit XML, merged from shards, and its
//! table.
//!
//! Both outputs are deterministic: no wall-clock time goes into them (a
//! JUnit `time` attribute would be one), so the outputs of two runs of the
//! same sweep can be compared byte for byte.

use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;

use quick_xml::events::{BytesDecl, BytesEnd, BytesStart, BytesText, Event};
use quick_xml::Writer;
use serde::{Deserialize, Serialize};
use thiserror::Error;

use super::rate::{failure_rates, judged_by_rate, FailureRate};
use super::sweep::{CaseMetrics, CaseResult, Shard};
use super::Verdict;
use crate::world::Check;

/// The JSON format's name and version. `/2` added the figures `compare`
/// pairs (time over the no-jerk bound, time above each limit, degraded
/// plans, replans, LP solves per replan), each run's world hash and
/// whether its seed matters. `/3` added each run's declared
/// `max_failure_rate` and, at the top, `rates`: every seeded world's
/// failure rate with its exact interval and judgment.
pub const FORMAT: &str = "itersteer.sweep/3";

/// The earlier formats this version still reads; their missing figures
/// read as absent.
pub const READS: [&str; 3] = ["itersteer.sweep/1", "itersteer.sweep/2", FORMAT];

/// A sweep's (or a shard's) results.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SweepResults {
    /// Always [`FORMAT`].
    pub format: String,
    /// Cases in the whole, unsharded sweep.
    pub total_cases: usize,
    /// The shards these results come from (empty: the whole sweep).
    pub shards: Vec<Shard>,
    /// The results, by case index.
    pub cases: Vec<CaseResult>,
}

/// Why shard results could not be merged.
#[derive(Debug, Error, PartialEq)]
pub enum MergeError {
    /// A file holds no sweep's results.
    #[error("{file}: not the results of an itersteer sweep: {reason}")]
    NotResults {
        /// The file.
        file: String,
        /// Why.
        reason: String,
    },
    /// The files come from different sweeps.
    #[error("{file}: from a sweep of {theirs} cases, the others have {ours}")]
    DifferentSweeps {
        /// The file.
        file: String,
        /// Its total.
        theirs: usize,
        /// The first file's total.
        ours: usize,
    },
    /// A case appears twice.
    #[error("case {index} ({id}) appears in more than one results file")]
    Duplicate {
        /// Case index.
        index: usize,
        /// Case id.
        id: String,
    },
    /// Cases are missing.
    #[error("the results hold {held} of {total} cases; missing shards: {missing}")]
    Incomplete {
        /// Cases present.
        held: usize,
        /// Cases in the sweep.
        total: usize,
        /// The missing shards, as `K/N`, or `unknown`.
        missing: String,
    },
}

impl SweepResults {
    /// Whether the sweep did what its worlds expect: every run of a world
    /// judged run by run, and every declared failure rate not above its
    /// bound ([`FailureRate`]).
    pub fn ok(&self) -> bool {
        self.missed() == 0 && self.rates_above() == 0
    }

    /// Runs that did not do what their world expects, among the worlds
    /// judged run by run.
    pub fn missed(&self) -> usize {
        let missed = |c: &&CaseResult| !c.ok && !judged_by_rate(c);
        self.cases.iter().filter(missed).count()
    }

    /// Worlds whose failure rate lies wholly above the declared one.
    pub fn rates_above(&self) -> usize {
        let above = |r: &FailureRate| r.verdict.is_some_and(|v| !v.passes());
        self.rates().iter().filter(|r| above(r)).count()
    }

    /// The failure rate of every seeded world and variant, judged when
    /// these results hold the whole sweep (not one shard of it).
    pub fn rates(&self) -> Vec<FailureRate> {
        failure_rates(&self.cases, self.cases.len() == self.total_cases)
    }

    /// The results as pretty JSON, with the failure rates after the runs.
    pub fn to_json(&self) -> String {
        #[derive(Serialize)]
        struct WithRates<'a> {
            #[serde(flatten)]
            results: &'a SweepResults,
            rates: Vec<FailureRate>,
        }
        let json = WithRates {
            results: self,
            rates: self.rates(),
        };
        serde_json::to_string_pretty(&json).unwrap_or_default() + "\n"
    }

    /// Reads results from JSON; `file` names it in errors.
    pub fn from_json(text: &str, file: &str) -> Result<SweepResults, MergeError> {
        let results: SweepResults =
            serde_json::from_str(text).map_err(|e| MergeError::NotResults {
                file: file.to_string(),
                reason: e.to_string(),
            })?;
        if !READS.contains(&results.format.as_str()) {
            return Err(MergeError::NotResults {
                file: file.to_string(),
                reason: format!(
                    "format is \"{}\", not one of \"{}\"",
                    results.format,
                    READS.join("\", \"")
                ),
            });
        }
        Ok(results)
    }

    /// Merges shards' results (each named by its file) into one, checking
    /// that they come from the same sweep, overlap nowhere and together
    /// hold every case.
    pub fn merge(files: &[(String, SweepResults)]) -> Result<SweepResults, MergeError> {
        let total = files.first().map_or(0, |(_, r)| r.total_cases);
        let mut cases: BTreeMap<usize, CaseResult> = BTreeMap::new();
        let mut shards = BTreeSet::new();
        for (file, r) in files {
            if r.total_cases != total {
                return Err(MergeError::DifferentSweeps {
                    file: file.clone(),
                    theirs: r.total_cases,
                    ours: total,
                });
            }
            shards.extend(r.shards.iter().map(|s| (s.n, s.k)));
            for c in &r.cases {
                if cases.insert(c.case.index, c.clone()).is_some() {
                    return Err(MergeError::Duplicate {
                        index: c.case.index,
                        id: c.case.id.clone(),
                    });
                }
            }
        }
        if cases.len() != total {
            let ns: BTreeSet<usize> = shards.iter().map(|(n, _)| *n).collect();
            let missing = match ns.iter().next() {
                Some(&n) if ns.len() == 1 => (1..=n)
                    .filter(|k| !shards.contains(&(n, *k)))
                    .map(|k| format!("{k}/{n}"))
                    .collect::<Vec<_>>()
                    .join(", "),
                _ => "unknown".to_string(),
            };
            return Err(MergeError::Incomplete {
                held: cases.len(),
                total,
                missing,
            });
        }
        Ok(SweepResults {
            format: FORMAT.into(),
            total_cases: total,
            shards: Vec::new(),
            cases: cases.into_values().collect(),
        })
    }

    /// JUnit XML: one `<testsuite>` per world, one `<testcase>` per run;
    /// a run that did not do what its world expects carries a `<failure>`
    /// listing its failed checks (or an `<error>` for a run that could not
    /// finish); the checks of every run go to `<system-out>`.
    pub fn to_junit(&self) -> String {
        let mut by_world: BTreeMap<&str, Vec<&CaseResult>> = BTreeMap::new();
        for c in &self.cases {
            by_world.entry(c.world.as_str()).or_default().push(c);
        }
        let count = |cases: &[&CaseResult], verdict: Verdict| {
            cases
                .iter()
                .filter(|c| !(verdict == Verdict::Fail && judged_by_rate(c)))
                .filter(|c| {
                    c.verdict == verdict || (verdict == Verdict::Fail && !c.ok && c.error.is_none())
                })
                .count()
                .to_string()
        };
        let mut w = Writer::new_with_indent(Vec::new(), b' ', 2);
        let all: Vec<&CaseResult> = self.cases.iter().collect();
        let _ = w.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)));
        let mut root = BytesStart::new("testsuites");
        let rates: Vec<FailureRate> = self
            .rates()
            .into_iter()
            .filter(|r| r.verdict.is_some())
            .collect();
        let rate_failures = rates
            .iter()
            .filter(|r| r.verdict.is_some_and(|v| !v.passes()))
            .count();
        root.push_attribute(("name", "itersteer sweep"));
        root.push_attribute(("tests", (all.len() + rates.len()).to_string().as_str()));
        let failures = count(&all, Verdict::Fail).parse::<usize>().unwrap_or(0) + rate_failures;
        root.push_attribute(("failures", failures.to_string().as_str()));
        root.push_attribute(("errors", count(&all, Verdict::Error).as_str()));
        let _ = w.write_event(Event::Start(root));
        for (world, cases) in &by_world {
            let mut suite = BytesStart::new("testsuite");
            suite.push_attribute(("name", *world));
            suite.push_attribute(("tests", cases.len().to_string().as_str()));
            suite.push_attribute(("failures", count(cases, Verdict::Fail).as_str()));
            suite.push_attribute(("errors", count(cases, Verdict::Error).as_str()));
            let _ = w.write_event(Event::Start(suite));
            for c in cases {
                let mut case = BytesStart::new("testcase");
                case.push_attribute(("classname", format!("itersteer.{world}").as_str()));
                case.push_attribute(("name", c.case.id.as_str()));
                let _ = w.write_event(Event::Start(case));
                write_properties(&mut w, c);
                if let Some(error) = &c.error {
                    let mut e = BytesStart::new("error");
                    e.push_attribute(("message", error.as_str()));
                    e.push_attribute(("type", "run"));
                    let _ = w.write_event(Event::Empty(e));
                } else if !c.ok && !judged_by_rate(c) {
                    let message = if c.verdict == Verdict::Interrupted {
                        "interrupted".to_string()
                    } else if c.failed_checks.is_empty() {
                        "passed, but the world expects failures".to_string()
                    } else {
                        format!("failed checks: {}", Check::list(&c.failed_checks))
                    };
                    let mut f = BytesStart::new("failure");
                    f.push_attribute(("message", message.as_str()));
                    f.push_attribute(("type", "criteria"));
                    let _ = w.write_event(Event::Start(f));
                    let _ = w.write_event(Event::Text(BytesText::new(&checks_text(c, true))));
                    let _ = w.write_event(Event::End(BytesEnd::new("failure")));
                }
                let _ = w.write_event(Event::Start(BytesStart::new("system-out")));
                let _ = w.write_event(Event::Text(BytesText::new(&checks_text(c, false))));
                let _ = w.write_event(Event::End(BytesEnd::new("system-out")));
                let _ = w.write_event(Event::End(BytesEnd::new("testcase")));
            }
            let _ = w.write_event(Event::End(BytesEnd::new("testsuite")));
        }
        if !rates.is_empty() {
            write_rates(&mut w, &rates, rate_failures);
        }
        let _ = w.write_event(Event::End(BytesEnd::new("testsuites")));
        String::from_utf8(w.into_inner()).unwrap_or_default() + "\n"
    }

    /// Per world and `--set` variant (so that variants, such as two
    /// supervisors, sit side by side): runs, as expected, not, the worst
    /// value of each figure over its runs, and the latest end.
    pub fn table(&self) -> String {
        let mut out = self.variant_rows();
        self.unexpected_lines(&mut out);
        let rates = self.rates();
        if !rates.is_empty() {
            let _ = writeln!(out, "failure rates of the seeded worlds:");
            for r in &rates {
                let _ = writeln!(out, "  {}", r.line());
            }
        }
        out
    }

    /// The table's header and a row per world and variant.
    fn variant_rows(&self) -> String {
        let mut by_variant: BTreeMap<(&str, String), Vec<&CaseResult>> = BTreeMap::new();
        for c in &self.cases {
            let key = (c.world.as_str(), c.case.overrides.join(" "));
            by_variant.entry(key).or_default().push(c);
        }
        let label = |(world, set): &(&str, String)| match set.is_empty() {
            true => world.to_string(),
            false => format!("{world} {set}"),
        };
        let width = by_variant
            .keys()
            .map(|k| label(k).len())
            .fold(20, usize::max);
        let mut out = String::new();
        let _ = writeln!(
            out,
            "{:<width$} {:>5} {:>5} {:>5}  {:>9} {:>9} {:>8} {:>6} {:>6} {:>6} {:>5} {:>5} {:>6} {:>8} {:>7}",
            "world", "runs", "ok", "not", "xtrack m", "rms m", "head rad", "v/lim", "a/lim",
            "j/lim", "recov", "fails", "t/tf1", "end s", "margin"
        );
        for (key, cases) in &by_variant {
            let ok = cases.iter().filter(|c| c.ok).count();
            let finished = || cases.iter().filter(|c| c.error.is_none());
            let best = CaseMetrics {
                margin: f64::INFINITY,
                ..CaseMetrics::default()
            };
            let worst = finished().fold(best, |w, c| w.worst(&c.metrics));
            let end = finished().map(|c| c.duration).fold(0.0, f64::max);
            let _ = writeln!(
                out,
                "{:<width$} {:>5} {:>5} {:>5}  {:>9.4} {:>9.4} {:>8.4} {:>6.3} {:>6.3} {:>6.3} {:>5} {:>5} {:>6.3} {:>8.3} {:>7.3}",
                label(key),
                cases.len(),
                ok,
                cases.len() - ok,
                worst.cross_track_max,
                worst.cross_track_rms,
                worst.heading_error_max,
                worst.v_ratio,
                worst.a_ratio,
                worst.j_ratio,
                worst.recoveries,
                worst.planner_failures,
                worst.time_over_first_plan,
                end,
                worst.margin
            );
        }
        out
    }

    /// The count of runs as expected, then a line per run that was not.
    fn unexpected_lines(&self, out: &mut String) {
        let ok = self.cases.iter().filter(|c| c.ok).count();
        let _ = writeln!(
            out,
            "{} runs: {} as expected, {} not",
            self.cases.len(),
            ok,
            self.cases.len() - ok
        );
        for c in self.cases.iter().filter(|c| !c.ok) {
            let _ = writeln!(
                out,
                "  {} {}: {}{}{}",
                c.verdict,
                c.case.id,
                c.error
                    .clone()
                    .unwrap_or_else(|| if c.failed_checks.is_empty() {
                        c.outcome.clone()
                    } else {
                        format!("failed {}", Check::list(&c.failed_checks))
                    }),
                c.mcap
                    .as_ref()
                    .map_or(String::new(), |m| format!(" (recorded: {m})")),
                match judged_by_rate(c) {
                    true => " [the world is judged by its failure rate]",
                    false => "",
                }
            );
        }
    }
}

fn checks_text(c: &CaseResult, failed_only: bool) -> String {
    let mut out = String::new();
    if !failed_only {
        let _ = writeln!(
            out,
            "{} {} seed {}{}: {} — {}",
            c.verdict,
            c.case.world_file,
            c.case.seed,
            c.case
                .overrides
                .iter()
                .map(|o| format!(" --set {o}"))
                .collect::<String>(),
            c.outcome,
            c.mcap.as_deref().unwrap_or("not recorded")
        );
    }
    for check in c.checks.iter().filter(|k| !failed_only || !k.passed) {
        let _ = writeln!(out, "{}", check.line());
    }
    out
}

/// The declared failure rates as one JUnit suite, `failure rates`: a
/// test per world, failed when its rate lies wholly above the declared one.
fn write_rates(w: &mut Writer<Vec<u8>>, rates: &[FailureRate], failures: usize) {
    let mut suite = BytesStart::new("testsuite");
    suite.push_attribute(("name", "failure rates"));
    suite.push_attribute(("tests", rates.len().to_string().as_str()));
    suite.push_attribute(("failures", failures.to_string().as_str()));
    suite.push_attribute(("errors", "0"));
    let _ = w.write_event(Event::Start(suite));
    for r in rates {
        let mut case = BytesStart::new("testcase");
        case.push_attribute(("classname", "itersteer.failure_rate"));
        case.push_attribute(("name", r.label().as_str()));
        let _ = w.write_event(Event::Start(case));
        if r.verdict.is_some_and(|v| !v.passes()) {
            let mut f = BytesStart::new("failure");
            f.push_attribute(("message", r.line().as_str()));
            f.push_attribute(("type", "failure_rate"));
            let _ = w.write_event(Event::Empty(f));
        }
        let _ = w.write_event(Event::Start(BytesStart::new("system-out")));
        let _ = w.write_event(Event::Text(BytesText::new(&r.line())));
        let _ = w.write_event(Event::End(BytesEnd::new("system-out")));
        let _ = w.write_event(Event::End(BytesEnd::new("testcase")));
    }
    let _ = w.write_event(Event::End(BytesEnd::new("testsuite")));
}

/// The values a case's seed drew, as JUnit `<properties>`, one
/// `<property name="drawn:FIELD" value="…"/>` each.
/// The case's properties: its verdict, then the values its seed drew.
fn write_properties(w: &mut Writer<Vec<u8>>, c: &CaseResult) {
    let _ = w.write_event(Event::Start(BytesStart::new("properties")));
    let mut e = BytesStart::new("property");
    e.push_attribute(("name", "verdict"));
    e.push_attribute(("value", c.verdict.name()));
    let _ = w.write_event(Event::Empty(e));
    for p in &c.parameters {
        let mut e = BytesStart::new("property");
        e.push_attribute(("name", format!("drawn:{}", p.field).as_str()));
        e.push_attribute(("value", p.value.to_string().as_str()));
        let _ = w.write_event(Event::Empty(e));
    }
    let _ = w.write_event(Event::End(BytesEnd::new("properties")));
}
