//! POLICY stage: policies on the product S × det(B,K), possibly randomised, read from
//! files written by people or other tools and resolved against a model, an automaton
//! and a product, with located errors. Comes after `product`; `exact` evaluates them,
//! `export` maps Storm's and PRISM's schedulers onto them (docs/policies.md).

pub mod batch;
pub mod chain;
pub(crate) mod graph;
pub(crate) mod json;
pub mod naming;
pub mod prism;
pub mod read;
pub mod storm;
pub mod write;

pub use chain::{InducedChain, Rejecting, UndefinedPolicy, chain};
pub use naming::Naming;

use crate::automata::dkcba::Dkcba;
use crate::diag::{Diagnostic, Span};
use crate::product::{ProdChoice, ProdState, Product, StateVec};
use crate::smdp::Smdp;

/// Tolerance on Σ probabilities = 1 of one state's distribution: the readers' one.
pub use crate::smdp::SUM_TOLERANCE;

/// A (possibly randomised) memoryful policy on a product: per product state undefined
/// or a distribution over the state's product choices, as (global choice index,
/// probability) with positive probabilities summing to 1 within [`SUM_TOLERANCE`].
/// The one policy type of kobuchi: optimal (π* from `exact`), learned
/// (`compare::metrics::product_policy`) and read from files. A deterministic state is
/// stored inline (no allocation): 16 bytes a state; the others are kept aside.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct ProductPolicy {
    /// Per state its single entry, or a marker: [`UNDEFINED`] or [`MANY`].
    one: Vec<(u32, f64)>,
    /// The distributions of the states marked [`MANY`] (any number of entries but one).
    many: std::collections::BTreeMap<u32, Box<[(u32, f64)]>>,
}

/// The marker of an undefined state (no product has 2³² − 1 choices: the CSR limit).
const UNDEFINED: u32 = u32::MAX;
/// The marker of a state whose distribution is in `ProductPolicy::many`.
const MANY: u32 = u32::MAX - 1;

impl ProductPolicy {
    /// The policy undefined on all `n` states.
    pub fn undefined(n: usize) -> Self {
        ProductPolicy {
            one: vec![(UNDEFINED, 0.0); n],
            many: Default::default(),
        }
    }
    /// The policy with the given distribution per state (`None`: undefined).
    pub fn from_dists(dists: impl IntoIterator<Item = Option<Vec<(u32, f64)>>>) -> Self {
        let mut p = ProductPolicy::default();
        for (s, d) in dists.into_iter().enumerate() {
            p.one.push((UNDEFINED, 0.0));
            p.set(s, d);
        }
        p
    }
    /// The deterministic policy taking choice `policy[s]` (`None` stays undefined).
    pub fn from_deterministic(policy: &[Option<ProdChoice>]) -> Self {
        ProductPolicy {
            one: policy
                .iter()
                .map(|c| c.map_or((UNDEFINED, 0.0), |c| (c.0, 1.0)))
                .collect(),
            many: Default::default(),
        }
    }
    /// Number of product states.
    pub fn num_states(&self) -> usize {
        self.one.len()
    }
    /// The distribution at `s` (`None`: undefined).
    pub fn get(&self, s: usize) -> Option<&[(u32, f64)]> {
        match self.one[s].0 {
            UNDEFINED => None,
            MANY => self.many.get(&(s as u32)).map(|d| &d[..]),
            _ => Some(std::slice::from_ref(&self.one[s])),
        }
    }
    /// The distribution at `s`, empty where undefined.
    pub fn entries(&self, s: usize) -> &[(u32, f64)] {
        self.get(s).unwrap_or(&[])
    }
    /// Whether the policy defines `s`.
    pub fn is_defined(&self, s: usize) -> bool {
        self.one[s].0 != UNDEFINED
    }
    /// Sets the distribution at `s` (`None`: undefined).
    pub fn set(&mut self, s: usize, d: Option<Vec<(u32, f64)>>) {
        self.many.remove(&(s as u32));
        self.one[s] = match d {
            None => (UNDEFINED, 0.0),
            Some(d) if d.len() == 1 => d[0],
            Some(d) => {
                self.many.insert(s as u32, d.into_boxed_slice());
                (MANY, 0.0)
            }
        };
    }
    /// Takes choice `c` at `s`.
    pub fn set_choice(&mut self, s: usize, c: u32) {
        self.many.remove(&(s as u32));
        self.one[s] = (c, 1.0);
    }
    /// The choice of each state if the policy is deterministic there.
    pub fn to_deterministic(&self) -> StateVec<Option<ProdChoice>> {
        (0..self.one.len())
            .map(|s| self.choice(s).map(ProdChoice))
            .collect()
    }
    /// The choice at `s` if the policy is deterministic there.
    pub fn choice(&self, s: usize) -> Option<u32> {
        let c = self.one[s].0;
        (c < MANY).then_some(c)
    }
    /// Number of states with a distribution.
    pub fn defined(&self) -> usize {
        (0..self.one.len()).filter(|&s| self.is_defined(s)).count()
    }
    /// Checks the invariants against `p`: one entry per state, choices of their own
    /// state, positive probabilities summing to 1 (±[`SUM_TOLERANCE`]).
    pub fn check(&self, p: &Product) -> Result<(), String> {
        if self.one.len() != p.num_states() {
            return Err(format!(
                "{} entries for {} product states",
                self.one.len(),
                p.num_states()
            ));
        }
        for s in p.states() {
            let Some(d) = self.get(s.index()) else {
                continue;
            };
            let range = p.choices(s);
            let mut sum = 0.0;
            for &(c, pr) in d {
                if !(range.contains(ProdChoice(c)) && pr > 0.0 && pr <= 1.0 + SUM_TOLERANCE) {
                    return Err(format!(
                        "state {s}: bad entry (choice {c}, probability {pr})"
                    ));
                }
                sum += pr;
            }
            if d.is_empty() || (sum - 1.0).abs() > SUM_TOLERANCE {
                return Err(format!("state {s}: probabilities sum to {sum}"));
            }
        }
        Ok(())
    }
}

