//! Format detection by extension and content, overridable, and one loader for the
//! explicit formats. The PRISM language and kobuchi's TOML are read elsewhere:
//! [`detect`] names them so that the caller dispatches.

use super::{drn, explicit, umb};
use crate::smdp::explicit::ExplicitModel;
use std::path::Path;

/// A model file format (`--input-format`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum InputFormat {
    /// kobuchi's TOML model.
    Toml,
    /// The PRISM language (`.prism`, `.nm`, `.pm`, `.sm`, `.ma`).
    Prism,
    /// Storm's DRN.
    Drn,
    /// Gzipped DRN.
    DrnGz,
    /// UMB (tar, optionally gzipped).
    Umb,
    /// PRISM explicit files (`.tra` with siblings); a two-number header is a DTMC.
    Explicit,
    /// PRISM explicit files of a CTMC (the `.tra` holds rates).
    ExplicitCtmc,
}

impl InputFormat {
    /// Every format with its command-line name.
    pub const ALL: &[(&str, InputFormat)] = &[
        ("toml", InputFormat::Toml),
        ("prism", InputFormat::Prism),
        ("drn", InputFormat::Drn),
        ("drn.gz", InputFormat::DrnGz),
        ("umb", InputFormat::Umb),
        ("explicit", InputFormat::Explicit),
        ("explicit-ctmc", InputFormat::ExplicitCtmc),
    ];
    /// The format named `name` (as in [`InputFormat::ALL`]).
    pub fn from_name(name: &str) -> Option<InputFormat> {
        Self::ALL.iter().find(|(n, _)| *n == name).map(|(_, f)| *f)
    }
    /// Its command-line name.
    pub fn name(self) -> &'static str {
        Self::ALL
            .iter()
            .find(|(_, f)| *f == self)
            .map_or("?", |(n, _)| n)
    }
}

/// What [`detect`] found: a format read by [`load_explicit`], or one read elsewhere.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Detected {
    /// kobuchi's TOML: read with `smdp::parse`.
    Toml,
    /// The PRISM language: read with the PRISM front end.
    PrismLanguage,
    /// An explicit format, read by [`load_explicit`].
    Explicit(InputFormat),
}

/// The format of `path`: `format` when given, else from the extension, else from the
/// first bytes (gzip or xz magic, tar's `ustar` at offset 257, `@type`/`// ` for DRN, a
/// `.tra` header of two or three counts, a PRISM model-type keyword, TOML tables).
pub fn detect(path: &Path, format: Option<InputFormat>) -> crate::Result<Detected> {
    let classify = |f: InputFormat| match f {
        InputFormat::Toml => Detected::Toml,
        InputFormat::Prism => Detected::PrismLanguage,
        other => Detected::Explicit(other),
    };
    if let Some(f) = format {
        return Ok(classify(f));
    }
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    let by_ext = [
        (".drn.gz", InputFormat::DrnGz),
        (".drn", InputFormat::Drn),
        (".umb", InputFormat::Umb),
        (".tra", InputFormat::Explicit),
        (".toml", InputFormat::Toml),
        (".prism", InputFormat::Prism),
        (".nm", InputFormat::Prism),
        (".pm", InputFormat::Prism),
        (".sm", InputFormat::Prism),
        (".ma", InputFormat::Prism),
    ];
    if let Some((_, f)) = by_ext.iter().find(|(e, _)| name.ends_with(e)) {
        return Ok(classify(*f));
    }
    let mut head = vec![0u8; 4096];
    let len = {
        use std::io::Read as _;
        let mut f = std::fs::File::open(path).map_err(|e| crate::Error::read(path, e))?;
        let mut len = 0;
        loop {
            let k = f
                .read(&mut head[len..])
                .map_err(|e| crate::Error::read(path, e))?;
            if k == 0 || len + k == head.len() {
                len += k;
                break;
            }
            len += k;
        }
        len
    };
    let head = &head[..len];
    Ok(classify(sniff(head).ok_or_else(|| {
        crate::Error::Input(format!(
            "{}: cannot tell the model format; give it with --input-format ({})",
            path.display(),
            InputFormat::ALL
                .iter()
                .map(|(n, _)| *n)
                .collect::<Vec<_>>()
                .join(", ")
        ))
    })?))
}

