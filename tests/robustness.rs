//! Bad-input robustness of the whole CLI, end to end on the built binary.
//!
//! The standard under test: bad input never panics and never corrupts output. A
//! malformed formula or model gets an error naming file, line and column (exit 2);
//! an input file that cannot be read exits 2 too, an output that cannot be written
//! exits 1; output files are written atomically. Inputs are seeded
//! (ChaCha8) mutations of the shipped models and formulas plus hand-picked nonsensical
//! command lines. Every run is killed after [`TIMEOUT`] and runs under an address-space
//! limit, so a hang or an unbounded allocation is a failure, not a stuck test.
//!
//! Chosen behaviour for odd but well-formed values (documented here, checked below):
//! `-k 0` is a valid bound (det(B,0) forbids every accepting visit) and works;
//! a huge `-k` must either work or stop with a clear limit error (exit 2) within the
//! timeout; `--runs 0` is an error (exit 2); `--episodes 0` may work (no learning)
//! or be rejected (exit 2), but must not panic.
//!
//! Cases that currently fail because of bugs outside this file are the `known_bug_*`
//! functions, ignored until fixed, so the rest stays green
//! (`cargo test --release --test robustness -- --ignored` runs them). For a longer
//! hunt, `KOBUCHI_ROBUST_SCALE=6 KOBUCHI_ROBUST_SEED=<n>` multiplies the random cases
//! and shifts their seeds. The default run takes ~6 s in release mode on 2 cores.

#![cfg(unix)]

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::io::{Read, Write};
use std::os::unix::process::ExitStatusExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

/// Every run is killed after this long and counted as a hang.
const TIMEOUT: Duration = Duration::from_secs(20);
/// Address-space limit of every run (KiB): far above what the small models need
/// (robot20 `check` peaks near 60 MB), far below "allocate without limit".
const MEMORY_KIB: u64 = 3_000_000;
/// Multiplier of the number of random cases: env `KOBUCHI_ROBUST_SCALE` (default 1),
/// for longer local hunts; CI runs the default.
fn scale() -> usize {
    std::env::var("KOBUCHI_ROBUST_SCALE")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1)
}

