//! A plan drawn like Figures 3–5 of the paper: jerk and acceleration in the
//! upper panel, velocity and position in the lower one, against time; the
//! limits as dashed lines; the continuous-time curves between the samples
//! with the samples as dots, so what happens between samples shows.

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::{Figure, FigureError, FONT};
use crate::mtc::{CapProfile, Limits, Plan, State};

/// Figure size, pixels.
pub const SIZE: (u32, u32) = (900, 720);
/// Points of the continuous curves.
const CURVE_POINTS: usize = 1500;

const JERK: RGBColor = RGBColor(120, 120, 120);
const ACCELERATION: RGBColor = RGBColor(200, 40, 40);
const VELOCITY: RGBColor = RGBColor(30, 90, 200);
const POSITION: RGBColor = RGBColor(20, 140, 60);
const CAP: RGBColor = RGBColor(230, 140, 0);

/// What to draw: the plan, its limits, and the time axis's end (s); `None`
/// ends it at `tf` rounded up to half a second.
pub struct PlanFigure<'a> {
    /// The plan.
    pub plan: &'a Plan,
    /// Its limits.
    pub limits: Limits,
    /// End of the time axis, s.
    pub t_end: Option<f64>,
    /// Title.
    pub title: String,
    /// A speed cap along the path the plan keeps, drawn against time as
    /// `cap(s(t))`, when it has one.
    pub cap: Option<&'a CapProfile>,
}

/// The time span of the paper's figure of example `n` (1, 2, 3), s.
pub fn paper_span(n: u8) -> Option<f64> {
    match n {
        1 => Some(6.0),
        2 => Some(3.5),
        3 => Some(4.0),
        _ => None,
    }
}

fn range(values: impl Iterator<Item = f64>, pad: f64) -> std::ops::Range<f64> {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    let span = (hi - lo).max(1e-6);
    (lo - pad * span)..(hi + pad * span)
}

/// The corner of a panel that the curves cross least, for the legend;
/// `points` are in fractions of the panel (0 to 1 on both axes).
pub(crate) fn quiet_corner(points: impl Iterator<Item = (f64, f64)>) -> SeriesLabelPosition {
    let mut counts = [0usize; 4];
    for (x, y) in points {
        let left = x < 0.4;
        let right = x > 0.6;
        let top = y > 0.6;
        let bottom = y < 0.4;
        for (i, hit) in [top && left, top && right, bottom && left, bottom && right]
            .into_iter()
            .enumerate()
        {
            counts[i] += usize::from(hit);
        }
    }
    let best = (0..4).min_by_key(|&i| counts[i]).unwrap_or(1);
    [
        SeriesLabelPosition::UpperLeft,
        SeriesLabelPosition::UpperRight,
        SeriesLabelPosition::LowerLeft,
        SeriesLabelPosition::LowerRight,
    ][best]
        .clone()
}

/// Tick labels with as many decimals as a tenth of the span needs, and
/// never a `-0.0`.
pub fn tick_label(span: f64) -> impl Fn(&f64) -> String {
    let decimals = (-(span / 10.0).log10().floor()).clamp(0.0, 6.0) as usize;
    move |v: &f64| {
        let text = format!("{v:.decimals$}");
        if text
            .trim_start_matches('-')
            .chars()
            .all(|c| c == '0' || c == '.')
        {
            text.trim_start_matches('-').to_string()
        } else {
            text
        }
    }
}

pub(crate) fn fraction(value: f64, range: &std::ops::Range<f64>) -> f64 {
    (value - range.start) / (range.end - range.start)
}

/// One point of the evaluated curve: `(t, s, v, a, j)`.
type CurvePoint = (f64, f64, f64, f64, f64);