/// A named position in a policy file.
#[derive(Clone, Debug, PartialEq)]
pub struct Named {
    /// The text (a state, memory or action name).
    pub name: String,
    /// Where it is.
    pub span: Span,
}

/// One rule of a policy file: in model state `state` with automaton state `memory`
/// (`None`: every automaton state), take the actions with the given probabilities.
#[derive(Clone, Debug, PartialEq)]
pub struct Rule {
    /// Model state name.
    pub state: Named,
    /// Automaton state name; `None` for a memoryless rule.
    pub memory: Option<Named>,
    /// (action name, probability, span of the probability) — deterministic rules have
    /// one action with probability 1 (the span is then the action's).
    pub actions: Vec<(Named, f64, Span)>,
}

/// A policy file read but not yet resolved: rules by names, with the source for errors.
#[derive(Clone, Debug, PartialEq)]
pub struct NamedPolicy {
    /// File name used in diagnostics.
    pub source_name: String,
    /// The file's text.
    pub source: String,
    /// The rules in file order.
    pub rules: Vec<Rule>,
}

/// Counts of how a policy file covered the product.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub struct Coverage {
    /// Rules in the file.
    pub rules: usize,
    /// Product states the file defines.
    pub defined: usize,
    /// Product states reachable under the policy (from the initial state) that the file
    /// leaves undefined and that got the uniform distribution (`--undefined uniform`).
    pub filled_uniform: usize,
    /// Product states left undefined (not reachable under the policy, or rejecting).
    pub undefined: usize,
}

impl NamedPolicy {
    fn diag(&self, span: Span, msg: impl Into<String>) -> Diagnostic {
        Diagnostic::new(&self.source_name, &self.source, span, msg)
    }