/// Added to every seed: env `KOBUCHI_ROBUST_SEED` (default 0), to explore other cases.
fn extra_seed() -> u64 {
    std::env::var("KOBUCHI_ROBUST_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0)
}

/// Worker threads running cases (the machine and CI have two cores).
const WORKERS: usize = 2;

/// The crate root, where models/ and formulas/ live.
fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// What one run of the binary did.
#[derive(Debug)]
struct Outcome {
    /// Exit code, if the process exited normally.
    code: Option<i32>,
    /// The terminating signal, if any (other than our own kill on timeout).
    signal: Option<i32>,
    timed_out: bool,
    stdout: Vec<u8>,
    stderr: String,
}

impl Outcome {
    fn stdout_text(&self) -> String {
        String::from_utf8_lossy(&self.stdout).into_owned()
    }
    /// A one-line summary for failure messages.
    fn summary(&self) -> String {
        let err: String = self.stderr.chars().take(600).collect();
        format!(
            "code {:?}, signal {:?}, timed out {}, stdout {} bytes, stderr: {err:?}",
            self.code,
            self.signal,
            self.timed_out,
            self.stdout.len()
        )
    }
}

/// Runs `kobuchi args…` in `cwd` under the time and memory limits; `stdin` is piped in
/// if given (else /dev/null).
fn run_in(cwd: &Path, args: &[&str], stdin: Option<&[u8]>) -> Outcome {
    let bin = env!("CARGO_BIN_EXE_kobuchi");
    let mut child = Command::new("/bin/sh")
        .arg("-c")
        .arg(format!("ulimit -v {MEMORY_KIB}; exec \"$0\" \"$@\""))
        .arg(bin)
        .args(args)
        .current_dir(cwd)
        .stdin(if stdin.is_some() {
            Stdio::piped()
        } else {
            Stdio::null()
        })
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn /bin/sh");
    if let Some(input) = stdin {
        let mut pipe = child.stdin.take().expect("stdin piped");
        let input = input.to_vec();
        std::thread::spawn(move || {
            let _ = pipe.write_all(&input);
        });
    }
    let mut out = child.stdout.take().expect("stdout piped");
    let mut err = child.stderr.take().expect("stderr piped");
    let out_t = std::thread::spawn(move || {
        let mut v = Vec::new();
        let _ = out.read_to_end(&mut v);
        v
    });
    let err_t = std::thread::spawn(move || {
        let mut v = Vec::new();
        let _ = err.read_to_end(&mut v);
        v
    });
    let start = Instant::now();
    let mut timed_out = false;
    let status = loop {
        if let Some(s) = child.try_wait().expect("wait") {
            break s;
        }
        if start.elapsed() > TIMEOUT {
            timed_out = true;
            let _ = child.kill();
            break child.wait().expect("wait after kill");
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    let stdout = out_t.join().unwrap_or_default();
    let stderr = String::from_utf8_lossy(&err_t.join().unwrap_or_default()).into_owned();
    Outcome {
        code: status.code(),
        signal: if timed_out { None } else { status.signal() },
        timed_out,
        stdout,
        stderr,
    }
}

/// Runs `kobuchi args…` in the crate root.
fn run(args: &[&str]) -> Outcome {
    run_in(&root(), args, None)
}

/// Whether some stderr line starts with `<file>:<line>:<col>: error:`.
fn has_location(stderr: &str, file: &str) -> bool {
    stderr.lines().any(|l| {
        let Some(rest) = l.strip_prefix(file).and_then(|r| r.strip_prefix(':')) else {
            return false;
        };
        let mut parts = rest.splitn(3, ':');
        let line = parts.next().unwrap_or("");
        let col = parts.next().unwrap_or("");
        let tail = parts.next().unwrap_or("");
        !line.is_empty()
            && line.bytes().all(|b| b.is_ascii_digit())
            && !col.is_empty()
            && col.bytes().all(|b| b.is_ascii_digit())
            && tail.starts_with(" error:")
    })
}

/// Checks the first `file:line:col: error:` diagnostic in `stderr` against `source`
/// (the file's text): the quoted line must be line `line` of the source and the caret
/// must stand under column `col` (counted in characters). `None` if consistent.
fn location_mismatch(stderr: &str, file: &str, source: &str) -> Option<String> {
    let lines: Vec<&str> = stderr.split('\n').collect();
    let (k, l, c) = lines.iter().enumerate().find_map(|(k, l)| {
        let rest = l.strip_prefix(file)?.strip_prefix(':')?;
        let mut parts = rest.splitn(3, ':');
        let line: usize = parts.next()?.parse().ok()?;
        let col: usize = parts.next()?.parse().ok()?;
        parts
            .next()?
            .starts_with(" error:")
            .then_some((k, line, col))
    })?;
    let src: Vec<&str> = source.split('\n').collect();
    let Some(want) = src.get(l.wrapping_sub(1)) else {
        return Some(format!(
            "line {l} is past the end of the source ({} lines)",
            src.len()
        ));
    };
    let shown = lines.get(k + 1).copied().unwrap_or("");
    // A long or binary line is shown cut around the error (src/diag.rs), with a note
    // "shown: characters A..B": the excerpt must be those characters of the line.
    let cut = lines.iter().skip(k + 3).find_map(|n| {
        let (a, b) = n
            .split_once("shown: characters ")?
            .1
            .split([',', ' '])
            .next()?
            .split_once("..")?;
        Some((a.parse::<usize>().ok()?, b.parse::<usize>().ok()?))
    });
    let (want, shift) = match cut {
        None => (want.to_string(), 0),
        Some((a, b)) => {
            let n = want.chars().count();
            let body: String = want
                .chars()
                .skip(a - 1)
                .take(b + 1 - a)
                .map(|ch| {
                    if ch.is_control() && ch != '\t' {
                        '\u{fffd}'
                    } else {
                        ch
                    }
                })
                .collect();
            let lead = if a > 1 { "…" } else { "" };
            let trail = if b < n { "…" } else { "" };
            (
                format!("{lead}{body}{trail}"),
                (a - 1) as isize - lead.chars().count() as isize,
            )
        }
    };
    if shown != want {
        return Some(format!(
            "quoted line {shown:?} is not line {l} of the source, {want:?}"
        ));
    }
    let caret = lines.get(k + 2).copied().unwrap_or("");
    let pad = caret.chars().take_while(|&ch| ch == ' ').count();
    if !caret[pad..].starts_with('^') || pad as isize + 1 + shift != c as isize {
        return Some(format!("caret line {caret:?} does not point at column {c}"));
    }
    None
}

/// Whether stderr has a caret line: only blanks then at least one `^`.
fn has_caret(stderr: &str) -> bool {
    stderr.lines().any(|l| {
        let t = l.trim_start();
        t.starts_with('^') && l[..l.len() - t.len()].chars().all(|c| c == ' ')
    })
}

/// The common verdict for a run on bad or possibly bad input: `None` if it is fine,
/// else why not. `file` is the name the error must be located in (for exit 2).
fn verdict(o: &Outcome, file: &str) -> Option<String> {
    if o.timed_out {
        return Some(format!("hang: killed after {TIMEOUT:?}"));
    }
    if let Some(sig) = o.signal {
        return Some(format!("killed by signal {sig}"));
    }
    match o.code {
        Some(0) => None,
        Some(2) => {
            // A missing `[spec]` has no position to point at; naming the file is enough.
            let no_spec = o
                .stderr
                .contains(&format!("error: {file}: the model has no [spec]"));
            if !has_location(&o.stderr, file) && !no_spec {
                Some(format!("exit 2 without a `{file}:line:col: error:` line"))
            } else if !o.stdout.is_empty() {
                Some("exit 2 with output on stdout".into())
            } else {
                None
            }
        }
        Some(101) => Some("panic (exit 101)".into()),
        Some(c) => Some(format!("exit {c} on bad input (1 is for I/O only)")),
        None => Some("no exit code".into()),
    }
}

/// Runs `cases` on [`WORKERS`] threads; `f` returns a failure message or `None`.
fn par_cases<T: Sync>(cases: &[T], f: impl Fn(usize, &T) -> Option<String> + Sync) -> Vec<String> {
    let next = AtomicUsize::new(0);
    let failures = Mutex::new(Vec::new());
    std::thread::scope(|s| {
        for _ in 0..WORKERS {
            s.spawn(|| {
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    if i >= cases.len() {
                        break;
                    }
                    if let Some(msg) = f(i, &cases[i]) {
                        failures.lock().unwrap().push((i, msg));
                    }
                }
            });
        }
    });
    let mut v = failures.into_inner().unwrap();
    v.sort();
    v.into_iter().map(|(_, m)| m).collect()
}

fn assert_no_failures(what: &str, total: usize, failures: &[String]) {
    assert!(
        failures.is_empty(),
        "{} of {total} {what} failed:\n\n{}",
        failures.len(),
        failures.join("\n\n")
    );
}

// ---------------------------------------------------------------------------------
// Mutations

/// Replacement values for a number (or a string) in a model file.
const NUMBERS: &[&str] = &[
    "0",
    "-1",
    "1e400",
    "nan",
    "-inf",
    "99999999999999999999",
    "18446744073709551616",
    "4294967296",
    "\"\"",
    "0.0",
    "1e-300",
];

/// Characters a flip may write.
const FLIP_CHARS: &[u8] = b"0123456789.-+e=\"[]{},#(): \nxaZ_\t'\\";

/// Keys an inserted line may use (some known elsewhere, some not known anywhere).
const KEYS: &[&str] = &[
    "bogus", "prob", "dwell", "k", "size", "initial", "labels", "name", "risk",
];

/// Byte spans of number literals in `text` (a crude scan: a maximal run of
/// `[0-9.eE+-]` containing a digit, not inside an identifier or a cell name).
fn number_spans(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let mut spans = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let start_ok = i == 0 || !(b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_');
        if start_ok
            && (b[i].is_ascii_digit()
                || (b[i] == b'-' && b.get(i + 1).is_some_and(u8::is_ascii_digit)))
        {
            let mut j = i + 1;
            while j < b.len() && (b[j].is_ascii_digit() || b"._eE+-".contains(&b[j])) {
                j += 1;
            }
            spans.push((i, j));
            i = j;
        } else {
            i += 1;
        }
    }
    spans
}

/// Byte spans of the contents of double-quoted strings in `text`.
fn string_spans(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let mut spans = Vec::new();
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'"' {
            let mut j = i + 1;
            while j < b.len() && b[j] != b'"' && b[j] != b'\n' {
                j += 1;
            }
            if j < b.len() && b[j] == b'"' {
                spans.push((i + 1, j));
            }
            i = j + 1;
        } else {
            i += 1;
        }
    }
    spans
}

/// One random mutation of a model file's bytes; returns the mutated bytes and a short
/// description of what was done.
fn mutate_model(text: &str, rng: &mut ChaCha8Rng) -> (Vec<u8>, String) {
    let lines: Vec<&str> = text.split_inclusive('\n').collect();
    let n = lines.len();
    let join = |ls: &[&str]| ls.concat().into_bytes();
    match rng.random_range(0..10) {
        0 => {
            let i = rng.random_range(0..n);
            let mut ls = lines.clone();
            ls.remove(i);
            (join(&ls), format!("delete line {}", i + 1))
        }
        1 => {
            let i = rng.random_range(0..n);
            let mut ls = lines.clone();
            ls.insert(i, lines[i]);
            (join(&ls), format!("duplicate line {}", i + 1))
        }
        2 => {
            let i = rng.random_range(0..n);
            let j = rng.random_range(0..n);
            let mut ls = lines.clone();
            ls.swap(i, j);
            (join(&ls), format!("swap lines {} and {}", i + 1, j + 1))
        }
        3 => {
            // Over ASCII bytes only, so the text stays UTF-8 (invalid UTF-8 has its
            // own test, `invalid_utf8_model`).
            let mut b = text.as_bytes().to_vec();
            let ascii: Vec<usize> = (0..b.len()).filter(|&i| b[i].is_ascii()).collect();
            let flips = rng.random_range(1..4);
            for _ in 0..flips {
                let i = ascii[rng.random_range(0..ascii.len())];
                b[i] = FLIP_CHARS[rng.random_range(0..FLIP_CHARS.len())];
            }
            (b, format!("flip {flips} characters"))
        }
        4 => {
            // A random ASCII byte (control characters included) over an ASCII byte;
            // invalid UTF-8 has its own test, `invalid_utf8_model`.
            let mut b = text.as_bytes().to_vec();
            let ascii: Vec<usize> = (0..b.len()).filter(|&i| b[i].is_ascii()).collect();
            let i = ascii[rng.random_range(0..ascii.len())];
            b[i] = rng.random_range(0..128u8);
            (b, format!("set byte {i} to a random ASCII value"))
        }
        5 => {
            let mut cut = rng.random_range(0..text.len());
            while !text.is_char_boundary(cut) {
                cut -= 1;
            }
            (
                text.as_bytes()[..cut].to_vec(),
                format!("truncate at byte {cut}"),
            )
        }
        6 | 7 => {
            let spans = number_spans(text);
            let (s, e) = spans[rng.random_range(0..spans.len())];
            let v = NUMBERS[rng.random_range(0..NUMBERS.len())];
            let out = format!("{}{v}{}", &text[..s], &text[e..]);
            (out.into_bytes(), format!("number {:?} -> {v}", &text[s..e]))
        }
        8 => {
            let spans = string_spans(text);
            let (s, e) = spans[rng.random_range(0..spans.len())];
            let v =
                ["", " ", "x", "(0,0)", "(99,1)", "q0", "G F", "\\u0000"][rng.random_range(0..8)];
            let out = format!("{}{v}{}", &text[..s], &text[e..]);
            (
                out.into_bytes(),
                format!("string {:?} -> {v:?}", &text[s..e]),
            )
        }
        _ => {
            let i = rng.random_range(0..=n);
            let key = KEYS[rng.random_range(0..KEYS.len())];
            let val = ["1", "\"x\"", "[]", "{}", "true", "-3", "[\"a\"]"][rng.random_range(0..7)];
            let line = format!("{key} = {val}\n");
            let mut ls: Vec<&str> = lines.clone();
            ls.insert(i, &line);
            (
                join(&ls),
                format!("insert `{}` before line {}", line.trim_end(), i + 1),
            )
        }
    }
}

/// The models the mutation test uses (small ones: the binary runs on each mutant).
const SMALL_MODELS: &[&str] = &["robot5", "queue", "maintenance", "robot20"];

/// A subcommand line for a mutated model at `path`.
fn model_command(path: &str, rng: &mut ChaCha8Rng) -> Vec<String> {
    let v: Vec<&str> = match rng.random_range(0..12) {
        0..=2 => vec!["check", path],
        3 => vec!["check", "--format", "json", "--product", "reachable", path],
        4 => vec!["export", path],
        5 => vec![
            "export",
            "--what",
            "product",
            "--product",
            "reachable",
            "--to",
            "dot",
            path,
        ],
        6 => vec!["export", "--what", "chain", "--to", "prism", path],
        7 => vec!["learn", "--episodes", "30", path],
        8 => vec!["learn", "--learner", "paper", "--episodes", "100", path],
        9 => vec![
            "learn",
            "--product",
            "reachable",
            "--format",
            "json",
            "--episodes",
            "30",
            path,
        ],
        10 => vec!["validate", "--runs", "1", "--episodes", "30", path],
        _ => vec![
            "validate",
            "--runs",
            "2",
            "--episodes",
            "30",
            "--format",
            "json",
            path,
        ],
    };
    v.into_iter().map(String::from).collect()
}

/// Random mutations of every small model through check / export / learn / validate:
/// exit 0 or 2, never a panic, signal or hang; exit 2 names file:line:col and prints
/// nothing on stdout.
#[test]
fn model_mutations() {
    let per_model = 80 * scale();
    let dir = tempfile::tempdir().expect("temp dir");
    let mut cases = Vec::new();
    for (m, name) in SMALL_MODELS.iter().enumerate() {
        let text = std::fs::read_to_string(root().join(format!("models/{name}.toml"))).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(0x5eed_0000 + m as u64 + extra_seed());
        for c in 0..per_model {
            let (bytes, what) = mutate_model(&text, &mut rng);
            let file = format!("{name}_{c:03}.toml");
            std::fs::write(dir.path().join(&file), &bytes).unwrap();
            let cmd = model_command(&file, &mut rng);
            cases.push((file, what, cmd, bytes));
        }
    }
    let rejected = AtomicUsize::new(0);
    let failures = par_cases(&cases, |_, (file, what, cmd, bytes)| {
        let args: Vec<&str> = cmd.iter().map(String::as_str).collect();
        let o = run_in(dir.path(), &args, None);
        if o.code == Some(2) {
            rejected.fetch_add(1, Ordering::Relaxed);
        }
        let source = String::from_utf8_lossy(bytes);
        let why = verdict(&o, file).or_else(|| location_mismatch(&o.stderr, file, &source));
        why.map(|why| {
            format!(
                "{why}\n  mutation: {what}\n  command: kobuchi {}\n  {}\n  input:\n{}",
                cmd.join(" "),
                o.summary(),
                String::from_utf8_lossy(bytes)
            )
        })
    });
    eprintln!(
        "model mutations: {} cases, {} rejected with exit 2",
        cases.len(),
        rejected.load(Ordering::Relaxed)
    );
    assert_no_failures("model mutations", cases.len(), &failures);
}

/// Tokens a formula mutation may insert.
const FORMULA_TOKENS: &[&str] = &[
    "(", ")", "!", "&", "|", "->", "<->", "U", "R", "W", "M", "X", "F", "G", "true", "false", "\"",
    "a", "b1", "1", "0", " ", "[]", "<>", "xor", "^", "~", "&&", "||", "=>", "#", "é",
];

/// One random mutation of a formula.
fn mutate_formula(f: &str, rng: &mut ChaCha8Rng) -> String {
    let chars: Vec<char> = f.chars().collect();
    let n = chars.len().max(1);
    let pos = rng.random_range(0..=chars.len());
    let head: String = chars[..pos].iter().collect();
    let tail: String = chars[pos..].iter().collect();
    match rng.random_range(0..5) {
        0 => {
            // delete one to three characters
            let len = rng
                .random_range(1..=3)
                .min(chars.len() - pos.min(chars.len()));
            let rest: String = chars[pos + len..].iter().collect();
            format!("{head}{rest}")
        }
        1 => {
            let t = FORMULA_TOKENS[rng.random_range(0..FORMULA_TOKENS.len())];
            format!("{head}{t}{tail}")
        }
        2 => head,
        3 => {
            let t = FORMULA_TOKENS[rng.random_range(0..FORMULA_TOKENS.len())];
            let len = rng
                .random_range(1..=2)
                .min(n - pos.min(n))
                .min(chars.len() - pos.min(chars.len()));
            let rest: String = chars[pos + len..].iter().collect();
            format!("{head}{t}{rest}")
        }
        _ => {
            // swap two characters
            let mut c = chars.clone();
            if !c.is_empty() {
                let i = rng.random_range(0..c.len());
                let j = rng.random_range(0..c.len());
                c.swap(i, j);
            }
            c.into_iter().collect()
        }
    }
}

/// Every formula line of formulas/**/*.ltl (blank and `#` lines skipped).
fn corpus_formulas() -> Vec<String> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        let mut entries: Vec<_> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .collect();
        entries.sort();
        for p in entries {
            if p.is_dir() {
                walk(&p, out);
            } else if p.extension().is_some_and(|e| e == "ltl") {
                out.push(p);
            }
        }
    }
    let mut files = Vec::new();
    walk(&root().join("formulas"), &mut files);
    let mut v = Vec::new();
    for f in files {
        for l in std::fs::read_to_string(&f).unwrap_or_default().lines() {
            let t = l.trim();
            if !t.is_empty() && !t.starts_with('#') {
                v.push(t.to_string());
            }
        }
    }
    v
}

