//! The C2 cubic spline through the waypoints, and its arc-length table.
//!
//! Each coordinate is an interpolating cubic spline in a chord-length
//! parameter `u` (natural end conditions for an open path, periodic for a
//! closed one). Both coordinates are then twice continuously
//! differentiable in `u`, and wherever `|r'(u)| > 0` the curvature
//! `κ = (x'y'' − y'x'')/|r'|³` is continuous: the path is G2, as the
//! unicycle's `ω = κ(s) v` needs. `dκ/ds` jumps at the waypoints (that
//! would take G3), which costs nothing since only `κ` is commanded.

use nalgebra::{DMatrix, DVector, Point2, Vector2};

/// One cubic piece `r(u) = a + b u + c u² + d u³`, `u ∈ [0, h]`.
#[derive(Clone, Debug)]
pub(crate) struct Piece {
    pub a: Vector2<f64>,
    pub b: Vector2<f64>,
    pub c: Vector2<f64>,
    pub d: Vector2<f64>,
    /// Parameter length (the chord length), m.
    pub h: f64,
    /// Arc length at `u = 0`, m.
    pub s0: f64,
    /// Arc length at each sub-interval boundary `u = h j / SUB`, from `s0`.
    pub table: [f64; SUB + 1],
    /// `|r'(u)|` at each sub-interval boundary (`ds/du`).
    pub speed: [f64; SUB + 1],
}

/// Sub-intervals per piece of the arc-length table.
pub(crate) const SUB: usize = 16;

impl Piece {
    #[inline]
    pub fn r(&self, u: f64) -> Vector2<f64> {
        self.a + u * (self.b + u * (self.c + u * self.d))
    }
    #[inline]
    pub fn dr(&self, u: f64) -> Vector2<f64> {
        self.b + u * (2.0 * self.c + 3.0 * u * self.d)
    }
    #[inline]
    pub fn ddr(&self, u: f64) -> Vector2<f64> {
        2.0 * self.c + 6.0 * u * self.d
    }
    #[inline]
    pub fn dddr(&self) -> Vector2<f64> {
        6.0 * self.d
    }
    /// Arc length from `u0` to `u1` (8-point Gauss–Legendre; the speed is
    /// the square root of a quartic, smooth on one sub-interval).
    pub fn arc(&self, u0: f64, u1: f64) -> f64 {
        const X: [f64; 4] = [
            0.183_434_642_495_649_8,
            0.525_532_409_916_329,
            0.796_666_477_413_626_7,
            0.960_289_856_497_536_3,
        ];
        const W: [f64; 4] = [
            0.362_683_783_378_362,
            0.313_706_645_877_887_3,
            0.222_381_034_453_374_5,
            0.101_228_536_290_376_3,
        ];
        let mid = 0.5 * (u0 + u1);
        let half = 0.5 * (u1 - u0);
        let mut sum = 0.0;
        for (x, w) in X.iter().zip(W) {
            sum += w * (self.dr(mid + half * x).norm() + self.dr(mid - half * x).norm());
        }
        sum * half
    }
    /// The sub-interval `j` holding `u` and its start `h j / SUB`.
    fn sub_of_u(&self, u: f64) -> (usize, f64) {
        let j = ((u / self.h * SUB as f64) as usize).min(SUB - 1);
        (j, self.h * j as f64 / SUB as f64)
    }
    /// Arc length from the piece start to `u`, m.
    pub fn s_at(&self, u: f64) -> f64 {
        let (j, lo) = self.sub_of_u(u.clamp(0.0, self.h));
        self.table[j] + self.arc(lo, u.clamp(0.0, self.h))
    }
    /// The parameter `u` where the arc length from the piece start is `ds`.
    ///
    /// The start is the cubic Hermite interpolant of `u(s)` on the table's
    /// sub-interval (its slopes `1/|r'|` are known at both ends), which is
    /// within `O(Δs⁴)`; Newton steps on the Gauss–Legendre arc then finish
    /// to round-off in one or two.
    pub fn u_at(&self, ds: f64) -> f64 {
        let j = match self.table.binary_search_by(|x| x.total_cmp(&ds)) {
            Ok(j) => j.min(SUB - 1),
            Err(j) => j.saturating_sub(1).min(SUB - 1),
        };
        let (lo, hi) = (
            self.h * j as f64 / SUB as f64,
            self.h * (j + 1) as f64 / SUB as f64,
        );
        let span = self.table[j + 1] - self.table[j];
        if span <= 0.0 {
            return lo;
        }
        let x = ((ds - self.table[j]) / span).clamp(0.0, 1.0);
        let (m0, m1) = (span / self.speed[j], span / self.speed[j + 1]);
        let (x2, x3) = (x * x, x * x * x);
        let mut u = lo * (2.0 * x3 - 3.0 * x2 + 1.0)
            + m0 * (x3 - 2.0 * x2 + x)
            + hi * (3.0 * x2 - 2.0 * x3)
            + m1 * (x3 - x2);
        u = u.clamp(lo, hi);
        for _ in 0..8 {
            let f = self.table[j] + self.arc(lo, u) - ds;
            let speed = self.dr(u).norm();
            if speed <= 0.0 {
                break;
            }
            let step = f / speed;
            u = (u - step).clamp(lo, hi);
            if step.abs() < 1e-14 * (1.0 + self.h) {
                break;
            }
        }
        u
    }
}

