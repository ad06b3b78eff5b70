//! Prints the text a structure-aware target makes of an input file, for triaging a
//! finding: `cargo run --release --example decode -- prism_structured|toml_structured|hoa_structured FILE`.

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let (Some(target), Some(file)) = (args.get(1), args.get(2)) else {
        eprintln!("usage: decode prism_structured|toml_structured|hoa_structured FILE");
        std::process::exit(2);
    };
    let bytes = std::fs::read(file).unwrap_or_else(|e| {
        eprintln!("{file}: {e}");
        std::process::exit(2)
    });
    let mut u = arbitrary::Unstructured::new(&bytes);
    let text = match target.as_str() {
        "prism_structured" => kobuchi_fuzz::prism_program::program(&mut u),
        "toml_structured" => kobuchi_fuzz::toml_text::model(&mut u),
        "hoa_structured" => kobuchi_fuzz::hoa_text(&mut u),
        _ => {
            eprintln!("no decoder for {target}");
            std::process::exit(2)
        }
    };
    match text {
        Ok(t) => print!("{t}"),
        Err(e) => {
            eprintln!("{file}: the input decodes to nothing ({e})");
            std::process::exit(1)
        }
    }
}
