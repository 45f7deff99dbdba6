//! Parameter distributions in world files: seeded draws, validation with
//! exact messages, and the drawn values in every output.

use crate::common;
use common::{fresh_dir, itersteer};

use std::path::Path;

use itersteer::world::distribution::{draw, find, Distribution};
use itersteer::world::{SampledValue, World};

const S_CURVE: &str = include_str!("../../worlds/s_curve.toml");

/// The S-curve with one line replaced, parsed as `f.toml`.
fn s_curve_with(line: &str, by: &str) -> Result<World, String> {
    assert!(S_CURVE.contains(line), "{line}");
    World::parse(&S_CURVE.replacen(line, by, 1), "f.toml").map_err(|e| e.to_string())
}

fn numbers(world: &World) -> Vec<f64> {
    world
        .sampled
        .iter()
        .map(|s| match s.value {
            SampledValue::Number(x) => x,
            SampledValue::Text(_) => panic!("{s:?}"),
        })
        .collect()
}

#[test]
fn same_seed_draws_the_same_world_and_another_seed_another() {
    let world = World::load("worlds/randomized_s_curve.toml").unwrap();
    let a = world.at_seed(5).unwrap();
    let b = world.at_seed(5).unwrap();
    let c = world.at_seed(6).unwrap();
    assert_eq!(a.sampled, b.sampled);
    assert_eq!(a.source, b.source);
    assert_eq!(a.sampled.len(), 8);
    assert!(numbers(&a).iter().zip(numbers(&c)).all(|(x, y)| *x != y));
    // The file's own seed draws the world it loads as.
    let own = world.at_seed(world.spec.sim.seed).unwrap();
    assert_eq!(own.sampled, world.sampled);
    assert_eq!(a.spec.robot.mass, numbers(&a)[0]);
}

#[test]
fn drawn_values_follow_their_distributions() {
    let doc = "a = { uniform = [2.0, 4.0] }\n\
               b = { normal = { mean = 1.0, std = 0.5, min = 0.5, max = 3.0 } }\n\
               c = { choice = [\"x\", \"y\"] }\n"
        .parse()
        .unwrap();
    let params = find(&doc).unwrap();
    let n = 4000;
    let draws = |k: usize| -> Vec<toml_edit::Value> {
        (0..n)
            .map(|seed| {
                params[k]
                    .distribution
                    .quantile(draw(seed, &params[k].field))
            })
            .collect()
    };
    let floats =
        |k: usize| -> Vec<f64> { draws(k).iter().map(|v| v.as_float().unwrap()).collect() };
    let a = floats(0);
    assert!(a.iter().all(|x| (2.0..=4.0).contains(x)));
    let mean = a.iter().sum::<f64>() / n as f64;
    assert!((mean - 3.0).abs() < 0.03, "{mean}");
    let b = floats(1);
    assert!(b.iter().all(|x| (0.5..=3.0).contains(x)));
    // The mean of N(1, 0.5) truncated to [0.5, 3]: 1 + 0.5·φ(−1)/(1 − Φ(−1)).
    let truncated_mean = 1.0 + 0.5 * 0.241_970_7 / (1.0 - 0.158_655_3);
    let mean_b = b.iter().sum::<f64>() / n as f64;
    assert!((mean_b - truncated_mean).abs() < 0.02, "{mean_b}");
    let xs = draws(2).iter().filter(|v| v.as_str() == Some("x")).count();
    assert!((xs as f64 / n as f64 - 0.5).abs() < 0.03, "{xs}");
    assert!(matches!(params[2].distribution, Distribution::Choice(_)));
}

#[test]
fn a_field_draws_the_same_whatever_else_is_distributed() {
    let one = s_curve_with("mass = 20.0 ", "mass = { uniform = [16.0, 24.0] }").unwrap();
    let text = S_CURVE
        .replacen("mass = 20.0 ", "mass = { uniform = [16.0, 24.0] }", 1)
        .replacen(
            "tyre_friction = 0.8",
            "tyre_friction = { uniform = [0.6, 1.0] }",
            1,
        );
    let two = World::parse(&text, "f.toml").unwrap();
    for seed in [1, 2, 99] {
        assert_eq!(
            one.at_seed(seed).unwrap().spec.robot.mass,
            two.at_seed(seed).unwrap().spec.robot.mass
        );
    }
}

