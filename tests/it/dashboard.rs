//! `compare --html`: one self-contained page (nothing fetched from
//! anywhere) that headless Chromium renders, with both sides' distributions
//! drawn, a panel per figure that varies, and the runs whose verdict
//! changed linked to their MCAP files.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

use serde_json::Value;

use crate::common::{fresh_dir, itersteer};

const STRONG: &str = "supervisor.gains.k_lateral=4.0";
const WEAK: &str = "supervisor.gains.k_lateral=1.0";

fn p(path: &Path) -> &str {
    path.to_str().unwrap()
}

/// Headless Chromium with `args`, installed first by tests/chromium/setup.sh
/// when missing; the flags keep it off this machine's closed network.
fn chromium(profile: &Path, args: &[&str]) -> Output {
    static READY: OnceLock<()> = OnceLock::new();
    READY.get_or_init(|| {
        let script = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/chromium/setup.sh");
        let o = Command::new("bash").arg(script).output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stdout));
    });
    Command::new("/usr/bin/chromium")
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--hide-scrollbars",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .args(args)
        .output()
        .unwrap()
}

/// A sweep of the noisy world with a strong and a weak lateral gain, every
/// run recorded; and a copy of its results in which one weak-gain run
/// failed, so that a verdict changes.
fn sweep(dir: &Path) -> (PathBuf, String) {
    let out = dir.join("sweep");
    let o = itersteer(&[
        "sweep",
        "worlds/noisy_sensors.toml",
        "--seeds",
        "1..12",
        "--set",
        "supervisor.gains.k_lateral=4.0,1.0",
        "--record",
        "all",
        "--quiet",
        "--out",
        p(&out),
    ]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let mut results: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("results.json")).unwrap()).unwrap();
    let case = results["cases"]
        .as_array_mut()
        .unwrap()
        .iter_mut()
        .find(|c| c["id"].as_str().unwrap().contains("k_lateral=1.0__seed5"))
        .unwrap();
    case["verdict"] = "FAIL".into();
    case["ok"] = false.into();
    let mcap = case["mcap"].as_str().unwrap().to_string();
    let edited = dir.join("edited.json");
    std::fs::write(&edited, serde_json::to_string(&results).unwrap()).unwrap();
    (edited, mcap)
}

#[test]
fn dashboard_is_self_contained_and_renders_both_sides_in_headless_chromium() {
    let dir = fresh_dir("dashboard");
    let (results, mcap) = sweep(&dir);
    let page = dir.join("pages/compare.html");
    std::fs::create_dir_all(page.parent().unwrap()).unwrap();
    let o = itersteer(&[
        "compare",
        p(&results),
        "--base-variant",
        STRONG,
        "--new-variant",
        WEAK,
        "--html",
        p(&page),
    ]);
    // The weak gain regresses cross-track error.
    assert_eq!(
        o.status.code(),
        Some(3),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let html = std::fs::read_to_string(&page).unwrap();
    for external in ["<script", "<link", "src=", "url(", "@import", "@font-face"] {
        assert!(!html.contains(external), "{external}");
    }
    let http: Vec<&str> = html.matches("http").collect();
    let xmlns = html.matches("xmlns=\"http://www.w3.org/2000/svg\"").count();
    assert_eq!(http.len(), xmlns, "only the SVG namespace names a URL");

    let uri = format!("file://{}", page.display());
    let dom = chromium(&dir.join("profile-dom"), &["--dump-dom", &uri]);
    let dom = String::from_utf8(dom.stdout).unwrap();
    let captions = dom.matches("<figcaption>").count();
    assert_eq!(captions, xmlns, "a caption per panel");
    assert!(captions >= 10, "{captions} panels");
    assert!(dom.contains("<span class=\"badge regressed\">regressed</span>cross_track_rms"));
    assert!(
        dom.contains("seed 5: PASS → FAIL"),
        "the changed verdict is listed"
    );

    // The changed run links to its new MCAP file, relative to the page.
    let href = dom
        .split("<a href=\"")
        .skip(1)
        .find(|s| s.contains("\">new MCAP</a>"))
        .map(|s| &s[..s.find('"').unwrap()])
        .expect("a link to the new run's MCAP file");
    assert!(href.starts_with("../sweep/"), "{href}");
    let linked = page.parent().unwrap().join(href);
    assert_eq!(
        std::fs::canonicalize(&linked).unwrap(),
        std::fs::canonicalize(&mcap).unwrap()
    );
    assert!(std::fs::read(&linked)
        .unwrap()
        .starts_with(b"\x89MCAP0\r\n"));

    // Both sides are drawn: pixels of each side's colour in a screenshot.
    let shot = dir.join("compare.png");
    let arg = format!("--screenshot={}", shot.display());
    let o = chromium(
        &dir.join("profile-shot"),
        &["--window-size=1300,1800", &arg, &uri],
    );
    assert!(shot.exists(), "{}", String::from_utf8_lossy(&o.stderr));
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&shot).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut pixels = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut pixels).unwrap();
    assert_eq!((info.width, info.height), (1300, 1800));
    let channels = info.color_type.samples();
    let near = |rgb: [u8; 3]| {
        pixels
            .chunks(channels)
            .filter(|px| (0..3).all(|i| px[i].abs_diff(rgb[i]) <= 24))
            .count()
    };
    let (base, new) = (near([0x3b, 0x6f, 0xb6]), near([0xd9, 0x48, 0x2b]));
    assert!(base > 1000 && new > 1000, "base {base} px, new {new} px");
}

