//! `compare --html`: a comparison as one self-contained page (no script,
//! no external style, font or image). Per world × variant: the pass rates,
//! the table, each figure's distributions for base and new side by side as
//! empirical CDFs, and the runs whose verdict changed, linked to their MCAP
//! files where the sweeps kept them.

use std::fmt::Write as _;

use super::compare::{group_name, number, p_value, Class, Comparison, Group, Pairing, Row};

/// Panel size, px.
const WIDTH: f64 = 250.0;
const HEIGHT: f64 = 130.0;
/// Plot area inside a panel, px: left, right, top, bottom.
const AREA: [f64; 4] = [6.0, 244.0, 6.0, 108.0];
const BASE_COLOUR: &str = "#3b6fb6";
const NEW_COLOUR: &str = "#d9482b";

const STYLE: &str = "body{font:14px/1.4 system-ui,sans-serif;margin:24px;color:#222;max-width:1280px}\
h1{font-size:22px}h2{font-size:18px;margin-top:32px;border-top:1px solid #ccc;padding-top:12px}\
table{border-collapse:collapse;font-size:13px}td,th{padding:2px 8px;text-align:right;white-space:nowrap}\
th{border-bottom:1px solid #999}td:nth-child(1),td:nth-child(2),th:nth-child(1),th:nth-child(2){text-align:left}\
.regressed{background:#f8d0c8}.improved{background:#d3ecd0}.changed{background:#f3e3b5}\
.inconclusive{background:#eee}.unchanged{color:#666}\
.badge{display:inline-block;padding:0 6px;border-radius:3px;margin-right:4px}\
.grid{display:flex;flex-wrap:wrap;gap:8px;margin-top:12px}\
figure{margin:0;border:1px solid #ddd;padding:4px}figcaption{font-size:12px}\
svg text{font-size:10px;fill:#444}.key{font-weight:600}.base{color:#3b6fb6}.new{color:#d9482b}";

/// The page, with `names` of the base and new results in its heading;
/// `link` turns an MCAP path of the results into the page's href.
pub fn dashboard(c: &Comparison, names: [&str; 2], link: &dyn Fn(&str) -> String) -> String {
    let mut out = String::with_capacity(64 * 1024);
    let _ = write!(
        out,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\
         <title>itersteer compare</title><style>{STYLE}</style></head><body>\n\
         <h1>itersteer compare</h1>\n<p><span class=\"key base\">■ base</span> {} \
         &nbsp; <span class=\"key new\">■ new</span> {} &nbsp; α = {} (Holm over {} rows)</p>\n",
        escape(names[0]),
        escape(names[1]),
        c.alpha,
        c.rows.len()
    );
    out += &headline(c);
    for (i, g) in c.groups.iter().enumerate() {
        out += &section(i, g, c, link);
    }
    for (side, names) in ["base", "new"].iter().zip(&c.unmatched) {
        for name in names {
            let _ = writeln!(
                out,
                "<p>unmatched: {} only in the {side} results</p>",
                escape(name)
            );
        }
    }
    out + "</body></html>\n"
}

/// The counts per class, and each group's worst class with its anchor.
fn headline(c: &Comparison) -> String {
    let mut out = String::from("<p>");
    for class in Class::ALL {
        let n = c.rows.iter().filter(|r| r.class == class).count();
        let _ = write!(
            out,
            "<span class=\"badge {0}\">{n} {0}</span>",
            class.name()
        );
    }
    out += "</p>\n<ul>\n";
    for (i, g) in c.groups.iter().enumerate() {
        let rows = group_rows(c, g);
        let worst = rows
            .iter()
            .map(|r| r.class)
            .min()
            .unwrap_or(Class::Unchanged);
        let _ = writeln!(
            out,
            "<li><a href=\"#g{i}\">{}</a> <span class=\"badge {1}\">{1}</span></li>",
            escape(&group_name(&g.world, &g.variant)),
            worst.name()
        );
    }
    out + "</ul>\n"
}

fn group_rows<'a>(c: &'a Comparison, g: &Group) -> Vec<&'a Row> {
    c.rows
        .iter()
        .filter(|r| r.world == g.world && r.variant == g.variant)
        .collect()
}

fn section(i: usize, g: &Group, c: &Comparison, link: &dyn Fn(&str) -> String) -> String {
    let rows = group_rows(c, g);
    let [[kb, nb], [kn, nn]] = g.as_expected;
    let [[lb, hb], [ln, hn]] = g.pass_rate_intervals;
    let pairing = match g.pairing {
        Pairing::Paired => "paired by seed",
        Pairing::Unpaired => "unpaired: the seed sets differ",
        Pairing::SingleRun => "one run a side: the seed changes nothing",
    };
    let mut out = format!(
        "<section id=\"g{i}\"><h2>{}</h2>\n<p>{pairing}; as expected {kb}/{nb} \
         [{:.0} %, {:.0} %] → {kn}/{nn} [{:.0} %, {:.0} %] (Wilson){}</p>\n",
        escape(&group_name(&g.world, &g.variant)),
        lb * 100.0,
        hb * 100.0,
        ln * 100.0,
        hn * 100.0,
        if g.world_changed {
            "; <b>the world file changed</b>"
        } else {
            ""
        }
    );
    out += &table(&rows);
    out += &panels(&rows);
    out += &verdict_changes(g, c, link);
    out + "</section>\n"
}

