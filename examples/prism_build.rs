//! The PRISM build alone as a whole process, for `benches/prism_storm.py`: `cargo run
//! --release --example prism_build -- FILE [CONSTS]` loads FILE as `kobuchi check` and
//! `export` do (`prism::load`: valuations, labels, rewards) and prints one line: states,
//! transitions and the build's wall time in seconds (the process's CPU time and peak
//! memory are the caller's to take, e.g. with `/usr/bin/time`).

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
    let built = match kobuchi::prism::load(Path::new(file), &consts) {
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
