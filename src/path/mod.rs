//! Fixed-path geometry, in terms of arc length `s` (m).
//!
//! A [`Path`] is a G2 curve through waypoints (see [`spline`] for the
//! construction) reparameterized by arc length. Queries take `s ∈ [0, L]`;
//! on an open path, `s` outside that range extends the path along its end
//! tangents as straight lines (so a robot that overshoots the goal still
//! has a well-defined along-track position); on a closed path `s` wraps.
//!
//! Frames: every point and pose is in the `world` frame; the normal points
//! to the left of the direction of travel, so a positive lateral offset is
//! to the left.

pub mod spline;

use nalgebra::{Point2, Vector2};
use serde::Serialize;
use thiserror::Error;

use spline::Piece;

/// Smallest distance between consecutive waypoints, m.
pub const MIN_WAYPOINT_SPACING: f64 = 0.05;
/// Largest turn between consecutive chords at a waypoint, degrees.
pub const MAX_TURN_DEG: f64 = 120.0;
/// Largest number of waypoints.
pub const MAX_WAYPOINTS: usize = 10_000;

/// Why waypoints do not make a followable path.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum PathError {
    /// Too few waypoints.
    #[error("{count} waypoints: an open path needs at least 2, a closed one 3")]
    TooFewWaypoints {
        /// How many were given.
        count: usize,
    },
    /// Too many waypoints.
    #[error("{count} waypoints: at most {MAX_WAYPOINTS} are accepted")]
    TooManyWaypoints {
        /// How many were given.
        count: usize,
    },
    /// A coordinate is NaN or infinite.
    #[error("waypoint {index} = ({x}, {y}) is not finite")]
    NotFinite {
        /// Waypoint index.
        index: usize,
        /// Its coordinates.
        x: f64,
        /// Its coordinates.
        y: f64,
    },
    /// Two consecutive waypoints (the last and first of a closed path
    /// included) are closer than [`MIN_WAYPOINT_SPACING`].
    #[error("waypoints {index} and {next} are {distance} m apart, closer than the {MIN_WAYPOINT_SPACING} m minimum")]
    TooClose {
        /// First waypoint index.
        index: usize,
        /// Second waypoint index.
        next: usize,
        /// Their distance, m.
        distance: f64,
    },
    /// The path turns back on itself at a waypoint.
    #[error("the path turns by {angle_deg:.1}° at waypoint {index}, more than {MAX_TURN_DEG}°: it doubles back on itself")]
    DoublesBack {
        /// Waypoint index.
        index: usize,
        /// Turn between the incoming and outgoing chords, degrees.
        angle_deg: f64,
    },
    /// The spline through the waypoints stops (a cusp) between two of them.
    #[error("the spline has a cusp between waypoints {index} and {next}: place the waypoints more evenly")]
    Cusp {
        /// First waypoint index.
        index: usize,
        /// Second waypoint index.
        next: usize,
    },
}

/// A planar pose in the `world` frame: position (m) and heading (rad).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Pose {
    /// Position, m.
    pub x: f64,
    /// Position, m.
    pub y: f64,
    /// Heading, rad, counter-clockwise from the world x axis.
    pub theta: f64,
}

/// A world point expressed against the path.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Projection {
    /// Arc length of the nearest path point, m.
    pub s: f64,
    /// Signed lateral offset, m (positive to the left).
    pub lateral: f64,
}

/// A world pose expressed against the path.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PoseProjection {
    /// Arc length of the nearest path point, m.
    pub s: f64,
    /// Signed lateral offset, m (positive to the left).
    pub lateral: f64,
    /// Pose heading minus path heading, wrapped to `(−π, π]`, rad.
    pub heading_error: f64,
}

/// A stretch of path where the lateral-acceleration limit caps the speed
/// below `v_max`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SpeedCapStretch {
    /// Where it starts, m.
    pub s_start: f64,
    /// Where it ends, m.
    pub s_end: f64,
    /// The lowest cap on it, `sqrt(a_lat / |κ|)`, m/s.
    pub v_cap: f64,
}

