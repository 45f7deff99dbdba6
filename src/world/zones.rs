//! Polygon speed zones as stretches of the route: the route is sampled
//! every [`ZONE_SPACING`] m and each change between outside and inside is
//! refined by bisection to [`ZONE_TOLERANCE`] m. The zone covers an `s`
//! when the path point at `s` lies inside the polygon (the test the
//! simulation uses for friction zones), so a polygon that the route
//! crosses in less than `ZONE_SPACING` may be missed.

use parry2d::math::Vector;

use crate::path::Path;

/// Sampling of the route for polygon zones, m.
pub const ZONE_SPACING: f64 = 0.01;
/// Precision of a stretch's ends, m.
pub const ZONE_TOLERANCE: f64 = 1e-6;

/// The stretches `(s_start, s_end)` of `s0 ≤ s ≤ s1` whose path point
/// lies inside `polygon`, in order.
pub fn polygon_stretches(polygon: &[[f64; 2]], path: &Path, s0: f64, s1: f64) -> Vec<(f64, f64)> {
    let vertices: Vec<Vector> = polygon
        .iter()
        .map(|p| Vector::new(p[0] as f32, p[1] as f32))
        .collect();
    let inside = |s: f64| {
        let p = path.point(s);
        parry2d::utils::point_in_poly2d(Vector::new(p.x as f32, p.y as f32), &vertices)
    };
    let cells = (((s1 - s0) / ZONE_SPACING).ceil() as usize).max(1);
    let at = |i: usize| s0 + (s1 - s0) * i as f64 / cells as f64;
    let mut stretches = Vec::new();
    let mut open = inside(s0).then_some(s0);
    let mut was_inside = open.is_some();
    for i in 1..=cells {
        let is_inside = inside(at(i));
        if is_inside != was_inside {
            let edge = crossing(&inside, at(i - 1), at(i), was_inside);
            match open.take() {
                Some(start) => stretches.push((start, edge)),
                None => open = Some(edge),
            }
        }
        was_inside = is_inside;
    }
    if let Some(start) = open {
        stretches.push((start, s1));
    }
    stretches
}

/// Where `inside` changes from `at_a` between `a` and `b`, to
/// [`ZONE_TOLERANCE`]; the end on the inside.
fn crossing(inside: &impl Fn(f64) -> bool, mut a: f64, mut b: f64, at_a: bool) -> f64 {
    while b - a > ZONE_TOLERANCE {
        let m = 0.5 * (a + b);
        if inside(m) == at_a {
            a = m;
        } else {
            b = m;
        }
    }
    if at_a {
        a
    } else {
        b
    }
}

/// The polygon's area (shoelace), m².
pub fn area(polygon: &[[f64; 2]]) -> f64 {
    let twice: f64 = polygon
        .iter()
        .zip(polygon.iter().cycle().skip(1))
        .map(|(p, q)| p[0] * q[1] - q[0] * p[1])
        .sum();
    0.5 * twice.abs()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn straight() -> Path {
        Path::through(&[[0.0, 0.0], [5.0, 0.0], [10.0, 0.0]], false).unwrap()
    }

    #[test]
    fn a_square_across_a_straight_path_covers_its_width() {
        let square = [[2.0, -1.0], [4.0, -1.0], [4.0, 1.0], [2.0, 1.0]];
        let found = polygon_stretches(&square, &straight(), 0.0, 10.0);
        assert_eq!(found.len(), 1);
        assert!((found[0].0 - 2.0).abs() < 1e-5, "{found:?}");
        assert!((found[0].1 - 4.0).abs() < 1e-5, "{found:?}");
    }

    #[test]
    fn a_u_shape_gives_one_stretch_per_pass() {
        // Two prongs crossing the path, joined below it.
        let u = [
            [1.0, -2.0],
            [7.0, -2.0],
            [7.0, 1.0],
            [6.0, 1.0],
            [6.0, -1.0],
            [2.0, -1.0],
            [2.0, 1.0],
            [1.0, 1.0],
        ];
        let found = polygon_stretches(&u, &straight(), 0.0, 10.0);
        assert_eq!(found.len(), 2, "{found:?}");
        assert!((found[0].0 - 1.0).abs() < 1e-5 && (found[0].1 - 2.0).abs() < 1e-5);
        assert!((found[1].0 - 6.0).abs() < 1e-5 && (found[1].1 - 7.0).abs() < 1e-5);
    }

    #[test]
    fn a_polygon_over_the_start_opens_at_the_start() {
        let square = [[-1.0, -1.0], [3.0, -1.0], [3.0, 1.0], [-1.0, 1.0]];
        let found = polygon_stretches(&square, &straight(), 0.0, 10.0);
        assert_eq!(found[0].0, 0.0);
        assert!((found[0].1 - 3.0).abs() < 1e-5);
    }

    #[test]
    fn a_polygon_off_the_path_gives_nothing() {
        let square = [[2.0, 1.0], [4.0, 1.0], [4.0, 2.0], [2.0, 2.0]];
        assert!(polygon_stretches(&square, &straight(), 0.0, 10.0).is_empty());
    }

    #[test]
    fn area_ignores_orientation() {
        let cw = [[0.0, 0.0], [0.0, 2.0], [3.0, 2.0], [3.0, 0.0]];
        assert_eq!(area(&cw), 6.0);
        assert_eq!(area(&[[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]]), 0.0);
    }
}
