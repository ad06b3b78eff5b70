//! The unified Markov binary format UMB (spec: the public `pmc-tools/umb` repository),
//! read and written for DTMC, CTMC, MDP and MA with choice actions, atomic
//! propositions, rewards and state valuations.
//!
//! A UMB file is a tar of `index.json` and little-endian binary arrays. The reader
//! keeps the archive in one buffer and reads every array in place, as slices of that
//! buffer (no copy per member); a gzipped or xz-compressed archive is inflated once
//! first. Branch
//! values are probabilities, with the exit rate of each Markovian state in its own
//! array; the reader multiplies them back into rates, the convention of
//! [`ExplicitModel`]. Unsupported: several players, observations, interval or
//! rational-interval values, optional or string-valued variables, several valuation
//! classes.

use super::{check_shape, exit_rate, is_rate_choice};
use crate::smdp::explicit::{ExplicitModel, ModelType, RewardModel, Valuations, Value};
use serde_json::{Value as Json, json};
use std::collections::BTreeMap;
use std::path::Path;

/// An error about member `member` of UMB file `file`.
fn bad(file: &str, member: &str, what: impl std::fmt::Display) -> crate::Error {
    crate::Error::Input(format!("{file}: {member}: {what}"))
}

/// The members of an archive as byte ranges of its buffer.
struct Archive<'a> {
    file: &'a str,
    buf: &'a [u8],
    members: BTreeMap<String, (usize, usize)>,
}

impl<'a> Archive<'a> {
    fn open(file: &'a str, buf: &'a [u8]) -> crate::Result<Self> {
        if buf.len() < 512 || &buf[257..262] != b"ustar" {
            return Err(bad(
                file,
                "(archive)",
                "not a tar archive (expected tar's \"ustar\" magic at byte 257)",
            ));
        }
        let mut members = BTreeMap::new();
        let mut ar = tar::Archive::new(std::io::Cursor::new(buf));
        let entries = ar
            .entries()
            .map_err(|e| bad(file, "(archive)", format!("not a tar archive: {e}")))?;
        for entry in entries {
            let entry = entry.map_err(|e| {
                bad(
                    file,
                    "(archive)",
                    format!("a corrupt or truncated tar entry: {e}"),
                )
            })?;
            if !entry.header().entry_type().is_file() {
                continue;
            }
            let path = entry
                .path()
                .map_err(|e| bad(file, "(archive)", format!("a member with a bad name: {e}")))?
                .to_string_lossy()
                .trim_start_matches("./")
                .trim_start_matches('/')
                .to_string();
            let start = entry.raw_file_position() as usize;
            let len = entry.size() as usize;
            if start.checked_add(len).is_none_or(|end| end > buf.len()) {
                return Err(bad(
                    file,
                    &path,
                    "the member runs past the end of the archive (truncated file)",
                ));
            }
            members.insert(path, (start, len));
        }
        if members.is_empty() {
            return Err(bad(file, "(archive)", "not a tar archive, or an empty one"));
        }
        Ok(Archive { file, buf, members })
    }
    fn get(&self, member: &str) -> Option<&'a [u8]> {
        self.members.get(member).map(|&(s, l)| &self.buf[s..s + l])
    }
    fn err(&self, member: &str, what: impl std::fmt::Display) -> crate::Error {
        bad(self.file, member, what)
    }
    /// A member of exactly `count` values of `width` bytes.
    fn sized(&self, member: &str, count: usize, width: usize) -> crate::Result<Option<&'a [u8]>> {
        let Some(b) = self.get(member) else {
            return Ok(None);
        };
        if Some(b.len()) != count.checked_mul(width) {
            let total = count
                .checked_mul(width)
                .map_or_else(|| "more than 2^64".to_string(), |t| t.to_string());
            return Err(self.err(
                member,
                format!(
                    "expected {count} values of {width} bytes ({total} bytes), found {} bytes",
                    b.len()
                ),
            ));
        }
        Ok(Some(b))
    }
    fn u64s(
        &self,
        member: &str,
        count: usize,
    ) -> crate::Result<Option<impl Iterator<Item = u64> + 'a>> {
        Ok(self.sized(member, count, 8)?.map(|b| {
            b.chunks_exact(8)
                .map(|c| u64::from_le_bytes(c.try_into().expect("chunks of 8")))
        }))
    }
    fn u32s(
        &self,
        member: &str,
        count: usize,
    ) -> crate::Result<Option<impl Iterator<Item = u32> + 'a>> {
        Ok(self.sized(member, count, 4)?.map(|b| {
            b.chunks_exact(4)
                .map(|c| u32::from_le_bytes(c.try_into().expect("chunks of 4")))
        }))
    }
    /// A value array of `count` numbers of the given UMB type (double or rational).
    fn numbers(&self, member: &str, count: usize, ty: NumType) -> crate::Result<Option<Vec<f64>>> {
        match ty {
            NumType::Double => Ok(self.sized(member, count, 8)?.map(|b| {
                b.chunks_exact(8)
                    .map(|c| f64::from_le_bytes(c.try_into().expect("chunks of 8")))
                    .collect()
            })),
            NumType::Rational => {
                let Some(b) = self.sized(member, count, 16)? else {
                    return Ok(None);
                };
                let mut out = Vec::with_capacity(count);
                for (i, c) in b.chunks_exact(16).enumerate() {
                    let num = i64::from_le_bytes(c[..8].try_into().expect("8 bytes"));
                    let den = u64::from_le_bytes(c[8..].try_into().expect("8 bytes"));
                    if den == 0 {
                        return Err(
                            self.err(member, format!("value {i}: a rational with denominator 0"))
                        );
                    }
                    out.push(num as f64 / den as f64);
                }
                Ok(Some(out))
            }
        }
    }
    /// A bit set over `count` entities.
    fn bits(&self, member: &str, count: usize) -> crate::Result<Option<Vec<bool>>> {
        let words = count.div_ceil(64);
        let Some(b) = self.sized(member, words, 8)? else {
            return Ok(None);
        };
        Ok(Some(
            (0..count).map(|i| b[i / 8] >> (i % 8) & 1 == 1).collect(),
        ))
    }
    /// A CSR array mapping `count` sources into `targets` targets.
    fn csr(&self, member: &str, count: usize, targets: u64) -> crate::Result<Option<Vec<u32>>> {
        let offsets = count
            .checked_add(1)
            .ok_or_else(|| self.err(member, format!("{count} entries: too many")))?;
        let Some(it) = self.u64s(member, offsets)? else {
            return Ok(None);
        };
        let v: Vec<u64> = it.collect();
        if v[0] != 0 {
            return Err(self.err(
                member,
                format!("expected the first offset 0, found {}", v[0]),
            ));
        }
        if let Some(i) = v.windows(2).position(|w| w[0] > w[1]) {
            return Err(self.err(member, format!("offsets decrease at entry {}", i + 1)));
        }
        if v[count] != targets {
            return Err(self.err(
                member,
                format!("expected the last offset {targets}, found {}", v[count]),
            ));
        }
        if targets > u32::MAX as u64 {
            return Err(self.err(member, "more than 2^32 entries"));
        }
        Ok(Some(v.into_iter().map(|x| x as u32).collect()))
    }
}

