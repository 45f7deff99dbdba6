//! `itersteer report FILE.mcap`: pictures of a recorded run.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;

use itersteer::record::atomic::write_atomically;
use itersteer::report::overlay::Overlay;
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
    /// Draw this second recording of the same world over the first: both
    /// tracks in the top view, both runs' true v, a, j and replan instants
    /// (what `itersteer diff` compares).
    #[arg(long, value_name = "B.mcap")]
    against: Option<PathBuf>,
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
    let log = super::load_run(&args.file)?;
    let contents = match &args.against {
        Some(other) => {
            let other_name = other.display().to_string();
            let other_log = super::load_run(other)?;
            super::same_world(&args.file, &log, other, &other_log, "--against overlays")?;
            let overlay = Overlay {
                a: (&log, &name),
                b: (&other_log, &other_name),
            };
            match format {
                None => overlay_page(&overlay)?.into_bytes(),
                Some(format) => report::render(&overlay, format)?,
            }
        }
        None => match format {
            None => run_report::html(&log, &name)?.into_bytes(),
            Some(format) => report::render(&run_report::Report(&log), format)?,
        },
    };
    write_atomically(&out, &contents)?;
    eprintln!("wrote {}", out.display());
    Ok(())
}

/// A self-contained page with the overlay as inline SVG.
fn overlay_page(overlay: &Overlay) -> Result<String> {
    let svg = String::from_utf8(report::render(overlay, Format::Svg)?)?;
    let title = quick_xml::escape::escape(format!("{} against {}", overlay.a.1, overlay.b.1));
    Ok(format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>itersteer: {title}</title>\n</head>\n<body>\n<h1>{title}</h1>\n<figure id=\"overlay\">\n{svg}\n</figure>\n</body>\n</html>\n"
    ))
}
