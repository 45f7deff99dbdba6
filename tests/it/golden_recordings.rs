//! Golden recordings: the MCAP file of each world below, at its own seed,
//! is byte-identical to the one its hash in `fixtures/golden_recordings.txt`
//! was taken from. A refactor must keep them; a change of behaviour that
//! is meant updates the hashes, with
//! `ITERSTEER_BLESS=1 cargo test --release --test it golden_recordings`, in
//! the same commit, so the change is visible in review.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use sha2::{Digest, Sha256};

use itersteer::record::RecordSettings;
use itersteer::scenario::{self, NullRecorder, RunOptions};
use itersteer::world::World;

const FIXTURE: &str = "tests/fixtures/golden_recordings.txt";

/// Worlds that between them take every path of the loop: nominal, the
/// Kalman filter with real sensors and noise, a push and its recoveries,
/// a collision, and LP replans.
const WORLDS: [&str; 6] = [
    "worlds/s_curve.toml",
    "worlds/realistic_robot.toml",
    "worlds/noisy_sensors.toml",
    "worlds/push_recovery.toml",
    "worlds/wall_across_path.toml",
    "worlds/paper_example_3.toml",
];

fn out(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("golden");
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// The sha256 of `world`'s recording at its own seed, hex; the file is
/// `tag`-`world name`.mcap (tests run in parallel).
fn recording_hash(world: &str, tag: &str) -> String {
    let w = World::load(world).unwrap();
    let file = out(&format!("{tag}-{}.mcap", w.spec.name));
    scenario::run_to_file(
        &w,
        RunOptions::default(),
        &file,
        RecordSettings::default(),
        &mut NullRecorder,
        &|| false,
    )
    .unwrap();
    let bytes = std::fs::read(&file).unwrap();
    Sha256::digest(&bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

fn golden() -> BTreeMap<String, String> {
    std::fs::read_to_string(FIXTURE)
        .unwrap_or_default()
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .filter_map(|l| l.split_once(' '))
        .map(|(w, h)| (w.to_string(), h.trim().to_string()))
        .collect()
}

#[test]
fn recordings_are_byte_identical_to_the_golden_ones() {
    let hashes: BTreeMap<String, String> = WORLDS
        .iter()
        .map(|w| (w.to_string(), recording_hash(w, "golden")))
        .collect();
    if std::env::var_os("ITERSTEER_BLESS").is_some() {
        let mut text = String::from("# world file, sha256 of its recording at its own seed\n");
        for (w, h) in &hashes {
            text.push_str(&format!("{w} {h}\n"));
        }
        std::fs::write(FIXTURE, text).unwrap();
        return;
    }
    let golden = golden();
    for (world, hash) in &hashes {
        let expected = golden.get(world).map_or("(none)", String::as_str);
        assert_eq!(
            hash, expected,
            "{world}: the recording changed; if that change of behaviour is meant, \
             bless it (see this file's docs)"
        );
    }
}

#[test]
fn a_recording_is_the_same_twice_in_one_process() {
    let world = WORLDS[1];
    assert_eq!(
        recording_hash(world, "first"),
        recording_hash(world, "second"),
        "{world}"
    );
}
