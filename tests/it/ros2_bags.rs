//! ROS 2 bags (`itersteer run --out DIR --ros2[=humble|jazzy]`) read by
//! readers this project did not write: rosbags' `AnyReader` with the type
//! store of the bag's distribution, and mcap-ros2-support's decoder on the
//! `.mcap` file alone (`tests/python/ros2_check.py`, pinned in
//! `tests/python/requirements.txt`).

use crate::common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use common::python::venv_python;
use common::{fresh_dir, message_counts};
use itersteer::record::ros2::itersteer::PACKAGE;
use itersteer::record::ros2::Distro;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// `itersteer run WORLD` with `args`; panics unless it ran.
fn run(world: &str, args: &[&str]) {
    let o = Command::new(env!("CARGO_BIN_EXE_itersteer"))
        .args(["run", world, "--quiet"])
        .args(args)
        .output()
        .unwrap();
    assert!(
        matches!(o.status.code(), Some(0 | 3)),
        "{world} {args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// The readers' findings on `bag`, compared with the default recording
/// `default` (every `every`-th message; 0: all), or their error.
fn check(bag: &Path, distro: Distro, default: &Path, every: usize) -> serde_json::Value {
    let o = Command::new(venv_python())
        .arg(root().join("tests/python/ros2_check.py"))
        .arg(bag)
        .arg(distro.name())
        .arg(root().join("ros2/itersteer_msgs/msg"))
        .arg(default)
        .arg(every.to_string())
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "{}",
        String::from_utf8_lossy(&o.stderr).trim()
    );
    serde_json::from_slice(&o.stdout).unwrap()
}

fn counts(value: &serde_json::Value) -> BTreeMap<String, u64> {
    value
        .as_object()
        .unwrap()
        .iter()
        .map(|(k, v)| (k.clone(), v.as_u64().unwrap()))
        .collect()
}

/// A recording and a bag of `world`'s default seed, in `dir`.
fn record_both(world: &str, dir: &Path, distro: Distro) -> (PathBuf, PathBuf) {
    let default = dir.join("default.mcap");
    let bag = dir.join(format!("bag_{distro}"));
    run(world, &["--out", default.to_str().unwrap()]);
    let flag = format!("--ros2={distro}");
    run(world, &["--out", bag.to_str().unwrap(), &flag]);
    (default, bag)
}

#[test]
fn ros2_bags_of_both_distributions_hold_the_default_recordings_values() {
    for distro in Distro::ALL {
        let dir = fresh_dir(&format!("ros2_bags_{distro}"));
        let (default, bag) = record_both("worlds/s_curve.toml", &dir, distro);
        // The bag directory holds its metadata and its one file, nothing
        // half-written.
        let mut files: Vec<String> = std::fs::read_dir(&bag)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
            .collect();
        files.sort();
        let file = format!("bag_{distro}_0.mcap");
        assert_eq!(
            files,
            [
                "bag_".to_string() + distro.name() + "_0.mcap",
                "metadata.yaml".into()
            ]
        );
        let metadata = std::fs::read_to_string(bag.join("metadata.yaml")).unwrap();
        let version = format!("  version: {}\n", distro.metadata_version());
        assert!(metadata.contains(&version), "{metadata}");
        assert!(metadata.contains(&format!("    - {file}\n")), "{metadata}");
        assert_eq!(
            metadata.contains("type_description_hash: RIHS01_"),
            distro == Distro::Jazzy
        );

        let findings = check(&bag, distro, &default, 0);
        let bag_counts = counts(&findings["counts"]);
        let default_counts = message_counts(&default);
        // The topics both formats have carry as many messages.
        for (ros2, ours) in [
            ("/tf", "/tf"),
            ("/state", "/state"),
            ("/limits", "/limits"),
            ("/tracking", "/tracking"),
            ("/estimate", "/estimate"),
            ("/planner/stats", "/planner/stats"),
            ("/plan/profile", "/plan/profile"),
            ("/plan/path", "/plan/trajectory"),
            ("/path", "/path"),
            ("/markers", "/scene"),
            ("/rosout", "/events"),
            ("/cmd_vel", "/cmd_vel"),
        ] {
            assert_eq!(bag_counts[ros2], default_counts[ours], "{distro} {ros2}");
        }
        for sampled in ["/clock", "/odom", "/odom/estimate"] {
            assert_eq!(
                bag_counts[sampled], default_counts["/tf"],
                "{distro} {sampled}"
            );
        }
        assert!(findings["compared"]["plans"].as_u64().unwrap() > 0);
        assert_eq!(findings["compared"]["cmd"], bag_counts["/cmd_vel"]);
    }
}

#[test]
fn shipped_msg_files_are_the_definitions_the_bags_carry() {
    let dir = root().join("ros2/itersteer_msgs");
    let cmake = std::fs::read_to_string(dir.join("CMakeLists.txt")).unwrap();
    let mut shipped: Vec<String> = std::fs::read_dir(dir.join("msg"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .collect();
    shipped.sort();
    let mut ours: Vec<String> = PACKAGE
        .iter()
        .map(|t| format!("{}.msg", t.name.rsplit('/').next().unwrap()))
        .collect();
    ours.sort();
    assert_eq!(shipped, ours);
    for ty in PACKAGE {
        let file = format!("{}.msg", ty.name.rsplit('/').next().unwrap());
        let text = std::fs::read_to_string(dir.join("msg").join(&file)).unwrap();
        let fields: String = text
            .lines()
            .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
            .map(|l| format!("{l}\n"))
            .collect();
        assert_eq!(fields, ty.definition(), "{file}");
        assert!(text.is_ascii(), "{file}");
        assert!(cmake.contains(&format!("\"msg/{file}\"")), "{file}");
    }
}

#[test]
fn inspect_report_and_diff_read_a_bag_as_the_default_recording() {
    // A push, and obstacles and a friction zone in the scene.
    for world in ["worlds/push_recovery.toml", "worlds/corridor.toml"] {
        let name = Path::new(world).file_stem().unwrap().to_str().unwrap();
        read_back(world, &fresh_dir(&format!("ros2_bags_read_{name}")));
    }
}

/// `inspect`, `report` and `diff` on a bag and a recording of `world`.
fn read_back(world: &str, dir: &Path) {
    let (default, bag) = record_both(world, dir, Distro::Jazzy);
    let report = |input: &Path, name: &str| {
        let svg = dir.join(name);
        let o = common::itersteer(&[
            "report",
            input.to_str().unwrap(),
            "--out",
            svg.to_str().unwrap(),
        ]);
        assert_eq!(
            o.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&o.stderr)
        );
        std::fs::read(svg).unwrap()
    };
    // The same series from the same messages: the same picture.
    assert!(report(&bag, "bag.svg") == report(&default, "default.svg"));
    let o = common::itersteer(&["diff", default.to_str().unwrap(), bag.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&o.stdout).ends_with("verdict: SAME\n"));
    let o = common::itersteer(&["inspect", bag.to_str().unwrap(), "--json"]);
    assert_eq!(o.status.code(), Some(0));
    let inspection: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(inspection["profile"], "ros2");
    let metadata = std::fs::read_to_string(bag.join("metadata.yaml")).unwrap();
    for channel in inspection["channels"].as_array().unwrap() {
        let topic = channel["topic"].as_str().unwrap();
        let entry = format!("        name: {topic}\n");
        let at = metadata.find(&entry).unwrap_or_else(|| panic!("{topic}"));
        let count = format!("      message_count: {}\n", channel["messages"]);
        let next = metadata[at..].find("      message_count: ").unwrap() + at;
        assert!(metadata[next..].starts_with(&count), "{topic}");
    }
}

#[test]
fn directories_that_are_not_bags_of_one_mcap_file_are_refused_by_name() {
    let dir = fresh_dir("ros2_bags_refused");
    let (_, bag) = record_both("worlds/s_curve.toml", &dir, Distro::Humble);
    let metadata = std::fs::read_to_string(bag.join("metadata.yaml")).unwrap();
    let variant = |name: &str, from: &str, to: &str| {
        let d = dir.join(name);
        std::fs::create_dir_all(&d).unwrap();
        std::fs::write(d.join("metadata.yaml"), metadata.replace(from, to)).unwrap();
        d
    };
    let empty = dir.join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    let sqlite = variant(
        "sqlite",
        "storage_identifier: mcap",
        "storage_identifier: sqlite3",
    );
    let split = variant(
        "split",
        "relative_file_paths:\n    - bag_humble_0.mcap\n",
        "relative_file_paths:\n    - a_0.mcap\n    - a_1.mcap\n",
    );
    let cases = [
        (&empty, format!("error: {}: not a rosbag2 bag (no metadata.yaml)\n", empty.display())),
        (
            &sqlite,
            format!(
                "error: {}/metadata.yaml: storage_identifier = sqlite3: only mcap bags are read (ros2 bag convert writes one)\n",
                sqlite.display()
            ),
        ),
        (
            &split,
            format!(
                "error: {}/metadata.yaml: relative_file_paths lists 2 files: only a bag of one file is read\n",
                split.display()
            ),
        ),
    ];
    for (path, message) in cases {
        for command in ["inspect", "report"] {
            let o = common::itersteer(&[command, path.to_str().unwrap()]);
            assert_eq!(o.status.code(), Some(1), "{command} {}", path.display());
            assert_eq!(String::from_utf8_lossy(&o.stderr), message);
        }
    }
    let o = common::itersteer(&[
        "run",
        "--ros2=kinetic",
        "--out",
        dir.join("k").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).starts_with(
        "error: invalid value 'kinetic' for '--ros2[=<DISTRO>]': \"kinetic\" is not a supported ROS 2 distribution (humble, jazzy)\n"
    ));
    assert!(!dir.join("k").exists());
    let o = common::itersteer(&["run", "--ros2=humble"]);
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(
        String::from_utf8_lossy(&o.stderr),
        "error: --ros2=humble: records a bag into --out DIR or serves it with --live; neither was given\n"
    );
}

/// Worlds of the sweep test: two short runs, decoded whole, and two long
/// routes (61 000 and 175 000 messages), counted from their metadata and
/// statistics and decoded in a window. Every shipped world, the long route's
/// 740 000 messages included, is read by both readers outside CI (the
/// book's command).
const SWEPT: [&str; 4] = [
    "worlds/wall_across_path.toml",
    "worlds/paper_example_2.toml",
    "worlds/figure_eight.toml",
    "worlds/zigzag_route.toml",
];

#[test]
fn bags_of_a_sweep_are_read_by_both_readers_whole_or_in_a_window() {
    let out = fresh_dir("ros2_bags_sweep");
    let mut args = vec!["sweep"];
    args.extend(SWEPT);
    args.extend([
        "--seeds", "1", "--record", "all", "--ros2", "--quiet", "--out",
    ]);
    args.push(out.to_str().unwrap());
    let o = common::itersteer(&args);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let results: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("results.json")).unwrap()).unwrap();
    // The results name each run's bag directory.
    let bags: Vec<PathBuf> = results["cases"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| PathBuf::from(c["mcap"].as_str().unwrap()))
        .collect();
    assert_eq!(bags.len(), SWEPT.len());
    for bag in &bags {
        assert!(bag.join("metadata.yaml").is_file(), "{}", bag.display());
    }
    let o = Command::new(venv_python())
        .arg(root().join("tests/python/ros2_check.py"))
        .args(["--bags", "jazzy"])
        .arg(root().join("ros2/itersteer_msgs/msg"))
        .arg(WHOLE.to_string())
        .args(&bags)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "{}",
        String::from_utf8_lossy(&o.stderr).trim()
    );
    let read: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let mut whole = 0;
    for bag in &bags {
        let name = bag.file_name().unwrap().to_str().unwrap();
        let counts = counts(&read[name]["counts"]);
        let all: u64 = counts.values().sum();
        assert!(
            counts["/state"] > 0 && counts["/state"] == counts["/tf"],
            "{name}"
        );
        assert_eq!(counts["/tf_static"], counts["/markers"], "{name}");
        let decoded = read[name]["rosbags_decoded"].as_u64().unwrap();
        if all <= WHOLE {
            assert_eq!(decoded, all, "{name}");
            whole += 1;
        } else {
            assert!(decoded > 0 && decoded < all, "{name}");
        }
        assert!(
            read[name]["mcap_ros2_decoded"].as_u64().unwrap() > 0,
            "{name}"
        );
    }
    assert_eq!(whole, 2, "the short runs decoded whole");
}

/// Bags of at most this many messages are deserialized whole.
const WHOLE: u64 = 20_000;
