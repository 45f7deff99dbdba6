//! `itersteer run --live` against clients that misbehave
//! (`tests/python/live_misbehave.py`, on the pinned `websockets`): bad
//! requests, a client that never reads beside one that does, a client
//! that leaves mid-run. The run goes on, counts what each client lost in
//! its summary, and records what it records without `--live`.

use crate::common;
use crate::live::{reference, world};

use std::io::{BufRead, BufReader, Write};
use std::path::Path;
use std::process::{Child, ChildStderr, Command, Stdio};

use common::python::venv_python;
use serde_json::Value;

/// A `run --live --wait=N --json` recording to `out`, its standard error
/// read up to the address line, and the address.
struct Served {
    run: Child,
    stderr: BufReader<ChildStderr>,
    url: String,
}

impl Served {
    /// One viewer on the test's world.
    fn start(out: &Path, rate: &str) -> Served {
        Self::start_world(&world(), out, rate, 1)
    }

    /// The run starts once `viewers` clients have subscribed.
    fn start_world(world: &str, out: &Path, rate: &str, viewers: u32) -> Served {
        let mut run = Command::new(env!("CARGO_BIN_EXE_itersteer"))
            .args(["run", world, "--live=127.0.0.1:0", "--json"])
            .arg(format!("--wait={viewers}"))
            .args(["--rate", rate, "--out", out.to_str().unwrap()])
            .stderr(Stdio::piped())
            .stdout(Stdio::piped())
            .spawn()
            .unwrap();
        let mut stderr = BufReader::new(run.stderr.take().unwrap());
        let line = read_until(&mut stderr, "serving live at ");
        let url = line.split("serving live at ").nth(1).unwrap();
        let url = url.split_whitespace().next().unwrap().to_string();
        Served { run, stderr, url }
    }

    /// Reads the run's standard error up to a line that holds `text`.
    fn wait_for(&mut self, text: &str) -> String {
        read_until(&mut self.stderr, text)
    }

    /// The exit code and the `--json` summary.
    fn finish(self) -> (Option<i32>, Value) {
        let Served { run, stderr, .. } = self;
        drop(stderr);
        let o = run.wait_with_output().unwrap();
        (o.status.code(), serde_json::from_slice(&o.stdout).unwrap())
    }
}

fn read_until(stderr: &mut BufReader<ChildStderr>, text: &str) -> String {
    let mut line = String::new();
    loop {
        line.clear();
        assert!(
            stderr.read_line(&mut line).unwrap() > 0,
            "no line with {text:?}"
        );
        if line.contains(text) {
            return line;
        }
    }
}

/// A client of `live_misbehave.py` in `mode`, started and waiting for
/// [`go`] once its imports are done.
fn client(mode: &str, url: &str, arg: Option<u64>) -> Child {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/python/live_misbehave.py");
    let mut child = Command::new(venv_python())
        .arg(script)
        .args([mode, url])
        .args(arg.map(|a| a.to_string()))
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stderr = BufReader::new(child.stderr.as_mut().unwrap());
    let mut line = String::new();
    stderr.read_line(&mut line).unwrap();
    assert_eq!(line, "ready\n", "{mode}");
    child
}

/// Tells a client to go on (connect, or after a stall, leave).
fn go(client: &mut Child) {
    let stdin = client.stdin.as_mut().unwrap();
    stdin.write_all(b"go\n").unwrap();
    stdin.flush().unwrap();
}

fn findings(client: Child) -> Value {
    let o = client.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    serde_json::from_slice(&o.stdout).unwrap()
}

fn counts(topics: &Value) -> std::collections::BTreeMap<String, u64> {
    let topics = topics.as_object().unwrap();
    topics
        .iter()
        .map(|(t, n)| (t.clone(), n.as_u64().unwrap()))
        .collect()
}

/// The live run recorded the same bytes as the run without `--live`.
fn assert_same_file(live: &Path, reference: &Path) {
    let same = std::fs::read(live).unwrap() == std::fs::read(reference).unwrap();
    assert!(
        same,
        "{} differs from {}",
        live.display(),
        reference.display()
    );
}

/// The run's per-client counts: `(delivered, dropped, peak_queued_bytes)`.
fn deliveries(summary: &Value) -> Vec<(u64, u64, u64)> {
    let clients = summary["live"]["clients"].as_array().unwrap();
    let field = |c: &Value, f: &str| c[f].as_u64().unwrap();
    clients
        .iter()
        .map(|c| {
            (
                field(c, "delivered"),
                field(c, "dropped"),
                field(c, "peak_queued_bytes"),
            )
        })
        .collect()
}