#[test]
fn waypoint_coordinates_and_choices_are_drawn_in_place() {
    let world = World::load("worlds/randomized_s_curve.toml").unwrap();
    let w = world.at_seed(3).unwrap();
    let fields: Vec<&str> = w.sampled.iter().map(|s| s.field.as_str()).collect();
    assert_eq!(
        fields,
        [
            "robot.mass",
            "robot.tyre_friction",
            "path.waypoints[2][0]",
            "path.waypoints[2][1]",
            "path.waypoints[3][0]",
            "path.waypoints[3][1]",
            "start.y",
            "start.theta"
        ]
    );
    let y = numbers(&w)[3];
    assert_eq!(w.spec.path.waypoints[2][1], y);
    // Lines stay where the file has them: the waypoints' line still holds
    // them, every distribution is gone.
    assert_eq!(w.source.lines().count(), world.source.lines().count());
    assert!(!w.source.contains("uniform"));
    let chosen = s_curve_with(
        "replan_period = 0.2 ",
        "replan_period = { choice = [0.1, 0.2, 0.4], nominal = 0.2 }",
    )
    .unwrap();
    let periods: std::collections::BTreeSet<String> = (0..40)
        .map(|seed| {
            let period = chosen.at_seed(seed).unwrap().spec.supervisor.replan_period;
            period.to_string()
        })
        .collect();
    assert_eq!(
        periods.into_iter().collect::<Vec<_>>(),
        ["0.1", "0.2", "0.4"]
    );
}

#[test]
fn malformed_distributions_are_refused_with_field_value_and_reason() {
    let mass = "mass = 20.0 ";
    let cases = [
        (mass, "mass = { uniform = [30, 10] }", "f.toml:10: robot.mass = { uniform = [30, 10] }: the range [30, 10] is reversed"),
        (mass, "mass = { uniform = [10, 10] }", "f.toml:10: robot.mass = { uniform = [10, 10] }: the range [10, 10] is empty"),
        (mass, "mass = { normal = { mean = 20, std = -2 } }", "f.toml:10: robot.mass = { normal = { mean = 20, std = -2 } }: std = -2 is negative"),
        (mass, "mass = { normal = { mean = 20, std = 2, min = 25, max = 30 } }", "f.toml:10: robot.mass = { normal = { mean = 20, std = 2, min = 25, max = 30 } }: the mean 20 lies outside its truncation"),
        (mass, "mass = { uniform = [10, 30], spread = 2 }", "f.toml:10: robot.mass = { uniform = [10, 30], spread = 2 }: `spread` is not a distribution key (uniform, normal, choice, nominal)"),
        (mass, "mass = { uniform = [10, 30], normal = { mean = 1, std = 1 } }", "f.toml:10: robot.mass = { uniform = [10, 30], normal = { mean = 1, std = 1 } }: names both uniform and normal"),
        (mass, "mass = { uniform = [nan, 10.0] }", "f.toml:10: robot.mass = { uniform = [nan, 10.0] }: the range's low end must be finite"),
        (mass, "mass = { normal = { mean = 20, std = inf } }", "f.toml:10: robot.mass = { normal = { mean = 20, std = inf } }: std must be finite"),
        (mass, "mass = { choice = [] }", "f.toml:10: robot.mass = { choice = [] }: choice takes a non-empty list of values"),
        (mass, "mass = { uniform = [10, 30], nominal = 40 }", "f.toml:10: robot.mass = { uniform = [10, 30], nominal = 40 }: nominal = 40 lies outside the support"),
        ("seed = 1", "seed = { choice = [1, 2] }", "f.toml:39: sim.seed = { choice = [1, 2] }: the seed draws the distributions and cannot be one"),
    ];
    for (line, by, message) in cases {
        assert_eq!(s_curve_with(line, by).unwrap_err(), message);
    }
}

#[test]
fn a_support_that_leaves_the_fields_range_is_refused() {
    assert_eq!(
        s_curve_with("mass = 20.0 ", "mass = { uniform = [-1.0, 10.0] }").unwrap_err(),
        "f.toml:10: robot.mass = { uniform = [-1.0, 10.0] }: its support reaches -1, but the field must be positive"
    );
    // An untruncated normal reaches Φ⁻¹(2⁻⁵³) = −8.21 standard deviations.
    assert_eq!(
        s_curve_with(
            "tyre_friction = 0.8",
            "tyre_friction = { normal = { mean = 0.8, std = 0.1 } }"
        )
        .unwrap_err(),
        "f.toml:16: robot.tyre_friction = { normal = { mean = 0.8, std = 0.1 } }: its support reaches -0.020953615160138828, but the field must be positive"
    );
    // Truncated inside the range, it is accepted.
    let ok = s_curve_with(
        "tyre_friction = 0.8",
        "tyre_friction = { normal = { mean = 0.8, std = 0.1, min = 0.5 } }",
    )
    .unwrap();
    assert!(ok.spec.robot.tyre_friction >= 0.5);
    // A support that breaks a rule between fields names the rule.
    assert_eq!(
        s_curve_with("[path]", "[start]\ny = { uniform = [-0.1, 0.3] }\n\n[path]").unwrap_err(),
        "f.toml:19: start.y = { uniform = [-0.1, 0.3] }: its support reaches 0.3, where start = (0, 0.3): is 0.296 m off the path, more than the robot's half-width 0.2 m"
    );
}

