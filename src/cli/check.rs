//! `itersteer check WORLD`: validate a world file and print its figures
//! (`WorldFacts`).

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::Result;
use clap::{Args, ValueEnum};

use itersteer::record::atomic::write_atomically;
use itersteer::world::{bound, World, WorldFacts};

#[derive(Debug, Clone, Copy, ValueEnum, PartialEq)]
enum Format {
    Text,
    Json,
}

/// Validate a world file and print its figures (exit code 1 on any error).
#[derive(Debug, Args)]
pub struct CheckArgs {
    /// The world file; without it, the embedded default world.
    world: Option<PathBuf>,
    /// Output format.
    #[arg(long, value_enum, default_value = "text")]
    format: Format,
    /// Also write the no-jerk bound's speed profile as CSV (`s,cap,speed`:
    /// m, the curvature and `v_max` cap in m/s, the bound's speed in m/s),
    /// every millimetre of arc length from the start to the goal. Formerly
    /// `--envelope`, which is still taken.
    #[arg(long, alias = "envelope", value_name = "FILE.csv")]
    bound_profile: Option<PathBuf>,
}

fn text(world: &World, s: &WorldFacts) -> String {
    let mut out = String::new();
    let l = &s.limits;
    let _ = writeln!(out, "{}: valid world \"{}\"", world.file, s.name);
    let kind = if s.closed {
        format!("closed, {} lap(s)", s.laps)
    } else {
        "open".to_string()
    };
    let _ = writeln!(
        out,
        "  path               {:.3} m ({kind}); start s = {:.3} m, goal s = {:.3} m",
        s.path_length, s.start_s, s.goal_s
    );
    let _ = writeln!(
        out,
        "  curvature          {:.4} .. {:.4} 1/m",
        s.curvature_range.0, s.curvature_range.1
    );
    let _ = writeln!(
        out,
        "  limits             v in [{}, {}] m/s, a in [{}, {}] m/s², |j| <= {} m/s³",
        l.v_min, l.v_max, l.a_min, l.a_max, l.j_max
    );
    let _ = writeln!(out, "  wheel speed cap    {:.3} m/s", s.wheel_speed_cap);
    cap_lines(&mut out, s);
    match s.min_clearance {
        Some((d, at, k)) => {
            let _ = writeln!(
                out,
                "  clearance          {d:.3} m to obstacles[{k}] at s = {at:.2} m (half-width {} m)",
                s.half_width
            );
        }
        None => {
            let _ = writeln!(out, "  clearance          no obstacles");
        }
    }
    if s.proposition1.holds {
        let _ = writeln!(
            out,
            "  Proposition 1      holds for the nominal start and goal"
        );
    } else {
        for v in &s.proposition1.violations {
            let _ = writeln!(
                out,
                "  Proposition 1      fails {}: {} = {} against bound {}",
                v.condition, v.quantity, v.value, v.bound
            );
        }
    }
    let _ = writeln!(
        out,
        "  no-jerk bound      {:.3} s to the goal (time-optimal under the caps and a, without the jerk limit)",
        s.no_jerk_bound
    );
    for w in &s.envelope_warnings {
        let _ = writeln!(out, "  warning            {w}");
    }
    out
}

/// The lateral speed caps and the speed zones, a line each.
fn cap_lines(out: &mut String, s: &WorldFacts) {
    if s.speed_caps.is_empty() {
        let _ = writeln!(
            out,
            "  lateral cap        none below v_max (a_lat_max {:.3} m/s²)",
            s.a_lat_max
        );
    } else {
        for c in &s.speed_caps {
            let _ = writeln!(
                out,
                "  lateral cap        {:.3} m/s on s = {:.2} .. {:.2} m (a_lat_max {:.3} m/s²)",
                c.v_cap, c.s_start, c.s_end, s.a_lat_max
            );
        }
    }
    for z in &s.speed_zones {
        let _ = writeln!(
            out,
            "  speed zone         {:.3} m/s on s = {:.2} .. {:.2} m (speed_zones[{}])",
            z.v_max, z.s_start, z.s_end, z.zone
        );
    }
}

pub fn run(args: CheckArgs) -> Result<()> {
    let world = match &args.world {
        Some(path) => World::load(path)?,
        None => World::default_world(),
    };
    let facts = world.facts();
    if let Some(file) = &args.bound_profile {
        write_bound_profile(&world, file)?;
    }
    match args.format {
        Format::Text => super::print_out(&text(&world, &facts)),
        Format::Json => super::print_out(&(serde_json::to_string_pretty(&facts)? + "\n")),
    }
    Ok(())
}

/// The bound's speed profile as CSV, written through a temporary file.
fn write_bound_profile(world: &World, file: &std::path::Path) -> Result<()> {
    let no_jerk = bound::no_jerk_bound(world, bound::GRID_SPACING);
    let mut csv = String::from("s,cap,speed\n");
    for (i, (cap, speed)) in no_jerk.cap.iter().zip(&no_jerk.speed).enumerate() {
        let s = no_jerk.s_start + no_jerk.spacing * i as f64;
        let _ = writeln!(csv, "{s},{cap},{speed}");
    }
    write_atomically(file, csv.as_bytes())?;
    Ok(())
}
