//! Writes the seed corpora under fuzz/corpus/<target>/ from the repository's inputs
//! (formulas/, models/ and their bad folders, policies/bad, the HOA files, the
//! regression reproducers) and kobuchi's own writers (every model as DRN, UMB and
//! PRISM explicit files). Run from fuzz/: `cargo run --release --example seeds`. Files
//! over 64 KB are left out (the corpora stay small; libFuzzer's -max_len is 64 KB).

use kobuchi::formats::explicit::to_explicit;
use kobuchi::smdp::explicit::ExplicitModel;
use std::fs;
use std::path::{Path, PathBuf};

const MAX: usize = 64 * 1024;

struct Seeds {
    root: PathBuf,
    written: usize,
}

impl Seeds {
    fn put(&mut self, target: &str, name: &str, bytes: &[u8]) {
        if bytes.is_empty() || bytes.len() > MAX {
            return;
        }
        let dir = self.root.join("corpus").join(target);
        fs::create_dir_all(&dir).expect("corpus folder");
        let name: String = name
            .chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() || c == '.' || c == '_' {
                    c
                } else {
                    '_'
                }
            })
            .collect();
        fs::write(dir.join(name), bytes).expect("seed written");
        self.written += 1;
    }
    fn files(&mut self, target: &str, dir: &Path, ext: &[&str]) {
        let Ok(rd) = fs::read_dir(dir) else { return };
        let mut paths: Vec<PathBuf> = rd.filter_map(|e| e.ok().map(|e| e.path())).collect();
        paths.sort();
        for p in paths {
            let e = p.extension().and_then(|e| e.to_str()).unwrap_or("");
            // A seed must run within the campaign's 1 s per-input timeout under ASan;
            // robot100's 10 000-state round trip does not (libFuzzer stops on it).
            let too_slow = p.file_name().is_some_and(|n| n == "robot100.toml");
            if p.is_file() && ext.contains(&e) && !too_slow {
                let bytes = fs::read(&p).expect("readable");
                let name = p.file_name().unwrap().to_string_lossy().into_owned();
                self.put(target, &name, &bytes);
            }
        }
    }
    /// The model through every writer.
    fn model(&mut self, name: &str, m: &ExplicitModel) {
        if let Ok(d) = kobuchi::formats::drn::to_drn(m) {
            self.put("drn", &format!("{name}.drn"), d.as_bytes());
        }
        if let Ok(u) = kobuchi::formats::umb::to_umb(m) {
            self.put("umb", &format!("{name}.umb"), &u);
        }
        if let Ok(files) = to_explicit(m) {
            let part = |ext: &str| {
                files
                    .iter()
                    .find(|(e, _)| e == ext || e.ends_with(&format!(".{ext}")))
                    .map_or("", |(_, t)| t.as_str())
            };
            let ctmc = m.model_type == kobuchi::smdp::explicit::ModelType::Ctmc;
            let mut bytes = vec![u8::from(ctmc)];
            bytes.extend(
                [
                    part("tra"),
                    part("lab"),
                    part("sta"),
                    part("srew"),
                    part("trew"),
                ]
                .join("\0")
                .bytes(),
            );
            self.put("explicit", &format!("{name}.explicit"), &bytes);
        }
    }
}