#[derive(Clone, Copy, PartialEq)]
enum NumType {
    Double,
    Rational,
}

fn num_type(file: &str, key: &str, t: &Json) -> crate::Result<NumType> {
    let ty = t.get("type").and_then(Json::as_str).unwrap_or("");
    let size = t.get("size").and_then(Json::as_u64);
    match (ty, size) {
        ("double", None | Some(64)) => Ok(NumType::Double),
        ("rational", None | Some(128)) => Ok(NumType::Rational),
        _ => Err(bad(
            file,
            "index.json",
            format!("{key}: expected type double or rational (128 bits), found {t}"),
        )),
    }
}

fn count(file: &str, ts: &Json, key: &str) -> crate::Result<u64> {
    ts.get(key).and_then(Json::as_u64).ok_or_else(|| {
        bad(
            file,
            "index.json",
            format!("transition-system.{key}: expected a non-negative integer"),
        )
    })
}

/// Reads a UMB archive (tar, or gzipped tar) from `bytes`; `file` names it in errors.
pub fn read_umb(file: &str, bytes: &[u8]) -> crate::Result<ExplicitModel> {
    if bytes.starts_with(&[0xfd, 0x37, 0x7a, 0x58, 0x5a, 0x00]) {
        let mut plain = Vec::new();
        lzma_rs::xz_decompress(&mut std::io::Cursor::new(bytes), &mut plain)
            .map_err(|e| bad(file, "(archive)", format!("bad xz data: {e}")))?;
        return read_tar(file, &plain);
    }
    if bytes.starts_with(&[0x1f, 0x8b]) {
        let mut plain = Vec::new();
        std::io::Read::read_to_end(&mut flate2::read::GzDecoder::new(bytes), &mut plain)
            .map_err(|e| bad(file, "(archive)", format!("bad gzip data: {e}")))?;
        return read_tar(file, &plain);
    }
    read_tar(file, bytes)
}

fn read_tar(file: &str, bytes: &[u8]) -> crate::Result<ExplicitModel> {
    let ar = Archive::open(file, bytes)?;
    let index = read_index(&ar)?;
    let ts = index
        .get("transition-system")
        .ok_or_else(|| ar.err("index.json", "no transition-system"))?;
    let sz = read_sizes(&ar, ts)?;
    let (model_type, n, k, bn) = (sz.model_type, sz.n, sz.k, sz.bn);
    let (choice_start, entry_start, targets, mut values) = read_structure(&ar, &sz)?;
    let initial_bits = ar
        .bits("state-is-initial.bin", n)?
        .unwrap_or_else(|| vec![false; n]);
    let initial: Vec<u32> = (0..n as u32)
        .filter(|s| initial_bits[*s as usize])
        .collect();
    if initial.len() as u64 != sz.n_init {
        return Err(ar.err(
            "state-is-initial.bin",
            format!(
                "{} initial states, index.json says {}",
                initial.len(),
                sz.n_init
            ),
        ));
    }
    let markovian = match model_type {
        ModelType::Ctmc => vec![true; n],
        ModelType::Ma => ar
            .bits("state-is-markovian.bin", n)?
            .unwrap_or_else(|| vec![false; n]),
        _ => Vec::new(),
    };
    if let Some(rt) = sz.rate_type {
        scale_by_exit_rates(
            &ar,
            rt,
            &markovian,
            &choice_start,
            &entry_start,
            &mut values,
        )?;
    }
    let choice_label = read_choice_labels(&ar, ts, k)?;
    let mut m = ExplicitModel {
        model_type,
        name: index
            .pointer("/model-data/name")
            .and_then(Json::as_str)
            .unwrap_or("")
            .to_string(),
        num_states: n as u32,
        initial,
        choice_start,
        choice_label,
        entry_start,
        entry_target: targets,
        entry_value: values,
        markovian,
        ..ExplicitModel::empty(model_type, n as u32)
    };
    read_annotations(&ar, &index, &mut m, (n, k, bn))?;
    if let Some(desc) = index.pointer("/valuations/states") {
        m.valuations = Some(read_valuations(&ar, desc, n)?);
    }
    Ok(m)
}

