//! `itersteer plan`: one minimum-time plan, printed as a table, JSON or CSV.

use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;

use itersteer::report::{self, plan_figure, plan_figure::PlanFigure};

use anyhow::{anyhow, bail, Result};
use clap::{Args, ValueEnum};
use serde::Serialize;

use itersteer::mtc::{
    self, paper_example, CapProfile, Extremes, Formulation, LegCap, Limits, Method, Minimality,
    Plan, PlanRequest, PlannerSettings, Proof, RecoveryPolicy, State,
};
use itersteer::world::cap;

#[derive(Debug, Clone, Copy, ValueEnum)]
enum FormulationArg {
    Sparse,
    Dense,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
enum MethodArg {
    Certified,
    Lp,
}

#[derive(Debug, Clone, Copy, ValueEnum, PartialEq)]
enum Format {
    Table,
    Json,
    Csv,
}

/// Plan a minimum-time velocity profile (MTC: Lini, Consolini, Piazzi 2009).
///
/// Give the full problem, or `--example 1|2|3` for one of the paper's
/// examples, which the other options then override. SI units: m, s, m/s,
/// m/s², m/s³.
#[derive(Debug, Args)]
#[command(allow_negative_numbers = true)]
pub struct PlanArgs {
    /// Start from one of the paper's examples (1, 2 or 3); Ts defaults to 0.01 s.
    #[arg(long, value_parser = clap::value_parser!(u8).range(1..=3))]
    example: Option<u8>,
    /// Start state: arc length (m), velocity (m/s), acceleration (m/s²).
    #[arg(long, value_name = "S,V,A", allow_hyphen_values = true, value_parser = parse_state)]
    start: Option<State>,
    /// Goal state: arc length (m), velocity (m/s), acceleration (m/s²).
    #[arg(long, value_name = "S,V,A", allow_hyphen_values = true, value_parser = parse_state)]
    goal: Option<State>,
    /// Largest velocity, m/s.
    #[arg(long)]
    v_max: Option<f64>,
    /// Smallest velocity, m/s (default -v_max; 0 forbids reversing).
    #[arg(long)]
    v_min: Option<f64>,
    /// Largest acceleration, m/s².
    #[arg(long)]
    a_max: Option<f64>,
    /// Smallest acceleration, m/s² (default -a_max).
    #[arg(long)]
    a_min: Option<f64>,
    /// Largest jerk magnitude, m/s³.
    #[arg(long)]
    j_max: Option<f64>,
    /// Sampling period Ts, s.
    #[arg(long)]
    ts: Option<f64>,
    /// LP formulation: banded sparse (fast) or the paper's dense condensed form.
    #[arg(long, value_enum, default_value = "sparse")]
    formulation: FormulationArg,
    /// How each horizon is decided: a verified certificate first and the LP
    /// only where none is found, or the LP for every horizon (the paper's search).
    #[arg(long, value_enum, default_value = "certified")]
    method: MethodArg,
    /// Keep the LP's own jerk sequence when an LP decides kf* (by default a
    /// second LP picks the feasible one of least total variation).
    #[arg(long)]
    no_smoothing: bool,
    /// Stop at the first horizon a certificate shows feasible within N steps
    /// of the lower bound, without proving the ones below infeasible (the
    /// plan may then last up to N Ts longer than the minimum).
    #[arg(long, value_name = "N", default_value_t = 0)]
    step_gap: usize,
    /// Output format; json and csv include the sampled profile.
    #[arg(long, value_enum, default_value = "table")]
    format: Format,
    /// Keep the velocity limit between samples too (tightens it by j_max Ts²/8).
    #[arg(long)]
    continuous_limit: bool,
    /// Largest horizon tried, steps.
    #[arg(long)]
    max_steps: Option<usize>,
    /// Feasibility tolerance, in each constraint's SI unit.
    #[arg(long)]
    tolerance: Option<f64>,
    /// Bracket hint: a guess of kf* (e.g. the previous plan's kf* minus elapsed steps).
    #[arg(long)]
    kf_hint: Option<usize>,
    /// Refuse a start state outside the limits instead of recovering from it.
    #[arg(long)]
    no_recovery: bool,
    /// Write the output to this file (atomically) instead of stdout.
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,
    /// Plan under a speed cap along the path: a CSV of `s,v_cap` rows (m,
    /// m/s; a header line and `#` comments allowed), each cap holding from
    /// its `s` to the next row's. One MTC leg per piece (a file with steps
    /// shorter than 0.75 s at their cap is rounded into pieces like a
    /// world's cap), and the legs between peaks of the boundary velocity are
    /// joined into legs of varying cap under the file's own cap where that
    /// is faster (see `mtc::road` and `mtc::windowed`).
    #[arg(long, value_name = "FILE.csv")]
    cap_file: Option<PathBuf>,
    /// With --cap-file: keep one leg of constant cap per piece, without
    /// joining legs into legs of varying cap (no windowed LPs: faster, and
    /// slower to the goal where a join would have gained).
    #[arg(long)]
    no_join: bool,
    /// Draw the plan like the paper's figures (jerk and acceleration;
    /// velocity and position; limits dashed) into FILE.svg or FILE.png.
    #[arg(long, value_name = "FILE.svg|FILE.png")]
    plot: Option<PathBuf>,
}

fn parse_state(text: &str) -> Result<State, String> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    if parts.len() != 3 {
        return Err(format!(
            "expected three comma-separated numbers S,V,A, got '{text}'"
        ));
    }
    let mut values = [0.0; 3];
    for (value, part) in values.iter_mut().zip(&parts) {
        *value = part
            .parse::<f64>()
            .map_err(|_| format!("'{part}' in '{text}' is not a number"))?;
    }
    Ok(State::new(values[0], values[1], values[2]))
}