impl PlanFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String>
    where
        DB::ErrorType: 'static,
    {
        let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        root.fill(&WHITE).map_err(e)?;
        let plan = self.plan;
        let tf = plan.tf();
        let t_end = self.t_end.unwrap_or((tf * 2.0).ceil() / 2.0).max(tf);
        let ts = plan.trajectory.ts();
        let jerk = plan.trajectory.jerk();
        let n = CURVE_POINTS;
        let curve: Vec<(f64, f64, f64, f64, f64)> = (0..=n)
            .map(|i| {
                let t = t_end * i as f64 / n as f64;
                let (x, j) = plan.evaluate(t.min(tf));
                (t, x.s, x.v, x.a, if t <= tf { j } else { 0.0 })
            })
            .collect();
        // Jerk is constant over each step: draw it as steps.
        let mut jerk_steps = Vec::with_capacity(2 * jerk.len() + 2);
        for (k, &j) in jerk.iter().enumerate() {
            jerk_steps.push((k as f64 * ts, j));
            jerk_steps.push(((k + 1) as f64 * ts, j));
        }
        jerk_steps.push((tf, 0.0));
        jerk_steps.push((t_end, 0.0));

        let title = root.titled(&self.title, (FONT, 20)).map_err(e)?;
        let (upper, lower) = title.split_vertically(SIZE.1 as i32 / 2 - 20);
        self.jerk_panel(&upper, &curve, jerk_steps, t_end)?;
        self.velocity_panel(&lower, &curve, t_end)?;
        root.present().map_err(e)?;
        Ok(())
    }

    /// The upper panel: jerk (as steps) and acceleration against their
    /// limits.
    fn jerk_panel<DB: DrawingBackend>(
        &self,
        upper: &DrawingArea<DB, Shift>,
        curve: &[CurvePoint],
        jerk_steps: Vec<(f64, f64)>,
        t_end: f64,
    ) -> Result<(), String>
    where
        DB::ErrorType: 'static,
    {
        let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        let l = self.limits;
        let jerk = self.plan.trajectory.jerk();
        let y = range(
            jerk.iter()
                .copied()
                .chain(curve.iter().map(|c| c.3))
                .chain([l.j_max, -l.j_max, l.a_max, l.a_min]),
            0.08,
        );
        let upper_legend = quiet_corner(curve.iter().flat_map(|c| {
            [
                (c.0 / t_end, fraction(c.3, &y)),
                (c.0 / t_end, fraction(c.4, &y)),
            ]
        }));
        let mut chart = ChartBuilder::on(upper)
            .margin(12)
            .x_label_area_size(36)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..t_end, y.clone())
            .map_err(e)?;
        chart
            .configure_mesh()
            .x_desc("t [s]")
            .y_desc("j [m/s³], a [m/s²]")
            .x_label_formatter(&tick_label(t_end))
            .y_label_formatter(&tick_label(y.end - y.start))
            .label_style((FONT, 13))
            .draw()
            .map_err(e)?;
        chart
            .draw_series(LineSeries::new(jerk_steps, JERK.stroke_width(2)))
            .map_err(e)?
            .label("jerk j")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], JERK.stroke_width(2)));
        chart
            .draw_series(LineSeries::new(
                curve.iter().map(|c| (c.0, c.3)),
                ACCELERATION.stroke_width(2),
            ))
            .map_err(e)?
            .label("acceleration a")
            .legend(|(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], ACCELERATION.stroke_width(2))
            });
        limit_lines(&mut chart, &l, t_end)?;
        chart
            .configure_series_labels()
            .position(upper_legend)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font((FONT, 13))
            .draw()
            .map_err(e)?;
        Ok(())
    }

    /// The lower panel: velocity with its samples, `v_max` and the cap
    /// (left axis), and position (right axis).
    fn velocity_panel<DB: DrawingBackend>(
        &self,
        lower: &DrawingArea<DB, Shift>,
        curve: &[CurvePoint],
        t_end: f64,
    ) -> Result<(), String>
    where
        DB::ErrorType: 'static,
    {
        let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        let (plan, l) = (self.plan, self.limits);
        let extremes = plan.continuous_extremes();
        let v = range(
            curve
                .iter()
                .map(|c| c.2)
                .chain([l.v_max, extremes.v_max, 0.0]),
            0.12,
        );
        let label_lift = 0.04 * (v.end - v.start);
        let s = range(curve.iter().map(|c| c.1), 0.08);
        let lower_legend = quiet_corner(curve.iter().flat_map(|c| {
            [
                (c.0 / t_end, fraction(c.2, &v)),
                (c.0 / t_end, fraction(c.1, &s)),
            ]
        }));
        let mut chart = ChartBuilder::on(lower)
            .margin(12)
            .x_label_area_size(36)
            .y_label_area_size(60)
            .right_y_label_area_size(60)
            .build_cartesian_2d(0.0..t_end, v.clone())
            .map_err(e)?
            .set_secondary_coord(0.0..t_end, s.clone());
        chart
            .configure_mesh()
            .x_desc("t [s]")
            .y_desc("v [m/s]")
            .x_label_formatter(&tick_label(t_end))
            .y_label_formatter(&tick_label(v.end - v.start))
            .label_style((FONT, 13))
            .draw()
            .map_err(e)?;
        chart
            .configure_secondary_axes()
            .y_desc("s [m]")
            .y_label_formatter(&tick_label(s.end - s.start))
            .label_style((FONT, 13))
            .draw()
            .map_err(e)?;
        self.velocity_series(&mut chart, curve, t_end)?;
        let peak = curve
            .iter()
            .max_by(|a, b| a.2.total_cmp(&b.2))
            .map_or((0.0, 0.0), |c| (c.0, c.2));
        let text = format!("max v between samples {:.4} m/s", extremes.v_max);
        mark(&mut chart, peak, text, t_end, label_lift)?;
        chart
            .draw_secondary_series(LineSeries::new(
                curve.iter().map(|c| (c.0, c.1)),
                POSITION.stroke_width(2),
            ))
            .map_err(e)?
            .label("position s (right axis)")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], POSITION.stroke_width(2)));
        chart
            .configure_series_labels()
            .position(lower_legend)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font((FONT, 13))
            .draw()
            .map_err(e)?;
        Ok(())
    }

    /// The velocity: the curve, its samples, `v_max` and the cap along
    /// the path, with their legend entries.
    fn velocity_series<DB: DrawingBackend>(
        &self,
        chart: &mut Plane<'_, DB>,
        curve: &[CurvePoint],
        t_end: f64,
    ) -> Result<(), String>
    where
        DB::ErrorType: 'static,
    {
        let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        let (plan, l) = (self.plan, self.limits);
        let ts = plan.trajectory.ts();
        let states = plan.trajectory.states();
        chart
            .draw_series(LineSeries::new(
                curve.iter().map(|c| (c.0, c.2)),
                VELOCITY.stroke_width(2),
            ))
            .map_err(e)?
            .label("velocity v")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], VELOCITY.stroke_width(2)));
        // The samples, so that the curve between them shows.
        let stride = states.len().div_ceil(120).max(1);
        chart
            .draw_series(
                states
                    .iter()
                    .enumerate()
                    .step_by(stride)
                    .map(|(k, x)| Circle::new((k as f64 * ts, x.v), 2, VELOCITY.filled())),
            )
            .map_err(e)?
            .label("samples")
            .legend(|(x, y)| Circle::new((x + 10, y), 2, VELOCITY.filled()));
        chart
            .draw_series(DashedLineSeries::new(
                [(0.0, l.v_max), (t_end, l.v_max)],
                8,
                5,
                VELOCITY.stroke_width(1),
            ))
            .map_err(e)?
            .label("v_max")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], VELOCITY.stroke_width(1)));
        if let Some(caps) = self.cap {
            let cap_of = |x: &State| caps.at(x.s).min(l.v_max);
            chart
                .draw_series(LineSeries::new(
                    states
                        .iter()
                        .enumerate()
                        .map(|(k, x)| (k as f64 * ts, cap_of(x))),
                    CAP.stroke_width(2),
                ))
                .map_err(e)?
                .label("cap(s(t))")
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], CAP.stroke_width(2)));
        }
        Ok(())
    }
}

