//! Runs one input through one target body (release build, no sanitizer) and prints the
//! time it took, for triaging a libFuzzer finding: is a timeout slow here too, does a
//! crash reproduce. `cargo run --release --example run_one -- TARGET FILE...`

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some((target, files)) = args.split_first() else {
        eprintln!("usage: run_one TARGET FILE...");
        std::process::exit(2);
    };
    let Some(&(_, body)) = kobuchi_fuzz::TARGETS.iter().find(|(n, _)| n == target) else {
        eprintln!("unknown target {target}");
        std::process::exit(2);
    };
    for f in files {
        let bytes = std::fs::read(f).unwrap_or_else(|e| {
            eprintln!("{f}: {e}");
            std::process::exit(2)
        });
        let t0 = std::time::Instant::now();
        body(&bytes);
        println!("{target} {f}: {:.3} s", t0.elapsed().as_secs_f64());
    }
}