#[test]
fn dumped_world_reproduces_the_seeded_run() {
    let out = fresh_dir("dump_world");
    let dumped = out.join("drawn.toml");
    let first = itersteer(&[
        "run",
        "worlds/randomized_s_curve.toml",
        "--seed",
        "7",
        "--json",
        "--dump-world",
        dumped.to_str().unwrap(),
    ]);
    let second = itersteer(&["run", dumped.to_str().unwrap(), "--json"]);
    let json = |o: &std::process::Output| -> serde_json::Value {
        let mut v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        v.as_object_mut().unwrap().remove("timing");
        v
    };
    let (mut a, b) = (json(&first), json(&second));
    let drawn = a.as_object_mut().unwrap().remove("parameters").unwrap();
    assert_eq!(drawn.as_array().unwrap().len(), 8);
    assert_eq!(drawn[0]["field"], "robot.mass");
    assert!(b.get("parameters").is_none());
    assert_eq!(a, b);
    let text = std::fs::read_to_string(&dumped).unwrap();
    assert!(text.contains("seed = 7"), "{text}");
    assert!(text.contains("# Drawn from worlds/randomized_s_curve.toml at seed 7:"));
}

#[test]
fn sweep_results_carry_the_drawn_values_in_json_and_junit() {
    let out = fresh_dir("drawn_sweep");
    let junit = out.join("results.xml");
    let o = itersteer(&[
        "sweep",
        "worlds/randomized_s_curve.toml",
        "--seeds",
        "1..3",
        "--out",
        out.to_str().unwrap(),
        "--junit",
        junit.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let results: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("results.json")).unwrap()).unwrap();
    let world = World::load("worlds/randomized_s_curve.toml").unwrap();
    for case in results["cases"].as_array().unwrap() {
        let seed = case["seed"].as_u64().unwrap();
        let drawn = world.at_seed(seed).unwrap();
        assert_eq!(case["parameters"][0]["value"], drawn.spec.robot.mass);
    }
    let xml = std::fs::read_to_string(&junit).unwrap();
    assert_eq!(
        xml.matches("<property name=\"drawn:start.theta\"").count(),
        3
    );
    let mass = world.at_seed(2).unwrap().spec.robot.mass;
    assert!(xml.contains(&format!(
        "<property name=\"drawn:robot.mass\" value=\"{mass}\"/>"
    )));
}

#[test]
fn recording_carries_the_drawn_values_and_the_drawn_world() {
    let out = fresh_dir("drawn_recording");
    let file = out.join("run.mcap");
    let o = itersteer(&[
        "run",
        "worlds/randomized_s_curve.toml",
        "--seed",
        "4",
        "--out",
        file.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.code() == Some(0) || o.status.code() == Some(3));
    let bytes = std::fs::read(&file).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    let metadata = summary
        .metadata_indexes
        .iter()
        .map(|i| mcap::read::metadata(&bytes, i).unwrap())
        .find(|m| m.name == "summary")
        .unwrap();
    let run: serde_json::Value = serde_json::from_str(&metadata.metadata["summary"]).unwrap();
    let drawn = World::load("worlds/randomized_s_curve.toml")
        .unwrap()
        .at_seed(4)
        .unwrap()
        .into_owned();
    assert_eq!(run["parameters"][6]["field"], "start.y");
    assert_eq!(run["parameters"][6]["value"], drawn.spec.start.y.unwrap());
    let attachment = mcap::read::LinearReader::new(&bytes)
        .unwrap()
        .find_map(|r| match r.unwrap() {
            mcap::records::Record::Attachment { data, .. } => Some(data.into_owned()),
            _ => None,
        })
        .unwrap();
    assert_eq!(String::from_utf8(attachment).unwrap(), drawn.source);
    // The `run` metadata, written before the first message, has them too,
    // and `inspect` shows them.
    let run_meta = summary
        .metadata_indexes
        .iter()
        .map(|i| mcap::read::metadata(&bytes, i).unwrap())
        .find(|m| m.name == "run")
        .unwrap();
    let at_start: serde_json::Value = serde_json::from_str(&run_meta.metadata["drawn"]).unwrap();
    assert_eq!(at_start, run["parameters"]);
    let shown = itersteer(&["inspect", file.to_str().unwrap()]);
    let text = String::from_utf8_lossy(&shown.stdout);
    let y = drawn.spec.start.y.unwrap();
    assert!(text.contains(&format!("  drawn start.y = {y}\n")), "{text}");
    assert!(Path::new(&file).exists());
}
