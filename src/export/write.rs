//! Writing results to a file (atomically: temporary file in the same folder, then
//! rename) or to standard output for `-`.

use std::io::Write;
use std::path::Path;

/// Writes `contents` to `path`, or to stdout when `path` is `-` or absent.
/// A file is replaced atomically, so readers never see a partial result.
pub fn write_output(path: Option<&Path>, contents: &str) -> std::io::Result<()> {
    match path {
        None => write_stdout(contents),
        Some(p) if p.as_os_str() == "-" => write_stdout(contents),
        Some(p) => {
            let dir = match p.parent() {
                Some(d) if !d.as_os_str().is_empty() => d,
                _ => Path::new("."),
            };
            let mut tmp = tempfile::NamedTempFile::new_in(dir)?;
            tmp.write_all(contents.as_bytes())?;
            tmp.as_file().sync_all()?;
            tmp.persist(p).map_err(|e| e.error)?;
            Ok(())
        }
    }
}

fn write_stdout(contents: &str) -> std::io::Result<()> {
    let mut out = std::io::stdout().lock();
    match out.write_all(contents.as_bytes()).and_then(|_| out.flush()) {
        // A closed pipe (e.g. `| head`) is not an error worth a non-zero exit.
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        r => r,
    }
}
