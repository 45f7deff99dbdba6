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
    /// The piece and spline parameter of each index sample.
    index_at: Vec<(usize, f64)>,
    /// A circle around each run of [`BLOCK`] index segments (centre, radius
    /// in m), so a window search skips the runs that cannot be nearest.
    blocks: Vec<(Point2<f64>, f64)>,
    /// The same samples as a parry2d polyline, for the global nearest search.
    index: parry2d::shape::Polyline,
    /// Half-width of the arc-length window searched around a hint, m.
    search_window: f64,
}

/// Largest spacing of the coarse index, m.
const INDEX_SPACING: f64 = 0.02;
/// Index segments per bounding circle.
const BLOCK: usize = 8;

/// The foot of a projection: on the spline (piece and parameter) or on
/// the straight extension beyond an open path's end (arc length, m).
#[derive(Clone, Copy, Debug, PartialEq)]
enum Foot {
    Spline { piece: usize, u: f64 },
    Beyond { s: f64 },
}

/// A circle around each run of [`BLOCK`] segments of the polyline
/// `points`: the centroid of the run's vertices, and the largest distance
/// from it to one of them (m).
fn bounding_circles(points: &[Point2<f64>]) -> Vec<(Point2<f64>, f64)> {
    let segments = points.len().saturating_sub(1);
    (0..segments.div_ceil(BLOCK))
        .map(|b| {
            let run = &points[b * BLOCK..=((b + 1) * BLOCK).min(segments)];
            let sum = run.iter().fold(Vector2::zeros(), |acc, p| acc + p.coords);
            let centre = Point2::from(sum / run.len() as f64);
            let radius = run.iter().map(|p| (p - centre).norm()).fold(0.0, f64::max);
            (centre, radius)
        })
        .collect()
}