/// `index.json`, of format version 1.
fn read_index(ar: &Archive<'_>) -> crate::Result<Json> {
    let index = ar
        .get("index.json")
        .ok_or_else(|| ar.err("index.json", "the archive has no index.json"))?;
    let index: Json = serde_json::from_slice(index)
        .map_err(|e| ar.err("index.json", format!("not valid JSON: {e}")))?;
    let version = index.get("format-version").and_then(Json::as_u64);
    if version != Some(1) {
        return Err(ar.err(
            "index.json",
            format!(
                "expected format-version 1, found {}",
                index.get("format-version").unwrap_or(&Json::Null)
            ),
        ));
    }
    Ok(index)
}

/// What `index.json`'s transition system declares.
struct Sizes {
    model_type: ModelType,
    n: usize,
    k: usize,
    bn: usize,
    n_init: u64,
    prob_type: NumType,
    rate_type: Option<NumType>,
}

/// The model type, sizes and number types of the transition system `ts`.
fn read_sizes(ar: &Archive<'_>, ts: &Json) -> crate::Result<Sizes> {
    let file = ar.file;
    let time = ts.get("time").and_then(Json::as_str).unwrap_or("");
    let players = count(file, ts, "#players")?;
    let model_type = match (time, players) {
        ("discrete", 0) => ModelType::Dtmc,
        ("discrete", 1) => ModelType::Mdp,
        ("stochastic", 0) => ModelType::Ctmc,
        ("urgent-stochastic", 1) => ModelType::Ma,
        _ => {
            return Err(ar.err(
                "index.json",
                format!("the model type (time \"{time}\", {players} players) is not supported; expected a DTMC, CTMC, MDP or MA"),
            ));
        }
    };
    if ts.get("#observations").and_then(Json::as_u64).unwrap_or(0) != 0 {
        return Err(ar.err("index.json", "observations (POMDP) are not supported"));
    }
    let n = count(file, ts, "#states")?;
    let k = count(file, ts, "#choices")?;
    let b = count(file, ts, "#branches")?;
    let n_init = count(file, ts, "#initial-states")?;
    if n == 0 || n > u32::MAX as u64 || k > u32::MAX as u64 || b > u32::MAX as u64 {
        return Err(ar.err(
            "index.json",
            format!("unsupported sizes: {n} states, {k} choices, {b} branches"),
        ));
    }
    confirm_sizes(ar, n as usize, k as usize, b as usize)?;
    let prob_type = match ts.get("branch-probability-type") {
        Some(t) => num_type(file, "branch-probability-type", t)?,
        None => {
            return Err(ar.err(
                "index.json",
                "no branch-probability-type (an LTS or a game is not supported)",
            ));
        }
    };
    let rate_type = match ts.get("exit-rate-type") {
        Some(t) => Some(num_type(file, "exit-rate-type", t)?),
        None if matches!(model_type, ModelType::Ctmc | ModelType::Ma) => {
            return Err(ar.err(
                "index.json",
                "expected exit-rate-type for a continuous-time model",
            ));
        }
        None => None,
    };
    Ok(Sizes {
        model_type,
        n: n as usize,
        k: k as usize,
        bn: b as usize,
        n_init,
        prob_type,
        rate_type,
    })
}

/// Confirms the declared sizes by the members that must hold them, before anything is
/// allocated for them: `#branches` by branch-to-target.bin, `#choices` by
/// choice-to-branches.bin (or, without it, one branch per choice), `#states` by
/// state-to-choices.bin (or one choice per state). Every later allocation is then
/// bounded by a small multiple of the archive's size.
fn confirm_sizes(ar: &Archive<'_>, n: usize, k: usize, bn: usize) -> crate::Result<()> {
    if ar.sized("branch-to-target.bin", bn, 8)?.is_none() {
        return Err(ar.err("branch-to-target.bin", "missing"));
    }
    let offsets = |count: usize| count.saturating_add(1);
    if ar.sized("choice-to-branches.bin", offsets(k), 8)?.is_none() && bn != k {
        return Err(ar.err(
            "choice-to-branches.bin",
            format!("missing, and {bn} branches for {k} choices"),
        ));
    }
    if ar.sized("state-to-choices.bin", offsets(n), 8)?.is_none() && k != n {
        return Err(ar.err(
            "state-to-choices.bin",
            format!("missing, and {k} choices for {n} states"),
        ));
    }
    Ok(())
}

/// The CSR structure: choice starts, branch starts, branch targets and values.
#[allow(clippy::type_complexity)]
fn read_structure(
    ar: &Archive<'_>,
    sz: &Sizes,
) -> crate::Result<(Vec<u32>, Vec<u32>, Vec<u32>, Vec<f64>)> {
    let (n, k, bn) = (sz.n, sz.k, sz.bn);
    let choice_start = match ar.csr("state-to-choices.bin", n, k as u64)? {
        Some(v) => v,
        None if k == n => (0..=n as u32).collect(),
        None => {
            return Err(ar.err(
                "state-to-choices.bin",
                format!("missing, and {k} choices for {n} states"),
            ));
        }
    };
    if matches!(sz.model_type, ModelType::Dtmc | ModelType::Ctmc)
        && let Some(s) = choice_start.windows(2).position(|w| w[1] - w[0] != 1)
    {
        return Err(ar.err(
            "state-to-choices.bin",
            format!(
                "state {s} of a Markov chain has {} choices, expected 1",
                choice_start[s + 1] - choice_start[s]
            ),
        ));
    }
    let entry_start = match ar.csr("choice-to-branches.bin", k, bn as u64)? {
        Some(v) => v,
        None if bn == k => (0..=k as u32).collect(),
        None => {
            return Err(ar.err(
                "choice-to-branches.bin",
                format!("missing, and {bn} branches for {k} choices"),
            ));
        }
    };
    let targets: Vec<u32> = match ar.u64s("branch-to-target.bin", bn)? {
        Some(it) => {
            let v: Vec<u64> = it.collect();
            if let Some(i) = v.iter().position(|t| *t >= n as u64) {
                return Err(ar.err(
                    "branch-to-target.bin",
                    format!(
                        "branch {i} goes to state {}, expected a state below {n}",
                        v[i]
                    ),
                ));
            }
            v.into_iter().map(|t| t as u32).collect()
        }
        None => return Err(ar.err("branch-to-target.bin", "missing")),
    };
    let values = ar
        .numbers("branch-to-probability.bin", bn, sz.prob_type)?
        .ok_or_else(|| ar.err("branch-to-probability.bin", "missing"))?;
    Ok((choice_start, entry_start, targets, values))
}

