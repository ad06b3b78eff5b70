//! Where the Büchi automaton B comes from: kobuchi's translation or a HOA file
//! (named by path and SHA-256 of its bytes). det(B,K) counts visits to B's accepting
//! states, so equivalent automata can give different results: every output that
//! depends on B should carry [`AutomatonSource::display_name`].

use std::path::{Path, PathBuf};

use super::hoa::{HoaAutomaton, parse_hoa};
use super::nba::Nba;
use crate::diag::{Diagnostic, Span};

/// The origin of the automaton B used for a specification.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum AutomatonSource {
    /// kobuchi's own LTL → NBA translation of ¬φ.
    Translated,
    /// A HOA file given by the user (`--automaton`): B itself.
    Hoa {
        /// The path as given.
        path: PathBuf,
        /// Lower-case hex SHA-256 of the file's bytes (what `sha256sum` prints).
        sha256: String,
    },
    /// A deterministic automaton for φ in a HOA file (`--phi-automaton`): B is its
    /// complement.
    PhiHoa {
        /// The path as given.
        path: PathBuf,
        /// Lower-case hex SHA-256 of the file's bytes.
        sha256: String,
    },
}

impl AutomatonSource {
    /// A one-line name for outputs: `kobuchi translation`, `FILE (sha256 0123abcd…)`
    /// or `the complement of FILE (sha256 0123abcd…)`.
    pub fn display_name(&self) -> String {
        let file = |path: &Path, sha256: &str| {
            format!(
                "{} (sha256 {})",
                path.display(),
                &sha256[..sha256.len().min(16)]
            )
        };
        match self {
            AutomatonSource::Translated => "kobuchi translation".into(),
            AutomatonSource::Hoa { path, sha256 } => file(path, sha256),
            AutomatonSource::PhiHoa { path, sha256 } => {
                format!("the complement of {}", file(path, sha256))
            }
        }
    }
}

impl std::fmt::Display for AutomatonSource {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.display_name())
    }
}

/// Reads the one automaton of a HOA file as B; with `aps_of_model`, every AP must be
/// one of the model's labels. I/O errors, non-UTF-8 text and every format error are
/// located diagnostics.
pub fn load_hoa(path: &Path, aps_of_model: Option<&[String]>) -> Result<Nba, Diagnostic> {
    load_hoa_with_source(path, aps_of_model).map(|(a, _)| a.nba)
}

/// [`load_hoa`] with the whole reading (name, conversion facts) and its source.
pub fn load_hoa_with_source(
    path: &Path,
    aps_of_model: Option<&[String]>,
) -> Result<(HoaAutomaton, AutomatonSource), Diagnostic> {
    let file = read_hoa_file(path).map_err(HoaReadError::located)?;
    let aut = parse_hoa(&file.name, &file.text, aps_of_model)?;
    Ok((
        aut,
        AutomatonSource::Hoa {
            path: path.to_path_buf(),
            sha256: file.sha256,
        },
    ))
}

/// The text of a HOA file, for reading and for diagnostics about the automaton.
#[derive(Clone, Debug)]
pub struct HoaFile {
    /// The path as shown in messages.
    pub name: String,
    /// The whole text.
    pub text: String,
    /// SHA-256 of the bytes, lower-case hex.
    pub sha256: String,
}

/// Why a HOA file could not be read as text.
#[derive(Debug)]
pub enum HoaReadError {
    /// The file could not be read (the path, what the OS said).
    Io(String, std::io::Error),
    /// The bytes are not UTF-8 (located at the first bad byte).
    NotText(Diagnostic),
}

impl HoaReadError {
    /// The error as a located diagnostic (an I/O error at the file's start).
    pub fn located(self) -> Diagnostic {
        match self {
            HoaReadError::Io(name, e) => Diagnostic::new(
                &name,
                "",
                Span::point(0),
                format!("cannot read the file: {e}"),
            ),
            HoaReadError::NotText(d) => d,
        }
    }
    /// The error of the command-line option `option` that named the file: an I/O
    /// error names the option (exit 2, as for every bad input).
    pub fn of_option(self, option: &str) -> crate::Error {
        match self {
            HoaReadError::Io(name, e) => {
                crate::Error::Input(format!("{option} {name}: cannot read the file: {e}"))
            }
            HoaReadError::NotText(d) => d.into(),
        }
    }
}

/// Reads a HOA file as UTF-8 text.
pub fn read_hoa_file(path: &Path) -> Result<HoaFile, HoaReadError> {
    let name = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|e| HoaReadError::Io(name.clone(), e))?;
    match String::from_utf8(bytes) {
        Ok(text) => Ok(HoaFile {
            name,
            sha256: sha256_hex(text.as_bytes()),
            text,
        }),
        Err(e) => {
            let good = e.utf8_error().valid_up_to();
            let shown = String::from_utf8_lossy(e.as_bytes()).into_owned();
            Err(HoaReadError::NotText(Diagnostic::new(
                &name,
                &shown,
                Span::new(good, good + 1),
                "the file is not UTF-8 text",
            )))
        }
    }
}