/// The example files of the stormpy wheel (`stormpy/examples/files/` in the oracle venv
/// `../.venv`, or the folder `STORMPY_EXAMPLES` names): PRISM programs, DRN files and
/// PRISM explicit `.tra`/`.lab` pairs as seeds, and the PRISM programs kobuchi builds
/// without constants through its writers. Nothing when the venv is absent. These seeds
/// are not committed (they are Storm's files, under Storm's licence): a campaign
/// regenerates them locally.
fn stormpy_examples(s: &mut Seeds, models: &mut Vec<(String, ExplicitModel)>) {
    let dir = std::env::var_os("STORMPY_EXAMPLES")
        .map(PathBuf::from)
        .or_else(|| {
            let lib = s.root.parent()?.join(".venv/lib");
            fs::read_dir(lib).ok()?.flatten().find_map(|e| {
                let d = e.path().join("site-packages/stormpy/examples/files");
                d.is_dir().then_some(d)
            })
        });
    let Some(dir) = dir else { return };
    let Ok(kinds) = fs::read_dir(&dir) else {
        return;
    };
    let mut kinds: Vec<PathBuf> = kinds.flatten().map(|e| e.path()).collect();
    kinds.sort();
    for kind in kinds {
        let stem = kind.file_name().unwrap().to_string_lossy().into_owned();
        s.files("prism", &kind, &["prism", "nm", "sm", "ma", "pm"]);
        s.files("drn", &kind, &["drn"]);
        let Ok(rd) = fs::read_dir(&kind) else {
            continue;
        };
        let mut paths: Vec<PathBuf> = rd.flatten().map(|e| e.path()).collect();
        paths.sort();
        for p in paths {
            let ext = p.extension().and_then(|e| e.to_str()).unwrap_or("");
            if ext == "tra" {
                let lab = fs::read_to_string(p.with_extension("lab")).unwrap_or_default();
                let mut bytes = vec![u8::from(stem == "ctmc")];
                bytes.extend(fs::read(&p).unwrap_or_default());
                bytes.push(0);
                bytes.extend(lab.bytes());
                let name = format!(
                    "stormpy_{stem}_{}",
                    p.file_name().unwrap().to_string_lossy()
                );
                s.put("explicit", &name, &bytes);
            }
            if ["prism", "nm", "sm", "ma", "pm"].contains(&ext)
                && fs::metadata(&p).is_ok_and(|m| m.len() < 16 * 1024)
                && let Ok(b) = kobuchi::prism::load(&p, &[])
                && b.model.num_states <= 2_000
            {
                let name = p.file_stem().unwrap().to_string_lossy();
                models.push((format!("stormpy_{stem}_{name}"), b.model));
            }
        }
    }
}

