//! The report of a recorded run: a top view of the world with the driven
//! trajectory coloured by speed and the replan points; measured and true
//! `v`, `a`, `j` against the active plan's reference and the limits, with
//! the replan instants as vertical lines; the tracking errors; a histogram
//! of the planner's solve times. As one SVG or PNG, or as a self-contained
//! HTML page with the summary and verdict above the figures.

use std::fmt::Write as _;

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::plan_figure::{fraction, quiet_corner, tick_label};
use super::{Figure, FigureError, FONT};
use crate::record::messages::ReplanKind;
use crate::record::read::{EstimateSample, ReplanSample, RunLog, SpeedZoneShape};
use crate::world::Verdict;

/// Width of every figure, pixels.
pub const WIDTH: u32 = 900;

/// Replan markers in the top view (a colour no other series uses).
pub const REPLAN_MARKER: RGBColor = RGBColor(255, 140, 0);
/// Replan instants in the profiles.
pub const REPLAN_LINE: RGBColor = RGBColor(255, 160, 64);
pub(super) const PATH: RGBColor = RGBColor(20, 140, 60);
const OBSTACLE: RGBColor = RGBColor(120, 120, 130);
const ZONE: RGBColor = RGBColor(60, 130, 230);
const SPEED_ZONE: RGBColor = RGBColor(150, 80, 200);
const MEASURED: RGBColor = RGBColor(150, 170, 220);
pub(super) const TRUE: RGBColor = RGBColor(20, 60, 170);
const REFERENCE: RGBColor = RGBColor(0, 0, 0);
pub(super) const LIMIT: RGBColor = RGBColor(200, 40, 40);

pub(super) type Area<'a, DB> = DrawingArea<DB, Shift>;

pub(super) fn err<E: std::fmt::Display>(e: E) -> FigureError {
    FigureError::Draw(e.to_string())
}

pub(super) fn span(values: impl Iterator<Item = f64>, pad: f64) -> std::ops::Range<f64> {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if !lo.is_finite() {
        return -1.0..1.0;
    }
    let width = (hi - lo).max(1e-6);
    (lo - pad * width)..(hi + pad * width)
}

/// The colour of a speed `v` between 0 and `v_max`: blue slow, red fast.
pub(crate) fn speed_colour(v: f64, v_max: f64) -> HSLColor {
    let x = (v / v_max.max(1e-9)).clamp(0.0, 1.0);
    HSLColor(0.66 * (1.0 - x), 0.85, 0.45)
}

/// The top view.
pub struct TopView<'a>(pub &'a RunLog);

impl TopView<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &Area<DB>) -> Result<(), FigureError> {
        let log = self.0;
        let s = &log.scene;
        let (x, y) = equal_scale(log, root.dim_in_pixel());
        let v_max = log.limits[0].max(1e-9);
        let mut chart = ground_chart(root, "top view (world frame)", &x, &y)?;
        friction_zones(&mut chart, &s.zones)?;
        speed_zones(&mut chart, &s.speed_zones)?;
        obstacles(&mut chart, s)?;
        driven(&mut chart, log, v_max)?;
        replans_and_goal(&mut chart, log)?;
        let corner = quiet_corner(
            s.path
                .iter()
                .map(|p| (fraction(p[0], &x), fraction(p[1], &y))),
        );
        legend(&mut chart, corner, 12)
    }
}