/// Random mutations of the formula corpus through `translate` and `check --spec`:
/// exit 0 or 2; a formula error is located, has a caret line and prints nothing on
/// stdout; both commands agree on whether the formula is malformed (check also refuses
/// a proposition that is not one of queue's labels).
#[test]
fn formula_mutations() {
    let cases_n = 150 * scale();
    let corpus = corpus_formulas();
    assert!(corpus.len() > 20, "formula corpus found");
    let mut rng = ChaCha8Rng::seed_from_u64(0xf0_4a_11 + extra_seed());
    let cases: Vec<String> = (0..cases_n)
        .map(|_| {
            let f = &corpus[rng.random_range(0..corpus.len())];
            let mut m = mutate_formula(f, &mut rng);
            if rng.random_bool(0.3) {
                m = mutate_formula(&m, &mut rng);
            }
            m
        })
        .collect();
    let rejected = AtomicUsize::new(0);
    let failures = par_cases(&cases, |i, f| {
        // Every other case also builds det(B,1) and prints HOA.
        let t = if i % 2 == 0 {
            run(&["translate", "--format", "json", "--", f])
        } else {
            run(&["translate", "-k", "1", "--", f])
        };
        if t.code == Some(2) {
            rejected.fetch_add(1, Ordering::Relaxed);
        }
        let mut why =
            verdict(&t, "<formula>").or_else(|| location_mismatch(&t.stderr, "<formula>", f));
        if why.is_none() && t.code == Some(2) && !has_caret(&t.stderr) {
            why = Some("formula error without a caret line".into());
        }
        if let Some(w) = why {
            return Some(format!(
                "translate: {w}\n  formula: {f:?}\n  {}",
                t.summary()
            ));
        }
        let spec = format!("--spec={f}");
        let c = run(&["check", &spec, "-k", "2", "models/queue.toml"]);
        let mut why = verdict(&c, "--spec").or_else(|| location_mismatch(&c.stderr, "--spec", f));
        if why.is_none() && c.code == Some(2) && !has_caret(&c.stderr) {
            why = Some("formula error without a caret line".into());
        }
        // A well-formed formula whose propositions are not queue's labels is refused
        // by check alone (docs/models.md, "Propositions"), at the proposition.
        let unknown = c.stderr.contains("is not a label of the model");
        if why.is_none() && (t.code == Some(2)) != (c.code == Some(2)) && !unknown {
            why = Some(format!(
                "translate exits {:?} but check --spec exits {:?}",
                t.code, c.code
            ));
        }
        why.map(|w| format!("check --spec: {w}\n  formula: {f:?}\n  {}", c.summary()))
    });
    eprintln!(
        "formula mutations: {} cases, {} rejected with exit 2",
        cases.len(),
        rejected.load(Ordering::Relaxed)
    );
    assert_no_failures("formula mutations", cases.len(), &failures);
}

