//! `itersteer report FILE.mcap`: pictures of a recorded run.

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Args;

use itersteer::record::output::write_atomically;
use itersteer::record::read;
use itersteer::report::{self, run_report, Format};

/// Draw a recorded run: top view, v/a/j against the plan and the limits,
/// tracking errors, solve times; as a self-contained HTML page (with the
/// summary and verdict) or as one SVG or PNG.
#[derive(Debug, Args)]
pub struct ReportArgs {
    /// The MCAP file of a run.
    file: PathBuf,
    /// Output: FILE.html (default: the recording's name with .html),
    /// FILE.svg or FILE.png.
    #[arg(long, value_name = "FILE.html|FILE.svg|FILE.png")]
    out: Option<PathBuf>,
}

pub fn run(args: ReportArgs) -> Result<()> {
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| args.file.with_extension("html"));
    let is_html = out
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("html"));
    let format = if is_html {
        None
    } else {
        Some(Format::of(&out).map_err(|_| {
            anyhow::anyhow!(
                "{}: the file name must end in .html, .svg or .png",
                out.display()
            )
        })?)
    };
    let name = args.file.display().to_string();
    let bytes = std::fs::read(&args.file).with_context(|| format!("cannot read {name}"))?;
    let log = read::read(&bytes).with_context(|| name.clone())?;
    let contents = match format {
        None => run_report::html(&log, &name)?.into_bytes(),
        Some(format) => report::render(&run_report::Report(&log), format)?,
    };
    write_atomically(&out, &contents)?;
    eprintln!("wrote {}", out.display());
    Ok(())
}
