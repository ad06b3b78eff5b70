//! Running the `kobuchi` binary from the crate folder, for the end-to-end tests.

use std::path::PathBuf;
use std::process::{Command, Output};

/// The crate folder (models/, formulas/ and golden/ are relative to it).
pub fn crate_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// `kobuchi ARGS…` run in the crate folder.
pub fn kobuchi(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_kobuchi"))
        .args(args)
        .current_dir(crate_dir())
        .output()
        .expect("the binary runs")
}

/// The JSON standard output of `kobuchi ARGS…`, which must succeed.
#[allow(dead_code)]
pub fn json_of(args: &[&str]) -> serde_json::Value {
    let out = kobuchi(args);
    assert!(
        out.status.success(),
        "kobuchi {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("valid JSON")
}