/// Turns the probabilities of each Markovian state's (first) choice into rates.
fn scale_by_exit_rates(
    ar: &Archive<'_>,
    rt: NumType,
    markovian: &[bool],
    choice_start: &[u32],
    entry_start: &[u32],
    values: &mut [f64],
) -> crate::Result<()> {
    let n = markovian.len();
    let rates = ar
        .numbers("state-to-exit-rate.bin", n, rt)?
        .ok_or_else(|| {
            ar.err(
                "state-to-exit-rate.bin",
                "missing for a continuous-time model",
            )
        })?;
    for s in 0..n {
        if markovian[s] {
            let c = choice_start[s] as usize;
            if c == choice_start[s + 1] as usize {
                return Err(ar.err(
                    "state-to-choices.bin",
                    format!("Markovian state {s} has no choice"),
                ));
            }
            if !(rates[s].is_finite() && rates[s] > 0.0) {
                return Err(ar.err(
                    "state-to-exit-rate.bin",
                    format!(
                        "state {s}: expected a positive exit rate, found {}",
                        rates[s]
                    ),
                ));
            }
            let range = entry_start[c] as usize..entry_start[c + 1] as usize;
            check_markovian_branches(ar, s, &values[range.clone()])?;
            values[range.clone()]
                .iter_mut()
                .for_each(|v| *v *= rates[s]);
            if !values[range].iter().sum::<f64>().is_finite() {
                return Err(ar.err(
                    "state-to-exit-rate.bin",
                    format!("state {s}: its rates overflow (exit rate {})", rates[s]),
                ));
            }
        }
    }
    Ok(())
}

/// The branch values of Markovian state `s`'s choice are probabilities (in [0, 1], not
/// all 0): the exit rate times them gives the rates, whose sum is the exit rate the
/// writers store (a negative or zero sum would not read back).
fn check_markovian_branches(ar: &Archive<'_>, s: usize, probs: &[f64]) -> crate::Result<()> {
    if let Some(p) = probs.iter().find(|p| !(0.0..=1.0).contains(*p)) {
        return Err(ar.err(
            "branch-to-probability.bin",
            format!("Markovian state {s}: branch probability {p} is not in [0, 1]"),
        ));
    }
    if probs.iter().sum::<f64>() <= 0.0 {
        return Err(ar.err(
            "branch-to-probability.bin",
            format!("Markovian state {s}: its branch probabilities are all 0"),
        ));
    }
    Ok(())
}

/// The action name of each of the `k` choices (`None`: no name, or an empty one).
fn read_choice_labels(ar: &Archive<'_>, ts: &Json, k: usize) -> crate::Result<Vec<Option<String>>> {
    let n_actions = ts
        .get("#choice-actions")
        .and_then(Json::as_u64)
        .unwrap_or(0);
    // Action ids are u32 values: more actions cannot be referred to.
    let n_actions = usize::try_from(n_actions)
        .ok()
        .filter(|&a| a <= u32::MAX as usize)
        .ok_or_else(|| {
            ar.err(
                "index.json",
                format!("#choice-actions {n_actions}: expected at most 2^32 - 1"),
            )
        })?;
    let mut choice_label = vec![None; k];
    if n_actions == 0 {
        return Ok(choice_label);
    }
    let names = read_action_names(ar, n_actions)?;
    let ids: Vec<u32> = match ar.u32s("actions/choices/values.bin", k)? {
        Some(it) => it.collect(),
        None => vec![0; k],
    };
    for (c, &a) in ids.iter().enumerate() {
        if a as usize >= n_actions {
            return Err(ar.err(
                "actions/choices/values.bin",
                format!(
                    "choice {c} has action {a}, expected one below #choice-actions {n_actions}"
                ),
            ));
        }
        choice_label[c] = names
            .as_ref()
            .map(|v| v[a as usize].clone())
            .filter(|s| !s.is_empty());
    }
    Ok(choice_label)
}

/// The names of the `n_actions` actions, if the archive has them.
fn read_action_names(ar: &Archive<'_>, n_actions: usize) -> crate::Result<Option<Vec<String>>> {
    match (
        ar.get("actions/choices/string-mapping.bin"),
        ar.get("actions/choices/strings.bin"),
    ) {
        (Some(_), Some(strings)) => {
            let map = ar
                .csr(
                    "actions/choices/string-mapping.bin",
                    n_actions,
                    strings.len() as u64,
                )?
                .expect("present");
            let mut names = Vec::with_capacity(n_actions);
            for a in 0..n_actions {
                let bytes = &strings[map[a] as usize..map[a + 1] as usize];
                names.push(
                    std::str::from_utf8(bytes)
                        .map_err(|_| {
                            ar.err(
                                "actions/choices/strings.bin",
                                format!("action {a} is not UTF-8"),
                            )
                        })?
                        .to_string(),
                );
            }
            Ok(Some(names))
        }
        (None, None) => Ok(None),
        _ => Err(ar.err(
            "actions/choices/strings.bin",
            "string-mapping.bin and strings.bin must come together",
        )),
    }
}

