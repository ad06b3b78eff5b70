//! Structure-aware UMB inputs: an archive kobuchi's writer made (a DTMC, an MDP with
//! actions and valuations, a CTMC with rewards), its index.json fields set to fuzzed
//! values (boundary numbers above all) and its arrays cut, grown or dropped, packed
//! again as a valid tar. Byte fuzzing rarely gets past the tar and JSON layers.

use arbitrary::Unstructured;
use serde_json::{Value, json};
use std::sync::OnceLock;

/// An archive's members: (path, bytes).
type Members = Vec<(String, Vec<u8>)>;

const MODELS: &[&str] = &[
    "dtmc\nmodule M\n  s : [0..2] init 0;\n  [] s<2 -> 0.5:(s'=s+1) + 0.5:(s'=0);\n  [] s=2 -> (s'=2);\nendmodule\nlabel \"goal\" = s=2;\n",
    "mdp\nmodule M\n  x : bool init false;\n  y : [-3..3] init 0;\n  [go] !x -> 0.5:(x'=true) + 0.5:(y'=-2);\n  [stay] true -> (x'=x);\nendmodule\nrewards \"r\"\n  [go] true : 2;\n  x : 1;\nendrewards\n",
    "ctmc\nmodule M\n  n : [0..3] init 0;\n  [] n<3 -> 2.5:(n'=n+1);\n  [] n>0 -> 1:(n'=n-1);\nendmodule\nrewards \"t\"\n  true : 1;\nendrewards\nlabel \"full\" = n=3;\n",
];

/// The writer's archives of [`MODELS`], as members.
fn bases() -> &'static Vec<Members> {
    static B: OnceLock<Vec<Members>> = OnceLock::new();
    B.get_or_init(|| {
        MODELS
            .iter()
            .map(|t| {
                let b = kobuchi::prism::build_str("m.prism", t, &[], &Default::default())
                    .expect("builds");
                members(&kobuchi::formats::umb::to_umb(&b.model).expect("writes"))
            })
            .collect()
    })
}

/// The members of a tar archive (empty if it is not one).
pub fn members(bytes: &[u8]) -> Vec<(String, Vec<u8>)> {
    let mut out = Vec::new();
    let mut ar = tar::Archive::new(bytes);
    let Ok(entries) = ar.entries() else {
        return out;
    };
    for e in entries {
        let Ok(mut e) = e else { break };
        let name = e
            .path()
            .map(|p| p.to_string_lossy().into_owned())
            .unwrap_or_default();
        let mut data = Vec::new();
        if std::io::Read::read_to_end(&mut e, &mut data).is_err() {
            break;
        }
        out.push((name, data));
    }
    out
}

/// A tar of `members`.
pub fn tar_of(members: &[(String, Vec<u8>)]) -> Vec<u8> {
    let mut b = tar::Builder::new(Vec::new());
    for (name, data) in members {
        let mut h = tar::Header::new_ustar();
        h.set_size(data.len() as u64);
        h.set_mode(0o644);
        h.set_cksum();
        if b.append_data(&mut h, name, data.as_slice()).is_err() {
            continue;
        }
    }
    b.into_inner().unwrap_or_default()
}

/// Numbers at the edges of every size and width check.
const BOUNDARY: &[u64] = &[
    0,
    1,
    2,
    3,
    7,
    8,
    63,
    64,
    65,
    128,
    255,
    256,
    (1 << 31) - 1,
    1 << 31,
    (1 << 32) - 1,
    1 << 32,
    (1 << 32) + 1,
    1 << 53,
    (1 << 63) - 1,
    1 << 63,
    u64::MAX - 1,
    u64::MAX,
];

/// The index.json fields the reader looks at.
const FIELDS: &[&str] = &[
    "/transition-system/#states",
    "/transition-system/#choices",
    "/transition-system/#branches",
    "/transition-system/#initial-states",
    "/transition-system/#choice-actions",
    "/transition-system/#players",
    "/transition-system/#observations",
    "/transition-system/time",
    "/transition-system/branch-probability-type/type",
    "/transition-system/branch-probability-type/size",
    "/transition-system/exit-rate-type",
    "/format-version",
    "/valuations/states/classes/0/variables/0/padding",
    "/valuations/states/classes/0/variables/0/type/size",
    "/valuations/states/classes/0/variables/1/type/size",
    "/valuations/states/classes/0/variables/1/offset",
    "/valuations/states/classes/0/variables/2/padding",
    "/valuations/states/classes",
    "/annotations/aps",
    "/annotations/rewards",
];

fn value(u: &mut Unstructured<'_>) -> arbitrary::Result<Value> {
    Ok(match u.int_in_range(0..=7u8)? {
        0..=3 => json!(*u.choose(BOUNDARY)?),
        4 => json!(u.arbitrary::<u64>()?),
        5 => json!(-(u.int_in_range(1..=i64::MAX)?)),
        6 => json!(*u.choose(&[
            "discrete",
            "stochastic",
            "urgent-stochastic",
            "double",
            "rational",
            ""
        ])?),
        _ => json!(null),
    })
}

/// Sets the field at JSON pointer `path`, creating objects on the way.
fn set(index: &mut Value, path: &str, v: Value) {
    let mut cur = index;
    let parts: Vec<&str> = path.split('/').skip(1).collect();
    for (i, p) in parts.iter().enumerate() {
        let last = i + 1 == parts.len();
        cur = match cur {
            Value::Object(m) => {
                if last {
                    m.insert(p.to_string(), v);
                    return;
                }
                m.entry(p.to_string()).or_insert(json!({}))
            }
            Value::Array(a) => match p.parse::<usize>() {
                Ok(k) if k < a.len() => {
                    if last {
                        a[k] = v;
                        return;
                    }
                    &mut a[k]
                }
                _ => return,
            },
            _ => return,
        };
    }
}

/// The fuzzed archive.
pub fn archive(u: &mut Unstructured<'_>) -> arbitrary::Result<Vec<u8>> {
    let mut m = u.choose(bases())?.clone();
    for _ in 0..u.int_in_range(0..=4usize)? {
        let at = u.choose_index(m.len())?;
        match u.int_in_range(0..=5u8)? {
            // An index.json field.
            0..=2 => {
                if let Some((_, idx)) = m.iter_mut().find(|(n, _)| n == "index.json")
                    && let Ok(mut index) = serde_json::from_slice::<Value>(idx)
                {
                    let path = *u.choose(FIELDS)?;
                    set(&mut index, path, value(u)?);
                    *idx = serde_json::to_vec(&index).unwrap_or_default();
                }
            }
            // An array cut or grown by a few values.
            3 => {
                let data = &mut m[at].1;
                let by = u.int_in_range(1..=17usize)?;
                if u.arbitrary()? {
                    data.truncate(data.len().saturating_sub(by));
                } else {
                    data.extend(std::iter::repeat_n(0xff, by));
                }
            }
            // Bytes of an array overwritten.
            4 => {
                let data = &mut m[at].1;
                if !data.is_empty() {
                    let i = u.choose_index(data.len())?;
                    data[i] = u.arbitrary()?;
                }
            }
            // A member dropped.
            _ => {
                m.remove(at);
            }
        }
    }
    Ok(tar_of(&m))
}
