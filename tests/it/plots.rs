//! `itersteer plan --plot`: the paper's Figures 3–5 as SVG and PNG, checked
//! by reading the SVG back: panels, axes, series, dashed limits, the time
//! span of the paper's figure, and the between-sample velocity peak.

use crate::common;

use common::svg_texts;
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::process::{Command, Output};

fn itersteer(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_itersteer"))
        .args(args)
        .output()
        .unwrap()
}

fn out(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("plots");
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

/// Horizontal two-point polylines by stroke colour: `colour -> {y: count}`.
fn horizontal_segments(svg: &str) -> BTreeMap<String, BTreeMap<i64, usize>> {
    use quick_xml::events::Event;
    let mut reader = quick_xml::Reader::from_str(svg);
    let mut out: BTreeMap<String, BTreeMap<i64, usize>> = BTreeMap::new();
    loop {
        match reader.read_event().unwrap() {
            Event::Empty(e) if e.name().as_ref() == b"polyline" => {
                let get = |name: &[u8]| {
                    e.attributes()
                        .map(|a| a.unwrap())
                        .find(|a| a.key.as_ref() == name)
                        .map(|a| String::from_utf8(a.value.to_vec()).unwrap())
                        .unwrap_or_default()
                };
                let points: Vec<(i64, i64)> = get(b"points")
                    .split_whitespace()
                    .map(|p| {
                        let (x, y) = p.split_once(',').unwrap();
                        (x.parse().unwrap(), y.parse().unwrap())
                    })
                    .collect();
                if points.len() == 2 && points[0].1 == points[1].1 && points[0].0 != points[1].0 {
                    *out.entry(get(b"stroke"))
                        .or_default()
                        .entry(points[0].1)
                        .or_default() += 1;
                }
            }
            Event::Eof => break,
            _ => {}
        }
    }
    out
}

fn plan_json(example: &str) -> serde_json::Value {
    let o = itersteer(&["plan", "--example", example, "--format", "json"]);
    serde_json::from_slice(&o.stdout).unwrap()
}

#[test]
fn paper_examples_plot_both_panels_with_dashed_limits_over_the_papers_time_span() {
    for (example, span) in [("1", "6.0"), ("2", "3.5"), ("3", "4.0")] {
        let path = out(&format!("example{example}.svg"));
        let o = itersteer(&[
            "plan",
            "--example",
            example,
            "--plot",
            path.to_str().unwrap(),
        ]);
        assert_eq!(
            o.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&o.stderr)
        );
        let svg = std::fs::read_to_string(&path).unwrap();
        let t = svg_texts(&svg);
        let has = |s: &str| t.iter().any(|x| x == s);
        assert!(has(&format!(
            "MTC plan, paper example {example} (Ts = 0.01 s)"
        )));
        for label in [
            "j [m/s³], a [m/s²]",
            "v [m/s]",
            "s [m]",
            "jerk j",
            "acceleration a",
            "±j_max",
            "a_max, a_min",
            "velocity v",
            "samples",
            "v_max",
            "position s (right axis)",
        ] {
            assert!(has(label), "example {example}: no {label:?} in {t:?}");
        }
        assert_eq!(t.iter().filter(|x| *x == "t [s]").count(), 2, "two panels");
        // The time axis ends where the paper's figure ends.
        let last_tick = t
            .iter()
            .filter_map(|x| x.parse::<f64>().ok())
            .fold(0.0f64, f64::max);
        assert!(t.iter().any(|x| x == span), "example {example}: {t:?}");
        assert!(last_tick >= span.parse::<f64>().unwrap());
        // The between-sample peak is the planner's continuous-time maximum.
        let plan = plan_json(example);
        let peak = plan["extremes"]["continuous"]["v_max"].as_f64().unwrap();
        assert!(
            has(&format!("max v between samples {peak:.4} m/s")),
            "example {example}: {t:?}"
        );
        // Limits are dashed: many short segments at one height per limit.
        let segments = horizontal_segments(&svg);
        for (colour, lines) in [("#C82828", 2), ("#787878", 2), ("#1E5AC8", 1)] {
            let dashed: Vec<_> = segments
                .get(colour)
                .map(|m| m.iter().filter(|(_, n)| **n >= 20).collect())
                .unwrap_or_default();
            assert_eq!(
                dashed.len(),
                lines,
                "example {example} {colour}: {segments:?}"
            );
        }
        // The samples are drawn as dots.
        assert!(svg.matches("<circle").count() > 50);
    }
}

#[test]
fn plan_plot_renders_png_with_the_embedded_font() {
    let path = out("example1.png");
    let o = itersteer(&["plan", "--example", "1", "--plot", path.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0));
    let bytes = std::fs::read(&path).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    let width = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
    let height = u32::from_be_bytes(bytes[20..24].try_into().unwrap());
    assert_eq!((width, height), (900, 720));
}

#[test]
fn plot_with_an_unknown_extension_is_refused_before_planning() {
    let path = out("figure.pdf");
    let o = itersteer(&["plan", "--example", "1", "--plot", path.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(o.stdout.is_empty());
    assert_eq!(
        String::from_utf8_lossy(&o.stderr),
        format!(
            "error: {}: the file name must end in .svg or .png\n",
            path.display()
        )
    );
    assert!(!path.exists());
}
