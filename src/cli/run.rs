//! `itersteer run [WORLD]`: one closed-loop run and its summary.

use std::fmt::Write as _;
use std::path::PathBuf;
use std::sync::atomic::Ordering;

use anyhow::Result;
use clap::Args;

use itersteer::record::live::{
    Delivery, LiveChannel, LiveServer, LiveSettings, DEFAULT_ADDRESS, DEFAULT_SEND_BUFFER_LIMIT,
};
use itersteer::record::ros2::Distro;
use itersteer::record::RecordSettings;
use itersteer::scenario::{
    self, Event, Outcome, Recorder, ReplanRecord, RunOptions, RunSummary, StepRecord, Verdict,
};
use itersteer::world::{Override, World, DEFAULT_WORLD, DEFAULT_WORLD_NAME};

/// Run a world in closed loop (without a world: the embedded default).
///
/// Exit code 0 when the run does what its world expects (`PASS`, or
/// `EXPECTED_FAIL`: exactly the world's `criteria.expected_failures`
/// failed), 3 when it does not (`FAIL`, `UNEXPECTED_PASS`), 130 when
/// interrupted by Ctrl-C (the recording is finished first), 1 on an error.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// The world file.
    world: Option<PathBuf>,
    /// Override the world's seed.
    #[arg(long)]
    seed: Option<u64>,
    /// Override one field of the world, e.g. `supervisor.kind=trapezoid`
    /// (repeatable; the same syntax as a sweep's `--set`, one value).
    #[arg(long = "set", value_name = "FIELD=VALUE")]
    set: Vec<Override>,
    /// Only the verdict line.
    #[arg(long)]
    quiet: bool,
    /// Print the summary as JSON.
    #[arg(long)]
    json: bool,
    /// Record the run to this MCAP file, or with --ros2 into this bag
    /// directory (written under temporary names and renamed when complete;
    /// the directory is created).
    #[arg(long, value_name = "FILE.mcap|DIR")]
    out: Option<PathBuf>,
    /// Record a ROS 2 bag instead, for `ros2 bag play`, RViz and
    /// PlotJuggler: `--out` then names the bag's directory, which gets
    /// `metadata.yaml` and `<its name>_0.mcap` (standard and
    /// `itersteer_msgs` types, CDR). `--ros2` writes what Jazzy's rosbag2
    /// writes, `--ros2=humble` what Humble's does. With `--live`, the
    /// server advertises the bag's channels instead of the default ones.
    /// Without `--out` or `--live` it is refused.
    #[arg(
        long,
        value_name = "DISTRO",
        num_args = 0..=1,
        require_equals = true,
        default_missing_value = "jazzy"
    )]
    ros2: Option<Distro>,
    /// Also record the planner's wall-clock solve times (`/planner/timing`):
    /// the file then differs from run to run.
    #[arg(long, requires = "out")]
    solve_times: bool,
    /// Write the concrete world this run drives — distributions replaced
    /// by the values the seed drew, `sim.seed` set — as a plain world file
    /// that reproduces it.
    #[arg(long, value_name = "FILE.toml")]
    dump_world: Option<PathBuf>,
    /// Serve the run while it runs over the Foxglove WebSocket protocol at
    /// ADDR (default 127.0.0.1:8765, loopback only), for Foxglove and
    /// Lichtblick: the recording's channels, schemas and messages. After the
    /// run it serves until the last viewer disconnects. An address is given
    /// as `--live=ADDR`, so that `--live WORLD` still reads the world.
    #[arg(
        long,
        value_name = "ADDR",
        num_args = 0..=1,
        require_equals = true,
        default_missing_value = DEFAULT_ADDRESS
    )]
    live: Option<String>,
    /// With --live: simulated seconds per wall-clock second (1 = real time).
    #[arg(long, requires = "live", default_value_t = 1.0)]
    rate: f64,
    /// With --live: start the run only once a viewer (or N viewers, as
    /// `--wait=N`) has subscribed.
    #[arg(
        long,
        requires = "live",
        value_name = "N",
        num_args = 0..=1,
        require_equals = true,
        default_missing_value = "1",
        value_parser = clap::value_parser!(u32).range(1..)
    )]
    wait: Option<u32>,
    /// With --live: bytes of messages queued for one viewer before its
    /// oldest are dropped, so that a slow viewer neither holds memory nor
    /// the run. The summary counts each viewer's drops.
    #[arg(long, requires = "live", value_name = "BYTES", default_value_t = DEFAULT_SEND_BUFFER_LIMIT)]
    send_buffer_limit: usize,
}