// ---------------------------------------------------------------------------------
// Nonsensical command-line values

/// Asserts a clean bad-input failure: exit 2, nothing on stdout, stderr containing
/// `needle` (case-insensitive).
fn assert_input_error(args: &[&str], needle: &str) {
    let o = run(args);
    assert!(
        o.code == Some(2)
            && o.stdout.is_empty()
            && o.stderr.to_lowercase().contains(&needle.to_lowercase()),
        "kobuchi {}: expected exit 2 with {needle:?} on stderr and empty stdout; got {}",
        args.join(" "),
        o.summary()
    );
}

/// Asserts a clean failure to read an input: exit 2 (bad input), nothing on stdout,
/// stderr naming `path` and saying it cannot be read.
fn assert_read_error(cwd: &Path, args: &[&str], path: &str) {
    let o = run_in(cwd, args, None);
    assert!(
        o.code == Some(2)
            && o.stdout.is_empty()
            && o.stderr.contains(path)
            && o.stderr.contains("cannot read the file"),
        "kobuchi {}: expected exit 2 naming {path:?} and empty stdout; got {}",
        args.join(" "),
        o.summary()
    );
}

/// Asserts a successful run.
fn assert_ok(args: &[&str]) -> Outcome {
    let o = run(args);
    assert!(
        o.code == Some(0),
        "kobuchi {}: expected success; got {}",
        args.join(" "),
        o.summary()
    );
    o
}

/// `-k 0` is a meaningful bound (no accepting visit allowed) and works everywhere.
#[test]
fn k_zero_works() {
    let o = assert_ok(&["translate", "-k", "0", "--format", "json", "G F a"]);
    assert!(o.stdout_text().contains("\"k\":0"), "{}", o.stdout_text());
    assert_ok(&["check", "-k", "0", "models/queue.toml"]);
    assert_ok(&[
        "export",
        "--what",
        "product",
        "--product",
        "reachable",
        "-k",
        "0",
        "models/maintenance.toml",
    ]);
}

/// Values clap must reject: negative or non-numeric numbers, unknown enum values,
/// unknown flags, missing arguments.
#[test]
fn malformed_options_are_rejected() {
    for args in [
        &["check", "-k", "-1", "models/queue.toml"][..],
        &["check", "-k", "x", "models/queue.toml"],
        &["check", "-k", "99999999999999999999", "models/queue.toml"],
        &["learn", "--seed", "-3", "models/queue.toml"],
        &["learn", "--episodes", "1e3", "models/queue.toml"],
        &["validate", "--runs", "-1", "models/queue.toml"],
        &["check", "--format", "yaml", "models/queue.toml"],
        &["export", "--to", "storm", "models/queue.toml"],
        &["check", "--bogus", "models/queue.toml"],
        &["check"],
        &["translate", "-k"],
        &["frobnicate"],
    ] {
        let o = run(args);
        assert!(
            o.code == Some(2) && o.stdout.is_empty() && !o.stderr.is_empty(),
            "kobuchi {}: expected a usage error (exit 2); got {}",
            args.join(" "),
            o.summary()
        );
    }
}

