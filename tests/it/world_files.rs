//! World files: every shipped world validates, and every malformed case
//! is refused with its exact message (file, line, field, value, reason).

use itersteer::world::{World, DEFAULT_WORLD};

const BASE: &str = include_str!("../fixtures/base_world.toml");

/// The base world with the first `from` replaced by `to`, parsed as `bad.toml`.
fn refused_edit(from: &str, to: &str) -> String {
    assert!(BASE.contains(from), "fixture lacks {from:?}");
    let text = BASE.replacen(from, to, 1);
    match World::parse(&text, "bad.toml") {
        Ok(_) => panic!("the edit {to:?} was accepted"),
        Err(e) => e.to_string(),
    }
}

/// The base world with `extra` appended.
fn refused_extra(extra: &str) -> String {
    match World::parse(&format!("{BASE}{extra}"), "bad.toml") {
        Ok(_) => panic!("the addition {extra:?} was accepted"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn every_shipped_world_parses_and_validates() {
    let mut count = 0;
    for entry in std::fs::read_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/worlds")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            let world = World::load(&path).unwrap_or_else(|e| panic!("{e}"));
            let text = std::fs::read_to_string(&path).unwrap();
            assert!(
                text.starts_with("# "),
                "{} lacks its comment block",
                path.display()
            );
            assert!(world.path.length() > 0.0);
            let facts = world.facts();
            assert!(facts.proposition1.holds, "{}", path.display());
            count += 1;
        }
    }
    assert!(count >= 9, "{count} worlds");
}

#[test]
fn embedded_default_world_is_the_s_curve() {
    let world = World::default_world();
    assert_eq!(world.spec.name, "s-curve");
    assert_eq!(
        DEFAULT_WORLD,
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/s_curve.toml"))
            .unwrap()
    );
}

#[test]
fn fixture_itself_is_valid() {
    World::parse(BASE, "base.toml").unwrap();
}

#[test]
fn unknown_key_is_refused() {
    assert_eq!(
        refused_edit("mass = 20.0              # kg", "mass = 20.0\ncolour = \"red\""),
        "bad.toml:11:1: in [robot]: unknown field `colour`, expected one of `mass`, `yaw_inertia`, \
         `footprint`, `wheel_track`, `wheel_radius`, `wheel_force_max`, `wheel_speed_max`, `tyre_friction`"
    );
}

#[test]
fn unknown_top_level_section_is_refused() {
    assert!(refused_extra("\n[weather]\nrain = true\n").starts_with("bad.toml:"));
    assert!(refused_extra("\n[weather]\nrain = true\n").contains("unknown field `weather`"));
}

#[test]
fn negative_mass_is_refused() {
    assert_eq!(
        refused_edit("mass = 20.0              # kg", "mass = -5.0"),
        "bad.toml:10: robot.mass = -5: must be positive"
    );
}

#[test]
fn zero_wheel_radius_is_refused() {
    assert_eq!(
        refused_edit("wheel_radius = 0.08      # m", "wheel_radius = 0.0"),
        "bad.toml:13: robot.wheel_radius = 0: must be positive"
    );
}

#[test]
fn nan_is_refused() {
    assert_eq!(
        refused_edit("mass = 20.0              # kg", "mass = nan"),
        "bad.toml:10: robot.mass = NaN: must be a finite number"
    );
}

#[test]
fn wrong_type_is_refused() {
    assert_eq!(
        refused_edit("mass = 20.0              # kg", "mass = \"heavy\""),
        "bad.toml:10:8: in [robot]: invalid type: string \"heavy\", expected f64"
    );
}

#[test]
fn missing_key_is_refused() {
    assert_eq!(
        refused_edit("j_max = 1.0       # m/s³", ""),
        "bad.toml:21:1: in [limits]: missing field `j_max`"
    );
}

#[test]
fn toml_syntax_error_is_refused() {
    assert_eq!(
        refused_edit("name = \"s-curve\"", "name = \"s-curve"),
        "bad.toml:6:16: invalid basic string, expected `\"`"
    );
}

#[test]
fn waypoints_too_close_are_refused() {
    assert_eq!(
        refused_edit(
            "[[0.0, 0.0], [2.0, 0.0], [4.0, 1.5]",
            "[[0.0, 0.0], [0.02, 0.0], [4.0, 1.5]"
        ),
        "bad.toml:19: path.waypoints[1] = [0.02, 0]: waypoints 0 and 1 are 0.02 m apart, \
         closer than the 0.05 m minimum"
    );
}

#[test]
fn path_doubling_back_is_refused() {
    assert_eq!(
        refused_edit("[6.0, 1.5], [8.0, 0.0]", "[6.0, 1.5], [3.0, 1.4]"),
        "bad.toml:19: path.waypoints[3] = [6, 1.5]: the path turns by 178.1° at waypoint 3, \
         more than 120°: it doubles back on itself"
    );
}

#[test]
fn path_through_an_obstacle_is_refused() {
    assert_eq!(
        refused_extra("\n[[obstacles]]\nshape = \"circle\"\nx = 6.0\ny = 1.5\nradius = 0.1\n"),
        "bad.toml:44: obstacles[0] = circle at (6, 1.5): lies on the path: the path enters it at s = 6.50 m"
    );
}

#[test]
fn obstacle_closer_than_half_width_is_refused() {
    assert_eq!(
        refused_extra(
            "\n[[obstacles]]\nshape = \"box\"\nx = 1.2\ny = -0.35\nlength = 1.0\nwidth = 0.2\n"
        ),
        "bad.toml:44: obstacles[0] = box at (1.2, -0.35): is 0.116 m from the path at s = 1.22 m, \
         less than the robot's half-width 0.2 m"
    );
}

#[test]
fn unknown_obstacle_shape_is_refused() {
    assert_eq!(
        refused_extra("\n[[obstacles]]\nshape = \"hexagon\"\nx = 5.0\n"),
        "bad.toml:45:9: in [[obstacles]]: unknown variant `hexagon`, expected one of `box`, `circle`, `wall`"
    );
}

#[test]
fn start_pose_off_the_path_is_refused() {
    assert_eq!(
        refused_extra("\n[start]\nx = 1.0\ny = 0.6\n"),
        "bad.toml:44: start = (1, 0.6): is 0.727 m off the path, more than the robot's half-width 0.2 m"
    );
}

#[test]
fn start_heading_across_the_path_is_refused() {
    assert_eq!(
        refused_extra("\n[start]\ntheta = 1.2\n"),
        "bad.toml:45: start.theta = 1.2: points 78.1° away from the path, more than 45°"
    );
}

#[test]
fn velocity_limit_above_the_wheels_is_refused() {
    assert_eq!(
        refused_edit("v_max = 0.8       # m/s", "v_max = 3.0"),
        "bad.toml:22: limits.v_max = 3: is above the 2 m/s the wheels reach \
         (robot.wheel_speed_max 25 rad/s × robot.wheel_radius 0.08 m)"
    );
}

#[test]
fn acceleration_limit_above_the_wheel_force_is_refused() {
    assert_eq!(
        refused_edit("a_max = 0.5       # m/s²", "a_max = 5.0"),
        "bad.toml:23: limits.a_max = 5: needs more than the 4 m/s² two wheels can push \
         (2 × robot.wheel_force_max 40 N / robot.mass 20 kg)"
    );
}

#[test]
fn goal_outside_the_limits_is_refused() {
    assert_eq!(
        refused_edit("tolerance = 0.05  # m", "tolerance = 0.05\nv = 1.0"),
        "bad.toml:29: goal.v = 1: is outside the limits [0, 0.8]"
    );
}

#[test]
fn replan_period_off_the_physics_step_is_refused() {
    assert_eq!(
        refused_edit("replan_period = 0.2      # s", "replan_period = 0.2005"),
        "bad.toml:32: supervisor.replan_period = 0.2005: must be a whole multiple of sim.dt = 0.001 s"
    );
}

#[test]
fn laps_on_an_open_path_are_refused() {
    assert_eq!(
        refused_edit("[path]\n", "[path]\nlaps = 2\n"),
        "bad.toml:19: path.laps = 2: more than one lap needs path.closed = true"
    );
}

#[test]
fn negative_disturbance_time_is_refused() {
    assert_eq!(
        refused_extra(
            "\n[[disturbances]]\nkind = \"impulse\"\ntime = -1.0\nimpulse = [1.0, 0.0]\n"
        ),
        "bad.toml:46: disturbances[0].time = -1: must not be negative"
    );
}

#[test]
fn missing_file_is_refused() {
    let err = World::load(std::path::Path::new("worlds/no-such-world.toml")).unwrap_err();
    assert!(
        err.to_string()
            .starts_with("worlds/no-such-world.toml: cannot read the world file: "),
        "{err}"
    );
}

#[test]
fn sensor_fields_are_validated() {
    let sensors = |keys: &str| {
        refused_extra(&format!(
            "\n[[disturbances]]\nkind = \"sensor_noise\"\n{keys}\n"
        ))
    };
    // The keys' line: after the base, a blank line, the table and `kind`.
    let line = BASE.lines().count() + 4;
    assert_eq!(
        sensors("pose_rate = 3.0"),
        format!("bad.toml:{line}: disturbances[0].pose_rate = 3: its period 0.333333 s is not a whole number of sim.dt = 0.001 s")
    );
    assert_eq!(
        sensors("pose_rate = 2000.0"),
        format!("bad.toml:{line}: disturbances[0].pose_rate = 2000: is above the physics rate 1/sim.dt = 1000 Hz")
    );
    assert!(sensors("foo = 1").starts_with(&format!(
        "bad.toml:{}:1: in [[disturbances]]: unknown field `foo`, expected one of `position_std`",
        line - 2
    )));
    assert_eq!(
        sensors("gyro_std = -0.1"),
        format!("bad.toml:{line}: disturbances[0].gyro_std = -0.1: must not be negative")
    );
    assert_eq!(
        sensors("acceleration_bias_walk = nan"),
        format!("bad.toml:{line}: disturbances[0].acceleration_bias_walk = NaN: must be a finite number")
    );
    assert_eq!(
        sensors("dropouts = [{ sensor = \"imu\", start = 1.0, duration = 0.0 }]"),
        format!("bad.toml:{line}: disturbances[0].dropouts[0].duration = 0: must be positive")
    );
    assert_eq!(
        sensors("dropouts = [{ sensor = \"lidar\", start = 1.0, duration = 1.0 }]"),
        format!("bad.toml:{line}: disturbances[0].dropouts[0].sensor = \"lidar\": must be \"pose\", \"odometry\" or \"imu\"")
    );
    assert_eq!(
        sensors("encoder_ticks = -5"),
        format!("bad.toml:{line}: disturbances[0].encoder_ticks = -5: must not be negative")
    );
}

#[test]
fn estimator_fields_are_validated() {
    let line = BASE.lines().count() + 3;
    assert_eq!(
        refused_extra("\n[estimator]\nkind = \"particle\"\n"),
        format!("bad.toml:{line}:8: in [estimator]: unknown variant `particle`, expected `kalman` or `raw`")
    );
    assert_eq!(
        refused_extra("\n[estimator]\nacceleration_walk = 0.0\n"),
        format!("bad.toml:{line}: estimator.acceleration_walk = 0: must be positive")
    );
}

#[test]
fn horizon_sampling_is_adaptive_or_full() {
    let line = BASE.lines().position(|l| l == "[supervisor]").unwrap() + 2;
    assert_eq!(
        refused_edit("[supervisor]\n", "[supervisor]\nhorizon_sampling = \"coarse\"\n"),
        format!(
            "bad.toml:{line}:20: in [supervisor]: unknown variant `coarse`, expected `adaptive` or `full`"
        )
    );
    let adaptive = BASE.replacen(
        "[supervisor]\n",
        "[supervisor]\nhorizon_sampling = \"adaptive\"\n",
        1,
    );
    let w = World::parse(&adaptive, "adaptive.toml").unwrap();
    assert_eq!(
        w.spec.supervisor.horizon_sampling,
        itersteer::world::HorizonSampling::Adaptive
    );
    let w = World::parse(BASE, "base.toml").unwrap();
    assert_eq!(
        w.spec.supervisor.horizon_sampling,
        itersteer::world::HorizonSampling::Full
    );
}

/// The base world with one speed zone of these fields.
fn refused_zone(fields: &str) -> String {
    refused_extra(&format!("\n[[speed_zones]]\n{fields}\n"))
}

#[test]
fn speed_zone_fields_are_validated() {
    let zone = |s0: &str, s1: &str, v: &str| format!("s_start = {s0}\ns_end = {s1}\nv_max = {v}");
    assert_eq!(
        refused_zone(&zone("-1.0", "2.0", "0.3")),
        "bad.toml:45: speed_zones[0].s_start = -1: must not be negative"
    );
    assert_eq!(
        refused_zone(&zone("4.0", "4.0", "0.3")),
        "bad.toml:46: speed_zones[0].s_end = 4: must be above s_start = 4"
    );
    assert_eq!(
        refused_zone(&zone("4.0", "12.0", "0.3")),
        "bad.toml:46: speed_zones[0].s_end = 12: is beyond the goal at s = 11.141 m"
    );
    assert_eq!(
        refused_zone(&zone("4.0", "6.0", "0.0")),
        "bad.toml:47: speed_zones[0].v_max = 0: must be positive"
    );
    assert_eq!(
        refused_zone(&zone("4.0", "6.0", "nan")),
        "bad.toml:47: speed_zones[0].v_max = NaN: must be a finite number"
    );
    assert_eq!(
        refused_zone(&zone("4.0", "6.0", "0.9")),
        "bad.toml:47: speed_zones[0].v_max = 0.9: is above limits.v_max = 0.8, which holds everywhere anyway"
    );
    assert_eq!(
        refused_zone("s_start = 4.0\ns_end = 6.0\nv_max = 0.3\nspeed = 1.0"),
        "bad.toml:48:1: in [[speed_zones]]: unknown field `speed`, expected one of `s_start`, `s_end`, `polygon`, `v_max`"
    );
}

#[test]
fn polygon_speed_zone_fields_are_validated() {
    let polygon = |points: &str| format!("polygon = {points}\nv_max = 0.3");
    assert_eq!(
        refused_zone(&polygon("[[1.0, -1.0], [2.0, -1.0]]")),
        "bad.toml:45: speed_zones[0].polygon = 2 points: a zone needs at least 3"
    );
    assert_eq!(
        refused_zone(&polygon("[[1.0, -1.0], [2.0, nan], [2.0, 1.0]]")),
        "bad.toml:45: speed_zones[0].polygon[1] = NaN: must be a finite number"
    );
    assert_eq!(
        refused_zone(&polygon("[[1.0, 0.0], [2.0, 0.0], [3.0, 0.0]]")),
        "bad.toml:45: speed_zones[0].polygon = 3 points: encloses no area"
    );
    assert_eq!(
        refused_zone(&polygon("[[1.0, -3.0], [2.0, -3.0], [2.0, -2.0], [1.0, -2.0]]")),
        "bad.toml:45: speed_zones[0].polygon = 4 points: never meets the route between the start and the goal"
    );
    assert_eq!(
        refused_zone("s_start = 1.0\npolygon = [[1.0, -1.0], [2.0, -1.0], [2.0, 1.0]]\nv_max = 0.3"),
        "bad.toml:45: speed_zones[0].s_start = 1: a zone is a stretch (s_start, s_end) or a polygon, not both"
    );
    assert_eq!(
        refused_zone("s_start = 1.0\nv_max = 0.3"),
        "bad.toml:44: speed_zones[0].s_end = (missing): a stretch zone needs both s_start and s_end"
    );
    assert_eq!(
        refused_zone("v_max = 0.3"),
        "bad.toml:44: speed_zones[0].polygon = (missing): a zone needs s_start and s_end, or a polygon"
    );
}

#[test]
fn a_polygon_speed_zone_caps_where_the_path_lies_inside_it() {
    // A band across the first straight, 1 ≤ x ≤ 1.5.
    let text = format!(
        "{BASE}\n[[speed_zones]]\npolygon = [[1.0, -1.0], [1.5, -1.0], [1.5, 1.0], [1.0, 1.0]]\nv_max = 0.3\n"
    );
    let world = World::parse(&text, "zoned.toml").unwrap();
    let plain = World::parse(BASE, "base.toml").unwrap();
    assert_eq!(world.speed_zones.len(), 1);
    let stretch = world.speed_zones[0];
    assert_eq!((stretch.zone, stretch.v_max), (0, 0.3));
    // The stretch's ends are where the path crosses the band's edges.
    assert!(
        (world.path.point(stretch.s_start).x - 1.0).abs() < 1e-5,
        "{stretch:?}"
    );
    assert!(
        (world.path.point(stretch.s_end).x - 1.5).abs() < 1e-5,
        "{stretch:?}"
    );
    let mid = 0.5 * (stretch.s_start + stretch.s_end);
    assert_eq!(world.speed_cap(mid), 0.3f64.min(plain.speed_cap(mid)));
    for s in [stretch.s_start - 0.01, stretch.s_end + 0.01, 5.0] {
        assert_eq!(world.speed_cap(s), plain.speed_cap(s), "s = {s}");
    }
}

/// The base world with a 0.3 m/s zone over `4 ≤ s ≤ 6` m.
fn zoned() -> World {
    let text = format!("{BASE}\n[[speed_zones]]\ns_start = 4.0\ns_end = 6.0\nv_max = 0.3\n");
    World::parse(&text, "zoned.toml").unwrap()
}

#[test]
fn a_speed_zone_caps_the_speed_limit_over_its_stretch() {
    let world = zoned();
    let plain = World::parse(BASE, "base.toml").unwrap();
    for s in [4.0, 5.0, 6.0] {
        assert_eq!(
            world.speed_cap(s),
            0.3f64.min(plain.speed_cap(s)),
            "s = {s}"
        );
    }
    for s in [3.99, 6.01, 10.0] {
        assert_eq!(world.speed_cap(s), plain.speed_cap(s), "s = {s}");
    }
}

#[test]
fn a_run_keeps_the_speed_zone() {
    use itersteer::scenario::{run, MemoryRecorder, Outcome, RunOptions};
    let world = zoned();
    let mut rec = MemoryRecorder {
        keep_steps: true,
        ..MemoryRecorder::default()
    };
    let summary = run(&world, RunOptions::default(), &mut rec);
    assert!(matches!(summary.outcome, Outcome::GoalReached { .. }));
    let in_zone: Vec<f64> = rec
        .steps
        .iter()
        .filter(|r| (4.0..=6.0).contains(&r.s_true))
        .map(|r| r.truth.v_forward)
        .collect();
    assert!(!in_zone.is_empty());
    let fastest = in_zone.iter().copied().fold(0.0, f64::max);
    assert!(fastest <= 0.3 * 1.02, "{fastest} m/s in the 0.3 m/s zone");
}
