mod nba_support;
#[test]
fn dump() {
    let Ok(t) = std::env::var("FORMULA") else {
        return;
    };
    let f = nba_support::read_spot(&t);
    let t0 = std::time::Instant::now();
    let b = kobuchi::automata::ltl2nba::translate_negation(&f);
    eprintln!("time {:?} states {}", t0.elapsed(), b.num_states());
    if std::env::var("HOA").is_ok() {
        println!("{}", kobuchi::export::hoa::nba_to_hoa(&b, &t));
    }
}