/// An unknown `--initial` is a located-less input error naming the state.
#[test]
fn unknown_initial_state() {
    assert_input_error(&["check", "--initial", "nope", "models/queue.toml"], "nope");
    assert_input_error(
        &["check", "--initial", "(9,9)", "models/robot5.toml"],
        "(9,9)",
    );
    assert_input_error(
        &["check", "--initial", "", "models/queue.toml"],
        "--initial",
    );
    assert_input_error(
        &["export", "--initial", "nope", "models/queue.toml"],
        "nope",
    );
}

/// `--runs 0` is an error; `--episodes 0` works (no learning) or is rejected, cleanly.
#[test]
fn zero_runs_and_episodes() {
    assert_input_error(&["validate", "--runs", "0", "models/queue.toml"], "--runs");
    for args in [
        &["learn", "--episodes", "0", "models/queue.toml"][..],
        &[
            "learn",
            "--episodes",
            "0",
            "--learner",
            "paper",
            "models/maintenance.toml",
        ],
        &[
            "validate",
            "--runs",
            "1",
            "--episodes",
            "0",
            "models/queue.toml",
        ],
    ] {
        let o = run(args);
        let clean = o.code == Some(0) || (o.code == Some(2) && o.stdout.is_empty());
        assert!(clean, "kobuchi {}: {}", args.join(" "), o.summary());
    }
}

/// A formula error on the command line: exit 2, located, with a caret line.
#[test]
fn command_line_formula_errors() {
    for f in ["", "G (a U", "a &", "F F F )", "\"unterminated"] {
        let o = run(&["translate", "--", f]);
        assert!(
            o.code == Some(2) && o.stdout.is_empty() && has_caret(&o.stderr),
            "translate {f:?}: {}",
            o.summary()
        );
        for cmd in ["check", "export"] {
            let spec = format!("--spec={f}");
            let mut args = vec![cmd, spec.as_str()];
            if cmd == "export" {
                args.push("--what=product");
            }
            args.push("models/queue.toml");
            let o = run(&args);
            assert!(
                o.code == Some(2)
                    && o.stdout.is_empty()
                    && has_location(&o.stderr, "--spec")
                    && has_caret(&o.stderr),
                "{cmd} --spec {f:?}: {}",
                o.summary()
            );
        }
    }
}

/// Missing files and directories given as input files: exit 2, the path named (after the
/// option that gave it, if any), no stdout.
#[test]
fn missing_files_and_directories() {
    let r = root();
    for cmd in ["check", "learn", "validate", "export"] {
        assert_read_error(
            &r,
            &[cmd, "models/no_such_model.toml"],
            "models/no_such_model.toml",
        );
        assert_read_error(&r, &[cmd, "models"], "models");
    }
    assert_read_error(
        &r,
        &["translate", "-F", "formulas/no_such.ltl"],
        "-F formulas/no_such.ltl",
    );
    assert_read_error(&r, &["translate", "-F", "formulas"], "-F formulas");
    assert_read_error(
        &r,
        &["crosscheck", "-F", "formulas/no_such.ltl"],
        "-F formulas/no_such.ltl",
    );
    // An input file given to an option is named with the option.
    for (cmd, option, file) in [
        ("check", "--automaton", "no_such.hoa"),
        ("check", "--phi-automaton", "no_such.hoa"),
        ("evaluate", "--policy", "no_such.json"),
        ("export", "--policy", "no_such.json"),
    ] {
        assert_read_error(
            &r,
            &[cmd, "models/robot5.toml", option, file],
            &format!("{option} {file}"),
        );
    }
}

/// The files in `dir`, sorted.
fn listing(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// `-o` into a missing directory or onto a directory: exit 1, nothing created, no
/// temporary file left behind.
#[test]
fn output_into_missing_directory() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let model = root().join("models/queue.toml");
    let model = model.to_str().unwrap();
    std::fs::create_dir(d.join("sub")).unwrap();
    let cases: Vec<Vec<&str>> = vec![
        vec!["check", model, "-o", "missing/out.txt"],
        vec!["learn", "--episodes", "20", model, "-o", "missing/out.txt"],
        vec![
            "validate",
            "--runs",
            "1",
            "--episodes",
            "20",
            model,
            "-o",
            "missing/out.txt",
        ],
        vec!["export", model, "-o", "missing/out.pm"],
        vec!["export", "--to", "explicit", model, "-o", "missing/out"],
        vec!["translate", "G F a", "-o", "missing/out.hoa"],
        vec!["check", model, "-o", "sub"],
        vec!["translate", "G F a", "-o", "sub"],
    ];
    for args in &cases {
        let o = run_in(d, args, None);
        assert!(
            o.code == Some(1) && o.stdout.is_empty() && !o.stderr.is_empty(),
            "kobuchi {}: expected exit 1; got {}",
            args.join(" "),
            o.summary()
        );
        assert_eq!(
            listing(d),
            vec!["sub".to_string()],
            "kobuchi {}: files left behind",
            args.join(" ")
        );
        assert!(
            listing(&d.join("sub")).is_empty(),
            "kobuchi {}: files left in sub/",
            args.join(" ")
        );
    }
}

/// `-o` over an existing file when the run fails: the old file is unchanged and no
/// temporary file is left.
#[test]
fn failed_run_leaves_existing_output_unchanged() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let old = b"old contents\n";
    std::fs::write(
        d.join("bad.toml"),
        "initial = \"s\"\n[[states]]\nname = \"s\"\n[[states]]\n",
    )
    .unwrap();
    let queue = root().join("models/queue.toml");
    let queue = queue.to_str().unwrap();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["check", "bad.toml", "-o", "out.txt"], "out.txt"),
        (vec!["learn", "bad.toml", "-o", "out.txt"], "out.txt"),
        (vec!["validate", "bad.toml", "-o", "out.txt"], "out.txt"),
        (vec!["export", "bad.toml", "-o", "out.txt"], "out.txt"),
        (
            vec!["export", "--to", "explicit", "bad.toml", "-o", "out"],
            "out.tra",
        ),
        (
            vec!["check", "--initial", "nope", queue, "-o", "out.txt"],
            "out.txt",
        ),
        (vec!["translate", "G (a", "-o", "out.txt"], "out.txt"),
        (
            vec![
                "validate",
                "--runs",
                "1",
                "--episodes",
                "10",
                "--plots",
                "out.txt",
                queue,
                "-o",
                "v.txt",
            ],
            "out.txt",
        ),
    ];
    for (args, file) in &cases {
        std::fs::write(d.join(file), old).unwrap();
        let before = listing(d);
        let o = run_in(d, args, None);
        assert!(
            matches!(o.code, Some(1) | Some(2)),
            "kobuchi {}: expected a failure; got {}",
            args.join(" "),
            o.summary()
        );
        assert_eq!(
            std::fs::read(d.join(file)).unwrap(),
            old,
            "kobuchi {}: {file} changed",
            args.join(" ")
        );
        assert_eq!(
            listing(d),
            before,
            "kobuchi {}: files created or removed",
            args.join(" ")
        );
        std::fs::remove_file(d.join(file)).unwrap();
    }
}

