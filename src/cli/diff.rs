//! `itersteer diff A.mcap B.mcap`: two recordings of the same world
//! compared as a replanning-behaviour regression.

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::{bail, Result};
use clap::Args;

use itersteer::record::diff::{compare, Comparison, Tolerances};

/// Compare two recordings of the same world: replan instants and count,
/// each replan's `kf*` and `tf`, recoveries, degraded plans and failures,
/// tracking errors, limit margins and time to the end.
///
/// Exit code 0 when every quantity is within its tolerance, 3 when one is
/// not, 1 on an error (an unreadable file, two different worlds).
#[derive(Debug, Args)]
pub struct DiffArgs {
    /// The reference recording (e.g. the golden run).
    a: PathBuf,
    /// The recording compared with it.
    b: PathBuf,
    /// Replan instants, `tf` and the end time may differ by this, s.
    #[arg(long, default_value_t = Tolerances::default().time)]
    time_tolerance: f64,
    /// A replan's `kf*` may differ by this many steps.
    #[arg(long, default_value_t = Tolerances::default().steps)]
    step_tolerance: u32,
    /// Replan, recovery, degraded-plan and failure counts may differ by this.
    #[arg(long, default_value_t = Tolerances::default().count)]
    count_tolerance: u32,
    /// Tracking errors and limit ratios may differ by this share of the
    /// larger value.
    #[arg(long, default_value_t = Tolerances::default().relative)]
    relative_tolerance: f64,
    /// Print the comparison as JSON.
    #[arg(long)]
    json: bool,
}

pub fn run(args: DiffArgs) -> Result<u8> {
    for (name, value) in [
        ("--time-tolerance", args.time_tolerance),
        ("--relative-tolerance", args.relative_tolerance),
    ] {
        if !(value.is_finite() && value >= 0.0) {
            bail!("{name} {value}: must be a finite number ≥ 0");
        }
    }
    let a = super::load_run(&args.a)?;
    let b = super::load_run(&args.b)?;
    super::same_world(&args.a, &a, &args.b, &b, "diff compares")?;
    let world_a = a.world().to_string();
    let tolerances = Tolerances::default()
        .time(args.time_tolerance)
        .steps(args.step_tolerance)
        .count(args.count_tolerance)
        .relative(args.relative_tolerance);
    let comparison = compare(&a, &b, &tolerances);
    if args.json {
        super::print_out(&(serde_json::to_string_pretty(&comparison)? + "\n"));
    } else {
        super::print_out(&text(&args, &world_a, &comparison));
    }
    Ok(if comparison.same { 0 } else { 3 })
}

fn text(args: &DiffArgs, world: &str, c: &Comparison) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{} vs {}: world \"{world}\"",
        args.a.display(),
        args.b.display()
    );
    let _ = writeln!(
        out,
        "  {:<20} {:>14} {:>14} {:>12} {:>12}",
        "quantity", "A", "B", "difference", "tolerance"
    );
    let cell = |v: Option<f64>| v.map_or("-".to_string(), number);
    for f in &c.findings {
        let _ = writeln!(
            out,
            "  {:<20} {:>14} {:>14} {:>12} {:>12}  {}",
            f.quantity.name(),
            cell(f.a),
            cell(f.b),
            number(f.difference),
            number(f.tolerance),
            if f.within { "ok" } else { "DIFFERS" }
        );
    }
    let differing: Vec<&str> = c.differences().map(|f| f.quantity.name()).collect();
    let _ = match differing.is_empty() {
        true => writeln!(out, "verdict: SAME"),
        false => writeln!(out, "verdict: DIFFERS ({})", differing.join(", ")),
    };
    out
}

/// A whole number as one, anything else to six decimals (`1e-6` as such).
fn number(v: f64) -> String {
    if v.fract() == 0.0 && v.abs() < 1e15 {
        format!("{v:.0}")
    } else if v != 0.0 && v.abs() < 1e-3 {
        format!("{v:.1e}")
    } else {
        format!("{v:.6}")
    }
}
