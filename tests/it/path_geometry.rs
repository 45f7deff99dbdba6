//! Path geometry: arc length, curvature, continuity, projection.

use std::f64::consts::PI;

use itersteer::path::{Path, Pose};
use nalgebra::Point2;

fn s_curve() -> Path {
    Path::through(
        &[
            [0.0, 0.0],
            [2.0, 0.0],
            [4.0, 1.5],
            [6.0, 1.5],
            [8.0, 0.0],
            [10.0, 0.0],
        ],
        false,
    )
    .unwrap()
}

/// A figure-eight (lemniscate of Gerono) through 32 waypoints; it crosses itself at the origin.
fn figure_eight() -> Path {
    let pts: Vec<[f64; 2]> = (0..32)
        .map(|k| {
            let t = 2.0 * PI * k as f64 / 32.0;
            [4.0 * t.sin(), 2.0 * (2.0 * t).sin()]
        })
        .collect();
    Path::through(&pts, true).unwrap()
}

/// Distance between two arc lengths on a closed path.
fn lap_distance(path: &Path, a: f64, b: f64) -> f64 {
    let x = (a - b).rem_euclid(path.length());
    x.min(path.length() - x)
}

#[test]
fn arc_length_matches_fine_polyline_integration() {
    for path in [s_curve(), figure_eight()] {
        let n = 400_000;
        let mut total = 0.0;
        let mut prev = path.point(0.0);
        for k in 1..=n {
            let p = path.point(path.length() * k as f64 / n as f64);
            total += (p - prev).norm();
            prev = p;
        }
        let rel = (total - path.length()).abs() / path.length();
        assert!(rel < 1e-6, "relative error {rel}");
        // The parameter is arc length: short chords are as long as their Δs.
        let ds = 1e-3;
        for k in 0..200 {
            let s = path.length() * k as f64 / 200.0;
            let chord = (path.point(s + ds) - path.point(s)).norm();
            assert!((chord / ds - 1.0).abs() < 1e-4, "s = {s}: chord {chord}");
        }
    }
}

#[test]
fn circle_through_waypoints_has_curvature_of_its_radius() {
    let r = 3.0;
    let pts: Vec<[f64; 2]> = (0..64)
        .map(|k| {
            let t = 2.0 * PI * k as f64 / 64.0;
            [r * t.cos(), r * t.sin()]
        })
        .collect();
    let path = Path::through(&pts, true).unwrap();
    assert!((path.length() - 2.0 * PI * r).abs() / (2.0 * PI * r) < 1e-5);
    for k in 0..100 {
        let s = path.length() * k as f64 / 100.0;
        let kappa = path.curvature(s);
        assert!((kappa - 1.0 / r).abs() < 1e-3 / r, "κ({s}) = {kappa}");
    }
}

#[test]
fn curvature_is_continuous_across_every_joint() {
    for path in [s_curve(), figure_eight()] {
        let joints: Vec<f64> = path.knot_s().to_vec();
        for &s in &joints[1..joints.len() - 1] {
            let eps = 1e-7;
            let jump = (path.curvature(s + eps) - path.curvature(s - eps)).abs();
            assert!(jump < 1e-4, "κ jumps by {jump} at s = {s}");
            let turn = (path.heading(s + eps) - path.heading(s - eps)).abs();
            assert!(turn < 1e-5, "heading jumps by {turn} at s = {s}");
        }
    }
}

#[test]
fn pose_derivatives_agree_with_tangent_and_curvature() {
    let path = s_curve();
    let h = 1e-5;
    for k in 1..100 {
        let s = path.length() * (k as f64 + 0.37) / 100.0;
        let dp = (path.point(s + h) - path.point(s - h)) / (2.0 * h);
        assert!((dp - path.tangent(s)).norm() < 1e-7, "s = {s}");
        let dtheta = (path.heading(s + h) - path.heading(s - h)) / (2.0 * h);
        assert!((dtheta - path.curvature(s)).abs() < 1e-6, "s = {s}");
        if path.knot_s().iter().all(|k| (k - s).abs() > 2.0 * h) {
            let dk = (path.curvature(s + h) - path.curvature(s - h)) / (2.0 * h);
            assert!(
                (dk - path.curvature_derivative(s)).abs() < 1e-4,
                "s = {s}: {dk} vs {}",
                path.curvature_derivative(s)
            );
        }
    }
}

#[test]
fn projection_round_trips_offset_points() {
    for path in [s_curve(), figure_eight()] {
        for k in 0..300 {
            let s = path.length() * (k as f64 + 0.5) / 300.0;
            for d in [-0.2, 0.0, 0.15] {
                let p = path.point(s) + d * path.normal(s);
                let proj = path.project(p, Some(s + 0.1));
                let ds = if path.is_closed() {
                    lap_distance(&path, proj.s, s)
                } else {
                    (proj.s - s).abs()
                };
                assert!(
                    ds < 1e-9 && (proj.lateral - d).abs() < 1e-9,
                    "s = {s}, d = {d}: {proj:?}"
                );
            }
        }
    }
}