/// The annotations: atomic propositions become labels, rewards reward models.
fn read_annotations(
    ar: &Archive<'_>,
    index: &Json,
    m: &mut ExplicitModel,
    (n, k, bn): (usize, usize, usize),
) -> crate::Result<()> {
    let empty = serde_json::Map::new();
    let annotations = index
        .get("annotations")
        .and_then(Json::as_object)
        .unwrap_or(&empty);
    for (group, map) in annotations {
        let Some(map) = map.as_object() else {
            return Err(ar.err(
                "index.json",
                format!("annotations.{group}: expected an object"),
            ));
        };
        for (id, ann) in map {
            let name = ann
                .get("alias")
                .and_then(Json::as_str)
                .unwrap_or(id)
                .to_string();
            let applies: Vec<&str> = ann
                .get("applies-to")
                .and_then(Json::as_array)
                .map(|a| a.iter().filter_map(Json::as_str).collect())
                .unwrap_or_default();
            let ty = ann.get("type").cloned().unwrap_or(Json::Null);
            match group.as_str() {
                "aps" => {
                    if applies != ["states"]
                        || ty.get("type").and_then(Json::as_str) != Some("bool")
                    {
                        return Err(ar.err(
                            "index.json",
                            format!("annotations.aps.{id}: expected a bool annotation of states"),
                        ));
                    }
                    let member = format!("annotations/aps/{id}/states/values.bin");
                    let bits = ar
                        .bits(&member, n)?
                        .ok_or_else(|| ar.err(&member, "missing"))?;
                    let states: Vec<u32> = (0..n as u32).filter(|s| bits[*s as usize]).collect();
                    m.labels.push((name, states));
                }
                "rewards" => {
                    let r = read_reward_annotation(ar, m, id, name, &applies, &ty, (n, k, bn))?;
                    m.rewards.push(r);
                }
                _ => {} // Other annotation groups carry nothing kobuchi reads.
            }
        }
    }
    Ok(())
}

/// Reward annotation `id` (on states, choices and/or branches) as a reward model.
fn read_reward_annotation(
    ar: &Archive<'_>,
    m: &ExplicitModel,
    id: &str,
    name: String,
    applies: &[&str],
    ty: &Json,
    (n, k, bn): (usize, usize, usize),
) -> crate::Result<RewardModel> {
    let nt = num_type(ar.file, &format!("annotations.rewards.{id}.type"), ty)?;
    let mut r = RewardModel {
        name,
        state: None,
        action: None,
    };
    for &what in applies {
        let member = format!("annotations/rewards/{id}/{what}/values.bin");
        match what {
            "states" => {
                r.state = Some(
                    ar.numbers(&member, n, nt)?
                        .ok_or_else(|| ar.err(&member, "missing"))?,
                )
            }
            "choices" => {
                let v = ar
                    .numbers(&member, k, nt)?
                    .ok_or_else(|| ar.err(&member, "missing"))?;
                let a = r.action.get_or_insert_with(|| vec![0.0; k]);
                a.iter_mut().zip(v).for_each(|(x, y)| *x += y);
            }
            "branches" => {
                // The expected branch reward becomes the choice's reward.
                let v = ar
                    .numbers(&member, bn, nt)?
                    .ok_or_else(|| ar.err(&member, "missing"))?;
                let a = r.action.get_or_insert_with(|| vec![0.0; k]);
                for (c, x) in a.iter_mut().enumerate() {
                    let es = m.entries(c);
                    let total: f64 = es.clone().map(|e| m.entry_value[e]).sum();
                    *x += es.map(|e| m.entry_value[e] / total * v[e]).sum::<f64>();
                }
            }
            _ => {
                return Err(ar.err(
                    "index.json",
                    format!("annotations.rewards.{id}: rewards on {what} are not supported"),
                ));
            }
        }
    }
    Ok(r)
}

/// A variable of a valuation class: its name, bit width, kind and offset.
#[derive(Debug)]
enum Slot {
    Pad(u32),
    Var {
        name: String,
        bits: u32,
        signed: bool,
        boolean: bool,
        offset: i64,
    },
}

/// The widest valuation row read (bits; padding included): 2^20 bits, far beyond any
/// real model's variables, small enough that no offset arithmetic can overflow.
const MAX_VALUATION_BITS: u32 = 1 << 20;

