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
            // A temporary file is private (0600); the result gets the permissions of the
            // file it replaces, or the usual 0644 for a new file.
            match std::fs::metadata(p) {
                Ok(m) => tmp.as_file().set_permissions(m.permissions())?,
                Err(_) => set_default_permissions(tmp.as_file())?,
            }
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

#[cfg(unix)]
fn set_default_permissions(file: &std::fs::File) -> std::io::Result<()> {
    use std::os::unix::fs::PermissionsExt;
    file.set_permissions(std::fs::Permissions::from_mode(0o644))
}

#[cfg(not(unix))]
fn set_default_permissions(_: &std::fs::File) -> std::io::Result<()> {
    Ok(())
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
            assert_eq!(mode, 0o644);
        }
        // Only the result is left in the folder: no temporary file behind.
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    #[test]
    fn a_missing_folder_is_an_error_and_writes_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("no/such/dir/out.txt");
        assert!(write_output(Some(&path), "x").is_err());
        assert!(!path.exists());
    }
}