/// The upper panel's dashed limits: `±j_max` and `a_max, a_min`, each pair
/// under one legend entry.
fn limit_lines<DB: DrawingBackend>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    l: &Limits,
    t_end: f64,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    for (value, color, name) in [
        (l.j_max, JERK, "±j_max"),
        (-l.j_max, JERK, ""),
        (l.a_max, ACCELERATION, "a_max, a_min"),
        (l.a_min, ACCELERATION, ""),
    ] {
        let s = chart
            .draw_series(DashedLineSeries::new(
                [(0.0, value), (t_end, value)],
                8,
                5,
                color.stroke_width(1),
            ))
            .map_err(e)?;
        if !name.is_empty() {
            s.label(name).legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(1))
            });
        }
    }
    Ok(())
}

/// A chart on plain `f64` axes.
type Plane<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// A cross at `at` with `text` above it by `lift`, on the side of the
/// chart (`0..t_end`) with more room.
fn mark<DB: DrawingBackend>(
    chart: &mut Plane<'_, DB>,
    at: (f64, f64),
    text: String,
    t_end: f64,
    lift: f64,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let side = if at.0 > t_end / 2.0 {
        HPos::Right
    } else {
        HPos::Left
    };
    let style = TextStyle::from((FONT, 13).into_font()).pos(Pos::new(side, VPos::Bottom));
    chart
        .draw_series([
            Cross::new(at, 6, BLACK.stroke_width(2)).into_dyn(),
            Text::new(text, (at.0, at.1 + lift), style).into_dyn(),
        ])
        .map_err(|e| e.to_string())?;
    Ok(())
}

impl Figure for PlanFigure<'_> {
    fn size(&self) -> (u32, u32) {
        SIZE
    }
    fn draw_svg(&self, root: &DrawingArea<SVGBackend<'_>, Shift>) -> Result<(), FigureError> {
        self.draw(root).map_err(FigureError::Draw)
    }
    fn draw_bitmap(&self, root: &DrawingArea<BitMapBackend<'_>, Shift>) -> Result<(), FigureError> {
        self.draw(root).map_err(FigureError::Draw)
    }
}
