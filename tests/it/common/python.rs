//! The pinned Python environment of the tests that use an independent
//! tool (`tests/python/requirements.txt`), made by `tests/python/setup.sh`.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

/// The environment's interpreter, the environment made on first use
/// (`setup.sh` does nothing when it is already there).
pub fn venv_python() -> &'static Path {
    static PYTHON: OnceLock<PathBuf> = OnceLock::new();
    PYTHON.get_or_init(|| {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        let venv = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
            .parent()
            .unwrap()
            .join("python-venv");
        let o = Command::new("bash")
            .arg(root.join("tests/python/setup.sh"))
            .arg(&venv)
            .output()
            .expect("bash runs");
        assert!(
            o.status.success(),
            "tests/python/setup.sh failed: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        venv.join("bin/python")
    })
}