/// A fixed, smooth path parameterized by arc length.
#[derive(Clone, Debug)]
pub struct Path {
    pieces: Vec<Piece>,
    closed: bool,
    length: f64,
    /// Arc length at each waypoint (the joints), m.
    knot_s: Vec<f64>,
    /// The coarse index: the path sampled densely, and the arc length of each sample.
    index_points: Vec<Point2<f64>>,
    index_s: Vec<f64>,
    /// The same samples as a parry2d polyline, for the global nearest search.
    index: parry2d::shape::Polyline,
    /// Half-width of the arc-length window searched around a hint, m.
    search_window: f64,
}

/// Largest spacing of the coarse index, m.
const INDEX_SPACING: f64 = 0.02;

/// `a` wrapped into [-π, π), rad.
pub fn wrap_angle(a: f64) -> f64 {
    let w =
        (a + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI) - std::f64::consts::PI;
    if w <= -std::f64::consts::PI {
        w + 2.0 * std::f64::consts::PI
    } else {
        w
    }
}

impl Path {
    /// The G2 path through `waypoints` (world frame, m). Checks the count,
    /// finiteness, spacing, sharp turns and cusps.
    pub fn through(waypoints: &[[f64; 2]], closed: bool) -> Result<Path, PathError> {
        let count = waypoints.len();
        if count < 2 || (closed && count < 3) {
            return Err(PathError::TooFewWaypoints { count });
        }
        if count > MAX_WAYPOINTS {
            return Err(PathError::TooManyWaypoints { count });
        }
        for (index, w) in waypoints.iter().enumerate() {
            if !(w[0].is_finite() && w[1].is_finite()) {
                return Err(PathError::NotFinite {
                    index,
                    x: w[0],
                    y: w[1],
                });
            }
        }
        let points: Vec<Point2<f64>> = waypoints.iter().map(|w| Point2::new(w[0], w[1])).collect();
        let chords = if closed { count } else { count - 1 };
        for i in 0..chords {
            let next = (i + 1) % count;
            let distance = (points[next] - points[i]).norm();
            if distance < MIN_WAYPOINT_SPACING {
                return Err(PathError::TooClose {
                    index: i,
                    next,
                    distance,
                });
            }
        }
        let corners: Vec<usize> = if closed {
            (0..count).collect()
        } else {
            (1..count - 1).collect()
        };
        for index in corners {
            let prev = points[(index + count - 1) % count];
            let next = points[(index + 1) % count];
            let incoming = points[index] - prev;
            let outgoing = next - points[index];
            let cos =
                (incoming.dot(&outgoing) / (incoming.norm() * outgoing.norm())).clamp(-1.0, 1.0);
            let angle_deg = cos.acos().to_degrees();
            if angle_deg > MAX_TURN_DEG {
                return Err(PathError::DoublesBack { index, angle_deg });
            }
        }
        let pieces = spline::build(&points, closed);
        for (index, piece) in pieces.iter().enumerate() {
            let min_speed = (0..=64)
                .map(|k| piece.dr(piece.h * k as f64 / 64.0).norm())
                .fold(f64::INFINITY, f64::min);
            // In the chord-length parameter |r'| is about 1; far below it is a cusp.
            if min_speed.is_nan() || min_speed <= 0.05 {
                return Err(PathError::Cusp {
                    index,
                    next: (index + 1) % count,
                });
            }
        }
        let length = pieces.last().map_or(0.0, |p| p.s0 + p.table[spline::SUB]);
        let mut knot_s: Vec<f64> = pieces.iter().map(|p| p.s0).collect();
        knot_s.push(length);

        let mut index_points = Vec::new();
        let mut index_s = Vec::new();
        for piece in &pieces {
            let piece_len = piece.table[spline::SUB];
            let n = ((piece_len / INDEX_SPACING).ceil() as usize).max(8);
            for k in 0..n {
                let ds = piece_len * k as f64 / n as f64;
                let u = piece.u_at(ds);
                let p = piece.r(u);
                index_points.push(Point2::new(p.x, p.y));
                index_s.push(piece.s0 + ds);
            }
        }
        let last = pieces.last().expect("at least one piece");
        let end = last.r(last.h);
        index_points.push(Point2::new(end.x, end.y));
        index_s.push(length);
        let vertices = index_points
            .iter()
            .map(|p| parry2d::math::Vector::new(p.x as f32, p.y as f32))
            .collect();
        let index = parry2d::shape::Polyline::new(vertices, None);
        Ok(Path {
            pieces,
            closed,
            length,
            knot_s,
            index_points,
            index_s,
            index,
            search_window: 1.0,
        })
    }