fn build_request(args: &PlanArgs) -> Result<PlanRequest> {
    let base = match args.example {
        Some(n) => Some(
            paper_example(n, args.ts.unwrap_or(0.01))
                .ok_or_else(|| anyhow!("there is no paper example {n}"))?,
        ),
        None => None,
    };
    let need = |name: &str| anyhow!("missing --{name} (or give --example 1|2|3)");
    let start = args
        .start
        .or(base.map(|b| b.start))
        .ok_or_else(|| need("start S,V,A"))?;
    let goal = args
        .goal
        .or(base.map(|b| b.goal))
        .ok_or_else(|| need("goal S,V,A"))?;
    let v_max = args
        .v_max
        .or(base.map(|b| b.limits.v_max))
        .ok_or_else(|| need("v-max"))?;
    let a_max = args
        .a_max
        .or(base.map(|b| b.limits.a_max))
        .ok_or_else(|| need("a-max"))?;
    let j_max = args
        .j_max
        .or(base.map(|b| b.limits.j_max))
        .ok_or_else(|| need("j-max"))?;
    let ts = args.ts.or(base.map(|b| b.ts)).ok_or_else(|| need("ts"))?;
    let mut limits = Limits::symmetric(v_max, a_max, j_max);
    if let Some(v_min) = args.v_min {
        limits = limits.with_v_min(v_min);
    }
    if let Some(a_min) = args.a_min {
        limits = limits.with_a_min(a_min);
    }
    let mut request = PlanRequest::new(start, goal, limits, ts);
    request.kf_hint = args.kf_hint;
    Ok(request)
}

fn build_settings(args: &PlanArgs) -> PlannerSettings {
    let mut settings = PlannerSettings::default()
        .formulation(match args.formulation {
            FormulationArg::Sparse => Formulation::Sparse,
            FormulationArg::Dense => Formulation::Dense,
        })
        .method(match args.method {
            MethodArg::Certified => Method::Certified,
            MethodArg::Lp => Method::Lp,
        })
        .continuous_velocity_limit(args.continuous_limit)
        .smooth_lp_jerk(!args.no_smoothing)
        .step_gap(args.step_gap)
        .recovery(if args.no_recovery {
            RecoveryPolicy::Reject
        } else {
            RecoveryPolicy::BrakeToLimits
        });
    if let Some(steps) = args.max_steps {
        settings = settings.max_steps(steps);
    }
    if let Some(tolerance) = args.tolerance {
        settings = settings.tolerance(tolerance);
    }
    settings
}