/// The top view's x and y ranges (m): the path, the driven poses and the
/// obstacles with a margin, the narrower one widened so that both axes
/// have one scale on a `(w, h)`-pixel area.
pub(super) fn equal_scale(
    log: &RunLog,
    (w, h): (u32, u32),
) -> (std::ops::Range<f64>, std::ops::Range<f64>) {
    let s = &log.scene;
    // Axis k (0 for x, 1 for y) of everything drawn.
    let axis = |k: usize| {
        let pose = move |p: &(f64, f64, f64)| if k == 0 { p.1 } else { p.2 };
        s.path
            .iter()
            .map(move |p| p[k])
            .chain(log.poses.iter().map(pose))
            .chain(s.obstacles.iter().flatten().map(move |p| p[k]))
            .chain(s.discs.iter().flat_map(move |(c, r)| [c[k] - r, c[k] + r]))
    };
    let (xs, ys) = (axis(0), axis(1));
    let (mut x, mut y) = (span(xs, 0.06), span(ys, 0.06));
    // Equal scale on both axes: widen the narrower range.
    let (plot_w, plot_h) = (w as f64 - 90.0, h as f64 - 90.0);
    let (sx, sy) = ((x.end - x.start) / plot_w, (y.end - y.start) / plot_h);
    if sx > sy {
        let grow = (sx * plot_h - (y.end - y.start)) / 2.0;
        y = (y.start - grow)..(y.end + grow);
    } else {
        let grow = (sy * plot_w - (x.end - x.start)) / 2.0;
        x = (x.start - grow)..(x.end + grow);
    }
    (x, y)
}

/// Friction zones, filled and labelled with their coefficient.
pub(super) fn friction_zones<'a, DB: DrawingBackend + 'a>(
    chart: &mut TimeChart<'a, DB>,
    zones: &[(crate::record::read::Polygon, String)],
) -> Result<(), FigureError> {
    for (outline, label) in zones {
        chart
            .draw_series([Polygon::new(
                outline.iter().map(|p| (p[0], p[1])).collect::<Vec<_>>(),
                ZONE.mix(0.25).filled(),
            )])
            .map_err(err)?;
        let n = outline.len().max(1) as f64;
        let c = outline
            .iter()
            .fold((0.0, 0.0), |c, p| (c.0 + p[0] / n, c.1 + p[1] / n));
        chart
            .draw_series([Text::new(format!("friction zone {label}"), c, (FONT, 12))])
            .map_err(err)?;
    }
    Ok(())
}

/// Obstacles, filled: boxes and walls as polygons, circles as discs.
pub(super) fn obstacles<'a, DB: DrawingBackend + 'a>(
    chart: &mut TimeChart<'a, DB>,
    s: &crate::record::read::Scene,
) -> Result<(), FigureError> {
    let discs = s.discs.iter().map(|(c, r)| {
        (0..48)
            .map(|k| {
                let a = k as f64 / 48.0 * std::f64::consts::TAU;
                (c[0] + r * a.cos(), c[1] + r * a.sin())
            })
            .collect::<Vec<_>>()
    });
    let shapes: Vec<Vec<(f64, f64)>> = s
        .obstacles
        .iter()
        .map(|o| o.iter().map(|p| (p[0], p[1])).collect())
        .chain(discs)
        .collect();
    if !shapes.is_empty() {
        chart
            .draw_series(
                shapes
                    .into_iter()
                    .map(|o| Polygon::new(o, OBSTACLE.filled())),
            )
            .map_err(err)?
            .label("obstacles")
            .legend(|(x, y)| Rectangle::new([(x, y - 5), (x + 15, y + 5)], OBSTACLE.filled()));
    }
    Ok(())
}

/// The fixed path, and the driven trajectory coloured by the true speed.
fn driven<'a, DB: DrawingBackend + 'a>(
    chart: &mut TimeChart<'a, DB>,
    log: &RunLog,
    v_max: f64,
) -> Result<(), FigureError> {
    let s = &log.scene;
    chart
        .draw_series(LineSeries::new(
            s.path.iter().map(|p| (p[0], p[1])),
            PATH.stroke_width(2),
        ))
        .map_err(err)?
        .label("fixed path")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], PATH.stroke_width(2)));
    // The driven trajectory, each segment coloured by the true speed.
    let speed_at = |t: f64| -> f64 {
        let i = log.states.partition_point(|s| s.t < t);
        log.states
            .get(i.min(log.states.len().saturating_sub(1)))
            .map_or(0.0, |s| s.v[1])
    };
    chart
        .draw_series(log.poses.windows(2).map(|w| {
            PathElement::new(
                vec![(w[0].1, w[0].2), (w[1].1, w[1].2)],
                speed_colour(speed_at(w[0].0), v_max).stroke_width(3),
            )
        }))
        .map_err(err)?
        .label(format!("driven, blue 0 → red {v_max} m/s"))
        .legend(move |(x, y)| {
            PathElement::new(
                vec![(x, y), (x + 20, y)],
                speed_colour(0.7 * v_max, v_max).stroke_width(3),
            )
        });
    Ok(())
}