fn main() {
    let fuzz = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let repo = fuzz.parent().expect("the repository").to_path_buf();
    let mut s = Seeds {
        root: fuzz.clone(),
        written: 0,
    };
    // LTL: one formula per seed.
    for f in [
        "formulas/base.ltl",
        "formulas/paper.ltl",
        "formulas/regressions.ltl",
    ] {
        let text = fs::read_to_string(repo.join(f)).unwrap_or_default();
        for (i, l) in text
            .lines()
            .filter(|l| !l.trim().is_empty() && !l.starts_with('#'))
            .enumerate()
            .take(60)
        {
            s.put(
                "ltl",
                &format!(
                    "{}_{i}",
                    Path::new(f).file_stem().unwrap().to_string_lossy()
                ),
                l.as_bytes(),
            );
            if l.len() <= 64 {
                let mut d = vec![(i % 4) as u8];
                d.extend(l.bytes());
                s.put(
                    "det",
                    &format!(
                        "{}_{i}",
                        Path::new(f).file_stem().unwrap().to_string_lossy()
                    ),
                    &d,
                );
            }
        }
    }
    s.files("ltl", &repo.join("formulas/bad"), &["ltl"]);
    for (i, phi) in [
        "G F p0",
        "F G p1",
        "G (p0 -> F p1)",
        "p0 U p1",
        "G !p0 & F p1",
        "X X p0 | G F p1",
    ]
    .iter()
    .enumerate()
    {
        s.put(
            "invariant",
            &format!("phi_{i}"),
            format!("{phi}\nseed{i}").as_bytes(),
        );
    }
    // TOML models.
    s.files("toml_model", &repo.join("models"), &["toml"]);
    s.files("toml_model", &repo.join("models/bad"), &["toml"]);
    // PRISM.
    s.files(
        "prism",
        &repo.join("models/prism"),
        &["prism", "nm", "sm", "ma", "pm"],
    );
    s.files(
        "prism",
        &repo.join("models/prism/bad"),
        &["prism", "nm", "sm", "ma", "pm"],
    );
    // HOA.
    s.files("hoa", &repo.join("formulas/hoa"), &["hoa"]);
    s.files("hoa", &repo.join("formulas/bad_hoa"), &["hoa"]);
    // Bad exchange files.
    s.files("drn", &repo.join("models/bad_formats"), &["drn"]);
    s.files("umb", &repo.join("models/bad_formats"), &["umb"]);
    let bad = repo.join("models/bad_formats");
    if let Ok(rd) = fs::read_dir(&bad) {
        for e in rd.flatten() {
            let p = e.path();
            if p.extension().and_then(|e| e.to_str()) == Some("tra") {
                let mut bytes = vec![0u8];
                bytes.extend(fs::read(&p).unwrap_or_default());
                s.put(
                    "explicit",
                    &p.file_name().unwrap().to_string_lossy(),
                    &bytes,
                );
            }
        }
    }
    // Policies: the bad ones, one byte for the format in front.
    if let Ok(rd) = fs::read_dir(repo.join("policies/bad")) {
        let mut paths: Vec<PathBuf> = rd.flatten().map(|e| e.path()).collect();
        paths.sort();
        for p in paths {
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            let fmt = if name.ends_with(".csv") {
                1
            } else if name.starts_with("storm-") {
                2
            } else if name.ends_with(".strat") {
                3
            } else {
                0
            };
            let mut bytes = vec![fmt];
            bytes.extend(fs::read(&p).unwrap_or_default());
            s.put("policy", &name, &bytes);
        }
    }
    // A CSV and a JSON policy of robot5 from its states and actions.
    let robot = kobuchi::smdp::grid::robot(5);
    let mut csv = vec![1u8];
    for (i, st) in robot.states.iter().enumerate() {
        let a = &robot.actions[robot.choices[i][0].action.0 as usize];
        csv.extend(format!("\"{st}\",{a}\n").bytes());
    }
    s.put("policy", "robot5_first_action.csv", &csv);
    // Every model through kobuchi's writers.
    let mut models: Vec<(String, ExplicitModel)> = Vec::new();
    if let Ok(rd) = fs::read_dir(repo.join("models")) {
        let mut paths: Vec<PathBuf> = rd.flatten().map(|e| e.path()).collect();
        paths.sort();
        for p in paths {
            if p.extension().and_then(|e| e.to_str()) == Some("toml")
                && let Ok(m) = kobuchi::smdp::parse::load(&p)
            {
                let stem = p.file_stem().unwrap().to_string_lossy().into_owned();
                models.push((stem, kobuchi::export::mdp::smdp_to_explicit(&m)));
            }
        }
    }
    if let Ok(rd) = fs::read_dir(repo.join("models/prism")) {
        let mut paths: Vec<PathBuf> = rd.flatten().map(|e| e.path()).collect();
        paths.sort();
        for p in paths {
            if p.is_file()
                && let Ok(b) = kobuchi::prism::load(&p, &[])
            {
                let stem = p.file_stem().unwrap().to_string_lossy().into_owned();
                models.push((format!("prism_{stem}"), b.model));
            }
        }
    }
    stormpy_examples(&mut s, &mut models);
    for (name, m) in &models {
        s.model(name, m);
    }
    // umb_structured and hoa_structured start from a few byte strings.
    for i in 0..8u8 {
        let bytes: Vec<u8> = (0..64u32)
            .map(|j| (j as u8).wrapping_mul(31).wrapping_add(i * 17))
            .collect();
        s.put("umb_structured", &format!("start_{i}"), &bytes);
        s.put("hoa_structured", &format!("start_{i}"), &bytes);
        s.put("prism_structured", &format!("start_{i}"), &bytes);
        s.put("toml_structured", &format!("start_{i}"), &bytes);
    }
    println!(
        "{} seeds written under {}",
        s.written,
        fuzz.join("corpus").display()
    );
}