/// Prints a line every 10 s of simulated time.
struct Progress {
    quiet: bool,
    next: f64,
    goal_s: f64,
    replans: u32,
}

impl Recorder for Progress {
    fn step(&mut self, r: &StepRecord) {
        if !self.quiet && r.t >= self.next {
            eprintln!(
                "t = {:6.1} s  s = {:7.2} / {:.2} m  v = {:5.2} m/s  replans {}",
                r.t, r.s_true, self.goal_s, r.truth.v_forward, self.replans
            );
            self.next += 10.0;
        }
    }
    fn replan(&mut self, _r: &ReplanRecord) {
        self.replans += 1;
    }
    fn event(&mut self, e: &Event) {
        if !self.quiet {
            if let Event::Recovery {
                t, cause, excess_v, ..
            } = e
            {
                eprintln!(
                    "t = {t:6.3} s  recovery after {cause} (velocity excess {excess_v:.3} m/s)"
                );
            }
        }
    }
}

/// The text `itersteer run` prints: the figures, one line per check, and
/// the verdict.
pub fn summary_text(file: &str, s: &RunSummary) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "{file}: world \"{}\", seed {}", s.world, s.seed);
    for p in &s.parameters {
        let _ = writeln!(out, "  drawn              {} = {}", p.field, p.value);
    }
    let end = s.outcome.describe();
    let first = s.first_plan_tf.map_or("-".into(), |t| format!("{t:.3} s"));
    let _ = writeln!(out, "  outcome            {end} (first plan's tf {first})");
    let to_bound = match s.outcome {
        Outcome::GoalReached { time } => {
            format!("; the run took {:.3}× that", time / s.no_jerk_bound)
        }
        _ => String::new(),
    };
    let _ = writeln!(
        out,
        "  no-jerk bound      {:.3} s to the goal{to_bound}",
        s.no_jerk_bound
    );
    limit_lines(&mut out, s);
    replan_lines(&mut out, s);
    speed_lines(&mut out, s);
    check_lines(&mut out, s);
    out
}

/// Tracking, the limits, and the envelope's warnings.
fn limit_lines(out: &mut String, s: &RunSummary) {
    let _ = writeln!(
        out,
        "  cross-track        max {:.4} m, RMS {:.4} m; slip max {:.4} m/s",
        s.cross_track_max, s.cross_track_rms, s.slip_max
    );
    let _ = writeln!(
        out,
        "                     limit       estimated max true max    time above"
    );
    for (name, unit, l) in [
        ("|v|", "m/s", &s.velocity),
        ("|a|", "m/s²", &s.acceleration),
        ("|j|", "m/s³", &s.jerk),
    ] {
        let _ = writeln!(
            out,
            "  {name:<18} {:<11.4} {:<13.4} {:<11.4} {:.2} %  ({unit})",
            l.limit,
            l.measured_max,
            l.true_max,
            l.share_above * 100.0
        );
    }
    for w in &s.envelope_warnings {
        let _ = writeln!(out, "  warning            {w}");
    }
}

/// The estimate, the replans and the speed cap.
fn replan_lines(out: &mut String, s: &RunSummary) {
    let e = &s.estimation;
    let _ = writeln!(
        out,
        "  estimate           RMS error s {:.4} m, v {:.4} m/s, a {:.4} m/s²; mean NEES (s, v) {:.2}",
        e.rms_s, e.rms_v, e.rms_a, e.nees_mean
    );
    let _ = writeln!(
        out,
        "  replans            {} ({} recoveries, {} degraded, {} failures, {} cap slowdowns, {} skipped near a leg's end, {} on plan)",
        s.replans,
        s.recoveries,
        s.degraded_plans,
        s.planner_failures,
        s.slowdowns,
        s.final_approach_skips,
        s.on_plan_skips
    );
    let _ = writeln!(
        out,
        "  speed cap          true |v| {:+.2} % of cap(s) at most",
        100.0 * s.speed_cap_excess
    );
}