/// The replans' marks where the robot was, and the goal.
fn replans_and_goal<'a, DB: DrawingBackend + 'a>(
    chart: &mut TimeChart<'a, DB>,
    log: &RunLog,
) -> Result<(), FigureError> {
    let s = &log.scene;
    let pose_at = |t: f64| {
        let i = log.poses.partition_point(|p| p.0 < t - 1e-9);
        log.poses[i.min(log.poses.len() - 1)]
    };
    let (marked, label) = replan_marks(log);
    chart
        .draw_series(marked.iter().map(|&t| {
            let p = pose_at(t);
            Circle::new((p.1, p.2), 4, REPLAN_MARKER.stroke_width(1))
        }))
        .map_err(err)?
        .label(label)
        .legend(|(x, y)| Circle::new((x + 10, y), 4, REPLAN_MARKER.stroke_width(1)));
    if let Some(g) = s.goal {
        chart
            .draw_series([Cross::new((g[0], g[1]), 7, LIMIT.stroke_width(3))])
            .map_err(err)?
            .label("goal")
            .legend(|(x, y)| Cross::new((x + 10, y), 5, LIMIT.stroke_width(2)));
    }
    Ok(())
}

/// Replans marked one by one in the figures, at most; a run with more
/// marks only its degraded ones, so that its figures stay readable.
pub const MAX_REPLAN_MARKS: usize = 200;

/// The times of the replans to mark and the legend's words for them.
fn replan_marks(log: &RunLog) -> (Vec<f64>, String) {
    let planned: Vec<&ReplanSample> = log.planned().collect();
    if planned.len() <= MAX_REPLAN_MARKS {
        let label = format!("replans ({})", planned.len());
        return (planned.iter().map(|r| r.t).collect(), label);
    }
    let degraded: Vec<f64> = planned
        .iter()
        .filter(|r| r.outcome == Some(ReplanKind::Degraded))
        .map(|r| r.t)
        .collect();
    let label = format!(
        "degraded replans ({} of {} replans)",
        degraded.len(),
        planned.len()
    );
    (degraded, label)
}

pub(super) type TimeChart<'a, DB> =
    ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Speed zones: a polygon filled, a stretch as a wide band along the path;
/// each labelled with its limit.
pub(super) fn speed_zones<'a, DB: DrawingBackend + 'a>(
    chart: &mut TimeChart<'a, DB>,
    zones: &[SpeedZoneShape],
) -> Result<(), FigureError> {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| FigureError::Draw(e.to_string());
    for (k, zone) in zones.iter().enumerate() {
        let mut anchor = None;
        if let Some(area) = &zone.area {
            let outline: Vec<(f64, f64)> = area.iter().map(|p| (p[0], p[1])).collect();
            anchor = outline.first().copied();
            chart
                .draw_series([Polygon::new(outline, SPEED_ZONE.mix(0.3).filled())])
                .map_err(err)?;
        }
        for band in &zone.bands {
            anchor = anchor.or(band.get(band.len() / 2).map(|p| (p[0], p[1])));
            chart
                .draw_series(LineSeries::new(
                    band.iter().map(|p| (p[0], p[1])),
                    SPEED_ZONE.mix(0.5).stroke_width(9),
                ))
                .map_err(err)?;
        }
        if let Some(at) = anchor {
            let text = format!("speed zone {}", zone.label);
            let series = chart
                .draw_series([Text::new(text, at, (FONT, 12))])
                .map_err(err)?;
            if k == 0 {
                series.label("speed zones").legend(|(x, y)| {
                    Rectangle::new([(x, y - 5), (x + 15, y + 5)], SPEED_ZONE.mix(0.5).filled())
                });
            }
        }
    }
    Ok(())
}