/// Pixels of `shot` within 24 of `rgb` in each channel.
fn pixels_near(shot: &Path, rgb: [u8; 3]) -> usize {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(shot).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut pixels = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut pixels).unwrap();
    let channels = info.color_type.samples();
    pixels
        .chunks(channels)
        .filter(|px| (0..3).all(|i| px[i].abs_diff(rgb[i]) <= 24))
        .count()
}

#[test]
fn search_pages_draw_every_run_and_mark_the_failures_in_headless_chromium() {
    let dir = fresh_dir("search_pages");
    let (falsify_page, risk_page) = (dir.join("falsify.html"), dir.join("risk.html"));
    // The flat-margin world's corner is found at once; a short estimate of
    // the corner world fails often enough to mark.
    let world = "benches/falsification/flat_margin.toml";
    let f = itersteer(&[
        "falsify",
        world,
        "--seed",
        "1",
        "--quiet",
        "--out",
        p(&dir),
        "--html",
        p(&falsify_page),
    ]);
    assert_eq!(
        f.status.code(),
        Some(3),
        "{}",
        String::from_utf8_lossy(&f.stderr)
    );
    let r = itersteer(&[
        "risk",
        "benches/falsification/corner.toml",
        "--budget",
        "200",
        "--quiet",
        "--json",
        p(&dir.join("risk.json")),
        "--html",
        p(&risk_page),
    ]);
    assert_eq!(
        r.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&r.stderr)
    );
    let results: Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("flat_margin.falsify.json")).unwrap(),
    )
    .unwrap();
    let estimate: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("risk.json")).unwrap()).unwrap();
    let pages = [
        (
            &falsify_page,
            results["evaluations"].as_array().unwrap().clone(),
            "margin",
            10,
        ),
        (
            &risk_page,
            estimate["draws"].as_array().unwrap().clone(),
            "failed",
            1,
        ),
    ];
    for (page, runs, key, panels) in pages {
        let html = std::fs::read_to_string(page).unwrap();
        for external in ["<script", "<link", "src=", "url(", "@import", "@font-face"] {
            assert!(!html.contains(external), "{external}");
        }
        let uri = format!("file://{}", page.display());
        let dom = chromium(&dir.join("profile-dom"), &["--dump-dom", &uri]);
        let dom = String::from_utf8(dom.stdout).unwrap();
        let figures = dom.matches("<figcaption>").count();
        assert_eq!(figures, panels, "{}", page.display());
        // Each panel draws every run: a circle per passing run, a cross per
        // failing one (and the shrunk failure's ring on falsify's).
        let failing = runs
            .iter()
            .filter(|e| match key {
                "margin" => e["margin"].as_f64().is_some_and(|m| m < 0.0),
                _ => e["failed"] == true,
            })
            .count();
        assert!(failing > 0);
        let crosses = dom
            .matches("stroke=\"#d62728\" stroke-width=\"1.5\"")
            .count();
        assert_eq!(crosses, failing * panels, "{}", page.display());
        let shot = dir.join("search.png");
        let arg = format!("--screenshot={}", shot.display());
        let o = chromium(
            &dir.join("profile-shot"),
            &["--window-size=1200,1600", &arg, &uri],
        );
        assert!(shot.exists(), "{}", String::from_utf8_lossy(&o.stderr));
        assert!(
            pixels_near(&shot, [0xd6, 0x27, 0x28]) > 50,
            "failures drawn"
        );
        std::fs::remove_file(&shot).unwrap();
    }
}
