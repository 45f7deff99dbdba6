//! `itersteer run --live`: the run served over the Foxglove WebSocket
//! protocol while it runs, checked by two independent clients
//! (`tests/python/live_client.py`: Python `websockets` and Foxglove's MCAP
//! decoders, pinned in `tests/python/requirements.txt`; and
//! `tests/node/live_client.js`: Foxglove's own `@foxglove/ws-protocol`
//! client, pinned in `tests/node/package-lock.json`, under each of the
//! protocol's names), and its refusals.

use crate::common;

use std::collections::BTreeMap;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use common::python::venv_python;
use serde_json::Value;

const WORLD: &str = "worlds/paper_example_2.toml";

pub(crate) fn world() -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join(WORLD)
        .to_string_lossy()
        .into_owned()
}

/// A running `itersteer run --live` (port chosen by the system, waiting
/// for a viewer, recording to `out`), with its standard error kept open
/// (a closed pipe would fail its later lines), and the address it serves.
type Serving = (std::process::Child, BufReader<std::process::ChildStderr>);

fn serve(out: &Path, rate: &str) -> (Serving, String) {
    serve_with(out, rate, &[])
}

/// [`serve`] with more arguments to `run`.
fn serve_with(out: &Path, rate: &str, more: &[&str]) -> (Serving, String) {
    let mut run = Command::new(env!("CARGO_BIN_EXE_itersteer"))
        .args([
            "run",
            &world(),
            "--live=127.0.0.1:0",
            "--wait",
            "--rate",
            rate,
        ])
        .args(["--quiet", "--out", out.to_str().unwrap()])
        .args(more)
        .stderr(Stdio::piped())
        .stdout(Stdio::null())
        .spawn()
        .unwrap();
    let mut stderr = BufReader::new(run.stderr.take().unwrap());
    let mut line = String::new();
    let url = loop {
        line.clear();
        assert!(stderr.read_line(&mut line).unwrap() > 0, "no address line");
        if let Some(rest) = line.split("serving live at ").nth(1) {
            break rest.split_whitespace().next().unwrap().to_string();
        }
    };
    ((run, stderr), url)
}

/// The client's JSON findings, after it succeeded; and the run's exit code.
fn watched((mut run, _stderr): Serving, client: std::process::Output) -> (Value, Option<i32>) {
    assert!(
        client.status.success(),
        "{}",
        String::from_utf8_lossy(&client.stderr)
    );
    let status = run.wait().unwrap();
    (
        serde_json::from_slice(&client.stdout).unwrap(),
        status.code(),
    )
}

/// Serves the world live and watches it with the Python client for
/// `expected` messages.
fn serve_and_watch(out: &Path, rate: &str, expected: u64) -> (Value, Option<i32>) {
    let (run, url) = serve(out, rate);
    let client = Command::new(venv_python())
        .arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/python/live_client.py"))
        .args([url.as_str(), &expected.to_string(), "60"])
        .output()
        .unwrap();
    watched(run, client)
}