    /// Resolves the names against the model `smdp`, the automaton `d` and its product
    /// `p` (full or reachable), then handles undefined reachable states per `undefined`.
    /// Errors: unknown state, memory or action; action not enabled in the state; a
    /// distribution not summing to 1; the same (state, memory) twice; an undefined
    /// reachable non-rejecting state under [`UndefinedPolicy::Error`].
    pub fn resolve(
        &self,
        smdp: &Smdp,
        d: &Dkcba,
        p: &Product,
        undefined: UndefinedPolicy,
    ) -> Result<(ProductPolicy, Coverage), Diagnostic> {
        // (model state, Some(aut) | None) → rule index.
        let nq = d.num_states();
        let mut specific: Vec<Option<usize>> = vec![None; smdp.num_states() * nq];
        let mut general: Vec<Option<usize>> = vec![None; smdp.num_states()];
        let mut resolved: Vec<Vec<(u32, f64)>> = Vec::with_capacity(self.rules.len());
        for (ri, r) in self.rules.iter().enumerate() {
            let s = smdp
                .state_by_name(&r.state.name)
                .ok_or_else(|| self.unknown(&r.state, "state", &smdp.states))?;
            let slot = match &r.memory {
                Some(m) => {
                    let q = d.names.iter().position(|n| *n == m.name).ok_or_else(|| {
                        self.unknown(m, "memory (automaton state)", &d.names)
                            .hint("memory names are the automaton states as `kobuchi check` prints them; a memoryless rule omits \"memory\"")
                    })?;
                    &mut specific[s.0 as usize * nq + q]
                }
                None => &mut general[s.0 as usize],
            };
            if let Some(prev) = *slot {
                let (l, _) = crate::diag::line_col(&self.source, self.rules[prev].state.span.start);
                return Err(self
                    .diag(
                        r.state.span,
                        format!("state `{}` is given twice", r.state.name),
                    )
                    .hint(format!("the first rule for it is on line {l}")));
            }
            *slot = Some(ri);
            let mut dist: Vec<(u32, f64)> = Vec::new();
            let mut sum = 0.0;
            for (a, pr, pspan) in &r.actions {
                let aid = smdp
                    .action_by_name(&a.name)
                    .ok_or_else(|| self.unknown(a, "action", &smdp.actions))?;
                if smdp.choice(s, aid).is_none() {
                    let enabled: Vec<String> = smdp.choices[s.0 as usize]
                        .iter()
                        .map(|c| smdp.actions[c.action.0 as usize].clone())
                        .collect();
                    return Err(self
                        .diag(
                            a.span,
                            format!(
                                "action `{}` is not enabled in state `{}`",
                                a.name, r.state.name
                            ),
                        )
                        .expected(enabled.iter().map(|e| format!("`{e}`")))
                        .found(format!("`{}`", a.name)));
                }
                if !(*pr > 0.0 && *pr <= 1.0 + SUM_TOLERANCE) {
                    return Err(self
                        .diag(*pspan, "a probability must be in (0, 1]")
                        .found(format!("{pr}"))
                        .hint("leave out actions with probability 0"));
                }
                if dist.iter().any(|&(x, _)| x == aid.0) {
                    return Err(self.diag(
                        a.span,
                        format!(
                            "action `{}` is given twice for state `{}`",
                            a.name, r.state.name
                        ),
                    ));
                }
                dist.push((aid.0, *pr));
                sum += pr;
            }
            if (sum - 1.0).abs() > SUM_TOLERANCE {
                return Err(self
                    .diag(
                        r.state.span,
                        format!(
                            "the probabilities for state `{}` sum to {sum}, not 1",
                            r.state.name
                        ),
                    )
                    .hint(format!("they must sum to 1 within {SUM_TOLERANCE:e}")));
            }
            resolved.push(dist);
        }
        let mut pol: Vec<Option<Vec<(u32, f64)>>> = Vec::with_capacity(p.num_states());
        for s in p.states() {
            let ms = p.model_state[s] as usize;
            let q = p.aut_state[s] as usize;
            let rule = specific[ms * nq + q].or(general[ms]);
            pol.push(rule.map(|ri| {
                resolved[ri]
                    .iter()
                    .map(|&(a, pr)| {
                        let c = p
                            .choices(s)
                            .find(|&c| p.choice_action[c].0 == a)
                            .expect("an action enabled in the model state is a product choice");
                        (c.0, pr)
                    })
                    .collect()
            }));
        }
        let defined = pol.iter().filter(|x| x.is_some()).count();
        let mut policy = ProductPolicy::from_dists(pol);
        let filled = complete(&mut policy, p, undefined).map_err(|s| {
            let ms = p.model_state[s] as usize;
            let q = p.aut_state[s] as usize;
            self.diag(Span::point(0), format!(
                "the policy does not define state `{}` with memory `{}`, which the run can reach from the initial state",
                smdp.states[ms], d.names[q]
            ))
            .hint("add a rule for it, or pass `--undefined uniform` to take every enabled action with equal probability there")
        })?;
        let coverage = Coverage {
            rules: self.rules.len(),
            defined,
            filled_uniform: filled,
            undefined: policy.num_states() - policy.defined(),
        };
        Ok((policy, coverage))
    }