fn read_valuations(ar: &Archive<'_>, desc: &Json, n: usize) -> crate::Result<Valuations> {
    let ctx = "index.json";
    let classes = desc
        .get("classes")
        .and_then(Json::as_array)
        .ok_or_else(|| ar.err(ctx, "valuations.states: expected classes"))?;
    if classes.len() != 1 || ar.get("valuations/states/valuation-to-class.bin").is_some() {
        return Err(ar.err(
            ctx,
            "valuations.states: only one valuation class is supported",
        ));
    }
    let vars = classes[0]
        .get("variables")
        .and_then(Json::as_array)
        .ok_or_else(|| ar.err(ctx, "valuations.states.classes[0]: expected variables"))?;
    let mut slots = Vec::new();
    let mut width = 0u64;
    for v in vars {
        if let Some(p) = v.get("padding").and_then(Json::as_u64) {
            let bits = u32::try_from(p).ok().filter(|&b| b <= MAX_VALUATION_BITS);
            width = bits
                .and_then(|b| width.checked_add(u64::from(b)))
                .filter(|&w| w <= u64::from(MAX_VALUATION_BITS))
                .ok_or_else(|| {
                    ar.err(
                        ctx,
                        format!(
                            "padding of {p} bits: a valuation is at most {MAX_VALUATION_BITS} bits"
                        ),
                    )
                })?;
            slots.push(Slot::Pad(bits.expect("checked")));
            continue;
        }
        let name = v
            .get("name")
            .and_then(Json::as_str)
            .ok_or_else(|| ar.err(ctx, "a valuation variable without a name"))?;
        if v.get("is-optional").and_then(Json::as_bool) == Some(true) {
            return Err(ar.err(
                ctx,
                format!("variable {name}: optional variables are not supported"),
            ));
        }
        let ty = v.pointer("/type/type").and_then(Json::as_str).unwrap_or("");
        let (default, signed, boolean) =
            match ty {
                "bool" => (1, false, true),
                "int" => (64, true, false),
                "uint" => (64, false, false),
                _ => return Err(ar.err(
                    ctx,
                    format!(
                        "variable {name}: type {ty:?} is not supported (expected bool, int, uint)"
                    ),
                )),
            };
        let bits = v
            .pointer("/type/size")
            .and_then(Json::as_u64)
            .unwrap_or(default);
        if bits == 0 || bits > 64 {
            return Err(ar.err(
                ctx,
                format!("variable {name}: {bits} bits, expected 1 to 64"),
            ));
        }
        width += bits; // at most MAX_VALUATION_BITS + 64: no overflow
        if width > u64::from(MAX_VALUATION_BITS) {
            return Err(ar.err(
                ctx,
                format!("variable {name}: a valuation is at most {MAX_VALUATION_BITS} bits"),
            ));
        }
        slots.push(Slot::Var {
            name: name.to_string(),
            bits: bits as u32,
            signed,
            boolean,
            offset: v.get("offset").and_then(Json::as_i64).unwrap_or(0),
        });
    }
    if !width.is_multiple_of(8) {
        return Err(ar.err(
            ctx,
            format!("valuation class of {width} bits, expected a multiple of 8"),
        ));
    }
    let bytes = (width / 8) as usize;
    let member = "valuations/states/valuations.bin";
    let data = ar
        .sized(member, n, bytes)?
        .ok_or_else(|| ar.err(member, "missing"))?;
    let mut out = Valuations {
        variables: slots
            .iter()
            .filter_map(|s| match s {
                Slot::Var { name, .. } => Some(name.clone()),
                Slot::Pad(_) => None,
            })
            .collect(),
        values: Vec::with_capacity(n),
        ranges: Vec::new(),
    };
    for s in 0..n {
        let row = &data[s * bytes..(s + 1) * bytes];
        let mut pos = 0usize;
        let mut vals = Vec::with_capacity(out.variables.len());
        for slot in &slots {
            match slot {
                Slot::Pad(p) => pos += *p as usize,
                Slot::Var {
                    bits,
                    signed,
                    boolean,
                    offset,
                    ..
                } => {
                    let mut raw = 0u64;
                    for i in 0..*bits as usize {
                        let bit = pos + i;
                        raw |= u64::from(row[bit / 8] >> (bit % 8) & 1) << i;
                    }
                    pos += *bits as usize;
                    vals.push(if *boolean {
                        Value::Bool(raw != 0)
                    } else {
                        let v = if *signed && *bits < 64 && raw >> (bits - 1) & 1 == 1 {
                            (raw | (!0u64 << bits)) as i64
                        } else {
                            raw as i64
                        };
                        Value::Int(v.wrapping_add(*offset))
                    });
                }
            }
        }
        out.values.push(vals);
    }
    Ok(out)
}

/// Reads a UMB file.
pub fn read_umb_file(path: &Path) -> crate::Result<ExplicitModel> {
    let bytes = std::fs::read(path).map_err(|e| crate::Error::read(path, e))?;
    let mut m = read_umb(&path.display().to_string(), &bytes)?;
    if m.name.is_empty() {
        m.name = super::drn::model_name(path);
    }
    Ok(m)
}

/// Annotation identifiers must match `[0-9a-z_-]+`: `name` made so, and unique.
fn identifier(name: &str, used: &mut std::collections::HashSet<String>) -> String {
    let mut id: String = name
        .chars()
        .map(|c| match c {
            'a'..='z' | '0'..='9' | '_' | '-' => c,
            'A'..='Z' => c.to_ascii_lowercase(),
            _ => '_',
        })
        .collect();
    if id.is_empty() {
        id.push('_');
    }
    let base = id.clone();
    let mut i = 1;
    while !used.insert(id.clone()) {
        id = format!("{base}-{i}");
        i += 1;
    }
    id
}

fn le64(v: impl IntoIterator<Item = u64>) -> Vec<u8> {
    v.into_iter().flat_map(u64::to_le_bytes).collect()
}
fn f64s(v: impl IntoIterator<Item = f64>) -> Vec<u8> {
    v.into_iter().flat_map(f64::to_le_bytes).collect()
}
fn bitset(n: usize, f: impl Fn(usize) -> bool) -> Vec<u8> {
    let mut out = vec![0u8; n.div_ceil(64) * 8];
    for i in (0..n).filter(|i| f(*i)) {
        out[i / 8] |= 1 << (i % 8);
    }
    out
}