/// The format of a file from its first bytes, if they tell.
pub(crate) fn sniff(head: &[u8]) -> Option<InputFormat> {
    if head.starts_with(&[0x1f, 0x8b]) {
        // Gzipped: DRN text or a UMB tar; look inside.
        let mut inner = vec![0u8; 512];
        let mut dec = flate2::read::GzDecoder::new(head);
        let mut len = 0;
        while len < inner.len() {
            match std::io::Read::read(&mut dec, &mut inner[len..]) {
                Ok(0) | Err(_) => break,
                Ok(k) => len += k,
            }
        }
        return match sniff(&inner[..len]) {
            Some(InputFormat::Drn) => Some(InputFormat::DrnGz),
            Some(InputFormat::Umb) => Some(InputFormat::Umb),
            _ if len < 262
                && !inner[..len].starts_with(b"@")
                && !inner[..len].starts_with(b"//") =>
            {
                Some(InputFormat::Umb)
            }
            _ => None,
        };
    }
    if head.starts_with(&[0xfd, 0x37, 0x7a, 0x58, 0x5a, 0x00]) {
        return Some(InputFormat::Umb); // xz: only UMB is xz-compressed
    }
    if head.len() >= 262 && &head[257..262] == b"ustar" {
        return Some(InputFormat::Umb);
    }
    let text = std::str::from_utf8(head).ok().or_else(|| {
        // A buffer cut inside a character: use the valid prefix.
        std::str::from_utf8(&head[..head.len().saturating_sub(3)]).ok()
    })?;
    let first = text
        .lines()
        .map(str::trim)
        .find(|l| !l.is_empty() && !l.starts_with("//") && !l.starts_with('#'));
    if text.lines().any(|l| l.trim_start().starts_with("@type")) {
        return Some(InputFormat::Drn);
    }
    let first = first?;
    let words: Vec<&str> = first.split_whitespace().collect();
    if (words.len() == 2 || words.len() == 3) && words.iter().all(|w| w.parse::<u64>().is_ok()) {
        return Some(InputFormat::Explicit);
    }
    let keyword = words.first().copied().unwrap_or("");
    if matches!(
        keyword,
        "dtmc"
            | "ctmc"
            | "mdp"
            | "ma"
            | "probabilistic"
            | "stochastic"
            | "nondeterministic"
            | "module"
            | "const"
            | "global"
            | "formula"
    ) {
        return Some(InputFormat::Prism);
    }
    if first.starts_with('[') || first.contains(" = ") {
        return Some(InputFormat::Toml);
    }
    None
}

/// Loads an explicit model (DRN, DRN.gz, UMB, PRISM explicit) from `path`, detecting
/// the format unless `format` is given. TOML and PRISM-language files are an error
/// here: [`detect`] them and read them with their own readers.
pub fn load_explicit(path: &Path, format: Option<InputFormat>) -> crate::Result<ExplicitModel> {
    match detect(path, format)? {
        Detected::Explicit(InputFormat::Drn | InputFormat::DrnGz) => drn::read_drn_file(path),
        Detected::Explicit(InputFormat::Umb) => umb::read_umb_file(path),
        Detected::Explicit(InputFormat::Explicit) => explicit::read_files(path, false),
        Detected::Explicit(InputFormat::ExplicitCtmc) => explicit::read_files(path, true),
        Detected::Explicit(f) => Err(crate::Error::Input(format!(
            "{}: {} is not an explicit format",
            path.display(),
            f.name()
        ))),
        Detected::Toml | Detected::PrismLanguage => Err(crate::Error::Input(format!(
            "{}: not an explicit model (TOML or PRISM language); load it with the model loader",
            path.display()
        ))),
    }
}
