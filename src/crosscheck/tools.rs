//! Running translators: a command template through `sh -c` with a timeout, or HOA files,
//! read into the automata under test.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use super::{Entry, Failure, Fetched, Tool};
use crate::automata::hoa::parse_hoa;
use crate::ltl::Formula;

/// `s` single-quoted for `sh`.
pub fn shell_quote(s: &str) -> String {
    format!("'{}'", s.replace('\'', "'\\''"))
}

/// Runs a command template on `formula` (Spot syntax) and returns the HOA text.
pub fn run_template(template: &str, formula: &str, timeout: Duration) -> Result<String, String> {
    let dir = tempfile::tempdir().map_err(|e| format!("temporary directory: {e}"))?;
    let out_path = dir.path().join("out.hoa");
    let stdout_path = dir.path().join("stdout");
    let stderr_path = dir.path().join("stderr");
    let cmd = template
        .replace("%f", &shell_quote(formula))
        .replace("%O", &shell_quote(&out_path.display().to_string()));
    let file = |p: &Path| std::fs::File::create(p).map_err(|e| format!("{}: {e}", p.display()));
    let mut child = Command::new("sh")
        .arg("-c")
        .arg(&cmd)
        .stdin(Stdio::null())
        .stdout(file(&stdout_path)?)
        .stderr(file(&stderr_path)?)
        .spawn()
        .map_err(|e| format!("cannot run sh: {e}"))?;
    let start = Instant::now();
    let status = loop {
        match child.try_wait() {
            Ok(Some(s)) => break s,
            Ok(None) if start.elapsed() > timeout => {
                let _ = child.kill();
                let _ = child.wait();
                return Err(format!("timed out after {:?}: {cmd}", timeout));
            }
            Ok(None) => std::thread::sleep(Duration::from_millis(5)),
            Err(e) => return Err(format!("waiting for the tool: {e}")),
        }
    };
    if !status.success() {
        let err = std::fs::read_to_string(&stderr_path).unwrap_or_default();
        let err: String = err.lines().take(3).collect::<Vec<_>>().join(" / ");
        return Err(format!("exited with {status}: {cmd}: {err}"));
    }
    let from = if template.contains("%O") {
        out_path
    } else {
        stdout_path
    };
    std::fs::read_to_string(&from).map_err(|e| format!("{}: {e}", from.display()))
}

/// The automata a tool gives for formula `index` (φ and/or ¬φ), or failures.
pub(super) fn tool_automata(
    tool: &Tool,
    index: usize,
    phi: &Formula,
    out: &mut Vec<Entry>,
    failures: &mut Vec<Failure>,
) {
    let jobs: Vec<(bool, Fetched)> = match tool {
        Tool::Command {
            template, timeout, ..
        } => {
            let pos = phi.to_spot();
            let neg = format!("!({pos})");
            [(false, pos), (true, neg)]
                .into_iter()
                .map(|(negated, f)| {
                    let r = run_template(template, &f, *timeout)
                        .map(|text| (format!("{}({})", tool.name(), f), text));
                    (negated, r)
                })
                .collect()
        }
        Tool::Hoa { phi: p, neg: n, .. } => [(false, p), (true, n)]
            .into_iter()
            .filter_map(|(negated, path)| {
                let path = PathBuf::from(path.as_ref()?.replace("%i", &(index + 1).to_string()));
                Some((
                    negated,
                    std::fs::read_to_string(&path)
                        .map(|t| (path.display().to_string(), t))
                        .map_err(|e| format!("{}: {e}", path.display())),
                ))
            })
            .collect(),
    };
    for (negated, r) in jobs {
        let name = format!("{}({})", tool.name(), if negated { "!φ" } else { "φ" });
        match r.and_then(|(src, text)| parse_hoa(&src, &text, None).map_err(|d| d.to_string())) {
            Ok(a) => out.push(Entry {
                name,
                negated,
                acceptance_sets: a.info.acceptance_sets,
                nba: a.nba,
            }),
            Err(message) => failures.push(Failure::Tool {
                formula: index,
                automaton: name,
                message,
            }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shell_quoting() {
        assert_eq!(shell_quote("a'b"), "'a'\\''b'");
        let out = run_template("printf %s %f", "G(a -> 'x')", Duration::from_secs(10)).unwrap();
        assert_eq!(out, "G(a -> 'x')");
        let err = run_template("sleep 5", "a", Duration::from_millis(50)).unwrap_err();
        assert!(err.starts_with("timed out"), "{err}");
        assert!(run_template("exit 3", "a", Duration::from_secs(10)).is_err());
    }
}
