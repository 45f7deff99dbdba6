//! Two recorded runs of one world on one picture, what `itersteer diff`
//! compares: a top view with both driven tracks and their replan points,
//! and the true `v`, `a`, `j` of both against the limits, with each run's
//! replan instants as ticks.

use plotters::prelude::*;

use super::plan_figure::{fraction, quiet_corner};
use super::run_report::{
    equal_scale, err, friction_zones, ground_chart, legend, obstacles, span, speed_zones, t_range,
    time_panel, Area, TimeChart, LIMIT, PATH, TRUE, WIDTH,
};
use super::{Figure, FigureError};
use crate::record::read::{RunLog, StateSample};

/// The second run's colour.
const OTHER: RGBColor = RGBColor(230, 110, 0);
/// Height of the top view and of each profile panel, pixels.
const TOP_HEIGHT: u32 = 560;
const PANEL_HEIGHT: u32 = 230;
/// A profile panel spans at most this many times its limit.
const CLIP_LIMITS: f64 = 2.0;

/// Run `a` (blue, solid) and run `b` (orange, dashed) with their names.
pub struct Overlay<'a> {
    /// The reference run, e.g. the golden one.
    pub a: (&'a RunLog, &'a str),
    /// The run compared with it.
    pub b: (&'a RunLog, &'a str),
}

impl Overlay<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &Area<DB>) -> Result<(), FigureError> {
        root.fill(&WHITE).map_err(err)?;
        let (top, profiles) = root.split_vertically(TOP_HEIGHT);
        self.top_view(&top)?;
        for (i, area) in profiles.split_evenly((3, 1)).iter().enumerate() {
            self.profile(area, i)?;
        }
        root.present().map_err(err)
    }

    fn top_view<DB: DrawingBackend>(&self, root: &Area<DB>) -> Result<(), FigureError> {
        let (a, b) = (self.a.0, self.b.0);
        let (x, y) = equal_scale(a, root.dim_in_pixel());
        let caption = format!("top view: {} and {}", self.a.1, self.b.1);
        let mut chart = ground_chart(root, &caption, &x, &y)?;
        friction_zones(&mut chart, &a.scene.zones)?;
        speed_zones(&mut chart, &a.scene.speed_zones)?;
        obstacles(&mut chart, &a.scene)?;
        chart
            .draw_series(LineSeries::new(
                a.scene.path.iter().map(|p| (p[0], p[1])),
                PATH.stroke_width(1),
            ))
            .map_err(err)?
            .label("fixed path")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], PATH));
        track(&mut chart, a, self.a.1, TRUE, false)?;
        track(&mut chart, b, self.b.1, OTHER, true)?;
        let corner = quiet_corner(
            a.scene
                .path
                .iter()
                .map(|p| (fraction(p[0], &x), fraction(p[1], &y))),
        );
        legend(&mut chart, corner, 12)
    }

    /// Panel `i` (0 `v`, 1 `a`, 2 `j`): both runs' true values.
    fn profile<DB: DrawingBackend>(&self, area: &Area<DB>, i: usize) -> Result<(), FigureError> {
        let (a, b) = (self.a.0, self.b.0);
        let (name, unit) = [("v", "m/s"), ("a", "m/s²"), ("j", "m/s³")][i];
        let pick = |s: &StateSample| [s.v, s.a, s.j][i][1];
        let limit = a.limits[i];
        let t = {
            let (ta, tb) = (t_range(a), t_range(b));
            0.0..ta.end.max(tb.end)
        };
        // A push's spike would flatten everything else: the panel spans
        // at most CLIP_LIMITS times the limit, and clips what lies beyond.
        let bound = CLIP_LIMITS * limit;
        let clip = |v: f64| v.clamp(-bound, bound);
        let y = span(
            a.states
                .iter()
                .chain(&b.states)
                .map(|s| clip(pick(s)))
                .chain([limit, -limit]),
            0.12,
        );
        let caption = format!(
            "true {name}; replans as ticks (top {}, bottom {})",
            self.a.1, self.b.1
        );
        let mut chart = time_panel(area, &caption, &format!("{name} [{unit}]"), &t, &y)?;
        let tick = (y.end - y.start) * 0.06;
        // The first run wide below, the second thin above: both show
        // where they agree.
        for (log, label, colour, width, at) in [
            (a, self.a.1, TRUE, 3, y.end),
            (b, self.b.1, OTHER, 1, y.start + tick),
        ] {
            chart
                .draw_series(LineSeries::new(
                    log.states.iter().map(|s| (s.t, clip(pick(s)))),
                    colour.stroke_width(width),
                ))
                .map_err(err)?
                .label(label.to_string())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(width))
                });
            chart
                .draw_series(log.planned().map(|r| {
                    PathElement::new(vec![(r.t, at), (r.t, at - tick)], colour.stroke_width(1))
                }))
                .map_err(err)?;
        }
        for value in [limit, -limit] {
            chart
                .draw_series(DashedLineSeries::new(
                    [(t.start, value), (t.end, value)],
                    8,
                    5,
                    LIMIT.stroke_width(1),
                ))
                .map_err(err)?;
        }
        let corner = quiet_corner(
            a.states
                .iter()
                .chain(&b.states)
                .map(|s| ((s.t - t.start) / (t.end - t.start), fraction(pick(s), &y))),
        );
        legend(&mut chart, corner, 11)
    }
}

/// One run's driven track, solid or dashed, with a dot at each replan.
fn track<'a, DB: DrawingBackend + 'a>(
    chart: &mut TimeChart<'a, DB>,
    log: &RunLog,
    label: &str,
    colour: RGBColor,
    dashed: bool,
) -> Result<(), FigureError> {
    let points: Vec<(f64, f64)> = log.poses.iter().map(|p| (p.1, p.2)).collect();
    let style = colour.stroke_width(2);
    let anno = if dashed {
        chart.draw_series(DashedLineSeries::new(points, 6, 4, style))
    } else {
        chart.draw_series(LineSeries::new(points, style))
    }
    .map_err(err)?;
    anno.label(format!("{label}: driven, replans as dots"))
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
    let pose_at = |t: f64| {
        let i = log.poses.partition_point(|p| p.0 < t - 1e-9);
        log.poses[i.min(log.poses.len().saturating_sub(1))]
    };
    chart
        .draw_series(log.planned().map(|r| {
            let p = pose_at(r.t);
            Circle::new((p.1, p.2), 2, colour.filled())
        }))
        .map_err(err)?;
    Ok(())
}

impl Figure for Overlay<'_> {
    fn size(&self) -> (u32, u32) {
        (WIDTH, TOP_HEIGHT + 3 * PANEL_HEIGHT)
    }
    fn draw_svg(&self, root: &Area<SVGBackend<'_>>) -> Result<(), FigureError> {
        self.draw(root)
    }
    fn draw_bitmap(&self, root: &Area<BitMapBackend<'_>>) -> Result<(), FigureError> {
        self.draw(root)
    }
}