/// Keeps `(d, foot)` in `best` if it is strictly nearer.
fn offer(best: &mut Option<(f64, Foot)>, d: f64, foot: Foot) {
    if best.is_none_or(|(bd, _)| d < bd) {
        *best = Some((d, foot));
    }
}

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
        check_spacing_and_turns(&points, closed)?;
        let pieces = spline::build(&points, closed);
        check_cusps(&pieces, count)?;
        let length = pieces.last().map_or(0.0, |p| p.s0 + p.table[spline::SUB]);
        let mut knot_s: Vec<f64> = pieces.iter().map(|p| p.s0).collect();
        knot_s.push(length);

        let ArcIndex {
            points: index_points,
            s: index_s,
            at: index_at,
        } = arc_length_index(&pieces, length);
        let blocks = bounding_circles(&index_points);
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
            index_at,
            blocks,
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
        let (p, t, _) = self.frame(s);
        Pose {
            x: p.x,
            y: p.y,
            theta: t.y.atan2(t.x),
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

    /// [`Path::project`] and the unit tangent there.
    fn project_with_tangent(
        &self,
        point: Point2<f64>,
        hint: Option<f64>,
    ) -> (Projection, Vector2<f64>) {
        let coarse = match hint {
            Some(h) if h.is_finite() => self.nearest_in_window(point, h),
            _ => self.nearest_global(point),
        };
        let (at, t, s) = self.foot_frame(self.refine(point, coarse));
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

    /// The foot at arc length `s`.
    fn foot_of(&self, s: f64) -> Foot {
        let s = if self.closed {
            s.rem_euclid(self.length)
        } else {
            s
        };
        if s < 0.0 || s > self.length {
            return Foot::Beyond { s };
        }
        let i = self.knot_s[..self.pieces.len()]
            .partition_point(|k| *k <= s)
            .saturating_sub(1);
        let piece = &self.pieces[i];
        Foot::Spline {
            piece: i,
            u: piece.u_at(s - piece.s0),
        }
    }

    /// Position, unit tangent and arc length of a foot.
    fn foot_frame(&self, foot: Foot) -> (Point2<f64>, Vector2<f64>, f64) {
        match foot {
            Foot::Spline { piece, u } => {
                let p = &self.pieces[piece];
                let r = p.r(u);
                (Point2::new(r.x, r.y), p.dr(u).normalize(), p.s0 + p.s_at(u))
            }
            Foot::Beyond { s } => {
                let (end, t, _) = self.frame(s.clamp(0.0, self.length));
                let beyond = s - s.clamp(0.0, self.length);
                (end + beyond * t, t, s)
            }
        }
    }

    fn nearest_global(&self, point: Point2<f64>) -> Foot {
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
            .unwrap_or_else(|| self.foot_of(s))
    }

    fn nearest_in_window(&self, point: Point2<f64>, hint: f64) -> Foot {
        let w = self.search_window;
        self.nearest_in_range(point, hint - w, hint + w)
            .unwrap_or_else(|| self.foot_of(hint))
    }

    /// Nearest point of the index segments whose arc length lies in `[lo, hi]`
    /// (wrapping on a closed path; extending beyond the ends on an open one).
    fn nearest_in_range(&self, point: Point2<f64>, lo: f64, hi: f64) -> Option<Foot> {
        let mut best: Option<(f64, Foot)> = None;
        // The run around the window's centre first, so the others prune.
        let mid = 0.5 * (lo + hi);
        self.for_segment_ranges(mid, mid, |range| self.scan(point, range, &mut best));
        self.for_segment_ranges(lo, hi, |range| self.scan(point, range, &mut best));
        // Beyond the ends of an open path, the straight extensions.
        if !self.closed {
            if lo < 0.0 {
                let along = (point - self.point(0.0))
                    .dot(&self.tangent(0.0))
                    .clamp(lo, 0.0);
                let d = (point - self.point(along)).norm_squared();
                offer(&mut best, d, Foot::Beyond { s: along });
            }
            if hi > self.length {
                let along = (point - self.point(self.length))
                    .dot(&self.tangent(self.length))
                    .clamp(0.0, hi - self.length);
                let s = self.length + along;
                let d = (point - self.point(s)).norm_squared();
                offer(&mut best, d, Foot::Beyond { s });
            }
        }
        best.map(|(_, foot)| foot)
    }

    /// Calls `each` with the index segments `start..stop` whose arc length
    /// meets `[lo, hi]`, once per lap on a closed path.
    fn for_segment_ranges(&self, lo: f64, hi: f64, mut each: impl FnMut(std::ops::Range<usize>)) {
        let n = self.index_points.len();
        let mut lap = |a: f64, b: f64| {
            if a <= b {
                let start = self.index_s.partition_point(|s| *s < a).saturating_sub(1);
                let end = self.index_s.partition_point(|s| *s <= b).min(n - 1);
                each(start..end.max(start + 1).min(n - 1));
            }
        };
        if self.closed {
            let mut offset = (lo / self.length).floor() * self.length;
            while offset <= hi {
                lap((lo - offset).max(0.0), (hi - offset).min(self.length));
                offset += self.length;
            }
        } else {
            lap(lo.max(0.0), hi.min(self.length));
        }
    }

    /// Offers each segment of `segments` to `best`, skipping every run of
    /// [`BLOCK`] whose circle is farther than the best so far.
    fn scan(
        &self,
        point: Point2<f64>,
        segments: std::ops::Range<usize>,
        best: &mut Option<(f64, Foot)>,
    ) {
        let mut k = segments.start;
        while k < segments.end {
            let block = k / BLOCK;
            let run_end = ((block + 1) * BLOCK).min(segments.end);
            let (centre, radius) = self.blocks[block];
            let gap = (point - centre).norm() - radius;
            let bound = best.map_or(f64::INFINITY, |(d, _)| d);
            if gap <= 0.0 || gap * gap < bound {
                for k in k..run_end {
                    let (d, foot) = self.segment_foot(point, k);
                    offer(best, d, foot);
                }
            }
            k = run_end;
        }
    }

    /// Squared distance to index segment `k` and the foot on it.
    fn segment_foot(&self, point: Point2<f64>, k: usize) -> (f64, Foot) {
        let (p, q) = (self.index_points[k], self.index_points[k + 1]);
        let seg = q - p;
        let len2 = seg.norm_squared();
        let t = if len2 > 0.0 {
            ((point - p).dot(&seg) / len2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let (piece, u0) = self.index_at[k];
        let (next, u1) = self.index_at[k + 1];
        let u1 = if next == piece {
            u1
        } else {
            self.pieces[piece].h
        };
        let d = (point - (p + t * seg)).norm_squared();
        (
            d,
            Foot::Spline {
                piece,
                u: u0 + t * (u1 - u0),
            },
        )
    }

    /// Newton steps on `(p − r(u))·r'(u) = 0` in the spline parameter,
    /// crossing into the neighbouring piece or onto an open path's straight
    /// extension, and kept within `2 · INDEX_SPACING` of the coarse foot.
    fn refine(&self, point: Point2<f64>, coarse: Foot) -> Foot {
        match coarse {
            Foot::Spline { piece, u } => self.refine_on_spline(point, piece, u),
            Foot::Beyond { s } => {
                let at_start = s <= 0.0;
                self.beyond(point, at_start).unwrap_or_else(|| {
                    let piece = if at_start { 0 } else { self.pieces.len() - 1 };
                    let u = if at_start { 0.0 } else { self.pieces[piece].h };
                    self.refine_on_spline(point, piece, u)
                })
            }
        }
    }

    fn refine_on_spline(&self, point: Point2<f64>, mut piece: usize, mut u: f64) -> Foot {
        let reach = 2.0 * INDEX_SPACING;
        let mut moved = 0.0;
        for _ in 0..12 {
            let p = &self.pieces[piece];
            let e = point.coords - p.r(u);
            let d1 = p.dr(u);
            let speed2 = d1.norm_squared();
            let curvature_term = (speed2 - e.dot(&p.ddr(u))).max(0.2 * speed2);
            let speed = speed2.sqrt();
            let ds = (e.dot(&d1) / curvature_term * speed).clamp(-reach - moved, reach - moved);
            moved += ds;
            let was = u;
            u += ds / speed;
            if u > p.h {
                match self.next_piece(piece) {
                    Some(n) => (piece, u) = (n, u - p.h),
                    None if was == p.h => {
                        return self
                            .beyond(point, false)
                            .unwrap_or(Foot::Spline { piece, u: p.h })
                    }
                    None => u = p.h,
                }
            } else if u < 0.0 {
                match self.previous_piece(piece) {
                    Some(n) => (piece, u) = (n, u + self.pieces[n].h),
                    None if was == 0.0 => {
                        return self
                            .beyond(point, true)
                            .unwrap_or(Foot::Spline { piece, u: 0.0 })
                    }
                    None => u = 0.0,
                }
            }
            if ds.abs() < 1e-13 * (1.0 + self.length) {
                break;
            }
        }
        Foot::Spline { piece, u }
    }

    /// The foot on the straight extension beyond the start (or the end) of
    /// an open path, if `point` lies beyond it.
    fn beyond(&self, point: Point2<f64>, at_start: bool) -> Option<Foot> {
        let (end_s, sign) = if at_start {
            (0.0, -1.0)
        } else {
            (self.length, 1.0)
        };
        let (end, t, _) = self.frame(end_s);
        let along = (point - end).dot(&t) * sign;
        (along > 0.0).then_some(Foot::Beyond {
            s: end_s + sign * along,
        })
    }

    fn next_piece(&self, piece: usize) -> Option<usize> {
        match piece + 1 {
            n if n < self.pieces.len() => Some(n),
            _ if self.closed => Some(0),
            _ => None,
        }
    }

    fn previous_piece(&self, piece: usize) -> Option<usize> {
        match piece {
            0 if self.closed => Some(self.pieces.len() - 1),
            0 => None,
            n => Some(n - 1),
        }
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

/// No two consecutive waypoints closer than [`MIN_WAYPOINT_SPACING`], no
/// turn at a waypoint sharper than [`MAX_TURN_DEG`].
fn check_spacing_and_turns(points: &[Point2<f64>], closed: bool) -> Result<(), PathError> {
    let count = points.len();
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
        let cos = (incoming.dot(&outgoing) / (incoming.norm() * outgoing.norm())).clamp(-1.0, 1.0);
        let angle_deg = cos.acos().to_degrees();
        if angle_deg > MAX_TURN_DEG {
            return Err(PathError::DoublesBack { index, angle_deg });
        }
    }
    Ok(())
}

/// No piece of the spline whose parametric speed nearly vanishes: a cusp.
fn check_cusps(pieces: &[spline::Piece], count: usize) -> Result<(), PathError> {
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
    Ok(())
}

/// The points of the projection index, every [`INDEX_SPACING`] or closer
/// (at least 8 per piece) and at the end: their positions, arc lengths and
/// `(piece, u)`.
fn arc_length_index(pieces: &[spline::Piece], length: f64) -> ArcIndex {
    let mut index_points = Vec::new();
    let mut index_s = Vec::new();
    let mut index_at = Vec::new();
    for (i, piece) in pieces.iter().enumerate() {
        let piece_len = piece.table[spline::SUB];
        let n = ((piece_len / INDEX_SPACING).ceil() as usize).max(8);
        for k in 0..n {
            let ds = piece_len * k as f64 / n as f64;
            let u = piece.u_at(ds);
            let p = piece.r(u);
            index_points.push(Point2::new(p.x, p.y));
            index_s.push(piece.s0 + ds);
            index_at.push((i, u));
        }
    }
    let last = pieces.last().expect("at least one piece");
    let end = last.r(last.h);
    index_points.push(Point2::new(end.x, end.y));
    index_s.push(length);
    index_at.push((pieces.len() - 1, last.h));
    ArcIndex {
        points: index_points,
        s: index_s,
        at: index_at,
    }
}

/// The projection index's points, their arc lengths (m) and `(piece, u)`.
struct ArcIndex {
    points: Vec<Point2<f64>>,
    s: Vec<f64>,
    at: Vec<(usize, f64)>,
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