/// Formulas from stdin and from a file with errors: every bad line is located in
/// `<stdin>` / the file, exit 2.
#[test]
fn formula_file_errors_are_located() {
    let o = run_in(
        &root(),
        &["translate", "-F", "-"],
        Some(b"G F a\nF (b\n\n# c\nX\n"),
    );
    assert_eq!(o.code, Some(2), "{}", o.summary());
    assert!(o.stderr.contains("<stdin>:2:3: error:"), "{}", o.summary());
    assert!(o.stderr.contains("<stdin>:5:"), "{}", o.summary());
    for bad in std::fs::read_dir(root().join("formulas/bad")).unwrap() {
        let p = bad.unwrap().path();
        let rel = format!("formulas/bad/{}", p.file_name().unwrap().to_string_lossy());
        let o = run(&["translate", "-F", &rel]);
        let fine = o.code == Some(0) && o.stdout.is_empty();
        let located = o.code == Some(2) && has_location(&o.stderr, &rel) && has_caret(&o.stderr);
        assert!(fine || located, "translate -f {rel}: {}", o.summary());
    }
}

/// Every file in models/bad fails cleanly under every subcommand.
#[test]
fn bad_models_fail_cleanly_everywhere() {
    let mut files: Vec<String> = std::fs::read_dir(root().join("models/bad"))
        .unwrap()
        .map(|e| format!("models/bad/{}", e.unwrap().file_name().to_string_lossy()))
        .collect();
    files.sort();
    let mut cases = Vec::new();
    for f in &files {
        for cmd in ["check", "learn", "validate", "export"] {
            cases.push((cmd, f.clone()));
        }
    }
    let failures = par_cases(&cases, |_, (cmd, f)| {
        let o = run(&[cmd, "--", f]);
        let why = match verdict(&o, f) {
            None if o.code == Some(0) => Some("accepted a bad model".to_string()),
            w => w,
        };
        why.map(|w| format!("kobuchi {cmd} {f}: {w}; {}", o.summary()))
    });
    assert_no_failures("bad-model runs", cases.len(), &failures);
}

/// Every number literal of the explicit models, and of robot5, replaced by each of
/// [`NUMBERS`] in turn, through `check` (which loads, builds the product and computes
/// the risk of every dwell law): same verdict as for random mutations.
#[test]
fn number_sweep() {
    let dir = tempfile::tempdir().expect("temp dir");
    let mut cases = Vec::new();
    for name in ["queue", "maintenance", "robot5"] {
        let text = std::fs::read_to_string(root().join(format!("models/{name}.toml"))).unwrap();
        // Numbers in comments are not part of the model.
        let spans: Vec<(usize, usize)> = number_spans(&text)
            .into_iter()
            .filter(|&(s, _)| {
                let line_start = text[..s].rfind('\n').map_or(0, |i| i + 1);
                !text[line_start..s].contains('#')
            })
            .collect();
        for (s, e) in spans {
            for v in NUMBERS {
                let file = format!("{name}_{}.toml", cases.len());
                let mutated = format!("{}{v}{}", &text[..s], &text[e..]);
                std::fs::write(dir.path().join(&file), &mutated).unwrap();
                let line = text[..s].matches('\n').count() + 1;
                cases.push((
                    file,
                    format!("{name}.toml line {line}: {:?} -> {v}", &text[s..e]),
                ));
            }
        }
    }
    assert!(cases.len() > 300, "sweep found the numbers");
    let failures = par_cases(&cases, |_, (file, what)| {
        let o = run_in(dir.path(), &["check", file], None);
        let source = std::fs::read_to_string(dir.path().join(file)).unwrap();
        verdict(&o, file)
            .or_else(|| location_mismatch(&o.stderr, file, &source))
            .map(|why| {
                format!(
                    "{why}\n  {what}\n  command: kobuchi check {file}\n  {}",
                    o.summary()
                )
            })
    });
    assert_no_failures("number replacements", cases.len(), &failures);
}

// ---------------------------------------------------------------------------------
// Known bugs, each a minimal reproducer of the desired behaviour. They fail today and
// are ignored so the rest stays green; remove the `#[ignore]` once fixed.

/// Writes `text` as `name` into a fresh temp dir and runs `args` (with `{}` replaced
/// by the file name) there.
fn run_on(name: &str, text: &[u8], args: &[&str]) -> Outcome {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join(name), text).unwrap();
    let args: Vec<&str> = args
        .iter()
        .map(|a| if *a == "{}" { name } else { a })
        .collect();
    run_in(dir.path(), &args, None)
}

/// A one-state model with dwell law `dwell` and risk `risk`.
fn one_state(dwell: &str, risk: &str) -> String {
    format!(
        "initial = \"s\"\n[[states]]\nname = \"s\"\nlabels = [\"a\"]\n\n[[transitions]]\nfrom = \"s\"\n\
         action = \"go\"\nto = \"s\"\nprob = 1.0\ndwell = {dwell}\n\n[spec]\nformula = \"G F a\"\n\
         k = 1\nrisk = {risk}\n"
    )
}

/// Invalid UTF-8 in a model (TOML, PRISM, DRN) or formula file is bad input: exit 2 with
/// the location of the first bad byte (it once was an I/O error, exit 1, without a
/// location).
#[test]
fn invalid_utf8_model() {
    let o = run_on(
        "m.toml",
        b"name = \"x\xff\"\ninitial = \"s\"\n",
        &["check", "{}"],
    );
    assert!(
        o.code == Some(2) && has_location(&o.stderr, "m.toml"),
        "{}",
        o.summary()
    );
    // The PRISM language and DRN readers locate it too (their lines cut and escaped).
    let o = run_on(
        "m.pm",
        b"mdp\nmodule m\n  x : [0..1] init 0;\n  [] x=0 -> (x'=1);\xff\nendmodule\n",
        &["check", "{}", "--spec", "F \"a\"", "-k", "1"],
    );
    assert!(
        o.code == Some(2) && has_location(&o.stderr, "m.pm") && o.stderr.contains("m.pm:4:20:"),
        "{}",
        o.summary()
    );
    let o = run_on(
        "m.drn",
        b"@type: MDP\n@parameters\n\n@reward_models\n\n@nr_states\n1\n@nr_choices\n1\n@model\nstate 0 init \xff\n",
        &["check", "{}", "--spec", "F \"a\"", "-k", "1"],
    );
    assert!(
        o.code == Some(2) && o.stderr.contains("m.drn:11:14:"),
        "{}",
        o.summary()
    );
    let o = run_on("f.ltl", b"G F a\xff\n", &["translate", "-F", "{}"]);
    assert!(
        o.code == Some(2) && has_location(&o.stderr, "f.ltl"),
        "{}",
        o.summary()
    );
}