#[test]
fn live_answers_bad_requests_with_status_errors_and_the_run_goes_on() {
    let dir = common::fresh_dir("live_bad_requests");
    let reference = reference(&dir);
    let expected = common::message_counts(&reference);
    let total: u64 = expected.values().sum();
    let live = dir.join("live.mcap");
    let served = Served::start(&live, "16");
    let mut bad = client("bad", &served.url, Some(total));
    go(&mut bad);
    let findings = findings(bad);
    let (code, summary) = served.finish();
    assert_eq!(code, Some(0));
    let unknown = findings["unknown_channel"].as_u64().unwrap();
    let statuses: Vec<(u64, &str)> = findings["statuses"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| (s["level"].as_u64().unwrap(), s["message"].as_str().unwrap()))
        .collect();
    assert_eq!(
        statuses,
        vec![
            (
                2,
                "Invalid message: key must be a string at line 1 column 2"
            ),
            (
                2,
                "Invalid message: unknown variant `frobnicate`, expected one of `subscribe`, \
                 `unsubscribe`, `advertise`, `unadvertise`, `getParameters`, `setParameters`, \
                 `subscribeParameterUpdates`, `unsubscribeParameterUpdates`, \
                 `subscribeConnectionGraph`, `unsubscribeConnectionGraph`, `fetchAsset` at line 1 \
                 column 19"
            ),
            (2, format!("Unknown channel ID: {unknown}").as_str()),
        ]
    );
    // After all that, the client subscribed and got every message.
    assert_eq!(counts(&findings["topics"]), expected);
    let [(sent, dropped, _)] = deliveries(&summary)[..] else {
        panic!("{summary}");
    };
    assert_eq!((sent, dropped), (total, 0));
    assert_same_file(&live, &reference);
}

#[test]
fn live_client_that_never_reads_loses_messages_not_the_run_and_one_beside_it_gets_them_all() {
    // 75 000 messages, 13 MB: far more than the queue and the kernel's
    // socket buffers hold.
    let world = Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds/figure_eight.toml");
    let world = world.to_str().unwrap();
    let dir = common::fresh_dir("live_never_reads");
    let reference = dir.join("reference.mcap");
    let o = common::itersteer(&[
        "run",
        world,
        "--quiet",
        "--out",
        reference.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0));
    let expected = common::message_counts(&reference);
    let total: u64 = expected.values().sum();
    let recorded = dir.join("live.mcap");
    // The default limit, at which the run keeps the one that reads.
    const LIMIT: u64 = 4 << 20;
    let mut served = Served::start_world(world, &recorded, "20", 2);
    let mut stalled = client("stall", &served.url, None);
    let mut reader = client("read", &served.url, Some(total));
    go(&mut stalled);
    go(&mut reader);
    // The run finishes while the stalled client has read nothing since
    // its subscription.
    served.wait_for("run finished: PASS; serving until the viewers disconnect");
    go(&mut stalled);
    let (stalled, reader) = (findings(stalled), findings(reader));
    let (code, summary) = served.finish();
    assert_eq!(code, Some(0));
    assert_eq!(stalled["subscribed"], expected.len() as u64);
    let live = &summary["live"];
    assert_eq!(counts(&reader["topics"]), expected, "{live}");
    let mut clients = deliveries(&summary);
    clients.sort_by_key(|&(_, dropped, _)| dropped);
    let [(sent, 0, _), (stalled_sent, stalled_dropped, peak)] = clients[..] else {
        panic!("{clients:?}: one client that lost nothing, one that did");
    };
    assert_eq!(sent, total);
    assert!(stalled_dropped > total / 4, "{stalled_dropped} of {total}");
    assert!(stalled_sent + stalled_dropped <= total);
    // The queue held up to its limit of messages, and no more.
    assert!(peak <= LIMIT && peak > LIMIT / 2, "{peak}");
    // The recording is as without --live.
    assert_same_file(&recorded, &reference);
}

#[test]
fn live_client_that_leaves_mid_run_leaves_the_recording_complete_and_unchanged() {
    let dir = common::fresh_dir("live_leaves");
    let reference = reference(&dir);
    let total: u64 = common::message_counts(&reference).values().sum();
    let live = dir.join("live.mcap");
    let served = Served::start(&live, "8");
    let mut leaver = client("leave", &served.url, Some(100));
    go(&mut leaver);
    assert_eq!(findings(leaver)["received"], 100);
    let (code, summary) = served.finish();
    assert_eq!(code, Some(0));
    let [(sent, dropped, _)] = deliveries(&summary)[..] else {
        panic!("{summary}");
    };
    assert!((100..total).contains(&sent), "{sent} of {total}");
    assert_eq!(dropped, 0);
    assert_same_file(&live, &reference);
}

#[test]
fn live_refuses_a_client_of_another_protocol_in_its_handshake_and_counts_no_viewer() {
    use std::io::Read;
    let dir = common::fresh_dir("live_other_protocol");
    let mut run = Command::new(env!("CARGO_BIN_EXE_itersteer"))
        .args([
            "run",
            &world(),
            "--live=127.0.0.1:0",
            "--json",
            "--rate",
            "4",
        ])
        .stderr(Stdio::piped())
        .stdout(Stdio::piped())
        .current_dir(&dir)
        .spawn()
        .unwrap();
    let mut stderr = BufReader::new(run.stderr.take().unwrap());
    let line = read_until(&mut stderr, "serving live at ws://");
    let address = line.split("ws://").nth(1).unwrap();
    let address = address.split_whitespace().next().unwrap();
    let mut socket = std::net::TcpStream::connect(address).unwrap();
    let request = format!(
        "GET / HTTP/1.1\r\nHost: {address}\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n\
         Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n\
         Sec-WebSocket-Protocol: chat\r\n\r\n"
    );
    socket.write_all(request.as_bytes()).unwrap();
    let mut answer = String::new();
    socket.read_to_string(&mut answer).unwrap();
    assert!(answer.starts_with("HTTP/1.1 400 "), "{answer}");
    drop(stderr);
    let o = run.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(0));
    let summary: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(summary["live"]["clients"], serde_json::json!([]));
}