/// The JSON document; its field names are stable (see the README).
#[derive(Serialize)]
struct PlanJson<'a> {
    format: &'static str,
    itersteer_version: &'static str,
    request: &'a PlanRequest,
    settings: &'a PlannerSettings,
    kf_star: usize,
    steps: usize,
    tf: f64,
    lp_solves: usize,
    certificates: usize,
    /// What proved `kf*` feasible and `kf* − 1` infeasible.
    kf_star_by: Option<Proof>,
    kf_star_minus_one_by: Option<Proof>,
    solver_iterations: u32,
    /// Wall-clock time of the whole plan call: the one field that differs
    /// between two runs of the same request.
    solve_time_s: f64,
    proposition1: &'a mtc::Proposition1,
    recovery: &'a Option<mtc::Recovery>,
    end: State,
    extremes: ExtremesJson,
    search: &'a mtc::SearchStats,
    profile: Profile,
}

#[derive(Serialize)]
struct ExtremesJson {
    sampled: Extremes,
    continuous: Extremes,
}

/// The sampled profile, one array a column; `j[k]` is the jerk held over
/// `[t[k], t[k+1])`, and 0 after the end.
#[derive(Serialize)]
struct Profile {
    t: Vec<f64>,
    s: Vec<f64>,
    v: Vec<f64>,
    a: Vec<f64>,
    j: Vec<f64>,
}

fn profile(plan: &Plan) -> Profile {
    let traj = &plan.trajectory;
    let n = traj.states().len();
    let mut p = Profile {
        t: Vec::with_capacity(n),
        s: Vec::with_capacity(n),
        v: Vec::with_capacity(n),
        a: Vec::with_capacity(n),
        j: Vec::with_capacity(n),
    };
    for (k, x) in traj.states().iter().enumerate() {
        p.t.push(k as f64 * traj.ts());
        p.s.push(x.s);
        p.v.push(x.v);
        p.a.push(x.a);
        p.j.push(traj.jerk().get(k).copied().unwrap_or(0.0));
    }
    p
}

fn table(request: &PlanRequest, settings: &PlannerSettings, plan: &Plan, seconds: f64) -> String {
    let mut out = heading(request, settings, plan);
    search_lines(&mut out, plan);
    let _ = writeln!(out, "  solve time         {:.3} ms", seconds * 1e3);
    condition_lines(&mut out, plan);
    extreme_lines(&mut out, plan, &request.limits);
    out
}

/// The table's first lines: the method, `kf*` and `tf`.
fn heading(request: &PlanRequest, settings: &PlannerSettings, plan: &Plan) -> String {
    let mut out = String::new();
    let stats = &plan.stats;
    let formulation = match settings.formulation {
        Formulation::Sparse => "sparse",
        Formulation::Dense => "dense",
    };
    let _ = writeln!(
        out,
        "MTC minimum-time plan ({}, {formulation} LP, Ts = {} s)",
        match settings.method {
            Method::Certified => "certified",
            Method::Lp => "LP only",
        },
        request.ts
    );
    let _ = writeln!(out, "  kf*                {} steps", plan.kf_star);
    let estimate = stats
        .continuous_time
        .map(|t| format!("  (continuous-time estimate {t:.6} s)"))
        .unwrap_or_default();
    let _ = writeln!(out, "  tf                 {:.6} s{estimate}", plan.tf());
    out
}

/// How the search decided `kf*`, and what it cost.
fn search_lines(out: &mut String, plan: &Plan) {
    let stats = &plan.stats;
    let by = |p: Option<Proof>| p.map_or("-".to_string(), |p| snake(&p));
    let _ = writeln!(
        out,
        "  decided by         kf* feasible: {}; kf*-1 infeasible: {}",
        by(stats.feasible_by(plan.kf_star)),
        if stats.minimality == Minimality::WithinGap {
            format!(
                "not proved (within the step gap of the lower bound {})",
                stats.lower_bound
            )
        } else {
            by(stats.infeasible_by())
        }
    );
    let _ = writeln!(
        out,
        "  LP solves          {} ({} interior-point iterations; {} certificates; first guess {} from {})",
        plan.lp_solves(),
        stats.iterations(),
        stats.certificates(),
        stats.first_guess,
        snake(&stats.guess_source),
    );
    if let Some(smoothing) = &stats.smoothing {
        let verdict = if smoothing.feasible {
            "kept"
        } else {
            "not kept (the LP's own sequence stands)"
        };
        let _ = writeln!(
            out,
            "  smoothing          least total variation of the jerk: one of the LP solves, {verdict}"
        );
    }
}