fn table(rows: &[&Row]) -> String {
    let mut out = String::from(
        "<table><tr><th>class</th><th>figure</th><th>base</th><th>new</th><th>shift</th>\
         <th>interval</th><th>test</th><th>p (Holm)</th><th></th></tr>\n",
    );
    for r in rows {
        let interval = if r.interval.iter().all(|x| x.is_finite()) {
            format!("[{}, {}]", number(r.interval[0]), number(r.interval[1]))
        } else {
            "(too few runs)".to_string()
        };
        let note = r.seeds_needed.map_or(String::new(), |n| {
            format!("~{n} paired seeds would resolve it")
        });
        let _ = writeln!(
            out,
            "<tr class=\"{0}\"><td>{0}</td><td>{1}</td><td>{2}</td><td>{3}</td><td>{4}</td>\
             <td>{interval}</td><td>{5}</td><td>{6}</td><td>{note}</td></tr>",
            r.class.name(),
            escape(&r.figure),
            number(r.medians[0]),
            number(r.medians[1]),
            number(r.shift),
            r.test,
            p_value(r.p_holm),
        );
    }
    out + "</table>\n"
}

/// An ECDF panel for each figure whose runs vary; the constant ones are
/// named in one line.
fn panels(rows: &[&Row]) -> String {
    let mut out = String::from("<div class=\"grid\">\n");
    let mut constant = Vec::new();
    for r in rows {
        // The pass rate has no samples: the table is its whole account.
        if r.samples.iter().any(Vec::is_empty) {
            continue;
        }
        let all = r.samples.iter().flatten();
        let (lo, hi) = all.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &x| {
            (lo.min(x), hi.max(x))
        });
        if hi <= lo || r.samples.iter().all(|s| s.len() < 2) {
            constant.push(format!("{} = {}", escape(&r.figure), number(lo)));
            continue;
        }
        let _ = writeln!(
            out,
            "<figure><figcaption><span class=\"badge {}\">{}</span>{}</figcaption>{}</figure>",
            r.class.name(),
            r.class.name(),
            escape(&r.figure),
            ecdf(r, lo, hi)
        );
    }
    out += "</div>\n";
    if !constant.is_empty() {
        let _ = writeln!(
            out,
            "<p>the same in every run, on both sides: {}</p>",
            constant.join("; ")
        );
    }
    out
}

/// Both sides' empirical CDFs over `[lo, hi]`, with dashed medians.
fn ecdf(r: &Row, lo: f64, hi: f64) -> String {
    let [left, right, top, bottom] = AREA;
    let x = |v: f64| left + (v - lo) / (hi - lo) * (right - left);
    let mut out = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{WIDTH}\" height=\"{HEIGHT}\" \
         viewBox=\"0 0 {WIDTH} {HEIGHT}\"><rect x=\"{left}\" y=\"{top}\" width=\"{}\" \
         height=\"{}\" fill=\"none\" stroke=\"#bbb\"/>",
        right - left,
        bottom - top
    );
    for (sample, (colour, median)) in r
        .samples
        .iter()
        .zip([(BASE_COLOUR, r.medians[0]), (NEW_COLOUR, r.medians[1])])
    {
        let mut sorted = sample.clone();
        sorted.sort_by(f64::total_cmp);
        let step = (bottom - top) / sorted.len() as f64;
        // Whole pixels across, one rise per pixel column: runs that fall in
        // one column draw one step, which keeps 400 panels of 200 runs
        // under 2 MB.
        let mut column = x(sorted[0]).round();
        let mut d = format!("M{column} {bottom}");
        for (i, v) in sorted.iter().enumerate() {
            let px = x(*v).round();
            if px != column {
                let _ = write!(d, "V{:.1}H{px}", bottom - step * i as f64);
                column = px;
            }
        }
        let _ = write!(d, "V{top}");
        let _ = write!(
            out,
            "<path d=\"{d}H{right:.1}\" fill=\"none\" stroke=\"{colour}\" stroke-width=\"1.5\"/>\
             <line x1=\"{0:.1}\" x2=\"{0:.1}\" y1=\"{top}\" y2=\"{bottom}\" stroke=\"{colour}\" \
             stroke-dasharray=\"3 2\"/>",
            x(median)
        );
    }
    let _ = write!(
        out,
        "<text x=\"{left}\" y=\"{}\">{}</text><text x=\"{right}\" y=\"{}\" \
         text-anchor=\"end\">{}</text></svg>",
        bottom + 14.0,
        number(lo),
        bottom + 14.0,
        number(hi)
    );
    out
}

fn verdict_changes(g: &Group, c: &Comparison, link: &dyn Fn(&str) -> String) -> String {
    let changes: Vec<_> = c
        .verdict_changes
        .iter()
        .filter(|v| v.world == g.world && v.variant == g.variant)
        .collect();
    if changes.is_empty() {
        return String::new();
    }
    let mut out = String::from("<p>runs whose verdict changed:</p><ul>\n");
    for v in changes {
        let files: Vec<String> = v
            .mcap
            .iter()
            .zip(["base", "new"])
            .filter_map(|(m, side)| {
                let m = m.as_deref()?;
                Some(format!("<a href=\"{}\">{side} MCAP</a>", escape(&link(m))))
            })
            .collect();
        let _ = writeln!(
            out,
            "<li>seed {}: {} → {} {}</li>",
            v.seed,
            v.verdicts[0],
            v.verdicts[1],
            files.join(" ")
        );
    }
    out + "</ul>\n"
}

fn escape(text: &str) -> String {
    quick_xml::escape::escape(text).into_owned()
}
