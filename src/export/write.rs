//! Writing results to a file (atomically: temporary file in the same folder, then
//! rename) or to standard output for `-`.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU32, Ordering};

/// Writes `contents` to `path`, or to stdout when `path` is `-` or absent.
///
/// A regular file is replaced atomically (a temporary file in the same folder, synced,
/// then renamed), so readers never see a partial result and a failed run leaves the
/// old file as it was. A symbolic link is followed (the link stays, its target is
/// replaced); a special file (a FIFO, a device) is written directly. A new file gets the
/// mode a plain `File::create` would (0666 less the umask); a replaced one keeps its mode.
pub(crate) fn write_output(path: Option<&Path>, contents: &str) -> std::io::Result<()> {
    write_output_bytes(path, contents.as_bytes())
}

/// [`write_output`] for binary contents (UMB, gzipped DRN).
pub(crate) fn write_output_bytes(path: Option<&Path>, contents: &[u8]) -> std::io::Result<()> {
    write_output_with(path, |w| w.write_all(contents))
}

/// [`write_output`] of what `fill` writes, streamed through a buffer (a large report
/// is never held whole in memory); the same atomic replacement, so a failed `fill`
/// leaves the old file as it was.
pub(crate) fn write_output_with(
    path: Option<&Path>,
    fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> std::io::Result<()> {
    match path {
        None => write_stdout(fill),
        Some(p) if p.as_os_str() == "-" => write_stdout(fill),
        Some(p) => {
            let target = resolve_links(p)?;
            match std::fs::metadata(&target) {
                Ok(m) if !m.is_file() && !m.is_dir() => {
                    let f = std::fs::OpenOptions::new().write(true).open(&target)?;
                    let mut w = std::io::BufWriter::new(f);
                    fill(&mut w)?;
                    w.flush()
                }
                Ok(m) => replace_atomically(&target, fill, Some(m.permissions())),
                Err(_) => replace_atomically(&target, fill, None),
            }
        }
    }
}

/// Follows symbolic links (at most 40, as the kernel does) to the path finally written.
fn resolve_links(p: &Path) -> std::io::Result<PathBuf> {
    let mut cur = p.to_path_buf();
    for _ in 0..40 {
        match std::fs::symlink_metadata(&cur) {
            Ok(m) if m.file_type().is_symlink() => {
                let next = std::fs::read_link(&cur)?;
                cur = match cur.parent() {
                    Some(dir) if next.is_relative() => dir.join(next),
                    _ => next,
                };
            }
            _ => return Ok(cur),
        }
    }
    Err(std::io::Error::other("too many levels of symbolic links"))
}

fn replace_atomically(
    target: &Path,
    fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
    keep: Option<std::fs::Permissions>,
) -> std::io::Result<()> {
    static COUNTER: AtomicU32 = AtomicU32::new(0);
    let dir = match target.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let name = target
        .file_name()
        .map_or_else(|| "out".into(), |n| n.to_string_lossy());
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let tmp = dir.join(format!(".{name}.kobuchi-{}-{n}.tmp", std::process::id()));
    let result = (|| {
        let f = std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&tmp)?;
        let mut w = std::io::BufWriter::new(f);
        fill(&mut w)?;
        let f = w.into_inner().map_err(|e| e.into_error())?;
        if let Some(perms) = keep {
            f.set_permissions(perms)?;
        }
        f.sync_all()?;
        std::fs::rename(&tmp, target)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

fn write_stdout(fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>) -> std::io::Result<()> {
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    match fill(&mut out).and_then(|_| out.flush()) {
        // A closed pipe (e.g. `| head`) is not an error worth a non-zero exit.
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        r => r,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn replaces_atomically_and_keeps_ordinary_permissions() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("out.txt");
        write_output(Some(&path), "first").unwrap();
        write_output(Some(&path), "second").unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "second");
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            let mode = std::fs::metadata(&path).unwrap().permissions().mode() & 0o777;
            // 0666 less the umask, as for File::create.
            std::fs::File::create(dir.path().join("probe")).unwrap();
            let probe = std::fs::metadata(dir.path().join("probe")).unwrap();
            assert_eq!(mode, probe.permissions().mode() & 0o777);
            std::fs::remove_file(dir.path().join("probe")).unwrap();
        }
        // Only the result is left in the folder: no temporary file behind.
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    #[test]
    #[cfg(unix)]
    fn a_symlink_is_followed_and_kept() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("real.txt"), "old").unwrap();
        std::os::unix::fs::symlink("real.txt", dir.path().join("link.txt")).unwrap();
        write_output(Some(&dir.path().join("link.txt")), "new").unwrap();
        let meta = std::fs::symlink_metadata(dir.path().join("link.txt")).unwrap();
        assert!(meta.file_type().is_symlink());
        assert_eq!(
            std::fs::read_to_string(dir.path().join("real.txt")).unwrap(),
            "new"
        );
    }

    #[test]
    fn a_missing_folder_is_an_error_and_writes_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("no/such/dir/out.txt");
        assert!(write_output(Some(&path), "x").is_err());
        assert!(!path.exists());
    }
}