/// Proposition 1 and the recovery.
fn condition_lines(out: &mut String, plan: &Plan) {
    if plan.proposition1.holds {
        let _ = writeln!(out, "  Proposition 1      holds");
    } else {
        for v in &plan.proposition1.violations {
            let _ = writeln!(
                out,
                "  Proposition 1      fails {}: {} = {} against bound {}",
                v.condition, v.quantity, v.value, v.bound
            );
        }
    }
    match &plan.recovery {
        None => {
            let _ = writeln!(out, "  recovery           none");
        }
        Some(r) => {
            let _ = writeln!(
                out,
                "  recovery           {} steps ({:.3} s) after {}; excess: v {:.3e} above v_max, {:.3e} below v_min; a {:.3e} above a_max, {:.3e} below a_min",
                r.steps,
                r.duration,
                r.cause.condition,
                r.excess.v_above_max,
                r.excess.v_below_min,
                r.excess.a_above_max,
                r.excess.a_below_min
            );
        }
    }
}

/// The end state and the extremes against the limits.
fn extreme_lines(out: &mut String, plan: &Plan, l: &Limits) {
    let end = plan.trajectory.end();
    let _ = writeln!(
        out,
        "  end state          s = {:.9} m, v = {:.9} m/s, a = {:.9} m/s²",
        printable(end.s),
        printable(end.v),
        printable(end.a)
    );
    let (sampled, cont) = (plan.sampled_extremes(), plan.continuous_extremes());
    let _ = writeln!(
        out,
        "                     at samples      continuous      limit"
    );
    let _ = writeln!(
        out,
        "  max |v|            {:<15.9} {:<15.9} {} m/s",
        sampled.v_abs_max(),
        cont.v_abs_max(),
        l.v_max.max(-l.v_min)
    );
    let _ = writeln!(
        out,
        "  max |a|            {:<15.9} {:<15.9} {} m/s²",
        sampled.a_abs_max(),
        cont.a_abs_max(),
        l.a_abs_max()
    );
    let _ = writeln!(
        out,
        "  max |j|            {:<15.9} {:<15.9} {} m/s³",
        sampled.j_abs_max, cont.j_abs_max, l.j_max
    );
}

/// The serde name of a unit enum variant, as the JSON has it.
fn snake(value: &impl Serialize) -> String {
    serde_json::to_value(value)
        .ok()
        .and_then(|v| v.as_str().map(str::to_owned))
        .unwrap_or_default()
}

/// Rounds what prints as ±0.000000000 to 0, so the table does not show "-0".
fn printable(x: f64) -> f64 {
    if x.abs() < 5e-10 {
        0.0
    } else {
        x
    }
}

fn csv(plan: &Plan) -> String {
    let p = profile(plan);
    let mut out = String::from("t,s,v,a,j\n");
    for k in 0..p.t.len() {
        let _ = writeln!(
            out,
            "{},{},{},{},{}",
            p.t[k], p.s[k], p.v[k], p.a[k], p.j[k]
        );
    }
    out
}