#[test]
fn projection_at_the_figure_eight_crossing_stays_on_its_branch() {
    let path = figure_eight();
    // The two passes through the origin are half a lap apart.
    let crossings: Vec<f64> = path
        .samples(0.001)
        .into_iter()
        .filter(|(_, p)| p.coords.norm() < 1e-3)
        .map(|(s, _)| s)
        .collect();
    let first = crossings[0];
    let second = crossings
        .iter()
        .copied()
        .find(|s| (s - first).abs() > 1.0)
        .unwrap();
    for &branch in &[first, second] {
        for d in [-0.05, 0.0, 0.05] {
            let p = path.point(branch) + d * path.normal(branch);
            let proj = path.project(p, Some(branch - 0.3));
            assert!(
                lap_distance(&path, proj.s, branch) < 1e-9,
                "branch {branch}: {proj:?}"
            );
            assert!((proj.lateral - d).abs() < 1e-9);
        }
    }
    // Without a hint either branch is a correct nearest point.
    let proj = path.project(Point2::new(0.0, 0.0), None);
    assert!(
        lap_distance(&path, proj.s, first) < 1e-6 || lap_distance(&path, proj.s, second) < 1e-6,
        "{proj:?}"
    );
}

#[test]
fn pose_projection_reports_heading_error() {
    let path = s_curve();
    let s = 5.0;
    let pose = path.pose(s);
    let turned = Pose {
        theta: pose.theta + 0.3,
        ..pose
    };
    let proj = path.project_pose(turned, Some(s));
    assert!((proj.s - s).abs() < 1e-9 && proj.lateral.abs() < 1e-9);
    assert!((proj.heading_error - 0.3).abs() < 1e-12);
}

#[test]
fn open_path_extends_straight_beyond_its_ends() {
    let path = s_curve();
    let end = path.point(path.length());
    let beyond = end + 0.5 * path.tangent(path.length());
    let proj = path.project(beyond, Some(path.length()));
    assert!((proj.s - (path.length() + 0.5)).abs() < 1e-9, "{proj:?}");
    assert_eq!(path.curvature(path.length() + 0.2), 0.0);
}

/// The nearest of the path points every millimetre of arc length in
/// `[lo, hi]`: its distance from `p`, m.
fn brute_force_distance(path: &Path, p: Point2<f64>, lo: f64, hi: f64) -> f64 {
    let n = ((hi - lo) / 1e-3).ceil() as usize;
    (0..=n)
        .map(|k| (p - path.point(lo + (hi - lo) * k as f64 / n as f64)).norm())
        .fold(f64::INFINITY, f64::min)
}

proptest::proptest! {
    // A fixed seed keeps CI reproducible.
    #![proptest_config(proptest::test_runner::Config {
        rng_seed: proptest::test_runner::RngSeed::Fixed(206),
        ..proptest::test_runner::Config::default()
    })]
    #[test]
    fn projection_is_the_nearest_point_of_the_searched_window(
        closed in proptest::bool::ANY,
        at in 0.0..1.0f64,
        offset in -0.3..0.3f64,
        slide in -0.5..0.5f64,
        hint_error in -0.2..0.2f64,
    ) {
        let path = if closed { figure_eight() } else { s_curve() };
        // Beyond an open path's ends too: `slide` reaches half a metre out.
        let s = path.length() * at + slide;
        let p = path.point(s) + offset * path.normal(s);
        let hint = s + hint_error;
        let proj = path.project(p, Some(hint));
        let foot = path.point(proj.s);
        let distance = (p - foot).norm();
        // The window is 1 m either side of the hint (the default).
        let nearest = brute_force_distance(&path, p, hint - 1.0, hint + 1.0);
        proptest::prop_assert!(distance <= nearest + 1e-9, "{proj:?}: {distance} > {nearest}");
        proptest::prop_assert!((proj.lateral.abs() - distance).abs() < 1e-9, "{proj:?}: {distance}");
        proptest::prop_assert!(
            (p - foot).dot(&path.tangent(proj.s)).abs() < 1e-9,
            "the foot {proj:?} is not orthogonal"
        );
    }
}

#[test]
fn open_path_extends_straight_before_its_start() {
    let path = s_curve();
    let behind = path.point(0.0) - 0.4 * path.tangent(0.0) + 0.1 * path.normal(0.0);
    let proj = path.project(behind, Some(0.0));
    assert!((proj.s + 0.4).abs() < 1e-12, "{proj:?}");
    assert!((proj.lateral - 0.1).abs() < 1e-12, "{proj:?}");
}
