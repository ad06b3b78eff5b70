//! Finding the Python oracles (Spot, Storm) for the cross-check tests.
//!
//! The interpreter is env `KOBUCHI_PYTHON`, else `<crate>/.venv/bin/python` (what
//! `.ci/run` installs). Without one that can import the module, a test prints
//! `skipped: no oracle …` and returns — unless `KOBUCHI_REQUIRE_ORACLES=1` (CI sets it),
//! in which case it fails.

use std::path::{Path, PathBuf};
use std::process::Command;

/// A Python interpreter that can `import module`, or `None` after saying why.
///
/// # Panics
/// When `KOBUCHI_REQUIRE_ORACLES=1` and there is none.
pub fn python(module: &str) -> Option<PathBuf> {
    let required = std::env::var("KOBUCHI_REQUIRE_ORACLES").is_ok_and(|v| v == "1");
    let candidate = std::env::var_os("KOBUCHI_PYTHON")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join(".venv/bin/python"));
    let why = if !candidate.exists() {
        format!(
            "{} does not exist; set KOBUCHI_PYTHON or run .ci/run",
            candidate.display()
        )
    } else {
        let imports = Command::new(&candidate)
            .args(["-c", &format!("import {module}")])
            .output()
            .is_ok_and(|o| o.status.success());
        if imports {
            return Some(candidate);
        }
        format!("{} cannot import {module}", candidate.display())
    };
    assert!(!required, "KOBUCHI_REQUIRE_ORACLES=1 but {why}");
    println!("skipped: no oracle ({why})");
    None
}

/// The example files inside the stormpy that `py` imports (`stormpy/examples/files`).
#[allow(dead_code)]
pub fn stormpy_examples(py: &Path) -> PathBuf {
    let o = Command::new(py)
        .args([
            "-c",
            "import os, stormpy; print(os.path.join(os.path.dirname(stormpy.__file__), 'examples', 'files'))",
        ])
        .output()
        .expect("python runs");
    PathBuf::from(String::from_utf8_lossy(&o.stdout).trim())
}