/// The cap profile of a `s,v_cap` CSV file; errors name the file and line.
fn read_caps(file: &std::path::Path) -> Result<CapProfile> {
    let text = std::fs::read_to_string(file)
        .map_err(|e| anyhow!("cannot read {}: {e}", file.display()))?;
    let mut steps = Vec::new();
    let mut lines = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let line = line.split('#').next().unwrap_or("").trim();
        if line.is_empty() || (steps.is_empty() && line.starts_with(|c: char| c.is_alphabetic())) {
            continue;
        }
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        let number = |k: usize| fields.get(k).and_then(|f| f.parse::<f64>().ok());
        match (fields.len(), number(0), number(1)) {
            (2, Some(s), Some(v)) => {
                steps.push((s, v));
                lines.push(n + 1);
            }
            _ => bail!(
                "{} line {}: expected two numbers `s,v_cap`, found `{line}`",
                file.display(),
                n + 1
            ),
        }
    }
    if steps.is_empty() {
        bail!("{}: no `s,v_cap` rows", file.display());
    }
    CapProfile::from_steps(&steps).map_err(|e| match e {
        mtc::PlanError::InvalidCap { index, .. } => {
            anyhow!("{} line {}: {e}", file.display(), lines[index])
        }
        e => e.into(),
    })
}

/// `plan --cap-file`: the road plan, as a table of its legs, a CSV with the
/// cap, or JSON.
fn run_road(
    args: &PlanArgs,
    request: &PlanRequest,
    settings: &PlannerSettings,
    caps: &CapProfile,
) -> Result<String> {
    let plot_format = args.plot.as_deref().map(report::Format::of).transpose()?;
    let started = Instant::now();
    let road = cap::plan_under(request, caps, settings, !args.no_join)?;
    let seconds = started.elapsed().as_secs_f64();
    let joined = road.joined();
    if let (Some(path), Some(format)) = (&args.plot, plot_format) {
        let figure = PlanFigure {
            plan: &joined,
            limits: request.limits,
            t_end: None,
            title: format!(
                "MTC road plan, {} legs (Ts = {} s)",
                road.legs.len(),
                request.ts
            ),
            cap: Some(caps),
        };
        let bytes = report::render(&figure, format)?;
        itersteer::record::atomic::write_atomically(path, &bytes)?;
        eprintln!("wrote {}", path.display());
    }
    let legs: Vec<LegJson> = road
        .legs
        .iter()
        .map(|l| LegJson {
            s_start: l.piece.s_start,
            s_end: l.piece.s_end,
            v_cap: printable(l.piece.v_cap),
            cap: l.cap,
            steps: l.plan.steps(),
            tf: l.plan.tf(),
            lp_solves: l.plan.lp_solves(),
            end: l.plan.trajectory.end(),
        })
        .collect();
    Ok(match args.format {
        Format::Table => road_table(&road, &legs, caps, seconds),
        Format::Csv => {
            eprint!("{}", road_table(&road, &legs, caps, seconds));
            let mut out = String::from("t,s,v,a,j,cap\n");
            let p = profile(&joined);
            for k in 0..p.t.len() {
                let cap = printable(caps.at(p.s[k]).min(request.limits.v_max));
                let _ = writeln!(
                    out,
                    "{},{},{},{},{},{cap}",
                    p.t[k], p.s[k], p.v[k], p.a[k], p.j[k]
                );
            }
            out
        }
        Format::Json => {
            let doc = RoadJson {
                format: "itersteer.road/1",
                itersteer_version: env!("CARGO_PKG_VERSION"),
                request,
                settings,
                steps: road.steps(),
                tf: road.tf(),
                lp_solves: road.lp_solves(),
                cap_excess: road.cap_excess(caps),
                solve_time_s: seconds,
                legs,
                profile: profile(&joined),
            };
            let mut text = serde_json::to_string_pretty(&doc)?;
            text.push('\n');
            text
        }
    })
}

/// One leg in the road plan's JSON.
#[derive(Serialize)]
struct LegJson {
    s_start: f64,
    s_end: f64,
    /// The highest cap over the leg, m/s.
    v_cap: f64,
    cap: LegCap,
    steps: usize,
    tf: f64,
    lp_solves: usize,
    end: State,
}

/// The JSON document of `plan --cap-file`.
#[derive(Serialize)]
struct RoadJson<'a> {
    format: &'static str,
    itersteer_version: &'static str,
    request: &'a PlanRequest,
    settings: &'a PlannerSettings,
    steps: usize,
    tf: f64,
    lp_solves: usize,
    /// The largest `v_k − cap(s_k)` over the samples, m/s.
    cap_excess: f64,
    solve_time_s: f64,
    legs: Vec<LegJson>,
    profile: Profile,
}