/// SHA-256 (FIPS 180-4) of `data` as lower-case hex.
pub fn sha256_hex(data: &[u8]) -> String {
    sha256(data).iter().map(|b| format!("{b:02x}")).collect()
}

const K256: [u32; 64] = [
    0x428a2f98, 0x71374491, 0xb5c0fbcf, 0xe9b5dba5, 0x3956c25b, 0x59f111f1, 0x923f82a4, 0xab1c5ed5,
    0xd807aa98, 0x12835b01, 0x243185be, 0x550c7dc3, 0x72be5d74, 0x80deb1fe, 0x9bdc06a7, 0xc19bf174,
    0xe49b69c1, 0xefbe4786, 0x0fc19dc6, 0x240ca1cc, 0x2de92c6f, 0x4a7484aa, 0x5cb0a9dc, 0x76f988da,
    0x983e5152, 0xa831c66d, 0xb00327c8, 0xbf597fc7, 0xc6e00bf3, 0xd5a79147, 0x06ca6351, 0x14292967,
    0x27b70a85, 0x2e1b2138, 0x4d2c6dfc, 0x53380d13, 0x650a7354, 0x766a0abb, 0x81c2c92e, 0x92722c85,
    0xa2bfe8a1, 0xa81a664b, 0xc24b8b70, 0xc76c51a3, 0xd192e819, 0xd6990624, 0xf40e3585, 0x106aa070,
    0x19a4c116, 0x1e376c08, 0x2748774c, 0x34b0bcb5, 0x391c0cb3, 0x4ed8aa4a, 0x5b9cca4f, 0x682e6ff3,
    0x748f82ee, 0x78a5636f, 0x84c87814, 0x8cc70208, 0x90befffa, 0xa4506ceb, 0xbef9a3f7, 0xc67178f2,
];

/// SHA-256 digest of `data`.
pub fn sha256(data: &[u8]) -> [u8; 32] {
    let mut h: [u32; 8] = [
        0x6a09e667, 0xbb67ae85, 0x3c6ef372, 0xa54ff53a, 0x510e527f, 0x9b05688c, 0x1f83d9ab,
        0x5be0cd19,
    ];
    let mut msg = data.to_vec();
    let bits = (data.len() as u64).wrapping_mul(8);
    msg.push(0x80);
    while msg.len() % 64 != 56 {
        msg.push(0);
    }
    msg.extend_from_slice(&bits.to_be_bytes());
    for block in msg.chunks_exact(64) {
        let mut w = [0u32; 64];
        for (i, word) in block.chunks_exact(4).enumerate() {
            w[i] = u32::from_be_bytes([word[0], word[1], word[2], word[3]]);
        }
        for i in 16..64 {
            let s0 = w[i - 15].rotate_right(7) ^ w[i - 15].rotate_right(18) ^ (w[i - 15] >> 3);
            let s1 = w[i - 2].rotate_right(17) ^ w[i - 2].rotate_right(19) ^ (w[i - 2] >> 10);
            w[i] = w[i - 16]
                .wrapping_add(s0)
                .wrapping_add(w[i - 7])
                .wrapping_add(s1);
        }
        let [mut a, mut b, mut c, mut d, mut e, mut f, mut g, mut hh] = h;
        for i in 0..64 {
            let s1 = e.rotate_right(6) ^ e.rotate_right(11) ^ e.rotate_right(25);
            let ch = (e & f) ^ (!e & g);
            let t1 = hh
                .wrapping_add(s1)
                .wrapping_add(ch)
                .wrapping_add(K256[i])
                .wrapping_add(w[i]);
            let s0 = a.rotate_right(2) ^ a.rotate_right(13) ^ a.rotate_right(22);
            let maj = (a & b) ^ (a & c) ^ (b & c);
            let t2 = s0.wrapping_add(maj);
            hh = g;
            g = f;
            f = e;
            e = d.wrapping_add(t1);
            d = c;
            c = b;
            b = a;
            a = t1.wrapping_add(t2);
        }
        for (x, y) in h.iter_mut().zip([a, b, c, d, e, f, g, hh]) {
            *x = x.wrapping_add(y);
        }
    }
    let mut out = [0u8; 32];
    for (i, x) in h.iter().enumerate() {
        out[4 * i..4 * i + 4].copy_from_slice(&x.to_be_bytes());
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sha256_known_answers() {
        // FIPS 180-4 examples and the empty string.
        assert_eq!(
            sha256_hex(b""),
            "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855"
        );
        assert_eq!(
            sha256_hex(b"abc"),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
        );
        assert_eq!(
            sha256_hex(b"abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1"
        );
    }
}
