//! The code stays readable in one screen: no function outside tests is
//! longer than 80 lines (issue 33's target, kept by this test).

use std::path::{Path, PathBuf};

/// The longest a function outside tests may be, lines from its `fn` to
/// its closing brace.
const MAX_LINES: usize = 80;

/// Every `.rs` file under `dir`, recursively, in a fixed order.
fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for path in entries {
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// Whether `line` starts a function item (`fn`, with any visibility and
/// qualifiers), and its indentation.
fn fn_start(line: &str) -> Option<usize> {
    let indent = line.len() - line.trim_start().len();
    let mut rest = line.trim_start();
    for prefix in [
        "pub(crate) ",
        "pub(super) ",
        "pub ",
        "const ",
        "async ",
        "unsafe ",
    ] {
        rest = rest.strip_prefix(prefix).unwrap_or(rest);
    }
    rest.starts_with("fn ").then_some(indent)
}

/// The functions of `text` outside its `#[cfg(test)]` module, each as
/// (first line, length in lines). A function ends at the first line that
/// is its indentation followed by `}`; one without a body is skipped.
fn functions(text: &str) -> Vec<(usize, usize)> {
    let lines: Vec<&str> = text.lines().collect();
    let tests = lines
        .iter()
        .position(|l| l.starts_with("#[cfg(test)]"))
        .unwrap_or(lines.len());
    let mut out = Vec::new();
    for (i, line) in lines[..tests].iter().enumerate() {
        let Some(indent) = fn_start(line) else {
            continue;
        };
        let body = lines[i..]
            .iter()
            .position(|l| l.contains('{') || l.ends_with(';'));
        match body {
            Some(b) if lines[i + b].trim_end().ends_with('}') => out.push((i + 1, 1)),
            Some(b) if lines[i + b].contains('{') => {
                let close = format!("{}}}", " ".repeat(indent));
                let end = lines[i + b..]
                    .iter()
                    .position(|l| l.trim_end() == close)
                    .map_or(lines.len(), |e| i + b + e);
                out.push((i + 1, end - i + 1));
            }
            _ => {}
        }
    }
    out
}

#[test]
fn the_scanner_measures_a_function_from_fn_to_its_brace() {
    let text = "fn a() {\n    x();\n}\n\npub(crate) fn b(\n    y: u8,\n) -> u8 {\n    y\n}\nfn c();\n#[cfg(test)]\nfn d() {\n}\n";
    assert_eq!(functions(text), vec![(1, 3), (5, 5)]);
    assert_eq!(functions("    fn e() { 1 }\n"), vec![(1, 1)]);
}

#[test]
fn no_function_outside_tests_is_over_80_lines() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    for dir in ["src", "crates/mtc/src", "python/src", "benches", "examples"] {
        rust_files(&root.join(dir), &mut files);
    }
    assert!(files.len() > 80, "{} files", files.len());
    let mut long = Vec::new();
    for file in &files {
        let text = std::fs::read_to_string(file).unwrap();
        for (line, length) in functions(&text) {
            if length > MAX_LINES {
                let name = file.strip_prefix(root).unwrap().display();
                long.push(format!("{name}:{line}: {length} lines"));
            }
        }
    }
    assert!(
        long.is_empty(),
        "over {MAX_LINES} lines:\n{}",
        long.join("\n")
    );
}