/// The planner's cost, the speed and the collisions.
fn speed_lines(out: &mut String, s: &RunSummary) {
    let t = &s.timing;
    let _ = writeln!(
        out,
        "  planner            {:.2} LP solves per replan (max {}), {} of {} replans without one ({:.1} %); solve time p50 {:.3} ms, p99 {:.2} ms, max {:.2} ms",
        s.lp_solves_mean,
        s.lp_solves_max,
        s.replans_without_lp,
        s.replans,
        100.0 * s.replans_without_lp as f64 / s.replans.max(1) as f64,
        t.solve_quantile(0.5) * 1e3,
        t.solve_quantile(0.99) * 1e3,
        t.solve_quantile(1.0) * 1e3
    );
    let wall = t.wall.as_secs_f64();
    let _ = writeln!(
        out,
        "  speed              {:.1}x real time ({:.2} s wall, planner {:.0} %)",
        s.duration / wall.max(1e-9),
        wall,
        100.0 * t.planner_total() / wall.max(1e-9)
    );
    let _ = writeln!(
        out,
        "  collisions         {} steps in contact",
        s.contact_steps
    );
}

/// One line per check, the failed ones, and the verdict.
fn check_lines(out: &mut String, s: &RunSummary) {
    for c in &s.checks {
        let _ = writeln!(out, "  {}", c.line());
    }
    if !s.as_expected || !s.passed {
        let _ = writeln!(
            out,
            "  failed checks      {}{}",
            itersteer::world::Check::list(&s.failed_checks),
            if s.as_expected {
                " — as the world expects (criteria.expected_failures)"
            } else {
                ""
            }
        );
    }
    let _ = writeln!(out, "verdict: {}", s.verdict());
}

pub fn run(args: RunArgs) -> Result<u8> {
    if let (Some(distro), None, None) = (args.ros2, &args.out, &args.live) {
        anyhow::bail!("--ros2={distro}: records a bag into --out DIR or serves it with --live; neither was given");
    }
    let loaded = match &args.world {
        Some(path) => World::load_with(path, &args.set)?,
        None if args.set.is_empty() => World::default_world(),
        None => World::parse_with(DEFAULT_WORLD, DEFAULT_WORLD_NAME, &args.set)?,
    };
    let seed = args.seed.unwrap_or(loaded.spec.sim.seed);
    let world = loaded.at_seed(seed)?;
    let live = start_live(&args, &world)?;
    if let Some(path) = &args.dump_world {
        let text = world.concrete_text(seed)?;
        itersteer::record::atomic::write_atomically(path, text.as_bytes())?;
        if !args.quiet {
            eprintln!("wrote {}", path.display());
        }
    }
    let mut progress = Progress {
        quiet: args.quiet,
        next: 10.0,
        goal_s: world.goal_s,
        replans: 0,
    };
    let options = RunOptions { seed: Some(seed) };
    let interrupted = super::interrupt_flag()?;
    let stop = || interrupted.load(Ordering::SeqCst);
    if let (Some(server), Some(viewers)) = (&live, args.wait) {
        match viewers {
            1 => eprintln!("waiting for a viewer to subscribe (Ctrl-C stops)"),
            n => eprintln!("waiting for {n} viewers to subscribe (Ctrl-C stops)"),
        }
        server.wait_for_viewers(viewers as usize, &stop);
    }
    let settings = RecordSettings::default().with_solve_times(args.solve_times);
    let summary = match (&args.out, &live) {
        (None, None) => scenario::run_until(&world, options, &mut progress, &stop),
        (Some(dir), None) if args.ros2.is_some() => {
            let distro = args.ros2.unwrap_or_default();
            let bag = scenario::run_to_bag;
            bag(&world, options, dir, distro, settings, &mut progress, &stop)?.0
        }
        (Some(path), None) => {
            scenario::run_to_file(&world, options, path, settings, &mut progress, &stop)?
        }
        (dir, Some(server)) if args.ros2.is_some() => scenario::run_mirrored_bag(
            &world,
            options,
            dir.as_deref(),
            args.ros2.unwrap_or_default(),
            settings,
            server.publisher(),
            &mut progress,
            &stop,
        )?,
        (path, Some(server)) => scenario::run_mirrored(
            &world,
            options,
            path.as_deref(),
            settings,
            server.publisher(),
            &mut progress,
            &stop,
        )?,
    };
    if let (Some(path), false) = (&args.out, args.quiet) {
        eprintln!("wrote {}", path.display());
    }
    let deliveries = live.map(|server| finish_live(server, summary.verdict(), &stop));
    print_summary(&args, &world.file, &summary, deliveries.as_deref())?;
    Ok(exit_code(summary.verdict()))
}

