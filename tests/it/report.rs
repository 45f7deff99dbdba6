//! `itersteer report`: the pictures of recorded runs of shipped worlds,
//! checked by reading the SVG and HTML back against the MCAP file.

use crate::common;

use common::svg_texts;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use itersteer::report::run_report::MAX_REPLAN_MARKS;
use prost_reflect::{DescriptorPool, DynamicMessage};

fn itersteer(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_itersteer"))
        .args(args)
        .output()
        .unwrap()
}

fn out(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("report");
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

fn p(path: &Path) -> &str {
    path.to_str().unwrap()
}

fn record(world: &str, name: &str, extra: &[&str]) -> PathBuf {
    let path = out(name);
    let mut args = vec!["run", world, "--quiet", "--out", p(&path)];
    args.extend(extra);
    let o = itersteer(&args);
    assert!(
        matches!(o.status.code(), Some(0 | 3)),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    path
}

/// `/planner/stats` outcomes and the number of `/planner/timing` messages,
/// decoded straight from the file.
fn replans(path: &Path) -> (Vec<String>, usize) {
    let bytes = std::fs::read(path).unwrap();
    let (mut outcomes, mut timings) = (Vec::new(), 0);
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        match m.channel.topic.as_str() {
            "/planner/stats" => {
                let schema = m.channel.schema.as_ref().unwrap();
                let pool = DescriptorPool::decode(schema.data.as_ref()).unwrap();
                let d = pool.get_message_by_name(&schema.name).unwrap();
                let msg = DynamicMessage::decode(d, m.data.as_ref()).unwrap();
                outcomes.push(
                    msg.get_field_by_name("outcome")
                        .unwrap()
                        .as_str()
                        .unwrap()
                        .to_string(),
                );
            }
            "/planner/timing" => timings += 1,
            _ => {}
        }
    }
    (outcomes, timings)
}

fn report_svg(mcap: &Path, name: &str) -> String {
    let svg = out(name);
    let o = itersteer(&["report", p(mcap), "--out", p(&svg)]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    std::fs::read_to_string(svg).unwrap()
}

#[test]
fn report_draws_every_panel_and_one_marker_per_replan_for_every_shipped_world() {
    let worlds = itersteer::scenario::sweep::world_files(Path::new("worlds")).unwrap();
    assert_eq!(worlds.len(), 17);
    let mut beyond_cap = 0;
    for world in &worlds {
        let name = world.file_stem().unwrap().to_str().unwrap();
        let mcap = record(p(world), &format!("{name}.mcap"), &[]);
        let svg = report_svg(&mcap, &format!("{name}.svg"));
        let t = svg_texts(&svg);
        let has = |s: &str| t.iter().any(|x| x == s);
        for label in [
            "top view (world frame)",
            "x [m]",
            "y [m]",
            "fixed path",
            "goal",
            "v: estimated, true, reference",
            "a: estimated, true, reference",
            "j: estimated, true, reference",
            "v [m/s]",
            "a [m/s²]",
            "j [m/s³]",
            "estimated v",
            "true v",
            "reference v",
            "±v limit",
            "cross-track error",
            "heading error",
            "along-track error",
            "estimation error of s, ±3σ; dots: pose-fix innovations",
            "estimation error of v, ±3σ",
            "estimation error of a, ±3σ",
            "estimate − truth",
            "±3σ",
            "planner solve times: not recorded (record with itersteer run --solve-times)",
        ] {
            assert!(has(label), "{name}: no {label:?}");
        }
        let (outcomes, _) = replans(&mcap);
        let count = |what: &str| outcomes.iter().filter(|o| *o == what).count();
        let (degraded, total) = (count("degraded"), count("planned") + count("degraded"));
        assert!(total > 0);
        // Every replan is marked, or on a long run only the degraded ones.
        let (marked, label) = if total <= MAX_REPLAN_MARKS {
            (total, format!("replans ({total})"))
        } else {
            beyond_cap += 1;
            (
                degraded,
                format!("degraded replans ({degraded} of {total} replans)"),
            )
        };
        assert!(has(&label), "{name}: no {label:?} in {t:?}");
        // One marker per marked replan in the top view, plus the legend's.
        assert_eq!(
            svg.matches("stroke=\"#FF8C00\"").count(),
            marked + 1,
            "{name}: replan markers"
        );
        // One vertical line per marked replan in each profile panel.
        assert_eq!(
            svg.matches("opacity=\"0.6\" stroke=\"#FFA040\"").count(),
            3 * marked,
            "{name}: replan lines"
        );
        if name == "long_route" {
            for zone in [
                "speed zones",
                "speed zone ≤ 0.4 m/s",
                "speed zone ≤ 0.25 m/s",
            ] {
                assert!(has(zone), "{name}: no {zone:?}");
            }
        }
    }
    assert!(
        beyond_cap > 0,
        "no shipped world has more than {MAX_REPLAN_MARKS} replans"
    );
}

#[test]
fn report_shows_obstacles_friction_zones_and_solve_times() {
    let corridor = record(
        "worlds/corridor.toml",
        "corridor_timed.mcap",
        &["--solve-times"],
    );
    let svg = report_svg(&corridor, "corridor_timed.svg");
    let t = svg_texts(&svg);
    assert!(t.iter().any(|x| x == "obstacles"));
    let (_, timings) = replans(&corridor);
    assert!(
        t.iter()
            .any(|x| x == &format!("planner solve times ({timings} replans, wall clock)")),
        "{t:?}"
    );
    assert!(t.iter().any(|x| x == "solve time [ms]"));

    let ice = record("worlds/low_friction_curve.toml", "ice_zone.mcap", &[]);
    let t = svg_texts(&report_svg(&ice, "ice_zone.svg"));
    assert!(
        t.iter().any(|x| x.starts_with("friction zone μ = ")),
        "{t:?}"
    );
}

#[test]
fn html_report_is_one_self_contained_page_with_summary_checks_and_figures() {
    let mcap = record("worlds/wall_across_path.toml", "wall_page.mcap", &[]);
    let o = itersteer(&["report", p(&mcap)]);
    assert_eq!(o.status.code(), Some(0));
    let page = std::fs::read_to_string(mcap.with_extension("html")).unwrap();
    assert!(page.starts_with("<!DOCTYPE html>"));
    for forbidden in ["<script", "<link", "src=", "href=", "@import", "url("] {
        assert!(!page.contains(forbidden), "{forbidden} in the page");
    }
    assert_eq!(page.matches("<svg").count(), 5);
    assert!(page.contains("<td id=\"verdict\" class=\"pass\">EXPECTED_FAIL</td>"));
    assert!(page.contains("<th>stopped</th><td>collision at "));
    // One row per check of the summary metadata.
    let bytes = std::fs::read(&mcap).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    let meta = summary
        .metadata_indexes
        .iter()
        .map(|i| mcap::read::metadata(&bytes, i).unwrap())
        .find(|m| m.name == "summary")
        .unwrap();
    let json: serde_json::Value = serde_json::from_str(&meta.metadata["summary"]).unwrap();
    let checks = json["checks"].as_array().unwrap();
    let table = &page[page.find("<table id=\"checks\">").unwrap()..];
    let table = &table[..table.find("</table>").unwrap()];
    assert_eq!(table.matches("<tr><td>").count(), checks.len());
    assert!(table.contains("<td>no_collision</td>"));
    assert_eq!(table.matches("class=\"fail\">FAIL").count(), 2);
}

#[test]
fn report_png_has_the_figures_size() {
    let mcap = record("worlds/paper_example_1.toml", "ex1.mcap", &[]);
    let png = out("ex1.png");
    let o = itersteer(&["report", p(&mcap), "--out", p(&png)]);
    assert_eq!(o.status.code(), Some(0));
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    assert_eq!(u32::from_be_bytes(bytes[16..20].try_into().unwrap()), 900);
}

#[test]
fn report_refuses_what_is_not_a_recorded_run() {
    let text = out("notes.txt");
    std::fs::write(&text, "hello").unwrap();
    let o = itersteer(&["report", p(&text), "--out", p(&out("x.html"))]);
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(
        String::from_utf8_lossy(&o.stderr),
        format!(
            "error: {}: not an MCAP file: it does not begin with the MCAP magic bytes\n",
            p(&text)
        )
    );
    // A valid MCAP file of something else.
    let other = out("other.mcap");
    {
        let file = std::io::BufWriter::new(std::fs::File::create(&other).unwrap());
        let mut w = mcap::Writer::new(file).unwrap();
        let schema = w.add_schema("s", "jsonschema", b"{}").unwrap();
        let channel = w
            .add_channel(schema, "/x", "json", &Default::default())
            .unwrap();
        w.write_to_known_channel(
            &mcap::records::MessageHeader {
                channel_id: channel,
                sequence: 0,
                log_time: 1,
                publish_time: 1,
            },
            b"{}",
        )
        .unwrap();
        w.finish().unwrap();
    }
    let o = itersteer(&["report", p(&other)]);
    assert_eq!(
        String::from_utf8_lossy(&o.stderr),
        format!(
            "error: {}: not an itersteer run: no /robot/pose channel\n",
            p(&other)
        )
    );
    assert!(!other.with_extension("html").exists());
    let mcap = record("worlds/paper_example_1.toml", "ex1_bad_out.mcap", &[]);
    let o = itersteer(&["report", p(&mcap), "--out", p(&out("report.pdf"))]);
    assert_eq!(
        String::from_utf8_lossy(&o.stderr),
        format!(
            "error: {}: the file name must end in .html, .svg or .png\n",
            p(&out("report.pdf"))
        )
    );
}
