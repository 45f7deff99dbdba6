//! One verdict per run: the sweep's `results.json`, its JUnit, each run's
//! MCAP metadata, the HTML report of that recording and `itersteer run`'s
//! exit code all say the same thing, for a pass, a failure and an
//! expected failure.

use std::collections::BTreeMap;
use std::path::Path;

use crate::common::{fresh_dir, itersteer};

/// The `summary` metadata record of a recording.
fn summary_metadata(path: &Path) -> BTreeMap<String, String> {
    let bytes = std::fs::read(path).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    summary
        .metadata_indexes
        .iter()
        .map(|i| mcap::read::metadata(&bytes, i).unwrap())
        .find(|m| m.name == "summary")
        .expect("summary metadata")
        .metadata
}

/// The `verdict` property of each JUnit testcase, by its name.
fn junit_verdicts(xml: &str) -> BTreeMap<String, String> {
    use quick_xml::events::Event;
    let mut reader = quick_xml::Reader::from_str(xml);
    let (mut out, mut case) = (BTreeMap::new(), String::new());
    let attr = |e: &quick_xml::events::BytesStart, name: &str| {
        e.attributes()
            .map(|a| a.unwrap())
            .find(|a| a.key.as_ref() == name.as_bytes())
            .map(|a| String::from_utf8(a.value.to_vec()).unwrap())
    };
    loop {
        match reader.read_event().unwrap() {
            Event::Start(e) if e.name().as_ref() == b"testcase" => {
                case = attr(&e, "name").unwrap();
            }
            Event::Empty(e)
                if e.name().as_ref() == b"property"
                    && attr(&e, "name").as_deref() == Some("verdict") =>
            {
                out.insert(case.clone(), attr(&e, "value").unwrap());
            }
            Event::Eof => break,
            _ => {}
        }
    }
    out
}

/// The verdict cell of an HTML report: its class and its text.
fn report_verdict(page: &str) -> (String, String) {
    let cell = &page[page.find("<td id=\"verdict\" class=\"").unwrap() + 24..];
    let (class, rest) = cell.split_once("\">").unwrap();
    let text = &rest[..rest.find("</td>").unwrap()];
    (class.to_string(), text.to_string())
}

#[test]
fn every_output_of_a_sweep_gives_each_run_the_same_verdict() {
    let out = fresh_dir("verdicts");
    let junit = out.join("junit.xml");
    let s = |p: &Path| p.to_str().unwrap().to_string();
    // A pass, a failure (no run on ice tracks its path within a
    // micrometre) and an expected failure (the wall).
    let o = itersteer(&[
        "sweep",
        "worlds/low_friction_curve.toml",
        "worlds/wall_across_path.toml",
        "--set",
        "criteria.max_cross_track_error=0.5,0.000001",
        "--record",
        "all",
        "--quiet",
        "--out",
        &s(&out),
        "--junit",
        &s(&junit),
    ]);
    assert_eq!(o.status.code(), Some(3), "the failure makes the exit 3");
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("results.json")).unwrap()).unwrap();
    let junit = junit_verdicts(&std::fs::read_to_string(&junit).unwrap());
    let mut seen = Vec::new();
    for case in doc["cases"].as_array().unwrap() {
        let id = case["id"].as_str().unwrap();
        let verdict = case["verdict"].as_str().unwrap();
        seen.push((
            id.split("__").next().unwrap().to_string(),
            verdict.to_string(),
        ));
        let as_expected = matches!(verdict, "PASS" | "EXPECTED_FAIL");
        assert_eq!(case["ok"], as_expected, "{id}");
        assert_eq!(junit[id], verdict, "{id}: JUnit");
        let mcap = out.join(format!("{id}.mcap"));
        assert_eq!(summary_metadata(&mcap)["verdict"], verdict, "{id}: MCAP");
        let report = itersteer(&["report", &s(&mcap)]);
        assert_eq!(report.status.code(), Some(0), "{id}: report");
        let page = std::fs::read_to_string(mcap.with_extension("html")).unwrap();
        let class = if as_expected { "pass" } else { "fail" };
        assert_eq!(
            report_verdict(&page),
            (class.to_string(), verdict.to_string()),
            "{id}: HTML"
        );
    }
    let seen: Vec<(&str, &str)> = seen.iter().map(|(w, v)| (w.as_str(), v.as_str())).collect();
    assert_eq!(
        seen,
        [
            ("low_friction_curve", "PASS"),
            ("low_friction_curve", "FAIL"),
            // It stops at the wall: on its path to the micrometre.
            ("wall_across_path", "EXPECTED_FAIL"),
            ("wall_across_path", "EXPECTED_FAIL"),
        ]
    );
}

#[test]
fn run_exits_0_for_an_expected_failure_and_says_so() {
    let o = itersteer(&["run", "worlds/wall_across_path.toml", "--quiet"]);
    assert_eq!(
        String::from_utf8(o.stdout).unwrap(),
        "worlds/wall_across_path.toml: EXPECTED_FAIL\n"
    );
    assert_eq!(o.status.code(), Some(0));
}

#[test]
fn run_exits_3_when_the_failures_are_not_the_expected_ones() {
    // Unchecked, the collision cannot fail: one expected failure is missing.
    let o = itersteer(&[
        "run",
        "worlds/wall_across_path.toml",
        "--set",
        "criteria.no_collision=false",
        "--quiet",
    ]);
    assert_eq!(
        String::from_utf8(o.stdout).unwrap(),
        "worlds/wall_across_path.toml (with --set criteria.no_collision=false): FAIL\n"
    );
    assert_eq!(o.status.code(), Some(3));
}