/// Serves the finished run until its viewers disconnect; what each was
/// sent.
fn finish_live(server: LiveServer, verdict: Verdict, stop: &dyn Fn() -> bool) -> Vec<Delivery> {
    if server.clients() > 0 {
        eprintln!("run finished: {verdict}; serving until the viewers disconnect (Ctrl-C stops)");
    }
    server.finish(stop)
}

/// The run's summary on standard output, as `--json`, `--quiet` or text
/// ask, with what each live viewer was sent.
fn print_summary(
    args: &RunArgs,
    file: &str,
    summary: &RunSummary,
    deliveries: Option<&[Delivery]>,
) -> Result<()> {
    if args.json {
        let mut value = serde_json::to_value(summary)?;
        // Wall-clock figures, kept out of the deterministic summary.
        value["timing"] = summary.timing.to_json();
        if let Some(d) = deliveries {
            value["live"] = serde_json::json!({ "clients": d });
        }
        super::print_out(&(serde_json::to_string_pretty(&value)? + "\n"));
    } else if args.quiet {
        super::print_out(&format!("{file}: {}\n", summary.verdict()));
    } else {
        let mut text = summary_text(file, summary);
        if let (Some(d), Some(at)) = (deliveries, text.rfind("verdict: ")) {
            // Before the verdict, which stays the last line.
            text.insert_str(at, &deliveries_text(d));
        }
        super::print_out(&text);
    }
    Ok(())
}

/// One line per live viewer: messages sent and dropped.
pub fn deliveries_text(deliveries: &[Delivery]) -> String {
    let mut out = format!("  live viewers       {}\n", deliveries.len());
    for d in deliveries {
        let _ = writeln!(
            out,
            "    {:<16} {} messages sent, {} dropped (queue peak {} B)",
            d.client, d.delivered, d.dropped, d.peak_queued_bytes
        );
    }
    out
}

/// The exit code of a verdict (see [`RunArgs`]).
fn exit_code(verdict: Verdict) -> u8 {
    match verdict {
        Verdict::Interrupted => super::EXIT_INTERRUPTED,
        v if v.as_expected() => 0,
        _ => 3,
    }
}

/// The live server `--live` asks for, listening before the run starts.
fn start_live(args: &RunArgs, world: &World) -> Result<Option<LiveServer>> {
    let Some(address) = &args.live else {
        return Ok(None);
    };
    let settings = LiveSettings::default()
        .with_address(address.as_str())
        .with_rate(args.rate)
        .with_send_buffer_limit(args.send_buffer_limit);
    let record = RecordSettings::default().with_solve_times(args.solve_times);
    let channels = match args.ros2 {
        Some(_) => LiveChannel::of_bag(&itersteer::scenario::recorder::bag_topics(&record)),
        None => LiveChannel::of_topics(&itersteer::record::topics(world, &record)),
    };
    let server = LiveServer::start(&settings, &channels)?;
    eprintln!(
        "serving live at ws://{} (Foxglove or Lichtblick: open a connection, Foxglove WebSocket), {}x real time",
        server.address(),
        args.rate
    );
    if !server.address().ip().is_loopback() {
        eprintln!(
            "warning: --live {}: listens beyond this machine; anyone on the network can watch the run",
            server.address()
        );
    }
    Ok(Some(server))
}
