//! `falsify --html` and `risk --html`: a search drawn as one self-contained
//! page (no script, no external style, font or image). Pairwise scatter
//! plots of the evaluated parameters' quantiles, each point coloured by its
//! margin, failures marked, the shrunk failure highlighted; and the margin
//! (falsify) or the failing share (risk) per generation.

use std::fmt::Write as _;

use super::falsify::Falsification;
use super::risk::{Phase, Risk};

/// The most parameters drawn pairwise: 5 give 10 panels.
const MAX_FIELDS: usize = 5;
/// Panel size, px, and its plot area's margin.
const PANEL: f64 = 190.0;
const INSET: f64 = 8.0;
const FAIL_COLOUR: &str = "#d62728";
const SHRUNK_COLOUR: &str = "#111";

const STYLE: &str =
    "body{font:14px/1.4 system-ui,sans-serif;margin:24px;color:#222;max-width:1280px}\
h1{font-size:22px}h2{font-size:18px;margin-top:28px}table{border-collapse:collapse;font-size:13px}\
td,th{padding:2px 8px;text-align:left}th{border-bottom:1px solid #999}\
.grid{display:grid;gap:6px;margin-top:12px}figure{margin:0;border:1px solid #ddd;padding:4px}\
figcaption{font-size:11px;color:#444}svg text{font-size:10px;fill:#444}\
.legend span{display:inline-block;margin-right:14px}";

/// One evaluated point.
pub struct Point {
    /// Its quantiles, one per field.
    pub quantiles: Vec<f64>,
    /// Its margin (falsify's objective for risk); `None` for no valid world.
    pub margin: Option<f64>,
    /// Whether the run failed.
    pub failed: bool,
}

/// What a page draws.
pub struct Picture {
    /// The heading.
    pub title: String,
    /// Lines of text under it: the outcome.
    pub lines: Vec<String>,
    /// The distributed fields.
    pub fields: Vec<String>,
    /// Every evaluated point, in order.
    pub points: Vec<Point>,
    /// The shrunk failure's quantiles, highlighted.
    pub shrunk: Option<Vec<f64>>,
    /// The per-generation series: its name and values.
    pub series: (String, Vec<f64>),
}

impl Picture {
    /// A falsification's picture.
    pub fn of_falsification(world: &str, f: &Falsification) -> Picture {
        let fields = f.evaluations.first().map_or_else(Vec::new, |e| {
            e.parameters.iter().map(|p| p.field.clone()).collect()
        });
        let points = f
            .evaluations
            .iter()
            .map(|e| Point {
                quantiles: e.parameters.iter().map(|p| p.quantile).collect(),
                margin: e.margin,
                failed: e.failed(),
            })
            .collect();
        let found = match f.found {
            Some(i) => format!("first failure at run {i}"),
            None => "no failure within the budget".into(),
        };
        let mut lines = vec![format!(
            "{} runs, {} ({}); {found}",
            f.evaluations.len(),
            f.method.name(),
            f.objective
        )];
        if let Some(s) = &f.shrunk {
            lines.push(format!(
                "shrunk in {} runs to margin {:+.5}, off nominal: {}",
                s.runs,
                s.margin,
                s.differing.join(", ")
            ));
        }
        Picture {
            title: format!("itersteer falsify {world}"),
            lines,
            fields,
            points,
            shrunk: f.shrunk.as_ref().map(|s| s.quantiles.clone()),
            series: (
                "best margin per generation".into(),
                f.best_per_generation.clone(),
            ),
        }
    }

    /// A risk estimate's picture.
    pub fn of_risk(r: &Risk) -> Picture {
        let points = r
            .draws
            .iter()
            .map(|d| Point {
                quantiles: d.quantiles.clone(),
                margin: d.objective.is_finite().then_some(d.objective),
                failed: d.failed,
            })
            .collect();
        let stages = r.draws.last().map_or(0, |d| d.stage + 1);
        let share: Vec<f64> = (0..stages)
            .map(|s| {
                let stage: Vec<_> = r.draws.iter().filter(|d| d.stage == s).collect();
                stage.iter().filter(|d| d.failed).count() as f64 / stage.len().max(1) as f64
            })
            .collect();
        let estimating = r
            .draws
            .iter()
            .filter(|d| d.phase == Phase::Estimation)
            .count();
        let mut lines = vec![
            format!(
                "P(fail) = {:.3} % [{:.3}, {:.3}] ({:.0} % interval), {}",
                100.0 * r.estimate,
                100.0 * r.interval[0],
                100.0 * r.interval[1],
                100.0 * r.confidence,
                r.method.name()
            ),
            format!(
                "{} runs ({} estimating), effective sample size {:.1}, Monte Carlo runs for this precision {:.0}",
                r.runs, estimating, r.effective_sample_size, r.monte_carlo_runs
            ),
        ];
        for m in &r.modes {
            lines.push(format!(
                "failure mode {}: {:.0} % of the estimate, {} failing draws",
                m.name(),
                100.0 * m.share,
                m.draws
            ));
        }
        Picture {
            title: format!("itersteer risk {}", r.world),
            lines,
            fields: r.fields.clone(),
            points,
            shrunk: None,
            series: ("failing share per stage".into(), share),
        }
    }
}

