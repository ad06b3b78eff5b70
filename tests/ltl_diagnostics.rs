//! Pins the rendered diagnostic of every bad input in `formulas/bad/` (one per file)
//! in insta snapshots under `golden/errors/`. The source name is the path relative to
//! the crate root, as the CLI would print it.

use kobuchi::ltl::parse::parse_named;
use std::path::Path;

#[test]
fn bad_formulas_render_pinned_diagnostics() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files: Vec<_> = std::fs::read_dir(root.join("formulas/bad"))
        .expect("formulas/bad exists")
        .map(|e| e.expect("readable entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "ltl"))
        .collect();
    files.sort();
    assert!(files.len() >= 12, "only {} bad inputs", files.len());
    let mut settings = insta::Settings::clone_current();
    settings.set_snapshot_path(root.join("golden/errors"));
    settings.set_prepend_module_to_snapshot(false);
    settings.bind(|| {
        for path in &files {
            let text = std::fs::read_to_string(path).expect("readable file");
            let name = format!(
                "formulas/bad/{}",
                path.file_name()
                    .and_then(|n| n.to_str())
                    .expect("utf-8 name")
            );
            let stem = path
                .file_stem()
                .and_then(|n| n.to_str())
                .expect("utf-8 stem");
            match parse_named(&name, &text) {
                Ok(f) => panic!("{name} parsed as {f}, but it is a bad input"),
                Err(d) => insta::assert_snapshot!(stem, d.to_string()),
            }
        }
    });
}
