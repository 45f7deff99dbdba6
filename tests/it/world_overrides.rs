//! `--set FIELD=VALUE` on a world: any field by its dotted path, applied to
//! the document and then validated like the file.

use itersteer::world::{Check, Override, World};

const BASE: &str = include_str!("../fixtures/base_world.toml");

fn with(sets: &[&str]) -> Result<World, String> {
    let overrides: Vec<Override> = sets.iter().map(|s| s.parse().unwrap()).collect();
    World::parse_with(BASE, "base.toml", &overrides).map_err(|e| e.to_string())
}

#[test]
fn override_sets_fields_tables_inline_tables_and_array_elements() {
    let w = with(&[
        "supervisor.replan_period=0.5",
        "robot.footprint.length=0.6",
        "path.waypoints[1]=[2.0, 0.5]",
        "criteria.max_recoveries=4",
        "criteria.optional=[\"jerk_limit\"]",
        "name=renamed",
    ])
    .unwrap();
    assert_eq!(w.spec.supervisor.replan_period, 0.5);
    match w.spec.robot.footprint {
        itersteer::world::Footprint::Box { length, .. } => assert_eq!(length, 0.6),
        other => panic!("{other:?}"),
    }
    assert_eq!(w.spec.path.waypoints[1], [2.0, 0.5]);
    assert_eq!(w.spec.criteria.max_recoveries, Some(4));
    assert_eq!(w.spec.criteria.optional, [Check::JerkLimit]);
    assert_eq!(w.spec.name, "renamed");
    assert_eq!(
        w.file,
        "base.toml (with --set supervisor.replan_period=0.5 --set robot.footprint.length=0.6 --set path.waypoints[1]=[2.0, 0.5] --set criteria.max_recoveries=4 --set criteria.optional=[\"jerk_limit\"] --set name=renamed)"
    );
    // Everything else as in the file, whose other lines stay where they were.
    let plain = World::parse(BASE, "base.toml").unwrap();
    assert_eq!(w.spec.limits, plain.spec.limits);
    assert!(w.source.contains("replan_period = 0.5"));
}

#[test]
fn override_of_a_missing_table_creates_it() {
    let w = with(&["start.v=0.1"]).unwrap();
    assert_eq!(w.spec.start.v, 0.1);
}

#[test]
fn override_errors_name_the_override() {
    assert_eq!(
        with(&["path.waypoints[40]=[1, 2]"]).unwrap_err(),
        format!(
            "base.toml: --set path.waypoints[40]=[1, 2]: `path.waypoints` has {} elements, no [40]",
            World::parse(BASE, "b").unwrap().spec.path.waypoints.len()
        )
    );
    assert_eq!(
        with(&["robot.mass.kg=3"]).unwrap_err(),
        "base.toml: --set robot.mass.kg=3: `robot.mass` is not a table"
    );
    assert_eq!(
        with(&["robot=3"]).unwrap_err(),
        "base.toml: --set robot=3: `robot` is a table, not a value"
    );
    assert_eq!(
        with(&["robot..mass=3"]).unwrap_err(),
        "base.toml: --set robot..mass=3: `robot..mass` has an empty key"
    );
}

#[test]
fn overridden_value_is_validated_like_the_file() {
    let line = BASE.lines().position(|l| l.starts_with("mass")).unwrap() + 1;
    assert_eq!(
        with(&["robot.mass=-2"]).unwrap_err(),
        format!("base.toml (with --set robot.mass=-2):{line}: robot.mass = -2: must be positive")
    );
    assert!(with(&["robot.mass=heavy"])
        .unwrap_err()
        .starts_with(&format!("base.toml (with --set robot.mass=heavy):{line}:")));
    assert!(with(&["robot.colour=red"])
        .unwrap_err()
        .contains("unknown field `colour`"));
}