/// The page.
pub fn page(p: &Picture) -> String {
    let mut out = String::with_capacity(256 * 1024);
    let _ = write!(
        out,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\
         <title>{0}</title><style>{STYLE}</style></head><body>\n<h1>{0}</h1>\n",
        escape(&p.title)
    );
    for line in &p.lines {
        let _ = writeln!(out, "<p>{}</p>", escape(line));
    }
    let scale = margin_scale(&p.points);
    out += &legend(scale);
    let shown = shown_fields(p);
    out += &format!(
        "<h2>Parameters, pairwise ({} of {})</h2>\n",
        shown.len(),
        p.fields.len()
    );
    out += &grid(p, &shown, scale);
    let _ = writeln!(out, "<h2>{}</h2>", escape(&p.series.0));
    out += &series(&p.series.1);
    out + "</body></html>\n"
}

/// The margin that takes the palest colour: the 95th percentile of the
/// positive margins.
fn margin_scale(points: &[Point]) -> f64 {
    let mut positive: Vec<f64> = points
        .iter()
        .filter_map(|p| p.margin)
        .filter(|m| *m > 0.0 && m.is_finite())
        .collect();
    positive.sort_by(f64::total_cmp);
    positive
        .get(positive.len() * 95 / 100)
        .copied()
        .unwrap_or(1.0)
}

/// A passing point's colour: dark orange near failing, pale blue far.
fn colour(margin: f64, scale: f64) -> String {
    let t = (margin / scale).clamp(0.0, 1.0);
    let mix = |a: f64, b: f64| (a + (b - a) * t).round() as u8;
    format!(
        "#{:02x}{:02x}{:02x}",
        mix(230.0, 170.0),
        mix(120.0, 200.0),
        mix(20.0, 235.0)
    )
}

fn legend(scale: f64) -> String {
    format!(
        "<p class=\"legend\"><span style=\"color:{}\">● margin 0</span>\
         <span style=\"color:{}\">● margin ≥ {scale:.3}</span>\
         <span style=\"color:{FAIL_COLOUR}\">✕ failed</span>\
         <span style=\"color:{SHRUNK_COLOUR}\">◎ shrunk failure</span></p>\n",
        colour(0.0, scale),
        colour(scale, scale)
    )
}

/// The fields drawn: all of up to [`MAX_FIELDS`], else those whose
/// failures (or lowest-margin tenth, without failures) are the most
/// concentrated.
fn shown_fields(p: &Picture) -> Vec<usize> {
    let d = p.fields.len();
    if d <= MAX_FIELDS {
        return (0..d).collect();
    }
    let mut focus: Vec<&Point> = p.points.iter().filter(|q| q.failed).collect();
    if focus.is_empty() {
        let mut by_margin: Vec<&Point> = p.points.iter().filter(|q| q.margin.is_some()).collect();
        by_margin.sort_by(|a, b| a.margin.unwrap_or(0.0).total_cmp(&b.margin.unwrap_or(0.0)));
        focus = by_margin
            .into_iter()
            .take(p.points.len() / 10 + 1)
            .collect();
    }
    let spread = |k: usize| -> f64 {
        let v: Vec<f64> = focus.iter().map(|q| q.quantiles[k]).collect();
        let mean = v.iter().sum::<f64>() / v.len().max(1) as f64;
        v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / v.len().max(1) as f64
    };
    let mut order: Vec<usize> = (0..d).collect();
    order.sort_by(|&a, &b| spread(a).total_cmp(&spread(b)));
    order.truncate(MAX_FIELDS);
    order.sort_unstable();
    order
}

/// The lower triangle of pairs `(x, y)`, x the column.
fn grid(p: &Picture, shown: &[usize], scale: f64) -> String {
    let n = shown.len();
    if n < 2 {
        return match shown.first() {
            Some(&k) => panel(p, k, None, scale),
            None => String::new(),
        };
    }
    let mut out = format!(
        "<div class=\"grid\" style=\"grid-template-columns:repeat({}, {}px)\">\n",
        n - 1,
        PANEL + 10.0
    );
    for row in 1..n {
        for col in 0..n - 1 {
            if col < row {
                out += &panel(p, shown[col], Some(shown[row]), scale);
            } else {
                out += "<div></div>\n";
            }
        }
    }
    out + "</div>\n"
}

