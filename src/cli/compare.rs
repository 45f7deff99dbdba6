//! `itersteer compare BASE NEW`: two sweeps' results (or two variants of
//! one) compared figure by figure, with statistics.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use clap::Args;

use itersteer::record::atomic::write_atomically;
use itersteer::scenario::compare::{compare, group_name, Class, Comparison, Settings, Variant};
use itersteer::scenario::dashboard::dashboard;
use itersteer::scenario::results::SweepResults;
use itersteer::scenario::store::from_parquet;

/// Compare two sweeps (their output directories or `results.json` files)
/// run by run, paired by world, overrides and seed: for every figure the
/// median shift with its 95 % interval, a Wilcoxon signed-rank test (Mann–
/// Whitney when the seeds differ), McNemar's test on the verdicts, Holm's
/// adjustment over the table, and a class per row.
///
/// Exit code 0 when nothing regressed, 3 when something did, 1 on an error.
#[derive(Debug, Args)]
pub struct CompareArgs {
    /// The base sweep: its output directory, its results.json or its
    /// runs.parquet.
    base: PathBuf,
    /// The new sweep; without it, compare `--base-variant` and
    /// `--new-variant` of BASE.
    new: Option<PathBuf>,
    /// The override that picks the base runs, e.g. `supervisor.kind=mtc`.
    #[arg(long, value_name = "FIELD=VALUE", requires = "new_variant")]
    base_variant: Option<String>,
    /// The override that picks the new runs.
    #[arg(long, value_name = "FIELD=VALUE", requires = "base_variant")]
    new_variant: Option<String>,
    /// Level of the tests, after Holm's adjustment; the intervals are at
    /// 1 − alpha.
    #[arg(long, default_value_t = Settings::default().alpha)]
    alpha: f64,
    /// The smallest shift that counts, as a share of the base median.
    #[arg(long, default_value_t = Settings::default().min_effect)]
    min_effect: f64,
    /// Compare only this figure (repeatable), e.g. `cross_track_rms`.
    #[arg(long = "metric", value_name = "NAME")]
    metrics: Vec<String>,
    /// Write every row as JSON here.
    #[arg(long, value_name = "FILE.json")]
    json: Option<PathBuf>,
    /// Write JUnit XML here: a testcase per world × figure, a regression
    /// a failure.
    #[arg(long, value_name = "FILE.xml")]
    junit: Option<PathBuf>,
    /// Write a self-contained dashboard here: per world, each figure's
    /// distributions for base and new, the table, and the runs whose
    /// verdict changed, linked to their MCAP files.
    #[arg(long, value_name = "FILE.html")]
    html: Option<PathBuf>,
}

/// The results of a sweep: `DIR/results.json` (else `DIR/runs.parquet`),
/// or the file itself, read as Parquet when its name ends in `.parquet`.
pub(super) fn load(path: &Path) -> Result<(String, SweepResults)> {
    let file = if path.is_dir() {
        ["results.json", "runs.parquet"]
            .map(|f| path.join(f))
            .into_iter()
            .find(|f| f.exists())
            .with_context(|| format!("{}: no results.json or runs.parquet in it", path.display()))?
    } else {
        path.to_path_buf()
    };
    let name = file.display().to_string();
    let results = if file.extension().is_some_and(|e| e == "parquet") {
        let bytes = std::fs::read(&file).with_context(|| format!("cannot read {name}"))?;
        from_parquet(bytes, &name)?
    } else {
        let text = std::fs::read_to_string(&file).with_context(|| format!("cannot read {name}"))?;
        SweepResults::from_json(&text, &name)?
    };
    Ok((name, results))
}

pub fn run(args: CompareArgs) -> Result<u8> {
    let mut settings = Settings::default()
        .with_alpha(args.alpha)
        .with_min_effect(args.min_effect)
        .with_metrics(args.metrics.clone());
    if let (Some(b), Some(n)) = (&args.base_variant, &args.new_variant) {
        settings = settings.with_variants(Variant(b.clone()), Variant(n.clone()));
    } else if args.new.is_none() {
        bail!("compare needs NEW, or --base-variant and --new-variant to compare within BASE");
    }
    let base = load(&args.base)?;
    let new = match &args.new {
        Some(path) => load(path)?,
        None => base.clone(),
    };
    let comparison = compare((&base.0, &base.1), (&new.0, &new.1), &settings)?;
    if let Some(path) = &args.json {
        let text = serde_json::to_string_pretty(&comparison)? + "\n";
        write_atomically(path, text.as_bytes())?;
    }
    if let Some(path) = &args.junit {
        write_atomically(path, junit(&comparison).as_bytes())?;
    }
    if let Some(path) = &args.html {
        let from = path.parent().unwrap_or(Path::new(""));
        let link = |mcap: &str| href(Path::new(mcap), from);
        let side = |name: &str, variant: &Option<String>| match variant {
            Some(v) => format!("{name} [{v}]"),
            None => name.to_string(),
        };
        let names = [
            side(&base.0, &args.base_variant),
            side(&new.0, &args.new_variant),
        ];
        let page = dashboard(&comparison, [&names[0], &names[1]], &link);
        write_atomically(path, page.as_bytes())?;
    }
    super::print_out(&comparison.table());
    Ok(if comparison.regressed() { 3 } else { 0 })
}

/// `target` as a link from a page in directory `from`: relative where both
/// are known from the current directory, else `file://` and absolute.
fn href(target: &Path, from: &Path) -> String {
    let absolute = |p: &Path| std::path::absolute(p).ok();
    let (Some(target), Some(from)) = (absolute(target), absolute(from)) else {
        return target.display().to_string();
    };
    let common = target
        .components()
        .zip(from.components())
        .take_while(|(a, b)| a == b)
        .count();
    if common <= 1 {
        return format!("file://{}", target.display());
    }
    let ups = from.components().count() - common;
    let mut relative = PathBuf::new();
    for _ in 0..ups {
        relative.push("..");
    }
    relative.extend(target.components().skip(common));
    relative.display().to_string()
}

/// JUnit XML: one testsuite, a testcase per world × figure, a failure per
/// regression.
fn junit(c: &Comparison) -> String {
    use quick_xml::escape::escape;
    let failures = c
        .rows
        .iter()
        .filter(|r| r.class == Class::Regressed)
        .count();
    let mut out = format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuites name=\"itersteer compare\" tests=\"{}\" failures=\"{failures}\">\n  <testsuite name=\"compare\" tests=\"{}\" failures=\"{failures}\">\n",
        c.rows.len(),
        c.rows.len()
    );
    for r in &c.rows {
        let name = escape(format!("{} {}", group_name(&r.world, &r.variant), r.figure));
        out += &format!("    <testcase classname=\"itersteer.compare\" name=\"{name}\"");
        if r.class == Class::Regressed {
            let message = escape(format!(
                "regressed: {} → {} (shift {}, interval [{}, {}], p (Holm) {:.4})",
                r.medians[0],
                r.medians[1],
                r.shift,
                r.interval[0],
                r.interval[1],
                r.p_holm.unwrap_or(f64::NAN)
            ));
            out += &format!(
                ">\n      <failure type=\"regression\" message=\"{message}\"/>\n    </testcase>\n"
            );
        } else {
            out += "/>\n";
        }
    }
    out + "  </testsuite>\n</testsuites>\n"
}
