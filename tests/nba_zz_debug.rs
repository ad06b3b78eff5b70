mod nba_support;
#[test]
fn dump() {
    let Ok(t) = std::env::var("FORMULA") else {
        return;
    };
    let f = nba_support::read_spot(&t);
    let n = kobuchi::ltl::nnf::negate(&f.ltl);
    let s = kobuchi::ltl::simplify::simplify(&n);
    eprintln!("nnf  {}", f.with_ltl(n.clone()).to_spot());
    eprintln!("simp {}", f.with_ltl(s.clone()).to_spot());
    let r = kobuchi::automata::ltl2nba::rewrite::rewrite(&s);
    eprintln!("rw   {}", f.with_ltl(r.clone()).to_spot());
    eprintln!(
        "cont {}",
        f.with_ltl(kobuchi::automata::ltl2nba::containment::simplify(&r))
            .to_spot()
    );
    let r = kobuchi::automata::ltl2nba::rewrite::rewrite(&n);
    eprintln!("rw0  {}", f.with_ltl(r.clone()).to_spot());
    eprintln!(
        "cont0 {}",
        f.with_ltl(kobuchi::automata::ltl2nba::containment::simplify(&r))
            .to_spot()
    );
}