/// The UMB archive of `m` (an uncompressed tar; index.json first, members in a fixed
/// order, timestamps 0, so equal models give equal bytes).
pub fn to_umb(m: &ExplicitModel) -> crate::Result<Vec<u8>> {
    check_shape(m)?;
    let (time, players) = match m.model_type {
        ModelType::Dtmc => ("discrete", 0),
        ModelType::Mdp => ("discrete", 1),
        ModelType::Ctmc => ("stochastic", 0),
        ModelType::Ma => ("urgent-stochastic", 1),
    };
    if players == 0
        && let Some(s) = (0..m.num_states).find(|s| m.choices(*s).len() != 1)
    {
        return Err(crate::Error::Input(format!(
            "state {s} of a Markov chain has {} choices, UMB needs exactly 1",
            m.choices(s).len()
        )));
    }
    let n = m.num_states as usize;
    let mut files = transition_files(m, n, players > 0);
    let num_actions = action_files(m, &mut files);
    let annotations = annotation_files(m, n, &mut files);
    let continuous = matches!(m.model_type, ModelType::Ctmc | ModelType::Ma);
    let mut ts = json!({
        "time": time,
        "#players": players,
        "#states": m.num_states,
        "#initial-states": m.initial.len(),
        "#choices": m.num_choices(),
        "#choice-actions": num_actions,
        "#branches": m.num_transitions(),
        "#branch-actions": 0,
        "#observations": 0,
        "branch-probability-type": {"type": "double", "size": 64},
    });
    if continuous {
        ts["exit-rate-type"] = json!({"type": "double", "size": 64});
    }
    let mut index = json!({
        "format-version": 1,
        "format-revision": 0,
        "model-data": {"name": m.name},
        "file-data": {"tool": "kobuchi", "tool-version": env!("CARGO_PKG_VERSION")},
        "transition-system": ts,
    });
    if !annotations.is_empty() {
        index["annotations"] = Json::Object(annotations);
    }
    if let Some(v) = &m.valuations
        && !v.variables.is_empty()
    {
        let (desc, data) = write_valuations(v);
        index["valuations"] = json!({"states": {"unique": false, "classes": [desc]}});
        files.push(("valuations/states/valuations.bin".into(), data));
    }
    tar_archive(&index, &files)
}

/// The members of the transition system: choice offsets (with `choices`), initial
/// states, Markovian states and exit rates (continuous time), branches, targets and
/// probabilities (rates divided by the exit rate), for `n` states.
fn transition_files(m: &ExplicitModel, n: usize, choices: bool) -> Vec<(String, Vec<u8>)> {
    let mut files: Vec<(String, Vec<u8>)> = Vec::new();
    if choices {
        files.push((
            "state-to-choices.bin".into(),
            le64(m.choice_start.iter().map(|x| *x as u64)),
        ));
    }
    files.push((
        "state-is-initial.bin".into(),
        bitset(n, |s| m.initial.binary_search(&(s as u32)).is_ok()),
    ));
    if m.model_type == ModelType::Ma {
        files.push((
            "state-is-markovian.bin".into(),
            bitset(n, |s| m.is_markovian(s as u32)),
        ));
    }
    if matches!(m.model_type, ModelType::Ctmc | ModelType::Ma) {
        files.push((
            "state-to-exit-rate.bin".into(),
            f64s((0..m.num_states).map(|s| exit_rate(m, s))),
        ));
    }
    files.push((
        "choice-to-branches.bin".into(),
        le64(m.entry_start.iter().map(|x| *x as u64)),
    ));
    files.push((
        "branch-to-target.bin".into(),
        le64(m.entry_target.iter().map(|x| *x as u64)),
    ));
    let mut probs = Vec::with_capacity(m.num_transitions());
    for s in 0..m.num_states {
        for c in m.choices(s) {
            let scale = if is_rate_choice(m, s, c) {
                exit_rate(m, s)
            } else {
                1.0
            };
            probs.extend(m.entries(c).map(|e| m.entry_value[e] / scale));
        }
    }
    files.push(("branch-to-probability.bin".into(), f64s(probs)));
    files
}

/// The choice actions' members, when a choice has a label: the distinct labels in order
/// of appearance ("" for none). Returns their number (0 without labels).
fn action_files(m: &ExplicitModel, files: &mut Vec<(String, Vec<u8>)>) -> usize {
    if !m.choice_label.iter().any(Option::is_some) {
        return 0;
    }
    let mut actions: Vec<&str> = Vec::new();
    let mut ids = Vec::with_capacity(m.num_choices());
    for l in &m.choice_label {
        let l = l.as_deref().unwrap_or("");
        let i = actions.iter().position(|a| *a == l).unwrap_or_else(|| {
            actions.push(l);
            actions.len() - 1
        });
        ids.push(i as u32);
    }
    files.push((
        "actions/choices/values.bin".into(),
        ids.iter().flat_map(|i| i.to_le_bytes()).collect(),
    ));
    let mut offsets = vec![0u64];
    let mut strings = Vec::new();
    for a in &actions {
        strings.extend_from_slice(a.as_bytes());
        offsets.push(strings.len() as u64);
    }
    files.push(("actions/choices/string-mapping.bin".into(), le64(offsets)));
    files.push(("actions/choices/strings.bin".into(), strings));
    actions.len()
}

/// Archive members: (path, bytes).
type Members = Vec<(String, Vec<u8>)>;

