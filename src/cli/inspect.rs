//! `itersteer inspect FILE.mcap`: what a recording holds.

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Args;

use itersteer::record::inspect::{inspect, verify, Inspection};
use itersteer::scenario::CheckResult;
use itersteer::world::Sampled;

/// Show a recorded run's channels, message counts and rates, time span,
/// attachments, and its summary and verdict from the metadata.
#[derive(Debug, Args)]
pub struct InspectArgs {
    /// The MCAP file.
    file: PathBuf,
    /// Print everything as JSON instead.
    #[arg(long)]
    json: bool,
    /// Also read every message, checking each chunk's CRC and the counts
    /// against the summary.
    #[arg(long)]
    verify: bool,
}

fn clock(ns: u64) -> String {
    let ms = ns / 1_000_000;
    format!(
        "{:02}:{:02}:{:02}.{:03}",
        ms / 3_600_000,
        ms / 60_000 % 60,
        ms / 1000 % 60,
        ms % 1000
    )
}

/// The summary metadata's checks, one line each.
fn checks(summary: &serde_json::Value, out: &mut String) {
    let checks: Vec<CheckResult> =
        serde_json::from_value(summary["checks"].clone()).unwrap_or_default();
    for c in &checks {
        let _ = writeln!(out, "  {}", c.line());
    }
}

pub fn text(file: &str, i: &Inspection) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{file}: {} bytes, profile \"{}\", {} messages from {} to {} ({:.3} s)",
        i.bytes,
        i.profile,
        i.messages,
        clock(i.start_ns),
        clock(i.end_ns),
        i.duration()
    );
    let yes = |b: bool| if b { "yes" } else { "no" };
    let _ = writeln!(
        out,
        "  {} chunks ({}), message indexes: {}, summary section: {}",
        i.chunks,
        if i.compression.is_empty() {
            "uncompressed"
        } else {
            &i.compression
        },
        yes(i.message_indexes),
        yes(i.summary_section)
    );
    channel_table(&mut out, i);
    if let Some(run) = i.metadata.get("run") {
        let get = |k: &str| run.get(k).map_or("?", String::as_str);
        let _ = writeln!(
            out,
            "run: world \"{}\", seed {}, itersteer {}",
            get("world"),
            get("seed"),
            get("itersteer_version")
        );
        if let Some(criteria) = run.get("criteria") {
            let _ = writeln!(out, "  criteria {criteria}");
        }
        drawn_lines(&mut out, run.get("drawn"));
    }
    match i.metadata.get("summary") {
        Some(summary) => {
            let get = |k: &str| summary.get(k).map_or("?", String::as_str);
            let _ = writeln!(
                out,
                "stopped: {} at {} s",
                get("stopped"),
                get("end_time_s")
            );
            if let Some(json) = summary
                .get("summary")
                .and_then(|s| serde_json::from_str::<serde_json::Value>(s).ok())
            {
                checks(&json, &mut out);
            }
            let _ = writeln!(out, "verdict: {}", get("verdict"));
        }
        None => {
            let _ = writeln!(out, "no summary metadata: not a finished itersteer run");
        }
    }
    out
}

/// The channels, with their schemas, counts and rates, and the
/// attachments.
fn channel_table(out: &mut String, i: &Inspection) {
    let topic_width = i
        .channels
        .iter()
        .map(|c| c.topic.len())
        .max()
        .unwrap_or(5)
        .max(5);
    let schema_width = i
        .channels
        .iter()
        .map(|c| c.schema.len())
        .max()
        .unwrap_or(6)
        .max(6);
    let _ = writeln!(
        out,
        "  {:<topic_width$}  {:<schema_width$}  {:>9}  {:>9}",
        "topic", "schema", "messages", "rate Hz"
    );
    for c in &i.channels {
        let rate = c.rate_hz.map_or("-".into(), |r| format!("{r:.2}"));
        let _ = writeln!(
            out,
            "  {:<topic_width$}  {:<schema_width$}  {:>9}  {:>9}",
            c.topic, c.schema, c.messages, rate
        );
    }
    for a in &i.attachments {
        let _ = writeln!(
            out,
            "  attachment {} ({}, {} bytes)",
            a.name, a.media_type, a.bytes
        );
    }
}

pub fn run(args: InspectArgs) -> Result<()> {
    let name = args.file.display().to_string();
    let file = super::recording_file(&args.file)?;
    let bytes = std::fs::read(&file).with_context(|| format!("cannot read {name}"))?;
    let inspection = inspect(&bytes).with_context(|| name.clone())?;
    if args.verify {
        verify(&bytes, &inspection).with_context(|| name.clone())?;
    }
    if args.json {
        super::print_out(&(serde_json::to_string_pretty(&inspection)? + "\n"));
    } else {
        super::print_out(&text(&name, &inspection));
    }
    Ok(())
}

/// One line per value the seed drew (`run` metadata `drawn`), if any.
fn drawn_lines(out: &mut String, drawn: Option<&String>) {
    let Some(Ok(values)) = drawn.map(|d| serde_json::from_str::<Vec<Sampled>>(d)) else {
        return;
    };
    for v in values {
        let _ = writeln!(out, "  drawn {} = {}", v.field, v.value);
    }
}