    /// Sets the half-width of the arc-length window that a projection with a
    /// hint searches (m, default 1). It must be shorter than the path between
    /// two branches that come near each other (a figure-eight's crossing).
    pub fn with_search_window(mut self, window: f64) -> Self {
        self.search_window = window;
        self
    }

    /// Total arc length `L`, m.
    pub fn length(&self) -> f64 {
        self.length
    }
    /// Whether the path is closed.
    pub fn is_closed(&self) -> bool {
        self.closed
    }
    /// Arc length of each waypoint, m (`L` last).
    pub fn knot_s(&self) -> &[f64] {
        &self.knot_s
    }

    /// The piece, its parameter and any straight extension beyond the ends.
    fn locate(&self, s: f64) -> (&Piece, f64, f64) {
        let s = if self.closed {
            s.rem_euclid(self.length)
        } else {
            s
        };
        if s <= 0.0 {
            let first = &self.pieces[0];
            return (first, 0.0, s);
        }
        if s >= self.length {
            let last = self.pieces.last().expect("at least one piece");
            return (last, last.h, s - self.length);
        }
        let i = match self.knot_s[..self.pieces.len()].binary_search_by(|x| x.total_cmp(&s)) {
            Ok(i) => i,
            Err(i) => i - 1,
        };
        let piece = &self.pieces[i];
        (piece, piece.u_at(s - piece.s0), 0.0)
    }

    /// Position, unit tangent and curvature at `s` from one evaluation of
    /// the spline: what [`Path::point`], [`Path::tangent`] and
    /// [`Path::curvature`] give, for a third of the cost (finding the
    /// spline parameter of an arc length is the expensive part).
    fn frame(&self, s: f64) -> (Point2<f64>, Vector2<f64>, f64) {
        let (piece, u, beyond) = self.locate(s);
        let d1 = piece.dr(u);
        let t = d1.normalize();
        let p = piece.r(u) + beyond * t;
        let kappa = if beyond != 0.0 {
            0.0
        } else {
            let d2 = piece.ddr(u);
            (d1.x * d2.y - d1.y * d2.x) / d1.norm().powi(3)
        };
        (Point2::new(p.x, p.y), t, kappa)
    }

    /// Position at `s`, world frame, m.
    pub fn point(&self, s: f64) -> Point2<f64> {
        let (piece, u, beyond) = self.locate(s);
        let t = piece.dr(u).normalize();
        let p = piece.r(u) + beyond * t;
        Point2::new(p.x, p.y)
    }
    /// Unit tangent at `s`.
    pub fn tangent(&self, s: f64) -> Vector2<f64> {
        let (piece, u, _) = self.locate(s);
        piece.dr(u).normalize()
    }
    /// Unit normal at `s`, pointing left.
    pub fn normal(&self, s: f64) -> Vector2<f64> {
        let t = self.tangent(s);
        Vector2::new(-t.y, t.x)
    }
    /// Heading of the tangent at `s`, rad.
    pub fn heading(&self, s: f64) -> f64 {
        let t = self.tangent(s);
        t.y.atan2(t.x)
    }
    /// Pose (position and heading) at `s`.
    pub fn pose(&self, s: f64) -> Pose {
        let p = self.point(s);
        Pose {
            x: p.x,
            y: p.y,
            theta: self.heading(s),
        }
    }
    /// Signed curvature `κ(s)`, 1/m (positive turning left); 0 on the straight extensions.
    pub fn curvature(&self, s: f64) -> f64 {
        let (piece, u, beyond) = self.locate(s);
        if beyond != 0.0 {
            return 0.0;
        }
        let d1 = piece.dr(u);
        let d2 = piece.ddr(u);
        (d1.x * d2.y - d1.y * d2.x) / d1.norm().powi(3)
    }
    /// `dκ/ds`, 1/m².
    pub fn curvature_derivative(&self, s: f64) -> f64 {
        let (piece, u, beyond) = self.locate(s);
        if beyond != 0.0 {
            return 0.0;
        }
        let d1 = piece.dr(u);
        let d2 = piece.ddr(u);
        let d3 = piece.dddr();
        let speed2 = d1.norm_squared();
        let speed = speed2.sqrt();
        let cross = d1.x * d2.y - d1.y * d2.x;
        let cross_dot = d1.x * d3.y - d1.y * d3.x;
        let dkappa_du = (cross_dot * speed2 - 3.0 * cross * d1.dot(&d2)) / speed.powi(5);
        dkappa_du / speed
    }