fn road_table(road: &mtc::RoadPlan, legs: &[LegJson], caps: &CapProfile, seconds: f64) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "road plan        {} legs, {} steps, tf = {:.4} s, {} LP solves, {:.3} ms",
        legs.len(),
        road.steps(),
        road.tf(),
        road.lp_solves(),
        seconds * 1e3
    );
    let _ = writeln!(
        out,
        "largest v - cap  {:.3e} m/s over every sample",
        road.cap_excess(caps)
    );
    let _ = writeln!(
        out,
        "{:>10} {:>10} {:>8} {:>9} {:>7} {:>9} {:>4} {:>10}",
        "s from", "s to", "v_cap", "cap", "steps", "tf", "LPs", "end v"
    );
    for l in legs {
        let cap = match l.cap {
            LegCap::Constant => "constant",
            LegCap::Varying => "varying",
        };
        let _ = writeln!(
            out,
            "{:>10.3} {:>10.3} {:>8.4} {cap:>9} {:>7} {:>9.3} {:>4} {:>10.4}",
            l.s_start, l.s_end, l.v_cap, l.steps, l.tf, l.lp_solves, l.end.v
        );
    }
    out
}

pub fn run(args: PlanArgs) -> Result<()> {
    let request = build_request(&args)?;
    let settings = build_settings(&args);
    if let Some(file) = &args.cap_file {
        let caps = read_caps(file)?;
        let text = run_road(&args, &request, &settings, &caps)?;
        return emit(&args, &text);
    }
    // Refuse a plot name without a format before planning.
    let plot_format = args.plot.as_deref().map(report::Format::of).transpose()?;
    let started = Instant::now();
    let plan = mtc::plan(&request, &settings)?;
    let seconds = started.elapsed().as_secs_f64();
    if let (Some(path), Some(format)) = (&args.plot, plot_format) {
        let figure = PlanFigure {
            plan: &plan,
            limits: request.limits,
            t_end: args.example.and_then(plan_figure::paper_span),
            title: match args.example {
                Some(n) => format!("MTC plan, paper example {n} (Ts = {} s)", request.ts),
                None => format!("MTC plan (Ts = {} s)", request.ts),
            },
            cap: None,
        };
        let bytes = report::render(&figure, format)?;
        itersteer::record::atomic::write_atomically(path, &bytes)?;
        eprintln!("wrote {}", path.display());
    }

    let text = match args.format {
        Format::Table => table(&request, &settings, &plan, seconds),
        Format::Csv => {
            eprint!("{}", table(&request, &settings, &plan, seconds));
            csv(&plan)
        }
        Format::Json => {
            let doc = PlanJson {
                format: "itersteer.plan/1",
                itersteer_version: env!("CARGO_PKG_VERSION"),
                request: &request,
                settings: &settings,
                kf_star: plan.kf_star,
                steps: plan.steps(),
                tf: plan.tf(),
                lp_solves: plan.lp_solves(),
                certificates: plan.stats.certificates(),
                kf_star_by: plan.stats.feasible_by(plan.kf_star),
                kf_star_minus_one_by: plan.stats.infeasible_by(),
                solver_iterations: plan.stats.iterations(),
                solve_time_s: seconds,
                proposition1: &plan.proposition1,
                recovery: &plan.recovery,
                end: plan.trajectory.end(),
                extremes: ExtremesJson {
                    sampled: plan.sampled_extremes(),
                    continuous: plan.continuous_extremes(),
                },
                search: &plan.stats,
                profile: profile(&plan),
            };
            let mut text = serde_json::to_string_pretty(&doc)?;
            text.push('\n');
            text
        }
    };
    emit(&args, &text)
}

/// Writes `text` to `--out` (atomically) or stdout.
fn emit(args: &PlanArgs, text: &str) -> Result<()> {
    match &args.out {
        Some(path) => {
            itersteer::record::atomic::write_atomically(path, text.as_bytes())?;
            if args.format != Format::Csv {
                eprintln!("wrote {}", path.display());
            }
        }
        None => {
            if text.is_empty() {
                bail!("nothing to write");
            }
            super::print_out(text);
        }
    }
    Ok(())
}
