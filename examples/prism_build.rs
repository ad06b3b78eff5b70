//! The PRISM build alone as a whole process, for `benches/prism_storm.py`: `cargo run
//! --release --example prism_build -- FILE [CONSTS]` loads FILE as `kobuchi check` and
//! `export` do (`prism::load`: valuations, labels, rewards) and prints one line: states,
//! transitions and the build's wall time in seconds (the process's CPU time and peak
//! memory are the caller's to take, e.g. with `/usr/bin/time`). `--no-valuations` as a
//! third argument builds without the state valuations (what they cost).

use std::path::Path;
use std::time::Instant;

fn main() {
    let a: Vec<String> = std::env::args().skip(1).collect();
    let Some(file) = a.first() else {
        eprintln!("usage: prism_build FILE [NAME=VALUE,...]");
        std::process::exit(2);
    };
    let consts = match kobuchi::prism::parse_consts(a.get(1).map_or("", String::as_str)) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(2);
        }
    };
    let t0 = Instant::now();
    let built = if a.get(2).is_some_and(|x| x == "--no-valuations") {
        let opts = kobuchi::prism::BuildOptions {
            valuations: false,
            ..kobuchi::prism::BuildOptions::default()
        };
        std::fs::read_to_string(file)
            .map_err(|e| e.to_string())
            .and_then(|text| {
                kobuchi::prism::build_str(file, &text, &consts, &opts).map_err(|e| e.to_string())
            })
    } else {
        kobuchi::prism::load(Path::new(file), &consts).map_err(|e| e.to_string())
    };
    let built = match built {
        Ok(b) => b,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(2);
        }
    };
    let dt = t0.elapsed().as_secs_f64();
    println!(
        "states {} transitions {} build {dt:.3}",
        built.model.num_states,
        built.model.num_transitions()
    );
}
