//! The Python package (`itersteer` on the Python side): its pytest suite,
//! `tests/python/package`, and the examples' own tests in
//! `examples/python`, run against the native module this build made.
//!
//! `cargo test` builds the module (`lib_itersteer.so`) with the rest of the
//! workspace, in its profile and with its features (this test is what makes
//! it: the crate is a dependency of its own tests), so nothing is compiled
//! twice. The test puts it beside the package's Python sources, as
//! `maturin develop` would, and runs pytest in the tests' pinned
//! environment (`tests/python/setup.sh`). A user installs the package with
//! `pip install .` (README).

use std::path::{Path, PathBuf};
use std::process::Command;

/// The repository's root.
fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap()
}

/// The directory of this build's artifacts: the test binary is in its
/// `deps/`.
fn profile_dir() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    exe.parent().and_then(Path::parent).unwrap().to_path_buf()
}

/// The native module this build made: the newest `lib_itersteer*.so`.
fn module() -> PathBuf {
    let deps = profile_dir().join("deps");
    let mut built: Vec<PathBuf> = std::fs::read_dir(&deps)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| {
            let name = p.file_name().unwrap().to_string_lossy();
            name.starts_with("lib_itersteer") && name.ends_with(".so")
        })
        .collect();
    built.sort_by_key(|p| std::fs::metadata(p).and_then(|m| m.modified()).ok());
    built.pop().unwrap_or_else(|| {
        panic!("no lib_itersteer*.so in {}", deps.display());
    })
}

/// The tests' pinned Python environment, made on first use.
fn venv_python() -> PathBuf {
    let venv = profile_dir().parent().unwrap().join("python-venv");
    let o = Command::new("bash")
        .arg(root().join("tests/python/setup.sh"))
        .arg(&venv)
        .output()
        .expect("bash runs");
    assert!(
        o.status.success(),
        "tests/python/setup.sh failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    venv.join("bin/python")
}

/// The package with the built module inside it, in a directory of its own.
fn staged_package() -> PathBuf {
    let stage = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("python-package");
    let package = stage.join("itersteer");
    let _ = std::fs::remove_dir_all(&stage);
    std::fs::create_dir_all(&package).unwrap();
    for entry in std::fs::read_dir(root().join("python/itersteer")).unwrap() {
        let path = entry.unwrap().path();
        std::fs::copy(&path, package.join(path.file_name().unwrap())).unwrap();
    }
    std::fs::copy(module(), package.join("_itersteer.abi3.so")).unwrap();
    stage
}

#[test]
fn python_package_passes_its_pytest_suite_and_the_examples_tests() {
    let binary = profile_dir().join("itersteer");
    assert!(
        binary.exists(),
        "{} is missing: `cargo test` builds it for the workspace's tests",
        binary.display()
    );
    let stage = staged_package();
    let o = Command::new(venv_python())
        .args(["-m", "pytest", "-q", "-p", "no:cacheprovider", "--color=no"])
        .args(["tests/python/package", "examples/python"])
        .current_dir(root())
        .env("PYTHONPATH", &stage)
        .env("PYTHONDONTWRITEBYTECODE", "1")
        .env("ITERSTEER_BIN", &binary)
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