/// The members of the labels (`aps`) and reward structures (`rewards`, a structure
/// without values being 0 on states), with their entries of the index's annotations.
fn annotation_files(
    m: &ExplicitModel,
    n: usize,
    files: &mut Vec<(String, Vec<u8>)>,
) -> serde_json::Map<String, Json> {
    let mut annotations = serde_json::Map::new();
    let mut used = std::collections::HashSet::new();
    let mut aps = serde_json::Map::new();
    // Members in the order of their ids, as index.json lists them and the reader reads
    // them: the same labels in another order make the same archive.
    let mut by_id: Vec<(String, (String, Vec<u8>))> = Vec::new();
    for (name, states) in &m.labels {
        let id = identifier(name, &mut used);
        let set: std::collections::HashSet<u32> = states.iter().copied().collect();
        by_id.push((
            id.clone(),
            (
                format!("annotations/aps/{id}/states/values.bin"),
                bitset(n, |s| set.contains(&(s as u32))),
            ),
        ));
        aps.insert(
            id,
            json!({"alias": name, "applies-to": ["states"], "type": {"type": "bool", "size": 1}}),
        );
    }
    by_id.sort_by(|a, b| a.0.cmp(&b.0));
    files.extend(by_id.drain(..).map(|(_, f)| f));
    if !aps.is_empty() {
        annotations.insert("aps".into(), Json::Object(aps));
    }
    let mut used = std::collections::HashSet::new();
    let mut rewards = serde_json::Map::new();
    // Per reward structure: its id and its members.
    let mut reward_files: Vec<(String, Members)> = Vec::new();
    for r in &m.rewards {
        let id = identifier(&r.name, &mut used);
        let mut files = Vec::new();
        let mut applies = Vec::new();
        let state = match (&r.state, &r.action) {
            (None, None) => Some(vec![0.0; n]),
            (s, _) => s.clone(),
        };
        if let Some(v) = state {
            files.push((
                format!("annotations/rewards/{id}/states/values.bin"),
                f64s(v),
            ));
            applies.push("states");
        }
        if let Some(v) = &r.action {
            files.push((
                format!("annotations/rewards/{id}/choices/values.bin"),
                f64s(v.iter().copied()),
            ));
            applies.push("choices");
        }
        rewards.insert(
            id.clone(),
            json!({"alias": r.name, "applies-to": applies, "type": {"type": "double", "size": 64}}),
        );
        reward_files.push((id, files));
    }
    reward_files.sort_by(|a, b| a.0.cmp(&b.0));
    files.extend(reward_files.into_iter().flat_map(|(_, f)| f));
    if !rewards.is_empty() {
        annotations.insert("rewards".into(), Json::Object(rewards));
    }
    annotations
}

/// The tar archive of `index` (as index.json, first) and `files`, in order.
fn tar_archive(index: &Json, files: &[(String, Vec<u8>)]) -> crate::Result<Vec<u8>> {
    let mut builder = tar::Builder::new(Vec::new());
    let index_text =
        serde_json::to_vec_pretty(index).map_err(|e| crate::Error::Failed(e.to_string()))?;
    let add = |b: &mut tar::Builder<Vec<u8>>, path: &str, data: &[u8]| -> crate::Result<()> {
        let mut h = tar::Header::new_ustar();
        h.set_size(data.len() as u64);
        h.set_mode(0o644);
        h.set_mtime(0);
        h.set_entry_type(tar::EntryType::Regular);
        b.append_data(&mut h, path, data)
            .map_err(|e| crate::Error::Failed(format!("tar: {path}: {e}")))
    };
    add(&mut builder, "index.json", &index_text)?;
    for (path, data) in files {
        add(&mut builder, path, data)?;
    }
    builder
        .into_inner()
        .map_err(|e| crate::Error::Failed(format!("tar: {e}")))
}

/// The valuation class of `v` (bool: 1 bit; int: the fewest bits above its least value,
/// as `uint` with an offset) and the packed valuations.
fn write_valuations(v: &Valuations) -> (Json, Vec<u8>) {
    let mut vars = Vec::new();
    let mut layout = Vec::new(); // (bits, offset, boolean)
    for (i, name) in v.variables.iter().enumerate() {
        let col = v.values.iter().map(|row| row[i]);
        let boolean = v
            .values
            .first()
            .is_some_and(|row| matches!(row[i], Value::Bool(_)))
            && col.clone().all(|x| matches!(x, Value::Bool(_)));
        if boolean {
            vars.push(json!({"name": name, "type": {"type": "bool", "size": 1}}));
            layout.push((1u32, 0i64, true));
            continue;
        }
        let ints: Vec<i64> = col
            .map(|x| match x {
                Value::Int(i) => i,
                Value::Bool(b) => i64::from(b),
            })
            .collect();
        let lo = ints.iter().copied().min().unwrap_or(0);
        let hi = ints.iter().copied().max().unwrap_or(0);
        let span = hi.wrapping_sub(lo) as u64;
        let bits = (64 - span.leading_zeros()).max(1);
        vars.push(json!({"name": name, "type": {"type": "uint", "size": bits}, "offset": lo, "lower": lo, "upper": hi}));
        layout.push((bits, lo, false));
    }
    let width: u32 = layout.iter().map(|l| l.0).sum();
    let pad = (8 - width % 8) % 8;
    if pad > 0 {
        vars.push(json!({"padding": pad}));
    }
    let bytes = ((width + pad) / 8) as usize;
    let mut data = vec![0u8; bytes * v.values.len()];
    for (s, row) in v.values.iter().enumerate() {
        let out = &mut data[s * bytes..(s + 1) * bytes];
        let mut pos = 0usize;
        for (x, &(bits, lo, _)) in row.iter().zip(&layout) {
            let raw = match x {
                Value::Int(i) => i.wrapping_sub(lo) as u64,
                Value::Bool(b) => u64::from(*b),
            };
            for i in 0..bits as usize {
                if raw >> i & 1 == 1 {
                    out[(pos + i) / 8] |= 1 << ((pos + i) % 8);
                }
            }
            pos += bits as usize;
        }
    }
    (json!({"variables": vars}), data)
}