/// The series legend of `chart` at `position`, in a `size`-pixel font on a
/// light box.
pub(super) fn legend<'a, DB: DrawingBackend + 'a>(
    chart: &mut TimeChart<'a, DB>,
    position: SeriesLabelPosition,
    size: u32,
) -> Result<(), FigureError> {
    chart
        .configure_series_labels()
        .position(position)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font((FONT, size))
        .draw()
        .map_err(err)
}

/// A top view over `x` and `y` (m, world frame) with its caption, mesh and
/// axis labels.
pub(super) fn ground_chart<'a, DB: DrawingBackend>(
    area: &Area<'a, DB>,
    caption: &str,
    x: &std::ops::Range<f64>,
    y: &std::ops::Range<f64>,
) -> Result<TimeChart<'a, DB>, FigureError> {
    let mut chart = ChartBuilder::on(area)
        .caption(caption, (FONT, 18))
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(45)
        .build_cartesian_2d(x.clone(), y.clone())
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("x [m]")
        .y_desc("y [m]")
        .x_label_formatter(&tick_label(x.end - x.start))
        .y_label_formatter(&tick_label(y.end - y.start))
        .label_style((FONT, 12))
        .draw()
        .map_err(err)?;
    Ok(chart)
}

/// A panel over time `t` (s) with its caption, mesh and axis labels.
pub(super) fn time_panel<'a, DB: DrawingBackend>(
    area: &Area<'a, DB>,
    caption: &str,
    y_desc: &str,
    t: &std::ops::Range<f64>,
    y: &std::ops::Range<f64>,
) -> Result<TimeChart<'a, DB>, FigureError> {
    let mut chart = ChartBuilder::on(area)
        .caption(caption, (FONT, 16))
        .margin(8)
        .x_label_area_size(30)
        .y_label_area_size(60)
        .build_cartesian_2d(t.clone(), y.clone())
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("t [s]")
        .y_desc(y_desc)
        .x_label_formatter(&tick_label(t.end - t.start))
        .y_label_formatter(&tick_label(y.end - y.start))
        .label_style((FONT, 12))
        .draw()
        .map_err(err)?;
    Ok(chart)
}

/// Estimated, true and reference `v`, `a`, `j` with limits and replan lines.
pub struct Profiles<'a>(pub &'a RunLog);

pub(super) fn t_range(log: &RunLog) -> std::ops::Range<f64> {
    let end = log.states.last().map_or(1.0, |s| s.t).max(1e-3);
    0.0..end
}