    /// Projects a world point onto the path. With a hint (the previous `s`)
    /// only the window of [`with_search_window`](Self::with_search_window)
    /// around it is searched, which keeps the answer on the right branch
    /// where the path comes back near itself; without one, the parry2d
    /// polyline index finds the nearest sample globally. Either way Newton
    /// steps on the spline refine the coarse answer.
    pub fn project(&self, point: Point2<f64>, hint: Option<f64>) -> Projection {
        self.project_with_tangent(point, hint).0
    }

    /// [`Path::project`] and the unit tangent there, from one evaluation
    /// of the spline.
    fn project_with_tangent(
        &self,
        point: Point2<f64>,
        hint: Option<f64>,
    ) -> (Projection, Vector2<f64>) {
        let coarse = match hint {
            Some(h) if h.is_finite() => self.nearest_in_window(point, h),
            _ => self.nearest_global(point),
        };
        let s = self.refine(point, coarse);
        let (at, t, _) = self.frame(s);
        let lateral = (point - at).dot(&Vector2::new(-t.y, t.x));
        let s = if self.closed {
            s.rem_euclid(self.length)
        } else {
            s
        };
        (Projection { s, lateral }, t)
    }

    /// Projects a pose: arc length, lateral offset and heading error.
    pub fn project_pose(&self, pose: Pose, hint: Option<f64>) -> PoseProjection {
        let (p, t) = self.project_with_tangent(Point2::new(pose.x, pose.y), hint);
        PoseProjection {
            s: p.s,
            lateral: p.lateral,
            heading_error: wrap_angle(pose.theta - t.y.atan2(t.x)),
        }
    }

    fn nearest_global(&self, point: Point2<f64>) -> f64 {
        use parry2d::query::PointQueryWithLocation;
        use parry2d::shape::SegmentPointLocation;
        let query = parry2d::math::Vector::new(point.x as f32, point.y as f32);
        let (_, (segment, location)) = self.index.project_local_point_and_get_location(query, true);
        let i = segment as usize;
        let (a, b) = (i, (i + 1).min(self.index_s.len() - 1));
        let s = match location {
            SegmentPointLocation::OnVertex(v) => {
                if v == 0 {
                    self.index_s[a]
                } else {
                    self.index_s[b]
                }
            }
            SegmentPointLocation::OnEdge(w) => {
                self.index_s[a] * w[0] as f64 + self.index_s[b] * w[1] as f64
            }
        };
        // The f32 index is only coarse: finish on the f64 samples around it.
        self.nearest_in_range(point, s - 4.0 * INDEX_SPACING, s + 4.0 * INDEX_SPACING)
            .unwrap_or(s)
    }

    fn nearest_in_window(&self, point: Point2<f64>, hint: f64) -> f64 {
        let w = self.search_window;
        self.nearest_in_range(point, hint - w, hint + w)
            .unwrap_or(hint)
    }

