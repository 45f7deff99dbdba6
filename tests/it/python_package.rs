//! The Python package (`python/`, `itersteer` on the Python side): its
//! pytest suite, `tests/python/package`, and the examples' own tests in
//! `examples/python`, run against the native module this build made.
//!
//! `cargo test` builds the module with every other workspace member
//! (`target/<profile>/lib_itersteer.so`, the dev profile into the shared
//! `target/`, so nothing is compiled twice); this test puts it beside the
//! package's Python sources, as `maturin develop` would, and runs pytest
//! in the tests' pinned environment. A user installs the package with
//! `pip install .` (README).

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::common::python::venv_python;

/// The directory of this build's artifacts: the test binary is in its
/// `deps/`.
fn profile_dir() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    exe.parent().and_then(Path::parent).unwrap().to_path_buf()
}

/// The package, the built module inside it, in a directory of its own.
fn staged_package() -> PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let module = profile_dir().join("lib_itersteer.so");
    assert!(
        module.exists(),
        "{} is missing: `cargo test` builds it with the workspace (or `cargo build -p itersteer-python`)",
        module.display()
    );
    let stage = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("python-package");
    let package = stage.join("itersteer");
    let _ = std::fs::remove_dir_all(&stage);
    std::fs::create_dir_all(&package).unwrap();
    for entry in std::fs::read_dir(root.join("python/itersteer")).unwrap() {
        let path = entry.unwrap().path();
        std::fs::copy(&path, package.join(path.file_name().unwrap())).unwrap();
    }
    std::fs::copy(&module, package.join("_itersteer.abi3.so")).unwrap();
    stage
}

#[test]
fn python_package_passes_its_pytest_suite_and_the_examples_tests() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let stage = staged_package();
    let o = Command::new(venv_python())
        .args(["-m", "pytest", "-q", "-p", "no:cacheprovider", "--color=no"])
        .args(["tests/python/package", "examples/python"])
        .current_dir(root)
        .env("PYTHONPATH", &stage)
        .env("PYTHONDONTWRITEBYTECODE", "1")
        .env("ITERSTEER_BIN", env!("CARGO_BIN_EXE_itersteer"))
        .env("ITERSTEER_TMP", env!("CARGO_TARGET_TMPDIR"))
        .output()
        .unwrap();
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "pytest failed:\n{out}\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    // Nothing skipped or deselected: every test of the suite ran.
    let last = out
        .lines()
        .rev()
        .find(|l| !l.trim().is_empty())
        .unwrap_or("");
    assert!(
        last.contains(" passed") && !last.contains("skipped") && !last.contains("deselected"),
        "{last}"
    );
    eprintln!("{last}");
}