impl Profiles<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &Area<DB>) -> Result<(), FigureError> {
        let log = self.0;
        let t = t_range(log);
        let panels = root.split_evenly((3, 1));
        let (replans, replan_label) = replan_marks(log);
        for (i, (area, (name, unit))) in panels
            .iter()
            .zip([("v", "m/s"), ("a", "m/s²"), ("j", "m/s³")])
            .enumerate()
        {
            let pick = |s: &crate::record::read::StateSample, k: usize| match i {
                0 => s.v[k],
                1 => s.a[k],
                _ => s.j[k],
            };
            let limit = log.limits[i];
            let y = span(
                log.states
                    .iter()
                    .flat_map(|s| [pick(s, 1), pick(s, 2)])
                    .chain([limit, -limit]),
                0.1,
            );
            let mut chart = time_panel(
                area,
                &format!("{name}: estimated, true, reference"),
                &format!("{name} [{unit}]"),
                &t,
                &y,
            )?;
            chart
                .draw_series(replans.iter().map(|&r| {
                    PathElement::new(
                        vec![(r, y.start), (r, y.end)],
                        REPLAN_LINE.mix(0.6).stroke_width(1),
                    )
                }))
                .map_err(err)?
                .label(replan_label.clone())
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], REPLAN_LINE));
            // The measured values, clipped to the panel (noise can spike).
            let clip = |v: f64| v.clamp(y.start, y.end);
            for (k, colour, label, width) in [
                (0, MEASURED, format!("estimated {name}"), 1),
                (1, TRUE, format!("true {name}"), 2),
                (2, REFERENCE, format!("reference {name}"), 1),
            ] {
                chart
                    .draw_series(LineSeries::new(
                        log.states.iter().map(|s| (s.t, clip(pick(s, k)))),
                        colour.stroke_width(width),
                    ))
                    .map_err(err)?
                    .label(label)
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
                    });
            }
            limit_band(&mut chart, name, limit, &t)?;
            let corner = quiet_corner(log.states.iter().flat_map(|s| {
                [1, 2].map(|k| {
                    (
                        (s.t - t.start) / (t.end - t.start),
                        fraction(pick(s, k), &y),
                    )
                })
            }));
            legend(&mut chart, corner, 11)?;
        }
        Ok(())
    }
}

/// `±limit` as dashed lines under one legend entry.
fn limit_band<'a, DB: DrawingBackend + 'a>(
    chart: &mut TimeChart<'a, DB>,
    name: &str,
    limit: f64,
    t: &std::ops::Range<f64>,
) -> Result<(), FigureError> {
    for (value, label) in [(limit, format!("±{name} limit")), (-limit, String::new())] {
        let s = chart
            .draw_series(DashedLineSeries::new(
                [(t.start, value), (t.end, value)],
                8,
                5,
                LIMIT.stroke_width(1),
            ))
            .map_err(err)?;
        if !label.is_empty() {
            s.label(label)
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], LIMIT));
        }
    }
    Ok(())
}

/// Cross-track, heading and along-track errors over time.
pub struct Tracking<'a>(pub &'a RunLog);

impl Tracking<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &Area<DB>) -> Result<(), FigureError> {
        let log = self.0;
        let t = t_range(log);
        let panels = root.split_evenly((3, 1));
        for (i, (area, (title, unit))) in panels
            .iter()
            .zip([
                ("cross-track error", "m"),
                ("heading error", "rad"),
                ("along-track error", "m"),
            ])
            .enumerate()
        {
            let pick = |r: &(f64, f64, f64, f64)| match i {
                0 => r.1,
                1 => r.2,
                _ => r.3,
            };
            let y = span(log.tracking.iter().map(pick).chain([0.0]), 0.1);
            let mut chart = time_panel(area, title, &format!("[{unit}]"), &t, &y)?;
            chart
                .draw_series(LineSeries::new(
                    log.tracking.iter().map(|r| (r.0, pick(r))),
                    TRUE.stroke_width(2),
                ))
                .map_err(err)?;
        }
        Ok(())
    }
}

/// A figure that has nothing to draw says why, in one line.
fn notice<DB: DrawingBackend>(root: &Area<DB>, text: &str) -> Result<(), FigureError> {
    root.draw(&Text::new(text, (20, 20), (FONT, 16)))
        .map_err(err)
}

/// The estimator's error against the truth with its ±3σ band, per state.
pub struct Estimation<'a>(pub &'a RunLog);

