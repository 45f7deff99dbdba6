//! The README and the book (`docs/src`): every relative link and anchor
//! resolves, and every command shown with a `$` prompt in a `console`
//! block runs and prints what the block shows. In the shown output a line
//! `[..]` stands for any number of lines and `[..]` within a line for any
//! text (wall-clock times, say).

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The README, every chapter, and the files the book includes.
fn documents() -> Vec<PathBuf> {
    let mut files = vec![
        root().join("README.md"),
        root().join("worlds/README.md"),
        root().join("python/README.md"),
    ];
    let mut chapters: Vec<PathBuf> = std::fs::read_dir(root().join("docs/src"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    chapters.sort();
    files.extend(chapters);
    files
}

/// A heading's anchor as GitHub and mdBook make it: lower case, spaces to
/// hyphens, punctuation other than `-` and `_` dropped.
fn anchor(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter_map(|c| match c {
            ' ' => Some('-'),
            c if c.is_alphanumeric() || c == '-' || c == '_' => Some(c),
            _ => None,
        })
        .collect()
}

/// The lines outside fenced code blocks.
fn prose(text: &str) -> Vec<&str> {
    let mut fenced = false;
    text.lines()
        .filter(|l| {
            if l.trim_start().starts_with("```") {
                fenced = !fenced;
                return false;
            }
            !fenced
        })
        .collect()
}

fn anchors(file: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(file).unwrap();
    prose(&text)
        .iter()
        .filter(|l| l.starts_with('#'))
        .map(|l| anchor(l.trim_start_matches('#')))
        .collect()
}

/// Every `](target)` of the prose, and every `{{#include target}}`.
fn links(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    for line in prose(text) {
        let mut rest = line;
        while let Some(start) = rest.find("](") {
            let after = &rest[start + 2..];
            let end = after.find(')').unwrap_or(after.len());
            out.push(after[..end].to_string());
            rest = &after[end..];
        }
        if let Some(include) = line.trim().strip_prefix("{{#include ") {
            out.push(include.trim_end_matches("}}").trim().to_string());
        }
    }
    out
}

#[test]
fn every_relative_link_and_anchor_of_the_readme_and_the_book_resolves() {
    let mut broken = Vec::new();
    let mut checked = 0;
    for file in documents() {
        let text = std::fs::read_to_string(&file).unwrap();
        for link in links(&text) {
            if link.starts_with("http://") || link.starts_with("https://") {
                continue;
            }
            checked += 1;
            let (path, fragment) = link.split_once('#').unwrap_or((&link, ""));
            let target = if path.is_empty() {
                file.clone()
            } else {
                file.parent().unwrap().join(path)
            };
            if !target.exists() {
                broken.push(format!("{}: {link}: no such file", file.display()));
            } else if !fragment.is_empty() && !anchors(&target).contains(&fragment.to_string()) {
                broken.push(format!("{}: {link}: no such heading", file.display()));
            }
        }
    }
    assert!(broken.is_empty(), "{}", broken.join("\n"));
    assert!(checked > 30, "only {checked} links checked");
}

/// `(command, shown output)` of every `$` line in a `console` block.
fn runnable(text: &str) -> Vec<(String, Vec<String>)> {
    let mut out: Vec<(String, Vec<String>)> = Vec::new();
    let mut inside = false;
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            inside = !inside && line.trim() == "```console";
            continue;
        }
        if !inside {
            continue;
        }
        match line.strip_prefix("$ ") {
            Some(command) => out.push((command.to_string(), Vec::new())),
            None => {
                if let Some((_, shown)) = out.last_mut() {
                    shown.push(line.to_string());
                }
            }
        }
    }
    out
}

/// Whether `line` matches `pattern`, where `[..]` matches any text.
fn line_matches(pattern: &str, line: &str) -> bool {
    let mut parts = pattern.split("[..]");
    let first = parts.next().unwrap_or("");
    let Some(mut rest) = line.strip_prefix(first) else {
        return false;
    };
    let parts: Vec<&str> = parts.collect();
    for (i, part) in parts.iter().enumerate() {
        if i + 1 == parts.len() {
            return rest.ends_with(part);
        }
        match rest.find(part) {
            Some(at) => rest = &rest[at + part.len()..],
            None => return false,
        }
    }
    rest.is_empty()
}

/// Whether `lines` match `shown`, where a `[..]` line matches any lines.
fn output_matches(shown: &[String], lines: &[&str]) -> bool {
    match shown.split_first() {
        None => lines.is_empty(),
        Some((first, rest)) if first == "[..]" => {
            (0..=lines.len()).any(|skip| output_matches(rest, &lines[skip..]))
        }
        Some((first, rest)) => lines
            .split_first()
            .is_some_and(|(line, more)| line_matches(first, line) && output_matches(rest, more)),
    }
}

#[test]
fn every_runnable_command_of_the_readme_and_the_book_prints_what_it_shows() {
    let mut ran = 0;
    let mut wrong = Vec::new();
    for file in documents() {
        let text = std::fs::read_to_string(&file).unwrap();
        for (command, shown) in runnable(&text) {
            let words: Vec<&str> = command.split_whitespace().collect();
            assert_eq!(words[0], "itersteer", "{}: {command}", file.display());
            let o = Command::new(env!("CARGO_BIN_EXE_itersteer"))
                .args(&words[1..])
                .current_dir(root())
                .output()
                .unwrap();
            let stdout = String::from_utf8_lossy(&o.stdout);
            let lines: Vec<&str> = stdout.lines().collect();
            if !output_matches(&shown, &lines) {
                wrong.push(format!(
                    "{}: $ {command}\nshown:\n{}\nprinted:\n{stdout}",
                    file.display(),
                    shown.join("\n")
                ));
            }
            ran += 1;
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n\n"));
    assert!(ran >= 4, "only {ran} runnable commands");
}

#[test]
fn the_matcher_elides_only_where_it_is_told_to() {
    let shown = |s: &[&str]| s.iter().map(|l| l.to_string()).collect::<Vec<_>>();
    assert!(output_matches(
        &shown(&["a", "[..]", "z"]),
        &["a", "b", "c", "z"]
    ));
    assert!(output_matches(&shown(&["a", "[..]"]), &["a"]));
    assert!(!output_matches(&shown(&["a", "z"]), &["a", "b", "z"]));
    assert!(line_matches("solve time [..] ms", "solve time 0.098 ms"));
    assert!(!line_matches("solve time [..] ms", "solve time 0.098 s"));
    assert!(!line_matches("kf* 538", "kf* 539"));
    assert_eq!(
        anchor(" The results store: `runs.parquet`"),
        "the-results-store-runsparquet"
    );
}