    fn unknown(&self, n: &Named, what: &str, known: &[String]) -> Diagnostic {
        let shown: Vec<String> = known.iter().take(6).map(|k| format!("`{k}`")).collect();
        let more = if known.len() > shown.len() {
            format!(" (and {} more)", known.len() - shown.len())
        } else {
            String::new()
        };
        self.diag(n.span, format!("unknown {what} `{}`", n.name))
            .expected([format!("one of {}{more}", shown.join(", "))])
            .found(format!("`{}`", n.name))
    }
}

/// Reads a policy file in any supported format (`None`: by its extension) and resolves
/// it on the product `p` of `problem` (full or reachable), handling undefined reachable
/// states per `undefined`; Storm schedulers and PRISM strategies are read against the
/// product's export naming ([`Naming::of`]). I/O errors exit 1, bad content 2 (located).
pub fn load(
    path: &std::path::Path,
    format: Option<read::PolicyFormat>,
    problem: &crate::problem::Problem,
    p: &Product,
    undefined: UndefinedPolicy,
) -> crate::Result<(ProductPolicy, Coverage)> {
    use read::PolicyFormat;
    let (smdp, d) = (&problem.smdp, problem.dkcba());
    let bytes = std::fs::read(path).map_err(|e| crate::Error::read(path, e))?;
    let name = path.display().to_string();
    let text = crate::smdp::parse::utf8_text(&name, &bytes)?;
    let naming = || Naming::of(smdp, p);
    // Storm's scheduler JSON is an array; kobuchi's policy file an object.
    let detected = match PolicyFormat::from_path(path) {
        PolicyFormat::Kobuchi if text.trim_start().starts_with('[') => PolicyFormat::Storm,
        f => f,
    };
    let out = match format.unwrap_or(detected) {
        PolicyFormat::Kobuchi => read::kobuchi_json(&name, text)?.resolve(smdp, d, p, undefined)?,
        PolicyFormat::Csv => read::csv(&name, text)?.resolve(smdp, d, p, undefined)?,
        PolicyFormat::Storm => storm::read_storm(&name, text, &naming(), p, undefined)?,
        PolicyFormat::Prism => prism::read_prism_strategy(&name, text, &naming(), p, undefined)?,
    };
    Ok(out)
}

/// Walks the chain from the initial states; at an undefined, non-rejecting state it
/// fails with that state (`Error`), fills in the uniform distribution or the first
/// choice, or leaves it undefined and stops there (`Absorbing`). Returns the number of
/// states filled.
pub fn complete(
    policy: &mut ProductPolicy,
    p: &Product,
    undefined: UndefinedPolicy,
) -> Result<usize, ProdState> {
    let mut seen = crate::product::StateSet::with_capacity(p.num_states());
    let mut queue = std::collections::VecDeque::new();
    for &s in &p.initial_states {
        if !seen.put(s) {
            queue.push_back(s);
        }
    }
    let mut filled = 0;
    while let Some(s) = queue.pop_front() {
        if p.is_rejecting(s) {
            continue;
        }
        if !policy.is_defined(s.index()) {
            match undefined {
                UndefinedPolicy::Error => return Err(s),
                UndefinedPolicy::Uniform => {
                    let r = p.choices(s);
                    let w = 1.0 / r.len() as f64;
                    policy.set(s.index(), Some(r.map(|c| (c.0, w)).collect()));
                    filled += 1;
                }
                UndefinedPolicy::FirstChoice => {
                    policy.set_choice(s.index(), p.choices(s).first().0);
                    filled += 1;
                }
                UndefinedPolicy::Absorbing => continue,
            }
        }
        for &(c, _) in policy.entries(s.index()) {
            for &t in &p.succ_target[p.succs(ProdChoice(c))] {
                if !seen.put(t) {
                    queue.push_back(t);
                }
            }
        }
    }
    Ok(filled)
}