/// One panel: field `x` across, `y` up (or, alone, its margin up).
fn panel(p: &Picture, x: usize, y: Option<usize>, scale: f64) -> String {
    let span = PANEL - 2.0 * INSET;
    let to_x = |u: f64| INSET + u * span;
    let to_y = |u: f64| PANEL - INSET - u * span;
    let mut svg = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{PANEL}\" height=\"{PANEL}\" viewBox=\"0 0 {PANEL} {PANEL}\">\
         <rect x=\"{INSET}\" y=\"{INSET}\" width=\"{span}\" height=\"{span}\" fill=\"#fafafa\" stroke=\"#bbb\"/>"
    );
    let height = |q: &Point| match y {
        Some(k) => q.quantiles[k],
        None => (q.margin.unwrap_or(scale) / scale).clamp(-1.0, 1.0) * 0.5 + 0.5,
    };
    // Passing points first, failures on top.
    for q in p.points.iter().filter(|q| !q.failed) {
        let fill = q.margin.map_or("#bbb".to_string(), |m| colour(m, scale));
        let _ = write!(
            svg,
            "<circle cx=\"{:.1}\" cy=\"{:.1}\" r=\"2\" fill=\"{fill}\" fill-opacity=\"0.8\"/>",
            to_x(q.quantiles[x]),
            to_y(height(q))
        );
    }
    for q in p.points.iter().filter(|q| q.failed) {
        let (cx, cy) = (to_x(q.quantiles[x]), to_y(height(q)));
        let _ = write!(
            svg,
            "<path d=\"M{:.1} {:.1}l5 5m0 -5l-5 5\" stroke=\"{FAIL_COLOUR}\" stroke-width=\"1.5\"/>",
            cx - 2.5,
            cy - 2.5
        );
    }
    if let (Some(s), Some(k)) = (&p.shrunk, y) {
        let _ = write!(
            svg,
            "<circle cx=\"{:.1}\" cy=\"{:.1}\" r=\"6\" fill=\"none\" stroke=\"{SHRUNK_COLOUR}\" stroke-width=\"2\"/>",
            to_x(s[x]),
            to_y(s[k])
        );
    }
    svg += "</svg>";
    let caption = match y {
        Some(k) => format!("across: {}; up: {} (quantiles)", p.fields[x], p.fields[k]),
        None => format!("across: {} (quantile); up: margin", p.fields[x]),
    };
    format!(
        "<figure>{svg}<figcaption>{}</figcaption></figure>\n",
        escape(&caption)
    )
}

/// A line of the per-generation values, with its range labelled.
fn series(values: &[f64]) -> String {
    let finite: Vec<(usize, f64)> = values
        .iter()
        .copied()
        .enumerate()
        .filter(|(_, v)| v.is_finite())
        .collect();
    let (w, h) = (640.0, 180.0);
    let (lo, hi) = finite
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), (_, v)| {
            (a.min(*v), b.max(*v))
        });
    let (lo, hi) = if lo < hi {
        (lo, hi)
    } else {
        (lo - 1.0, lo + 1.0)
    };
    let n = values.len().max(2) as f64 - 1.0;
    let to_x = |i: usize| 40.0 + i as f64 / n * (w - 50.0);
    let to_y = |v: f64| h - 20.0 - (v - lo) / (hi - lo) * (h - 30.0);
    let path: Vec<String> = finite
        .iter()
        .map(|(i, v)| format!("{:.1},{:.1}", to_x(*i), to_y(*v)))
        .collect();
    let mut svg = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\">\
         <polyline points=\"{}\" fill=\"none\" stroke=\"#2a6fb0\" stroke-width=\"2\"/>\
         <text x=\"2\" y=\"{:.1}\">{hi:.3}</text><text x=\"2\" y=\"{:.1}\">{lo:.3}</text>\
         <text x=\"40\" y=\"{:.1}\">0</text><text x=\"{:.1}\" y=\"{:.1}\">{}</text>",
        path.join(" "),
        to_y(hi) + 4.0,
        to_y(lo),
        h - 4.0,
        w - 30.0,
        h - 4.0,
        values.len().saturating_sub(1)
    );
    if lo < 0.0 && hi > 0.0 {
        let _ = write!(
            svg,
            "<line x1=\"40\" x2=\"{:.1}\" y1=\"{zero:.1}\" y2=\"{zero:.1}\" stroke=\"{FAIL_COLOUR}\" stroke-dasharray=\"4 3\"/>",
            w - 10.0,
            zero = to_y(0.0)
        );
    }
    svg + "</svg>\n"
}

fn escape(text: &str) -> String {
    quick_xml::escape::escape(text).into_owned()
}