/// The Node client's modules, installed on first use
/// (`tests/node/setup.sh` does nothing when they are there).
fn node_modules() -> PathBuf {
    static DIR: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    DIR.get_or_init(|| {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
            .parent()
            .unwrap()
            .join("node-client");
        let o = Command::new("bash")
            .arg(root.join("tests/node/setup.sh"))
            .arg(&dir)
            .output()
            .expect("bash runs");
        assert!(
            o.status.success(),
            "tests/node/setup.sh failed: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        dir.join("node_modules")
    })
    .clone()
}

/// Serves the world live and watches it with Foxglove's own client,
/// offering `subprotocol`.
fn serve_and_watch_with_foxglove_client(
    out: &Path,
    subprotocol: &str,
    expected: u64,
) -> (Value, Option<i32>) {
    watch_with_foxglove_client(serve(out, "8"), subprotocol, expected)
}

/// Foxglove's client on the served run `served`.
fn watch_with_foxglove_client(
    (run, url): (Serving, String),
    subprotocol: &str,
    expected: u64,
) -> (Value, Option<i32>) {
    let modules = node_modules();
    let client = Command::new("node")
        .arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/node/live_client.js"))
        .args([url.as_str(), subprotocol, &expected.to_string(), "60"])
        .env("NODE_PATH", modules)
        .output()
        .unwrap();
    watched(run, client)
}

/// Messages per topic in a client's findings.
fn served(topics: &serde_json::Map<String, Value>) -> BTreeMap<String, u64> {
    topics
        .iter()
        .map(|(t, v)| (t.clone(), v["messages"].as_u64().unwrap()))
        .collect()
}

/// The client decoded the first `/state` the file holds, and the live
/// recording is byte-identical to the unserved one.
fn assert_decoded_and_unchanged(findings: &Value, reference: &Path, live: &Path) {
    let log = itersteer::record::read::read(&std::fs::read(reference).unwrap()).unwrap();
    let first = &findings["first_state"];
    assert_eq!(
        first["v_reference"].as_f64(),
        Some(log.states[0].v[2]),
        "{first}"
    );
    assert_eq!(
        first["j_reference"].as_f64(),
        Some(log.states[0].j[2]),
        "{first}"
    );
    assert_eq!(
        std::fs::read(live).unwrap(),
        std::fs::read(reference).unwrap()
    );
}

pub(crate) fn reference(dir: &Path) -> PathBuf {
    let path = dir.join("reference.mcap");
    let o = common::itersteer(&["run", &world(), "--quiet", "--out", path.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0));
    path
}

#[test]
fn live_run_serves_every_recorded_message_in_time_order_and_records_the_same_file() {
    let dir = common::fresh_dir("live_serves");
    let reference = reference(&dir);
    let expected = common::message_counts(&reference);
    let total: u64 = expected.values().sum();
    let live = dir.join("live.mcap");
    let (findings, code) = serve_and_watch(&live, "8", total);
    assert_eq!(code, Some(0));
    assert_eq!(findings["received"], total);
    assert_eq!(findings["arrival_in_log_time_order"], true);
    assert!(findings["time_broadcasts"].as_u64().unwrap() > 0);
    let topics = findings["topics"].as_object().unwrap();
    let served = served(topics);
    assert_eq!(served, expected, "messages per channel");
    for (topic, v) in topics {
        assert_eq!(v["log_times_sorted"], true, "{topic}");
    }
    assert_eq!(topics["/state"]["schema"], "robotstate.RobotState");
    assert_eq!(topics["/signals/v"]["encoding"], "cdr");
    // The client decoded with the advertised schemas what the file holds.
    assert_decoded_and_unchanged(&findings, &reference, &live);
}

#[test]
fn foxglove_ws_protocol_client_connects_under_every_name_of_the_protocol() {
    let dir = common::fresh_dir("live_ws_protocol");
    let reference = reference(&dir);
    let expected = common::message_counts(&reference);
    let total: u64 = expected.values().sum();
    for subprotocol in ["foxglove.websocket.v1", "foxglove.sdk.v1"] {
        let live = dir.join(format!("{subprotocol}.mcap"));
        let (findings, code) = serve_and_watch_with_foxglove_client(&live, subprotocol, total);
        assert_eq!(code, Some(0), "{subprotocol}");
        assert_eq!(findings["protocol"], subprotocol);
        assert_eq!(findings["errors"], serde_json::json!([]), "{subprotocol}");
        assert_eq!(
            findings["advertised"],
            expected.len() as u64,
            "{subprotocol}"
        );
        let topics = findings["topics"].as_object().unwrap();
        let served = served(topics);
        assert_eq!(served, expected, "{subprotocol}: messages per channel");
        for (topic, v) in topics {
            assert_eq!(v["decoded"], v["messages"], "{subprotocol} {topic}");
        }
        assert!(findings["time_broadcasts"].as_u64().unwrap() > 0);
        assert_decoded_and_unchanged(&findings, &reference, &live);
    }
}

#[test]
fn live_ros2_serves_the_bags_channels_in_cdr_to_foxglove_client() {
    let dir = common::fresh_dir("live_ros2");
    // Bags of the same directory name, so that their files compare.
    let (reference, live) = (dir.join("a/bag"), dir.join("b/bag"));
    let o = common::itersteer(&[
        "run",
        &world(),
        "--quiet",
        "--ros2",
        "--out",
        reference.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0));
    let file = |bag: &Path| bag.join("bag_0.mcap");
    let expected = common::message_counts(&file(&reference));
    let total: u64 = expected.values().sum();
    let served = serve_with(&live, "8", &["--ros2"]);
    let (findings, code) = watch_with_foxglove_client(served, "foxglove.websocket.v1", total);
    assert_eq!(code, Some(0));
    assert_eq!(findings["errors"], serde_json::json!([]));
    assert_eq!(findings["advertised"], expected.len() as u64);
    let topics = findings["topics"].as_object().unwrap();
    assert_eq!(self::served(topics), expected, "messages per channel");
    for (topic, v) in topics {
        assert_eq!(v["encoding"], "cdr", "{topic}");
        assert_eq!(v["decoded"], v["messages"], "{topic}");
    }
    assert_eq!(topics["/odom"]["schema"], "nav_msgs/msg/Odometry");
    assert_decoded_and_unchanged(&findings, &file(&reference), &file(&live));
}

#[test]
fn live_on_a_non_loopback_address_warns_that_anyone_can_watch() {
    let o = common::itersteer(&[
        "run",
        &world(),
        "--live=0.0.0.0:0",
        "--rate",
        "64",
        "--quiet",
    ]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{stderr}");
    let warning = stderr.lines().nth(1).unwrap_or("");
    assert!(
        warning.starts_with("warning: --live 0.0.0.0:")
            && warning.ends_with(
                ": listens beyond this machine; anyone on the network can watch the run"
            ),
        "{stderr}"
    );
}

#[test]
fn live_run_is_paced_no_faster_than_its_rate() {
    // A lower bound only: the pacing sleeps until each message is due, so
    // a slow machine can only stretch the span, never shorten it.
    let dir = common::fresh_dir("live_paced");
    let total: u64 = common::message_counts(&reference(&dir)).values().sum();
    let (findings, code) = serve_and_watch(&dir.join("live.mcap"), "4", total);
    assert_eq!(code, Some(0));
    let log_span = findings["log_span_s"].as_f64().unwrap();
    let arrival_span = findings["arrival_span_s"].as_f64().unwrap();
    assert!(log_span > 3.0, "{log_span}");
    assert!(
        arrival_span >= 0.9 * log_span / 4.0,
        "{arrival_span} s of arrivals for {log_span} s of run at 4x"
    );
}

fn refusal(args: &[&str]) -> (Option<i32>, String) {
    let o = common::itersteer(args);
    (o.status.code(), String::from_utf8(o.stderr).unwrap())
}

#[test]
fn live_refuses_a_port_in_use_before_the_run_and_writes_nothing() {
    let taken = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let address = taken.local_addr().unwrap().to_string();
    let dir = common::fresh_dir("live_port_in_use");
    let out = dir.join("never.mcap");
    let flag = format!("--live={address}");
    let (code, stderr) = refusal(&["run", &world(), &flag, "--out", out.to_str().unwrap()]);
    assert_eq!(code, Some(1));
    assert_eq!(
        stderr,
        format!(
            "error: --live {address}: cannot listen there: Address already in use (os error 98)\n"
        )
    );
    assert!(std::fs::read_dir(&dir).unwrap().next().is_none());
}

#[test]
fn live_refuses_an_address_it_cannot_bind() {
    // 192.0.2.1 (TEST-NET-1) is no address of this machine.
    let (code, stderr) = refusal(&["run", &world(), "--live=192.0.2.1:8765"]);
    assert_eq!(code, Some(1));
    assert_eq!(
        stderr,
        "error: --live 192.0.2.1:8765: cannot listen there: Cannot assign requested address (os error 99)\n"
    );
}

#[test]
fn live_refuses_an_address_that_is_not_one() {
    let (code, stderr) = refusal(&["run", &world(), "--live=nowhere"]);
    assert_eq!(code, Some(1));
    assert_eq!(
        stderr,
        "error: --live nowhere: not an address (expected HOST:PORT, e.g. 127.0.0.1:8765)\n"
    );
}

#[test]
fn live_without_an_address_serves_on_loopback_and_reads_the_world_after_it() {
    // `--live WORLD` runs WORLD on the default address (the verdict line
    // names the world's file), and finishes when no viewer is connected.
    let o = common::itersteer(&["run", "--live", &world(), "--rate", "64", "--quiet"]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{stderr}");
    assert_eq!(
        String::from_utf8(o.stdout).unwrap(),
        format!("{}: PASS\n", world())
    );
    assert!(
        stderr.starts_with("serving live at ws://127.0.0.1:8765 "),
        "{stderr}"
    );
    let help = common::itersteer(&["run", "--help"]);
    let text = String::from_utf8(help.stdout).unwrap();
    assert!(text.contains("--live[=<ADDR>]"), "{text}");
}

#[test]
fn live_refuses_a_rate_that_is_not_a_positive_factor() {
    for rate in ["0", "-2", "NaN", "inf"] {
        let flag = format!("--rate={rate}");
        let (code, stderr) = refusal(&["run", &world(), "--live=127.0.0.1:0", &flag]);
        assert_eq!(code, Some(1), "{rate}");
        let shown = rate.parse::<f64>().unwrap();
        assert_eq!(
            stderr,
            format!("error: --rate {shown}: must be a positive, finite factor of real time\n")
        );
    }
}

#[test]
fn live_refuses_to_wait_for_no_viewer() {
    let (code, stderr) = refusal(&["run", &world(), "--live=127.0.0.1:0", "--wait=0"]);
    assert_eq!(code, Some(2));
    assert_eq!(
        stderr,
        "error: invalid value '0' for '--wait[=<N>]': 0 is not in 1..=4294967295\n\n\
         For more information, try '--help'.\n"
    );
}
