//! `itersteer sweep` and `merge`: the combinations, deterministic disjoint
//! shards whose merge equals the unsharded sweep, `--set` validated like the
//! file, JUnit that CI systems read, and kept MCAP files of failed runs.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use itersteer::scenario::sweep::{parse_seeds, parse_set, Shard, Sweep};

fn itersteer(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_itersteer"))
        .args(args)
        .output()
        .unwrap()
}

fn dir(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("sweep")
        .join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn p(path: &Path) -> &str {
    path.to_str().unwrap()
}

#[test]
fn cases_run_every_world_set_combination_and_seed_in_a_fixed_order() {
    let files = [
        PathBuf::from("worlds/paper_example_1.toml"),
        PathBuf::from("worlds/s_curve.toml"),
    ];
    let sets = [
        parse_set("supervisor.replan_period=0.1,0.5").unwrap(),
        parse_set("criteria.max_recoveries=1,2,3").unwrap(),
    ];
    let seeds = parse_seeds("4..5").unwrap();
    let sweep = Sweep::new(&files, &sets, Some(&seeds)).unwrap();
    assert_eq!(sweep.cases.len(), 2 * 2 * 3 * 2);
    assert_eq!(sweep.worlds.len(), 2 * 2 * 3);
    let ids: BTreeSet<&str> = sweep.cases.iter().map(|c| c.id.as_str()).collect();
    assert_eq!(ids.len(), sweep.cases.len(), "ids are unique");
    assert_eq!(
        sweep.cases[0].id,
        "paper_example_1__supervisor.replan_period=0.1__criteria.max_recoveries=1__seed4"
    );
    assert_eq!(
        sweep.cases[7].id,
        "paper_example_1__supervisor.replan_period=0.5__criteria.max_recoveries=1__seed5"
    );
    for (i, c) in sweep.cases.iter().enumerate() {
        assert_eq!(c.index, i);
        let w = &sweep.worlds[c.variant];
        let period: f64 = c.overrides[0].split('=').nth(1).unwrap().parse().unwrap();
        assert_eq!(w.spec.supervisor.replan_period, period);
        let recoveries: u32 = c.overrides[1].split('=').nth(1).unwrap().parse().unwrap();
        assert_eq!(w.spec.criteria.max_recoveries, Some(recoveries));
    }
}

#[test]
fn shards_are_disjoint_and_together_make_the_whole_sweep() {
    let files = [PathBuf::from("worlds/corridor.toml")];
    let sets = [parse_set("supervisor.replan_period=0.1,0.2,0.5").unwrap()];
    let seeds = parse_seeds("1..7").unwrap();
    let sweep = Sweep::new(&files, &sets, Some(&seeds)).unwrap();
    for n in 1..=8 {
        let mut seen = vec![0; sweep.cases.len()];
        for k in 1..=n {
            let shard = Shard::parse(&format!("{k}/{n}")).unwrap();
            for c in sweep.cases.iter().filter(|c| shard.holds(c.index)) {
                seen[c.index] += 1;
            }
        }
        assert!(seen.iter().all(|&s| s == 1), "n = {n}: {seen:?}");
    }
}

#[test]
fn bad_shard_seeds_and_set_values_are_refused() {
    let err = |r: Result<(), itersteer::scenario::sweep::SweepError>| r.unwrap_err().to_string();
    assert_eq!(
        err(Shard::parse("3/2").map(|_| ())),
        "--shard 3/2: needs 1 <= K <= N"
    );
    assert_eq!(
        err(Shard::parse("two").map(|_| ())),
        "--shard two: is not K/N"
    );
    assert_eq!(
        err(parse_seeds("5..2").map(|_| ())),
        "--seeds 5..2: the range is empty"
    );
    assert_eq!(
        err(parse_seeds("1,x").map(|_| ())),
        "--seeds 1,x: `x` is not a whole number"
    );
    assert_eq!(
        err(parse_set("supervisor.ts").map(|_| ())),
        "--set supervisor.ts: `supervisor.ts` is not FIELD=VALUE"
    );
    assert_eq!(
        err(parse_set("supervisor.ts=0.02,").map(|_| ())),
        "--set supervisor.ts=0.02,: has an empty value"
    );
    assert_eq!(
        parse_set("path.waypoints=[[0, 0], [1, 0]],[[0, 0], [2, 0]]")
            .unwrap()
            .1,
        ["[[0, 0], [1, 0]]", "[[0, 0], [2, 0]]"]
    );
}

#[test]
fn set_value_is_validated_like_the_file() {
    let o = itersteer(&[
        "sweep",
        "worlds/s_curve.toml",
        "--set",
        "supervisor.replan_period=0.2,-1",
        "--out",
        p(&dir("invalid")),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(
        String::from_utf8_lossy(&o.stderr),
        "error: worlds/s_curve.toml (with --set supervisor.replan_period=-1):32: supervisor.replan_period = -1: must be positive\n"
    );
    assert!(
        !dir("invalid").join("results.json").exists(),
        "nothing runs when one combination is invalid"
    );
}

fn sweep_json(extra: &[&str], out: &Path) -> String {
    let mut args = vec![
        "sweep",
        "worlds/paper_example_1.toml",
        "worlds/paper_example_3.toml",
        "--seeds",
        "1..2",
        "--set",
        "supervisor.replan_period=0.2,0.4",
        "--record",
        "none",
        "--quiet",
        "--out",
        p(out),
    ];
    args.extend(extra);
    let o = itersteer(&args);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    std::fs::read_to_string(out.join("results.json")).unwrap()
}

#[test]
fn merged_shards_equal_the_unsharded_sweep() {
    let whole = dir("whole");
    let whole_junit = whole.join("junit.xml");
    let unsharded = sweep_json(&["--junit", p(&whole_junit), "--jobs", "1"], &whole);
    let doc: serde_json::Value = serde_json::from_str(&unsharded).unwrap();
    assert_eq!(doc["total_cases"], 8);
    let mut shard_dirs = Vec::new();
    for k in 1..=3 {
        let d = dir(&format!("shard{k}"));
        let shard = format!("{k}/3");
        let text = sweep_json(&["--shard", &shard, "--jobs", "2"], &d);
        let doc: serde_json::Value = serde_json::from_str(&text).unwrap();
        let indexes: Vec<u64> = doc["cases"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| c["index"].as_u64().unwrap())
            .collect();
        assert!(indexes.iter().all(|i| i % 3 == k - 1), "{indexes:?}");
        shard_dirs.push(d);
    }
    let merged = dir("merged");
    let mut args = vec!["merge".to_string()];
    // Any order: merge sorts by case index.
    for d in shard_dirs.iter().rev() {
        args.push(p(d).to_string());
    }
    args.extend([
        "--json".to_string(),
        p(&merged.join("all.json")).to_string(),
        "--junit".to_string(),
        p(&merged.join("all.xml")).to_string(),
    ]);
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let o = itersteer(&args);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    // Deterministic results: the merged files equal the unsharded ones.
    assert_eq!(
        std::fs::read_to_string(merged.join("all.json")).unwrap(),
        unsharded
    );
    assert_eq!(
        std::fs::read_to_string(merged.join("all.xml")).unwrap(),
        std::fs::read_to_string(&whole_junit).unwrap()
    );

    // A missing shard and a shard given twice are refused.
    let o = itersteer(&["merge", p(&shard_dirs[0]), p(&shard_dirs[2])]);
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(
        String::from_utf8_lossy(&o.stderr),
        "error: the results hold 5 of 8 cases; missing shards: 2/3\n"
    );
    let o = itersteer(&["merge", p(&shard_dirs[0]), p(&shard_dirs[0])]);
    assert_eq!(
        String::from_utf8_lossy(&o.stderr),
        "error: case 0 (paper_example_1__supervisor.replan_period=0.2__seed1) appears in more than one results file\n"
    );
}

/// `(testcase name, failure message)` of every testcase in a JUnit file.
fn junit_cases(xml: &str) -> Vec<(String, Option<String>)> {
    use quick_xml::events::Event;
    let mut reader = quick_xml::Reader::from_str(xml);
    let mut out: Vec<(String, Option<String>)> = Vec::new();
    let attr = |e: &quick_xml::events::BytesStart, name: &str| {
        e.attributes()
            .map(|a| a.unwrap())
            .find(|a| a.key.as_ref() == name.as_bytes())
            .map(|a| {
                a.normalized_value(quick_xml::XmlVersion::Explicit1_0)
                    .unwrap()
                    .to_string()
            })
    };
    loop {
        match reader.read_event().unwrap() {
            Event::Start(e) | Event::Empty(e) if e.name().as_ref() == b"testcase" => {
                out.push((attr(&e, "name").unwrap(), None));
            }
            Event::Start(e) | Event::Empty(e) if e.name().as_ref() == b"failure" => {
                out.last_mut().unwrap().1 = attr(&e, "message");
            }
            Event::Eof => break,
            _ => {}
        }
    }
    out
}

#[test]
fn failed_run_keeps_its_mcap_and_carries_its_checks_in_junit() {
    let out = dir("failing");
    let junit = out.join("junit.xml");
    let o = itersteer(&[
        "sweep",
        "worlds/paper_example_2.toml",
        "--set",
        "criteria.max_time_over_first_plan=-0.5,0.5",
        "--quiet",
        "--out",
        p(&out),
        "--junit",
        p(&junit),
    ]);
    // The negative margin is refused by validation.
    assert_eq!(o.status.code(), Some(1));
    let o = itersteer(&[
        "sweep",
        "worlds/low_friction_curve.toml",
        "--set",
        "criteria.max_cross_track_error=0.000001,0.5",
        "--quiet",
        "--out",
        p(&out),
        "--junit",
        p(&junit),
    ]);
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("results.json")).unwrap()).unwrap();
    let cases = doc["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 2);
    let xml = std::fs::read_to_string(&junit).unwrap();
    let junit = junit_cases(&xml);
    assert_eq!(junit.len(), 2);
    for (case, (name, failure)) in cases.iter().zip(&junit) {
        assert_eq!(case["id"].as_str().unwrap(), name);
        let mcap = out.join(format!("{name}.mcap"));
        if case["ok"] == true {
            assert!(failure.is_none());
            assert!(!mcap.exists(), "a passing run keeps no file");
            assert!(case["mcap"].is_null());
        } else {
            let failed: Vec<&str> = case["failed_checks"]
                .as_array()
                .unwrap()
                .iter()
                .map(|c| c.as_str().unwrap())
                .collect();
            assert_eq!(
                failure.as_deref(),
                Some(format!("failed checks: {}", failed.join(", ")).as_str())
            );
            assert!(mcap.exists(), "{} kept", mcap.display());
            assert_eq!(case["mcap"], p(&mcap));
        }
    }
    // No run tracks its path within a micrometre, and every one within
    // half a metre; one failure makes the exit 3.
    assert_eq!(cases[0]["verdict"], "FAIL");
    assert_eq!(cases[0]["failed_checks"][0], "max_cross_track_error");
    assert_eq!(cases[1]["verdict"], "PASS");
    assert_eq!(o.status.code(), Some(3));
}

#[test]
fn interrupted_sweep_reports_what_ran_and_starts_nothing_more() {
    let out = dir("interrupted");
    let child = Command::new(env!("CARGO_BIN_EXE_itersteer"))
        .args([
            "sweep",
            "worlds/figure_eight.toml",
            "--seeds",
            "1..20",
            "--jobs",
            "1",
            "--record",
            "none",
            "--quiet",
            "--out",
            p(&out),
        ])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Each 74 s figure-eight run takes seconds; stop during the first.
    std::thread::sleep(std::time::Duration::from_millis(1500));
    let kill = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let o = child.wait_with_output().unwrap();
    assert_eq!(
        o.status.code(),
        Some(130),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("results.json")).unwrap()).unwrap();
    let cases = doc["cases"].as_array().unwrap();
    assert!(
        !cases.is_empty() && cases.len() < 20,
        "{} cases",
        cases.len()
    );
    assert_eq!(cases.last().unwrap()["verdict"], "INTERRUPTED");
    assert_eq!(doc["total_cases"], 20);
}