/// Second derivatives of the interpolating spline of `values` over knot
/// spacings `h` (natural or periodic).
fn second_derivatives(values: &[f64], h: &[f64], closed: bool) -> Vec<f64> {
    let n = h.len(); // number of pieces
    if closed {
        // Unknowns M_0 .. M_{n-1}, indices modulo n.
        let mut m = DMatrix::<f64>::zeros(n, n);
        let mut rhs = DVector::<f64>::zeros(n);
        for i in 0..n {
            let prev = (i + n - 1) % n;
            let next = (i + 1) % n;
            m[(i, prev)] += h[prev];
            m[(i, i)] += 2.0 * (h[prev] + h[i]);
            m[(i, next)] += h[i];
            let slope_next = (values[(i + 1) % n] - values[i]) / h[i];
            let slope_prev = (values[i] - values[prev]) / h[prev];
            rhs[i] = 6.0 * (slope_next - slope_prev);
        }
        let solved = m.lu().solve(&rhs).unwrap_or_else(|| DVector::zeros(n));
        let mut out: Vec<f64> = solved.iter().copied().collect();
        out.push(out[0]);
        out
    } else {
        // Natural ends: M_0 = M_n = 0; a tridiagonal system for the rest.
        let mut out = vec![0.0; n + 1];
        if n < 2 {
            return out;
        }
        let k = n - 1;
        let mut diag = vec![0.0; k];
        let mut upper = vec![0.0; k];
        let mut rhs = vec![0.0; k];
        for i in 1..n {
            diag[i - 1] = 2.0 * (h[i - 1] + h[i]);
            upper[i - 1] = h[i];
            rhs[i - 1] =
                6.0 * ((values[i + 1] - values[i]) / h[i] - (values[i] - values[i - 1]) / h[i - 1]);
        }
        // Thomas algorithm; the system is diagonally dominant.
        for i in 1..k {
            let f = h[i] / diag[i - 1];
            diag[i] -= f * upper[i - 1];
            rhs[i] -= f * rhs[i - 1];
        }
        out[k] = rhs[k - 1] / diag[k - 1];
        for i in (1..k).rev() {
            out[i] = (rhs[i - 1] - upper[i - 1] * out[i + 1]) / diag[i - 1];
        }
        out
    }
}

/// The pieces through `points` (for a closed path the first point is not
/// repeated at the end).
pub(crate) fn build(points: &[Point2<f64>], closed: bool) -> Vec<Piece> {
    let mut knots: Vec<Point2<f64>> = points.to_vec();
    if closed {
        knots.push(points[0]);
    }
    let h: Vec<f64> = knots.windows(2).map(|w| (w[1] - w[0]).norm()).collect();
    let xs: Vec<f64> = knots.iter().map(|p| p.x).collect();
    let ys: Vec<f64> = knots.iter().map(|p| p.y).collect();
    let (mx, my) = if closed {
        (
            second_derivatives(&xs[..xs.len() - 1], &h, true),
            second_derivatives(&ys[..ys.len() - 1], &h, true),
        )
    } else {
        (
            second_derivatives(&xs, &h, false),
            second_derivatives(&ys, &h, false),
        )
    };
    let mut pieces = Vec::with_capacity(h.len());
    let mut s0 = 0.0;
    for i in 0..h.len() {
        let hi = h[i];
        let coef = |y: &[f64], m: &[f64]| {
            let a = y[i];
            let c = m[i] / 2.0;
            let d = (m[i + 1] - m[i]) / (6.0 * hi);
            let b = (y[i + 1] - y[i]) / hi - hi * (2.0 * m[i] + m[i + 1]) / 6.0;
            (a, b, c, d)
        };
        let (ax, bx, cx, dx) = coef(&xs, &mx);
        let (ay, by, cy, dy) = coef(&ys, &my);
        let mut piece = Piece {
            a: Vector2::new(ax, ay),
            b: Vector2::new(bx, by),
            c: Vector2::new(cx, cy),
            d: Vector2::new(dx, dy),
            h: hi,
            s0,
            table: [0.0; SUB + 1],
            speed: [0.0; SUB + 1],
        };
        for j in 0..=SUB {
            piece.speed[j] = piece.dr(hi * j as f64 / SUB as f64).norm();
        }
        for j in 0..SUB {
            let (u0, u1) = (hi * j as f64 / SUB as f64, hi * (j + 1) as f64 / SUB as f64);
            piece.table[j + 1] = piece.table[j] + piece.arc(u0, u1);
        }
        s0 += piece.table[SUB];
        pieces.push(piece);
    }
    pieces
}
