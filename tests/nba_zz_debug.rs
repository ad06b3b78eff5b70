mod nba_support;
#[test]
fn dump() {
    let Ok(t) = std::env::var("FORMULA") else {
        return;
    };
    let f = nba_support::read_spot(&t);
    let b = kobuchi::automata::ltl2nba::translate_negation(&f);
    println!("{}", kobuchi::export::hoa::nba_to_hoa(&b, &t));
}
