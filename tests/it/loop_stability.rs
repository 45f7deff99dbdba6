//! The loop's stability over the supported envelope
//! (`itersteer::world::envelope`): random noise levels, delays, pose-fix
//! rates, encoder resolutions and replan periods within it never drive the
//! true velocity, acceleration or jerk more than 5 % over their limits.

use std::path::Path;

use proptest::prelude::*;

use itersteer::scenario::{run, NullRecorder, Outcome, RunOptions};
use itersteer::world::envelope::outside_envelope;
use itersteer::world::{Override, World};

fn with(overrides: &[String]) -> World {
    let overrides: Vec<Override> = overrides.iter().map(|o| o.parse().unwrap()).collect();
    World::load_with(Path::new("worlds/realistic_robot.toml"), &overrides)
        .unwrap_or_else(|e| panic!("{e}"))
}

proptest! {
    // A fixed seed keeps CI reproducible.
    #![proptest_config(ProptestConfig {
        cases: 12,
        rng_seed: proptest::test_runner::RngSeed::Fixed(12),
        ..ProptestConfig::default()
    })]

    #[test]
    fn true_motion_keeps_its_limits_within_the_envelope(
        position_std in 0.0..0.05f64,
        velocity_std in 0.0..0.05f64,
        acceleration_std in 0.0..0.2f64,
        delay_ms in 0u32..=50,
        replan_ms in prop::sample::select(vec![50u32, 100, 200, 500, 1000]),
        pose_rate in prop::sample::select(vec![0.0f64, 5.0, 10.0, 50.0]),
        ticks in prop::sample::select(vec![0u32, 256, 1024, 4096]),
        seed in 0u64..1000,
    ) {
        let w = with(&[
            format!("disturbances[0].position_std={position_std}"),
            format!("disturbances[0].velocity_std={velocity_std}"),
            format!("disturbances[0].acceleration_std={acceleration_std}"),
            format!("disturbances[0].delay={}", f64::from(delay_ms) / 1000.0),
            format!("supervisor.replan_period={}", f64::from(replan_ms) / 1000.0),
            format!("disturbances[0].pose_rate={pose_rate}"),
            format!("disturbances[0].encoder_ticks={ticks}"),
        ]);
        prop_assert!(outside_envelope(&w.spec).is_empty());
        let s = run(&w, RunOptions { seed: Some(seed) }, &mut NullRecorder);
        for (stat, what) in [(&s.velocity, "v"), (&s.acceleration, "a"), (&s.jerk, "j")] {
            prop_assert!(
                stat.true_max <= stat.limit * 1.05,
                "true {} {} over {} + 5 %", what, stat.true_max, stat.limit
            );
        }
        prop_assert_eq!(s.planner_failures, 0);
    }
}

#[test]
fn a_world_outside_the_envelope_runs_and_is_warned_about() {
    let w = with(&[
        "disturbances[0].delay=0.08".into(),
        "disturbances[0].pose_rate=2".into(),
    ]);
    let s = run(&w, RunOptions::default(), &mut NullRecorder);
    assert!(
        matches!(s.outcome, Outcome::GoalReached { .. }),
        "{:?}",
        s.outcome
    );
    assert_eq!(
        s.envelope_warnings,
        [
            "disturbances[0].delay = 0.08: outside the supported envelope (at most 0.05 s); limit compliance is not shown there",
            "disturbances[0].pose_rate = 2: outside the supported envelope (every step (0) or at least 5 Hz); limit compliance is not shown there",
        ]
    );
    assert_eq!(s.envelope_warnings, w.facts().envelope_warnings);
}