/// A batch with one bad formula fails (exit 2). With `-o` the output file is left as
/// it was (atomic write contract); to stdout, the good lines' results are printed and
/// the bad lines' diagnostics go to stderr, as Spot's tools do.
#[test]
fn translate_batch_with_a_bad_line() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("mixed.ltl"), "G F a\nG (b\n").unwrap();
    std::fs::write(d.join("out.txt"), "old\n").unwrap();
    let o = run_in(d, &["translate", "-F", "mixed.ltl", "-o", "out.txt"], None);
    assert_eq!(o.code, Some(2), "{}", o.summary());
    assert_eq!(
        std::fs::read_to_string(d.join("out.txt")).unwrap(),
        "old\n",
        "out.txt changed"
    );
    let o = run_in(d, &["translate", "-F", "mixed.ltl"], None);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.code == Some(2)
            && stdout.starts_with("HOA: v1")
            && stdout.matches("--END--").count() == 1
            && has_location(&o.stderr, "mixed.ltl"),
        "{}",
        o.summary()
    );
}

/// `translate -f` on a file that is not UTF-8: a diagnostic at the first bad byte.
#[test]
fn translate_file_not_utf8() {
    let o = run_on(
        "f.ltl",
        b"G F a\nF (b &\xff c)\n",
        &["translate", "-F", "{}"],
    );
    assert!(
        o.code == Some(2) && o.stderr.contains("f.ltl:2:7:") && o.stdout.is_empty(),
        "{}",
        o.summary()
    );
}

/// A huge K must work or stop with a clear limit error within the timeout:
/// det(B,K) construction/minimisation is super-linear in K, so K above
/// `counting::MAX_K` is rejected.
#[test]
fn huge_k_is_a_limit_error() {
    for args in [
        &["translate", "-k", "100000", "G F a"][..],
        &["check", "-k", "100000", "models/queue.toml"],
        &[
            "export",
            "--what",
            "product",
            "--product",
            "reachable",
            "-k",
            "100000",
            "models/queue.toml",
        ],
    ] {
        let o = run(args);
        let clean = o.code == Some(0)
            || (o.code == Some(2) && o.stdout.is_empty() && o.stderr.contains("-k"));
        assert!(clean, "kobuchi {}: {}", args.join(" "), o.summary());
    }
    // `translate` rejects K > 2³¹ − 2, `check` silently clamps it (and then hangs).
    let o = run(&["check", "-k", "4294967295", "models/queue.toml"]);
    let clean = o.code == Some(2) && o.stdout.is_empty() && o.stderr.contains("-k");
    assert!(clean, "check -k 4294967295: {}", o.summary());
}

/// A huge `k` in the model file's `[spec]` must be a located error (at the `k` key).
/// (It once was rejected only later, without a line and column.)
#[test]
fn huge_k_in_model_file() {
    let text = std::fs::read_to_string(root().join("models/queue.toml")).unwrap();
    for k in ["2147483646", "4294967295"] {
        let text = text.replace("k = 5", &format!("k = {k}"));
        let o = run_on("q.toml", text.as_bytes(), &["check", "{}"]);
        let clean = o.code == Some(0) || (o.code == Some(2) && has_location(&o.stderr, "q.toml"));
        assert!(clean, "check with k = {k} in the file: {}", o.summary());
    }
}

/// A gamma law with a huge shape and a quantile or CVaR risk hangs in the quantile
/// (statrs `Gamma::inverse_cdf`; shape 1e15 takes 1.3 s, 1e20 does not finish).
#[test]
fn gamma_huge_shape() {
    for risk in [
        "{ measure = \"quantile\", alpha = 0.1 }",
        "{ measure = \"cvar\", alpha = 0.1 }",
    ] {
        let text = one_state("{ dist = \"gamma\", shape = 1e20, scale = 1.0 }", risk);
        for cmd in ["check", "export"] {
            let args: &[&str] = if cmd == "export" {
                &[
                    "export",
                    "--what",
                    "product",
                    "--product",
                    "reachable",
                    "{}",
                ]
            } else {
                &["check", "{}"]
            };
            let o = run_on("g.toml", text.as_bytes(), args);
            assert!(
                verdict(&o, "g.toml").is_none(),
                "{cmd} gamma shape 1e20, risk {risk}: {}",
                o.summary()
            );
        }
    }
}

/// Finite parameters whose mean or risk overflows (Erlang rate 1e-320, lognormal
/// mu 1e20, exponential mean 1e308, Weibull shape 1e-300) load without complaint: `check` reports risk `inf` and exits 0, `export`
/// exits 1 with `reward "dwell" of choice 0 is inf` and no location. Bad input should
/// be rejected at load, located at the dwell table (exit 2).
#[test]
fn infinite_mean_dwell() {
    for dwell in [
        "{ dist = \"erlang\", k = 3, rate = 1e-320 }",
        "{ dist = \"lognormal\", mu = 1e20, sigma = 0.4 }",
        "{ dist = \"exponential\", mean = 1e308 }",
        "{ dist = \"weibull\", shape = 1e-300, scale = 8.0 }",
    ] {
        let text = one_state(dwell, "{ measure = \"mean+std\", lambda = 1.0 }");
        for args in [&["check", "{}"][..], &["export", "{}"]] {
            let o = run_on("d.toml", text.as_bytes(), args);
            assert!(
                o.code == Some(2) && has_location(&o.stderr, "d.toml"),
                "{} with dwell {dwell}: {}",
                args[0],
                o.summary()
            );
        }
    }
}

/// `export --spec` with a malformed formula and without `--product`: bad input is
/// reported (exit 2) even when the formula is not needed (it once was ignored).
#[test]
fn export_rejects_a_bad_spec() {
    let o = run(&["export", "--spec", "G F (", "models/queue.toml"]);
    assert!(
        o.code == Some(2) && has_location(&o.stderr, "--spec"),
        "{}",
        o.summary()
    );
}

/// More than 64 propositions (letters are `u64` bitmasks) must be a located error:
/// the parser stops at the 65th ("at most 64 atomic propositions").
#[test]
fn more_than_64_propositions() {
    let f: Vec<String> = (0..65).map(|i| format!("F p{i}")).collect();
    let f = f.join(" & ");
    let o = run(&["translate", "--format", "json", "--", &f]);
    assert!(
        o.code == Some(2) && has_location(&o.stderr, "<formula>"),
        "{}",
        o.summary()
    );
    let spec = format!("--spec={f}");
    let o = run(&["check", &spec, "-k", "1", "models/queue.toml"]);
    assert!(
        o.code == Some(2) && has_location(&o.stderr, "--spec"),
        "{}",
        o.summary()
    );
}