    /// Nearest point of the index segments whose arc length lies in `[lo, hi]`
    /// (wrapping on a closed path; extending beyond the ends on an open one).
    fn nearest_in_range(&self, point: Point2<f64>, lo: f64, hi: f64) -> Option<f64> {
        let n = self.index_points.len();
        let mut best: Option<(f64, f64)> = None;
        let mut consider = |s: f64, q: Point2<f64>| {
            let d = (point - q).norm_squared();
            if best.is_none_or(|(bd, _)| d < bd) {
                best = Some((d, s));
            }
        };
        let ranges: Vec<(f64, f64, f64)> = if self.closed {
            // Shift the window into [0, L) copies: (lo, hi, offset).
            let mut v = Vec::new();
            let mut offset = (lo / self.length).floor() * self.length;
            while offset < hi {
                v.push((
                    (lo - offset).max(0.0),
                    (hi - offset).min(self.length),
                    offset,
                ));
                offset += self.length;
            }
            v
        } else {
            vec![(lo.max(0.0), hi.min(self.length), 0.0)]
        };
        for (a, b, offset) in ranges {
            let start = self.index_s.partition_point(|s| *s < a).saturating_sub(1);
            let end = self.index_s.partition_point(|s| *s <= b).min(n - 1);
            for k in start..end.max(start + 1).min(n - 1) {
                let (p, q) = (self.index_points[k], self.index_points[k + 1]);
                let seg = q - p;
                let len2 = seg.norm_squared();
                let t = if len2 > 0.0 {
                    ((point - p).dot(&seg) / len2).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                let s = self.index_s[k] + t * (self.index_s[k + 1] - self.index_s[k]);
                consider(s + offset, p + t * seg);
            }
        }
        // Beyond the ends of an open path, the straight extensions.
        if !self.closed {
            if lo < 0.0 {
                let along = (point - self.point(0.0))
                    .dot(&self.tangent(0.0))
                    .clamp(lo, 0.0);
                consider(along, self.point(along));
            }
            if hi > self.length {
                let along = (point - self.point(self.length))
                    .dot(&self.tangent(self.length))
                    .clamp(0.0, hi - self.length);
                consider(self.length + along, self.point(self.length + along));
            }
        }
        best.map(|(_, s)| s)
    }

    /// Newton steps on `(p − r(s))·T(s) = 0`, kept near the coarse answer.
    fn refine(&self, point: Point2<f64>, coarse: f64) -> f64 {
        let mut s = coarse;
        let reach = 2.0 * INDEX_SPACING;
        for _ in 0..12 {
            let (at, t, kappa) = self.frame(s);
            let e = point - at;
            let n = Vector2::new(-t.y, t.x);
            let along = e.dot(&t);
            let denom = (1.0 - kappa * e.dot(&n)).max(0.2);
            let next = (s + along / denom).clamp(coarse - reach, coarse + reach);
            let done = (next - s).abs() < 1e-13 * (1.0 + self.length);
            s = next;
            if done {
                break;
            }
        }
        s
    }

    /// `(min κ, max κ)` over the path, 1/m, sampled every `spacing` m.
    pub fn curvature_range(&self, spacing: f64) -> (f64, f64) {
        let n = ((self.length / spacing).ceil() as usize).max(1);
        (0..=n)
            .map(|k| self.curvature(self.length * k as f64 / n as f64))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), k| {
                (lo.min(k), hi.max(k))
            })
    }

    /// The stretches where `sqrt(a_lat / |κ|) < v_max`, sampled every
    /// `spacing` m.
    pub fn speed_cap_stretches(
        &self,
        a_lat: f64,
        v_max: f64,
        spacing: f64,
    ) -> Vec<SpeedCapStretch> {
        let n = ((self.length / spacing).ceil() as usize).max(1);
        let mut out: Vec<SpeedCapStretch> = Vec::new();
        let mut open: Option<SpeedCapStretch> = None;
        for k in 0..=n {
            let s = self.length * k as f64 / n as f64;
            let kappa = self.curvature(s).abs();
            let cap = if kappa > 0.0 {
                (a_lat / kappa).sqrt()
            } else {
                f64::INFINITY
            };
            if cap < v_max {
                match open.as_mut() {
                    Some(st) => {
                        st.s_end = s;
                        st.v_cap = st.v_cap.min(cap);
                    }
                    None => {
                        open = Some(SpeedCapStretch {
                            s_start: s,
                            s_end: s,
                            v_cap: cap,
                        })
                    }
                }
            } else if let Some(st) = open.take() {
                out.push(st);
            }
        }
        out.extend(open);
        out
    }

    /// Points along the path every `spacing` m or closer, with their `s`.
    pub fn samples(&self, spacing: f64) -> Vec<(f64, Point2<f64>)> {
        let n = ((self.length / spacing).ceil() as usize).max(1);
        (0..=n)
            .map(|k| {
                let s = self.length * k as f64 / n as f64;
                (s, self.point(s))
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn straight_line_is_its_own_arc_length() {
        let path = Path::through(&[[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]], false).unwrap();
        assert!((path.length() - 2.0).abs() < 1e-12);
        assert!((path.point(1.5).x - 1.5).abs() < 1e-12);
        assert_eq!(path.curvature(0.7), 0.0);
    }

    #[test]
    fn wrap_angle_is_in_half_open_interval() {
        assert!((wrap_angle(3.0 * std::f64::consts::PI) - std::f64::consts::PI).abs() < 1e-12);
        assert!((wrap_angle(-0.5) + 0.5).abs() < 1e-15);
    }
}