impl Estimation<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &Area<DB>) -> Result<(), FigureError> {
        let log = self.0;
        if log.estimates.is_empty() {
            return notice(root, "estimation: no /estimate channel in this recording");
        }
        let t = t_range(log);
        let panels = root.split_evenly((3, 1));
        let titles = [
            (
                "estimation error of s, ±3σ; dots: pose-fix innovations",
                "m",
            ),
            ("estimation error of v, ±3σ", "m/s"),
            ("estimation error of a, ±3σ", "m/s²"),
        ];
        for (i, (area, (title, unit))) in panels.iter().zip(titles).enumerate() {
            self.panel(area, i, title, unit, &t)?;
        }
        Ok(())
    }

    fn panel<DB: DrawingBackend>(
        &self,
        area: &Area<DB>,
        i: usize,
        title: &str,
        unit: &str,
        t: &std::ops::Range<f64>,
    ) -> Result<(), FigureError> {
        let e = &self.0.estimates;
        let band = |r: &EstimateSample| 3.0 * r.std[i];
        let y = span(
            e.iter()
                .flat_map(|r| [r.error[i], band(r), -band(r)])
                .chain([0.0]),
            0.1,
        );
        let mut chart = time_panel(area, title, &format!("[{unit}]"), t, &y)?;
        let style = LIMIT.stroke_width(1);
        let dashed = |sign: f64| {
            DashedLineSeries::new(e.iter().map(move |r| (r.t, sign * band(r))), 6, 4, style)
        };
        chart
            .draw_series(dashed(1.0))
            .map_err(err)?
            .label("±3σ")
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
        chart.draw_series(dashed(-1.0)).map_err(err)?;
        chart
            .draw_series(LineSeries::new(
                e.iter().map(|r| (r.t, r.error[i])),
                TRUE.stroke_width(2),
            ))
            .map_err(err)?
            .label("estimate − truth")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], TRUE.stroke_width(2)));
        if i == 0 {
            chart
                .draw_series(e.iter().filter_map(|r| {
                    r.fix_innovation
                        .map(|v| Circle::new((r.t, v), 2, MEASURED.filled()))
                }))
                .map_err(err)?;
        }
        legend(&mut chart, SeriesLabelPosition::UpperRight, 12)
    }
}

/// A histogram of the planner's wall-clock solve times.
pub struct SolveTimes<'a>(pub &'a RunLog);

/// Bins of the solve-time histogram.
pub const SOLVE_TIME_BINS: usize = 30;

impl SolveTimes<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &Area<DB>) -> Result<(), FigureError> {
        let times = &self.0.solve_times_ms;
        if times.is_empty() {
            return notice(
                root,
                "planner solve times: not recorded (record with itersteer run --solve-times)",
            );
        }
        let max = times.iter().copied().fold(0.0f64, f64::max).max(1e-3);
        let width = max / SOLVE_TIME_BINS as f64 * 1.0001;
        let mut counts = [0u32; SOLVE_TIME_BINS];
        for &t in times {
            counts[((t / width) as usize).min(SOLVE_TIME_BINS - 1)] += 1;
        }
        let top = counts.iter().copied().max().unwrap_or(1) + 1;
        let mut chart = ChartBuilder::on(root)
            .caption(
                format!("planner solve times ({} replans, wall clock)", times.len()),
                (FONT, 16),
            )
            .margin(8)
            .x_label_area_size(30)
            .y_label_area_size(45)
            .build_cartesian_2d(0.0..max * 1.02, 0u32..top)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("solve time [ms]")
            .y_desc("replans")
            .x_label_formatter(&tick_label(max))
            .label_style((FONT, 12))
            .draw()
            .map_err(err)?;
        chart
            .draw_series(counts.iter().enumerate().map(|(k, &n)| {
                Rectangle::new(
                    [(k as f64 * width, 0), ((k + 1) as f64 * width, n)],
                    TRUE.mix(0.7).filled(),
                )
            }))
            .map_err(err)?;
        Ok(())
    }
}