/// A formula whose det(B,K) explodes must stop with a clear limit error, not run for
/// ever or allocate without bound: det(B,K) has a state and a letter-class budget
/// (`counting::MAX_DKCBA_STATES`, `MAX_DKCBA_STEPS`).
#[test]
fn det_blowup_has_a_limit() {
    for n in [16, 24] {
        let f: Vec<String> = (0..n).map(|i| format!("F p{i}")).collect();
        let f = f.join(" & ");
        let o = run(&["translate", "--format", "json", "-k", "1", "--", &f]);
        let clean = o.code == Some(0) || (o.code == Some(2) && o.stdout.is_empty());
        assert!(
            clean,
            "translate -k 1 with {n} propositions: {}",
            o.summary()
        );
    }
}

/// A grid within the documented limit (at most 10⁶ cells) whose exact analysis needs
/// more memory than there is must fail with a clear error (it once aborted on a failed
/// allocation): the product size limit (`product::build::MAX_PRODUCT_TRANSITIONS`)
/// refuses a 300×300 robot with exit 2. robot100 (10⁴ cells) peaks at 1.5 GB.
#[test]
fn large_grid_is_refused_with_a_limit_error() {
    let text = std::fs::read_to_string(root().join("models/robot5.toml"))
        .unwrap()
        .replace("size = 5", "size = 300")
        .replace("(5,5)", "(300,300)")
        .replace("\"(5,1)\"", "\"(300,1)\"");
    let o = run_on("big.toml", text.as_bytes(), &["check", "{}"]);
    assert!(
        o.code == Some(2) && o.stdout.is_empty() && o.stderr.contains("KOBUCHI_MAX_TRANSITIONS"),
        "{}",
        o.summary()
    );
}

/// A model without `[spec]` given to a subcommand that needs one: every subcommand
/// says `error: FILE: the model has no [spec]; …` (export once did not name the file).
#[test]
fn export_no_spec_message_names_the_file() {
    let text = "initial = \"s\"\n[[states]]\nname = \"s\"\n[[transitions]]\nfrom = \"s\"\n\
                action = \"a\"\nto = \"s\"\nprob = 1.0\ndwell = { dist = \"deterministic\", value = 1.0 }\n";
    for args in [
        &["export", "--what", "chain", "{}"][..],
        &[
            "export",
            "--what",
            "product",
            "--product",
            "reachable",
            "{}",
        ],
    ] {
        let o = run_on("n.toml", text.as_bytes(), args);
        assert!(
            o.code == Some(2) && o.stderr.contains("n.toml"),
            "kobuchi {}: {}",
            args.join(" "),
            o.summary()
        );
    }
}

/// The location checker itself: it accepts a consistent diagnostic and catches a wrong
/// line, a wrong column and a line past the end.
#[test]
fn location_checker_self_test() {
    let src = "a = 1\nbb = x\n";
    let good = "f:2:6: error: bad\nbb = x\n     ^ expected a value";
    assert_eq!(location_mismatch(good, "f", src), None);
    assert!(location_mismatch("f:1:6: error: bad\nbb = x\n     ^", "f", src).is_some());
    assert!(location_mismatch("f:2:5: error: bad\nbb = x\n     ^", "f", src).is_some());
    assert!(location_mismatch("f:9:1: error: bad\n\n^", "f", src).is_some());
    assert!(has_location(good, "f") && has_caret(good));
    assert!(!has_location("error: f: bad", "f"));
}

/// A chain of `<->` of 20–24 operands (a 100-character formula) makes the translation
/// exponential: `a <-> b <-> …` with 20 operands takes 8 s and 1.1 GB, with 24 it
/// aborts on a failed allocation under the 3 GB limit; with 20 distinct propositions
/// it runs past the timeout. Spot translates the negation of the first in 1 ms
/// (1 state). It must finish, or stop with a clear limit error — it now stops with one
/// (`pipeline::MAX_NNF_NODES`), computed from the NNF's size before building it.
/// Cause: `ltl::nnf` rewrites `a <-> b` as `(a & b) | (!a & !b)` (and `xor` alike),
/// copying both operands in both polarities, so an n-operand chain becomes a tree of
/// 2^n nodes before the translator sees it. A real fix needs either Boolean subformulas
/// handled as guards (truth table / BDD; the 20 distinct operands' xor still has 2^19
/// cubes in DNF, so that case also needs a size-limit error from a fallible NNF) or
/// hash-consed sharing through NNF, simplification and the VWAA construction.
#[test]
fn iff_chain_is_a_limit_error() {
    let alternating: Vec<&str> = ["a", "b"].iter().copied().cycle().take(24).collect();
    let distinct: Vec<String> = (0..20).map(|i| format!("p{i}")).collect();
    for f in [alternating.join(" <-> "), distinct.join(" <-> ")] {
        let o = run(&["translate", "--format", "json", "--", &f]);
        let clean = o.code == Some(2) && o.stdout.is_empty() && o.stderr.contains("<->");
        assert!(clean, "translate {f:?}: {}", o.summary());
    }
}

/// `-o` onto a symbolic link must write through it (the link stays, its target gets
/// the output), and a new output file gets the mode any other file created here gets
/// (umask), not 0600. The atomic write once renamed its temporary file over the path,
/// replacing links, FIFOs and (as root) device nodes; special files are now written
/// directly (device nodes are not tested here).
#[test]
fn output_follows_links_and_umask() {
    use std::os::unix::fs::PermissionsExt;
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("real.txt"), "old\n").unwrap();
    std::os::unix::fs::symlink("real.txt", d.join("link.txt")).unwrap();
    let queue = root().join("models/queue.toml");
    let queue = queue.to_str().unwrap();
    let o = run_in(d, &["check", queue, "-o", "link.txt"], None);
    assert_eq!(o.code, Some(0), "{}", o.summary());
    let meta = std::fs::symlink_metadata(d.join("link.txt")).unwrap();
    assert!(
        meta.file_type().is_symlink(),
        "link.txt was replaced by a regular file"
    );
    assert_ne!(
        std::fs::read_to_string(d.join("real.txt")).unwrap(),
        "old\n"
    );
    // The mode a plain `File::create` gets under the same umask.
    std::fs::File::create(d.join("probe")).unwrap();
    let want = std::fs::metadata(d.join("probe"))
        .unwrap()
        .permissions()
        .mode()
        & 0o777;
    let o = run_in(d, &["check", queue, "-o", "new.txt"], None);
    assert_eq!(o.code, Some(0), "{}", o.summary());
    let got = std::fs::metadata(d.join("new.txt"))
        .unwrap()
        .permissions()
        .mode()
        & 0o777;
    assert_eq!(
        got, want,
        "mode of the output file: {got:o}, expected {want:o}"
    );
}
