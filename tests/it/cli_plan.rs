//! `itersteer plan` as a user runs it: output formats, files, exit codes.

use std::path::PathBuf;
use std::process::{Command, Output};

fn itersteer(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_itersteer"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn stdout(o: &Output) -> String {
    String::from_utf8(o.stdout.clone()).unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8(o.stderr.clone()).unwrap()
}

fn scratch_dir(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

#[test]
fn json_output_has_the_documented_fields_and_profile() {
    let o = itersteer(&["plan", "--example", "1", "--format", "json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let doc: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(doc["format"], "itersteer.plan/1");
    assert_eq!(doc["kf_star"], 538);
    assert_eq!(doc["steps"], 538);
    assert!((doc["tf"].as_f64().unwrap() - 5.38).abs() < 1e-9);
    assert_eq!(doc["lp_solves"], 0);
    assert_eq!(doc["certificates"], 1);
    assert_eq!(doc["kf_star_by"], "certificate");
    assert_eq!(doc["kf_star_minus_one_by"], "lower_bound");
    assert_eq!(doc["settings"]["method"], "certified");
    assert_eq!(doc["proposition1"]["holds"], true);
    assert!(doc["recovery"].is_null());
    assert_eq!(doc["search"]["minimality"], "below_lower_bound");
    assert_eq!(doc["search"]["guess_source"], "lower_bound");
    assert!(doc["solve_time_s"].as_f64().unwrap() > 0.0);
    let cont = doc["extremes"]["continuous"]["v_max"].as_f64().unwrap();
    let sampled = doc["extremes"]["sampled"]["v_max"].as_f64().unwrap();
    assert!(cont >= sampled && cont <= 0.65 + 0.5 * 1e-4 / 8.0 + 1e-6);
    for column in ["t", "s", "v", "a", "j"] {
        assert_eq!(
            doc["profile"][column].as_array().unwrap().len(),
            539,
            "{column}"
        );
    }
    let s = doc["profile"]["s"].as_array().unwrap();
    assert!((s[538].as_f64().unwrap() - 2.0).abs() < 1e-6);
}

#[test]
fn lp_method_decides_both_horizons_with_the_lp() {
    let o = itersteer(&[
        "plan",
        "--example",
        "1",
        "--method",
        "lp",
        "--format",
        "json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let doc: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(doc["kf_star"], 538);
    // The two of the search and the one that smooths the jerk.
    assert_eq!(doc["lp_solves"], 3);
    assert_eq!(doc["search"]["smoothing"]["kf"], 538);
    assert_eq!(doc["search"]["smoothing"]["feasible"], true);
    assert_eq!(doc["certificates"], 0);
    assert_eq!(doc["kf_star_by"], "lp");
    assert_eq!(doc["kf_star_minus_one_by"], "lp");
    assert_eq!(doc["search"]["guess_source"], "continuous_time");
}

#[test]
fn no_smoothing_keeps_the_lp_sequence() {
    let args = ["plan", "--example", "1", "--method", "lp", "--no-smoothing"];
    let o = itersteer(&[&args[..], &["--format", "json"]].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    let doc: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(doc["lp_solves"], 2);
    assert!(doc["search"]["smoothing"].is_null());
    let table = stdout(&itersteer(&args));
    assert!(!table.contains("smoothing"), "{table}");
    let smoothed = stdout(&itersteer(&args[..5]));
    assert!(
        smoothed.contains(
            "  smoothing          least total variation of the jerk: one of the LP solves, kept"
        ),
        "{smoothed}"
    );
}

#[test]
fn table_says_what_decided_kf_star_and_the_step_below() {
    let o = itersteer(&["plan", "--example", "1"]);
    let text = stdout(&o);
    assert!(
        text.contains(
            "decided by         kf* feasible: certificate; kf*-1 infeasible: lower_bound"
        ),
        "{text}"
    );
    assert!(text.contains("LP solves          0 ("), "{text}");
}

#[test]
fn same_request_gives_identical_json_apart_from_solve_time() {
    let run = || {
        let o = itersteer(&["plan", "--example", "3", "--format", "json"]);
        let mut doc: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
        doc.as_object_mut().unwrap().remove("solve_time_s");
        serde_json::to_string(&doc).unwrap()
    };
    assert_eq!(run(), run());
}

#[test]
fn csv_output_is_the_profile_with_the_table_on_stderr() {
    let o = itersteer(&[
        "plan", "--start", "0,0,0", "--goal", "2,1,0.25", "--v-max", "1.5", "--a-max", "0.6",
        "--j-max", "0.5", "--ts", "0.01", "--format", "csv",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("t,s,v,a,j"));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 351);
    let last = rows.last().unwrap();
    assert!(
        (last[1] - 2.0).abs() < 1e-6
            && (last[2] - 1.0).abs() < 1e-6
            && (last[3] - 0.25).abs() < 1e-6
    );
    assert!(stderr(&o).contains("kf*                350 steps"));
}

#[test]
fn table_reports_recovery_and_proposition_one() {
    let o = itersteer(&[
        "plan",
        "--start",
        "0,0.9,0.5",
        "--goal",
        "3,0,0",
        "--v-max",
        "1",
        "--a-max",
        "1",
        "--j-max",
        "1",
        "--ts",
        "0.01",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(
        text.contains("Proposition 1      fails (14): v0 + a0^2/(2 j_max) = 1.025 against bound 1"),
        "{text}"
    );
    assert!(text.contains("recovery           "), "{text}");
    assert!(
        text.contains("after (14); excess: v 2.500e-2 above v_max"),
        "{text}"
    );
}

#[test]
fn out_file_is_written_and_its_directory_created() {
    let dir = scratch_dir("plan_out");
    let path = dir.join("nested/plan.json");
    let o = itersteer(&[
        "plan",
        "--example",
        "2",
        "--format",
        "json",
        "--out",
        path.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    assert_eq!(doc["kf_star"], 350);
    let leftovers: Vec<_> = std::fs::read_dir(path.parent().unwrap()).unwrap().collect();
    assert_eq!(leftovers.len(), 1, "only the output file remains");
}

#[test]
fn planning_error_exits_1_with_the_message_and_writes_no_file() {
    let dir = scratch_dir("plan_error");
    let path = dir.join("plan.json");
    let o = itersteer(&[
        "plan",
        "--example",
        "1",
        "--v-max",
        "-1",
        "--format",
        "json",
        "--out",
        path.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(
        stderr(&o),
        "error: invalid limits.v_max = -1: must be positive\n"
    );
    assert!(!path.exists());
    assert!(!dir.exists(), "nothing is created for a refused request");
}

#[test]
fn nan_in_a_state_is_named() {
    let o = itersteer(&[
        "plan", "--start", "0,nan,0", "--goal", "1,0,0", "--v-max", "1", "--a-max", "1", "--j-max",
        "1", "--ts", "0.01",
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(
        stderr(&o),
        "error: invalid start.v = NaN: must be a finite number\n"
    );
}

#[test]
fn missing_problem_data_is_named() {
    let o = itersteer(&["plan", "--goal", "1,0,0"]);
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(
        stderr(&o),
        "error: missing --start S,V,A (or give --example 1|2|3)\n"
    );
}

#[test]
fn malformed_state_is_a_usage_error() {
    let o = itersteer(&["plan", "--example", "1", "--start", "1,2"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("expected three comma-separated numbers S,V,A, got '1,2'"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn negative_values_are_accepted() {
    let o = itersteer(&[
        "plan",
        "--example",
        "1",
        "--start",
        "-1,0,0",
        "--a-min",
        "-0.8",
        "--format",
        "json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let doc: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(doc["request"]["start"]["s"], -1.0);
    assert_eq!(doc["request"]["limits"]["a_min"], -0.8);
}

#[test]
fn step_gap_says_kf_star_minus_one_is_not_proved() {
    // The long-cruise replan of tests/it/step_gap.rs.
    let args = [
        "plan",
        "--start",
        "16.934292039383784,0.7688211379197117,0.2274954273268902",
        "--goal",
        "48.771917798191545,0,0",
        "--v-max",
        "0.8",
        "--v-min",
        "0",
        "--a-max",
        "0.45",
        "--j-max",
        "0.9",
        "--ts",
        "0.02",
        "--continuous-limit",
    ];
    let exact = stdout(&itersteer(&args));
    assert!(
        exact.contains("decided by         kf* feasible: certificate; kf*-1 infeasible: lp"),
        "{exact}"
    );
    let gapped = itersteer(&[&args[..], &["--step-gap", "1"]].concat());
    assert!(gapped.status.success(), "{}", stderr(&gapped));
    let table = stdout(&gapped);
    assert!(
        table.contains(
            "decided by         kf* feasible: certificate; kf*-1 infeasible: not proved (within the step gap of the lower bound 2047)"
        ),
        "{table}"
    );
    assert!(table.contains("  LP solves          0 "), "{table}");
}

/// Every sample of a road plan's JSON profile is under `cap` at its arc
/// length.
fn assert_profile_under(doc: &serde_json::Value, cap: impl Fn(f64) -> f64) {
    let (s, v) = (
        doc["profile"]["s"].as_array().unwrap(),
        doc["profile"]["v"].as_array().unwrap(),
    );
    for (s, v) in s.iter().zip(v) {
        let (s, v) = (s.as_f64().unwrap(), v.as_f64().unwrap());
        assert!(v <= cap(s) + 1e-9, "v {v} at s {s}");
    }
}

const ROAD: [&str; 14] = [
    "plan",
    "--start",
    "0,0,0",
    "--goal",
    "7,0,0",
    "--v-max",
    "0.8",
    "--v-min",
    "0",
    "--a-max",
    "0.45",
    "--j-max",
    "0.9",
    "--continuous-limit",
];

#[test]
fn cap_file_plans_under_the_cap_and_reports_its_legs() {
    let dir = scratch_dir("cap_file");
    std::fs::create_dir_all(&dir).unwrap();
    let caps = dir.join("caps.csv");
    std::fs::write(&caps, "s,v_cap\n0,0.8\n3,0.3  # a tight bend\n4.2,0.8\n").unwrap();
    let mut args = ROAD.to_vec();
    args.extend([
        "--ts",
        "0.02",
        "--format",
        "json",
        "--cap-file",
        caps.to_str().unwrap(),
    ]);
    let o = itersteer(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let doc: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(doc["format"], "itersteer.road/1");
    let legs = doc["legs"].as_array().unwrap();
    assert_eq!(legs.len(), 3);
    assert_eq!(legs[1]["v_cap"], 0.3);
    assert!(doc["cap_excess"].as_f64().unwrap() <= 1e-9);
    // Every sample of the profile keeps the cap of its arc length.
    assert_profile_under(&doc, |s| if (3.0..4.2).contains(&s) { 0.3 } else { 0.8 });
    let steps: u64 = legs.iter().map(|l| l["steps"].as_u64().unwrap()).sum();
    assert_eq!(doc["steps"].as_u64().unwrap(), steps);
}

#[test]
fn finely_sampled_cap_file_plans_few_legs_that_dip_with_the_cap() {
    // A bend every 4 m, its cap sampled every centimetre: rounded into
    // pieces, joined into legs of varying cap, each sample under the file's
    // own cap.
    let dir = scratch_dir("fine_cap_file");
    std::fs::create_dir_all(&dir).unwrap();
    let caps = dir.join("bends.csv");
    let cap = |s: f64| {
        let dip = |x: f64| 0.8 - 0.3 * (-(s - x).powi(2) / 0.18).exp();
        dip(3.0).min(dip(7.0))
    };
    let mut text = String::from("s,v_cap\n");
    for i in 0..1200 {
        let s = f64::from(i) * 0.01;
        text.push_str(&format!("{s},{}\n", cap(s).min(cap(s + 0.01))));
    }
    std::fs::write(&caps, text).unwrap();
    let o = itersteer(&[
        "plan",
        "--start",
        "0,0,0",
        "--goal",
        "12,0,0",
        "--v-max",
        "0.8",
        "--a-max",
        "0.5",
        "--j-max",
        "1",
        "--ts",
        "0.02",
        "--format",
        "json",
        "--cap-file",
        caps.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let doc: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    let legs = doc["legs"].as_array().unwrap();
    assert!(legs.len() < 10, "{} legs", legs.len());
    assert!(legs.iter().any(|l| l["cap"] == "varying"), "{legs:?}");
    assert!(doc["cap_excess"].as_f64().unwrap() <= 1e-9);
    // Faster than one leg under the lowest cap, 0.5 m/s over 12 m.
    assert!(doc["tf"].as_f64().unwrap() < 12.0 / 0.5);
    assert_profile_under(&doc, |s| {
        let row = (s / 0.01).floor() * 0.01;
        cap(row).min(cap(row + 0.01))
    });
}

#[test]
fn malformed_cap_files_are_refused_with_their_line() {
    let dir = scratch_dir("bad_cap_file");
    std::fs::create_dir_all(&dir).unwrap();
    let caps = dir.join("caps.csv");
    let refuse = |text: &str| {
        std::fs::write(&caps, text).unwrap();
        let mut args = ROAD.to_vec();
        args.extend(["--ts", "0.02", "--cap-file", caps.to_str().unwrap()]);
        let o = itersteer(&args);
        assert_eq!(o.status.code(), Some(1));
        stderr(&o).replace(caps.to_str().unwrap(), "FILE")
    };
    assert_eq!(
        refuse("0,0.8\n3,x\n"),
        "error: FILE line 2: expected two numbers `s,v_cap`, found `3,x`\n"
    );
    assert_eq!(
        refuse("# caps\n0,0.8\n3,-1\n"),
        "error: FILE line 3: invalid caps[1].v_cap = -1: must be a positive speed\n"
    );
    assert_eq!(
        refuse("s,v_cap\n2,0.5\n1,0.4\n"),
        "error: FILE line 3: invalid caps[1].s = 1: must be above the previous step's s = 2\n"
    );
    assert_eq!(refuse("s,v_cap\n"), "error: FILE: no `s,v_cap` rows\n");
}