/// Each figure's `Figure` impl: fill, draw, present, at [`WIDTH`] by the
/// figure's own `height()`.
macro_rules! figure {
    ($name:ident) => {
        impl Figure for $name<'_> {
            fn size(&self) -> (u32, u32) {
                (WIDTH, self.height())
            }
            fn draw_svg(&self, root: &Area<SVGBackend<'_>>) -> Result<(), FigureError> {
                root.fill(&WHITE).map_err(err)?;
                self.draw(root)?;
                root.present().map_err(err)
            }
            fn draw_bitmap(&self, root: &Area<BitMapBackend<'_>>) -> Result<(), FigureError> {
                root.fill(&WHITE).map_err(err)?;
                self.draw(root)?;
                root.present().map_err(err)
            }
        }
    };
}

impl TopView<'_> {
    /// Height for the world's aspect ratio at [`WIDTH`], pixels.
    pub fn height(&self) -> u32 {
        let s = &self.0.scene;
        let xs = span(
            s.path
                .iter()
                .map(|p| p[0])
                .chain(self.0.poses.iter().map(|p| p.1)),
            0.06,
        );
        let ys = span(
            s.path
                .iter()
                .map(|p| p[1])
                .chain(self.0.poses.iter().map(|p| p.2)),
            0.06,
        );
        let ratio = (ys.end - ys.start) / (xs.end - xs.start).max(1e-9);
        ((WIDTH as f64 - 90.0) * ratio + 90.0).clamp(360.0, 900.0) as u32
    }
}

impl Profiles<'_> {
    /// Height, pixels.
    pub fn height(&self) -> u32 {
        840
    }
}

impl Tracking<'_> {
    /// Height, pixels.
    pub fn height(&self) -> u32 {
        600
    }
}

impl Estimation<'_> {
    /// Height, pixels.
    pub fn height(&self) -> u32 {
        600
    }
}

impl SolveTimes<'_> {
    /// Height, pixels.
    pub fn height(&self) -> u32 {
        280
    }
}

figure!(TopView);
figure!(Profiles);
figure!(Tracking);
figure!(Estimation);
figure!(SolveTimes);

/// Every figure stacked: the one-file SVG or PNG report.
pub struct Report<'a>(pub &'a RunLog);

impl Report<'_> {
    fn heights(&self) -> [u32; 5] {
        [
            TopView(self.0).height(),
            Profiles(self.0).height(),
            Tracking(self.0).height(),
            Estimation(self.0).height(),
            SolveTimes(self.0).height(),
        ]
    }

    fn draw<DB: DrawingBackend>(&self, root: &Area<DB>) -> Result<(), FigureError> {
        root.fill(&WHITE).map_err(err)?;
        let mut rest = root.clone();
        for (i, h) in self.heights().iter().enumerate() {
            let (area, below) = rest.split_vertically(*h);
            match i {
                0 => TopView(self.0).draw(&area)?,
                1 => Profiles(self.0).draw(&area)?,
                2 => Tracking(self.0).draw(&area)?,
                3 => Estimation(self.0).draw(&area)?,
                _ => SolveTimes(self.0).draw(&area)?,
            }
            rest = below;
        }
        root.present().map_err(err)
    }
}

impl Figure for Report<'_> {
    fn size(&self) -> (u32, u32) {
        (WIDTH, self.heights().iter().sum())
    }
    fn draw_svg(&self, root: &Area<SVGBackend<'_>>) -> Result<(), FigureError> {
        self.draw(root)
    }
    fn draw_bitmap(&self, root: &Area<BitMapBackend<'_>>) -> Result<(), FigureError> {
        self.draw(root)
    }
}

fn escape(text: &str) -> String {
    quick_xml::escape::escape(text).to_string()
}

/// The HTML page: a summary table from the metadata, then the figures as
/// inline SVG. Self-contained: no scripts, styles or images from elsewhere.
pub fn html(log: &RunLog, source: &str) -> Result<String, FigureError> {
    let run = log.metadata.get("run").cloned().unwrap_or_default();
    let summary = log.metadata.get("summary").cloned().unwrap_or_default();
    let get = |m: &std::collections::BTreeMap<String, String>, k: &str| {
        escape(m.get(k).map_or("?", String::as_str))
    };
    let verdict = get(&summary, "verdict");
    // A recording of an older version, or a damaged one, says something
    // that is not a verdict: shown as it is, and not as a pass.
    let class = match verdict.parse::<Verdict>() {
        Ok(v) if v.as_expected() => "pass",
        _ => "fail",
    };
    let mut out = String::new();
    let _ = write!(
        out,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>itersteer report: {world}</title>\n<style>\nbody {{ font-family: sans-serif; margin: 2em; color: #222; }}\ntable {{ border-collapse: collapse; margin-bottom: 1.5em; }}\ntd, th {{ border: 1px solid #ccc; padding: 0.25em 0.6em; text-align: left; }}\n.pass {{ color: #176317; }} .fail {{ color: #b01c1c; font-weight: bold; }}\nfigure {{ margin: 1em 0; }}\n</style>\n</head>\n<body>\n<h1>itersteer report: {world}</h1>\n",
        world = get(&run, "world")
    );
    let _ = write!(
        out,
        "<table id=\"summary\">\n<tr><th>recording</th><td>{}</td></tr>\n<tr><th>world file</th><td>{}</td></tr>\n<tr><th>seed</th><td>{}</td></tr>\n<tr><th>itersteer</th><td>{}</td></tr>\n<tr><th>stopped</th><td>{} at {} s</td></tr>\n<tr><th>replans</th><td>{}</td></tr>\n<tr><th>verdict</th><td id=\"verdict\" class=\"{}\">{}</td></tr>\n</table>\n",
        escape(source),
        get(&run, "world_file"),
        get(&run, "seed"),
        get(&run, "itersteer_version"),
        get(&summary, "stopped"),
        get(&summary, "end_time_s"),
        log.planned().count(),
        class,
        verdict
    );
    let checks: Vec<serde_json::Value> = summary
        .get("summary")
        .and_then(|s| serde_json::from_str::<serde_json::Value>(s).ok())
        .and_then(|v| v["checks"].as_array().cloned())
        .unwrap_or_default();
    if !checks.is_empty() {
        out.push_str("<table id=\"checks\">\n<tr><th>check</th><th>expected</th><th>actual</th><th>result</th></tr>\n");
        for c in &checks {
            let passed = c["passed"].as_bool() == Some(true);
            let optional = c["optional"].as_bool() == Some(true);
            let _ = writeln!(
                out,
                "<tr><td>{}</td><td>{}</td><td>{}</td><td class=\"{}\">{}{}</td></tr>",
                escape(c["name"].as_str().unwrap_or("?")),
                escape(c["expected"].as_str().unwrap_or("?")),
                escape(c["actual"].as_str().unwrap_or("?")),
                if passed { "pass" } else { "fail" },
                if passed { "pass" } else { "FAIL" },
                if optional { " (optional)" } else { "" }
            );
        }
        out.push_str("</table>\n");
    }
    let figures: [(&str, &str, &dyn Figure); 5] = [
        ("top-view", "Top view: obstacles, friction zones, the fixed path, the driven trajectory coloured by speed, replan points.", &TopView(log)),
        ("profiles", "Estimated and true v, a, j against the active plan's reference and the limits; replans as vertical lines.", &Profiles(log)),
        ("tracking", "Tracking errors of the true pose.", &Tracking(log)),
        ("estimation", "The estimator's error against the truth with its ±3σ band; pose-fix innovations as dots.", &Estimation(log)),
        ("solve-times", "Planner solve times (wall clock).", &SolveTimes(log)),
    ];
    for (id, caption, figure) in figures {
        let svg = super::svg(figure)?;
        let _ = write!(
            out,
            "<figure id=\"{id}\">\n{svg}\n<figcaption>{caption}</figcaption>\n</figure>\n"
        );
    }
    out.push_str("</body>\n</html>\n");
    Ok(out)
}
