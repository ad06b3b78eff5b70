//! Explicit-state builder: breadth-first exploration from the initial states, states
//! packed into `u64` words and interned in an open-addressing table, choices in the
//! order of Storm's sparse builder.

use super::expr::{Code, EvalError};
use super::program::{CCommand, Program};
use crate::diag::{Diagnostic, Span};
use crate::smdp::SUM_TOLERANCE;
use crate::smdp::explicit::{ExplicitModel, ModelType, RewardModel, Valuations, Value};

/// Options of the builder.
#[derive(Clone, Debug)]
pub struct BuildOptions {
    /// Keep the state valuations in the model (costs memory per state and variable).
    pub valuations: bool,
    /// Stop with an error beyond this many states.
    pub max_states: u32,
    /// Stop with an error beyond this many transitions enumerated: one per update
    /// combination tried (of a command, or of a synchronised combination of
    /// commands), zero-probability ones included, and one per synchronised
    /// combination. It bounds the work per state, which `max_states` does not: the
    /// combinations of synchronised commands multiply.
    pub max_transitions: u64,
}

impl Default for BuildOptions {
    fn default() -> Self {
        BuildOptions {
            valuations: true,
            max_states: 50_000_000,
            // About 3 GB of entries in the built model.
            max_transitions: 200_000_000,
        }
    }
}

/// Bit layout of a packed state.
struct Layout {
    offset: Vec<u32>,
    bits: Vec<u32>,
    lo: Vec<i64>,
    words: usize,
}

impl Layout {
    fn new(p: &Program) -> Layout {
        let mut offset = Vec::new();
        let mut bits = Vec::new();
        let mut at = 0u32;
        for v in &p.vars {
            let span = (v.hi - v.lo) as u64;
            let b = 64 - span.leading_zeros();
            // Keep a variable inside one word.
            if b > 0 && at / 64 != (at + b - 1) / 64 {
                at = (at / 64 + 1) * 64;
            }
            offset.push(at);
            bits.push(b);
            at += b;
        }
        Layout {
            offset,
            bits,
            lo: p.vars.iter().map(|v| v.lo).collect(),
            words: (at as usize).div_ceil(64).max(1),
        }
    }
    fn pack(&self, vals: &[i64], out: &mut [u64]) {
        out.iter_mut().for_each(|w| *w = 0);
        for (i, &v) in vals.iter().enumerate() {
            if self.bits[i] == 0 {
                continue;
            }
            let x = (v - self.lo[i]) as u64;
            let o = self.offset[i];
            out[(o / 64) as usize] |= x << (o % 64);
        }
    }
    fn unpack(&self, packed: &[u64], out: &mut [i64]) {
        for (i, slot) in out.iter_mut().enumerate() {
            let b = self.bits[i];
            if b == 0 {
                *slot = self.lo[i];
                continue;
            }
            let o = self.offset[i];
            let mask = if b == 64 { u64::MAX } else { (1u64 << b) - 1 };
            *slot = self.lo[i] + ((packed[(o / 64) as usize] >> (o % 64)) & mask) as i64;
        }
    }
}

/// Interned packed states: a flat word store and an open-addressing index.
struct StateTable {
    words: usize,
    store: Vec<u64>,
    slots: Vec<u32>,
    len: u32,
}

fn hash(words: &[u64]) -> u64 {
    let mut h: u64 = 0x9E37_79B9_7F4A_7C15;
    for &w in words {
        h = (h ^ w).wrapping_mul(0xFF51_AFD7_ED55_8CCD);
        h ^= h >> 32;
    }
    h
}

impl StateTable {
    fn new(words: usize) -> StateTable {
        StateTable {
            words,
            store: Vec::new(),
            slots: vec![u32::MAX; 1024],
            len: 0,
        }
    }
    fn get(&self, i: u32) -> &[u64] {
        &self.store[i as usize * self.words..(i as usize + 1) * self.words]
    }
    /// The index of `key`, inserting it if new; `true` when new.
    fn intern(&mut self, key: &[u64]) -> (u32, bool) {
        if (self.len as usize + 1) * 2 > self.slots.len() {
            self.grow();
        }
        let mask = self.slots.len() - 1;
        let mut at = hash(key) as usize & mask;
        loop {
            let s = self.slots[at];
            if s == u32::MAX {
                self.slots[at] = self.len;
                self.store.extend_from_slice(key);
                self.len += 1;
                return (self.len - 1, true);
            }
            // Word by word: a state is one or two words, too few for memcmp.
            if self.get(s).iter().zip(key).all(|(a, b)| a == b) {
                return (s, false);
            }
            at = (at + 1) & mask;
        }
    }
    fn grow(&mut self) {
        let n = self.slots.len() * 2;
        let mut slots = vec![u32::MAX; n];
        for i in 0..self.len {
            let mut at = hash(self.get(i)) as usize & (n - 1);
            while slots[at] != u32::MAX {
                at = (at + 1) & (n - 1);
            }
            slots[at] = i;
        }
        self.slots = slots;
    }
}

/// A choice of the current state: label, rate flag, its entries
/// `Choices::entries[start..end]`.
#[derive(Clone, Copy)]
struct Choice {
    label: Option<u32>,
    markovian: bool,
    start: u32,
    end: u32,
}

/// The choices of the current state under construction, in buffers reused from state
/// to state: `(target, value)` entries, and `rewards[i * nrew + k]` the action reward
/// of reward structure `k` on choice `i`.
#[derive(Default)]
struct Choices {
    list: Vec<Choice>,
    entries: Vec<(u32, f64)>,
    rewards: Vec<f64>,
}

impl Choices {
    fn clear(&mut self) {
        self.list.clear();
        self.entries.clear();
        self.rewards.clear();
    }
    /// Where the entries of the next choice start.
    fn open(&self) -> u32 {
        self.entries.len() as u32
    }
    /// Closes the choice whose entries start at `start`; a choice without entries
    /// (all its probabilities or rates 0) is no choice.
    fn close(&mut self, label: Option<u32>, markovian: bool, start: u32) {
        let end = self.entries.len() as u32;
        if end > start {
            self.list.push(Choice {
                label,
                markovian,
                start,
                end,
            });
        }
    }
}

/// A command with its expressions compiled.
struct CodeCommand<'p> {
    c: &'p CCommand,
    guard: Code,
    /// Per update: its probability (or rate) and its assignments.
    updates: Vec<(Code, Vec<(u32, Code)>)>,
}

/// A reward item with its expressions compiled.
struct CodeRewardItem {
    action: Option<Option<u32>>,
    guard: Code,
    value: Code,
}

/// The program's expressions compiled once for the build.
struct Compiled<'p> {
    /// Per module, its commands in order.
    modules: Vec<Vec<CodeCommand<'p>>>,
    labels: Vec<Code>,
    init: Option<Code>,
    /// Per reward structure, its items.
    rewards: Vec<Vec<CodeRewardItem>>,
}

impl<'p> Compiled<'p> {
    fn new(p: &'p Program) -> Compiled<'p> {
        let command = |c: &'p CCommand| CodeCommand {
            c,
            guard: Code::new(&c.guard),
            updates: c
                .updates
                .iter()
                .map(|u| {
                    let assigns = u.assigns.iter().map(|(v, e)| (*v, Code::new(e))).collect();
                    (Code::new(&u.prob), assigns)
                })
                .collect(),
        };
        Compiled {
            modules: p
                .modules
                .iter()
                .map(|m| m.commands.iter().map(command).collect())
                .collect(),
            labels: p.labels.iter().map(|(_, e)| Code::new(e)).collect(),
            init: p.init.as_ref().map(Code::new),
            rewards: p
                .rewards
                .iter()
                .map(|r| {
                    r.items
                        .iter()
                        .map(|it| CodeRewardItem {
                            action: it.action,
                            guard: Code::new(&it.guard),
                            value: Code::new(&it.value),
                        })
                        .collect()
                })
                .collect(),
        }
    }
}

struct Ctx<'a> {
    p: &'a Program,
    code: &'a Compiled<'a>,
    layout: Layout,
    table: StateTable,
    queue_end: u32,
    max_states: u32,
    /// Transitions the budget `max_transitions` still allows.
    transitions_left: u64,
    max_transitions: u64,
    key: Vec<u64>,
}

impl Ctx<'_> {
    fn eval_err(&self, e: EvalError, state: &[i64]) -> Diagnostic {
        Diagnostic::new(
            &self.p.source_name,
            &self.p.source,
            e.span,
            format!("{} in state {}", e.message, name_of(self.p, state)),
        )
    }
    /// Takes `n` transitions from the budget, or fails at `span` in state `vals`.
    fn spend(&mut self, n: u64, span: Span, vals: &[i64]) -> Result<(), Diagnostic> {
        if n > self.transitions_left {
            return Err(Diagnostic::new(
                &self.p.source_name,
                &self.p.source,
                span,
                format!(
                    "the model has more than {} transitions (reached in state {})",
                    self.max_transitions,
                    name_of(self.p, vals)
                ),
            ));
        }
        self.transitions_left -= n;
        Ok(())
    }
    fn target(&mut self, vals: &[i64]) -> Result<u32, Diagnostic> {
        self.layout.pack(vals, &mut self.key);
        let key = std::mem::take(&mut self.key);
        let (i, new) = self.table.intern(&key);
        self.key = key;
        if new {
            self.queue_end += 1;
            if self.queue_end > self.max_states {
                return Err(Diagnostic::new(
                    &self.p.source_name,
                    &self.p.source,
                    Span::point(0),
                    format!("the model has more than {} states", self.max_states),
                ));
            }
        }
        Ok(i)
    }
}

/// The name of a valuation, `x=1,y=true` in variable order.
pub(crate) fn name_of(p: &Program, vals: &[i64]) -> String {
    p.vars
        .iter()
        .zip(vals)
        .map(|(v, x)| {
            if v.is_bool {
                format!("{}={}", v.name, *x != 0)
            } else {
                format!("{}={x}", v.name)
            }
        })
        .collect::<Vec<_>>()
        .join(",")
}

/// Builds the reachable state space of `p`; returns the model and its warnings.
pub(crate) fn build(
    p: &Program,
    model_name: &str,
    opts: &BuildOptions,
) -> Result<(ExplicitModel, Vec<String>), Diagnostic> {
    let layout = Layout::new(p);
    let words = layout.words;
    let code = Compiled::new(p);
    let mut ctx = Ctx {
        p,
        code: &code,
        layout,
        table: StateTable::new(words),
        queue_end: 0,
        max_states: opts.max_states,
        transitions_left: opts.max_transitions,
        max_transitions: opts.max_transitions,
        key: vec![0; words],
    };
    let nv = p.vars.len();
    let mt = p.model_type;
    let initial = initial_states(&mut ctx)?;

    let nrew = p.rewards.len();
    let mut out = Built {
        choice_start: vec![0],
        choice_label: Vec::new(),
        entry_start: vec![0],
        entry_target: Vec::new(),
        entry_value: Vec::new(),
        markovian: Vec::new(),
        state_rew: vec![Vec::new(); nrew],
        action_rew: vec![Vec::new(); nrew],
        deadlocks: Vec::new(),
        warnings: Vec::new(),
        values_out: Vec::new(),
    };
    let mut vals = vec![0i64; nv];
    let mut next = vec![0i64; nv];
    let mut packed = vec![0u64; words];
    let mut choices = Choices::default();

    let by_action = commands_by_action(p, &code);
    // As Storm's generator: commands whose action no other module has are taken in
    // the first pass with the unlabelled ones (module and command order); only the
    // actions of two or more modules go through the synchronised product.
    let synchronised: Vec<bool> = by_action.iter().map(|per| per.len() > 1).collect();
    let first_pass: Vec<&CodeCommand<'_>> = code
        .modules
        .iter()
        .flatten()
        .filter(|c| c.c.action.is_none_or(|a| !synchronised[a as usize]))
        .collect();
    let mut sync = SyncScratch::default();
    let rates = mt == ModelType::Ctmc;
    let mut s: u32 = 0;
    while s < ctx.table.len {
        packed.copy_from_slice(ctx.table.get(s));
        ctx.layout.unpack(&packed, &mut vals);
        if opts.valuations {
            out.values_out.push(
                p.vars
                    .iter()
                    .zip(&vals)
                    .map(|(v, x)| {
                        if v.is_bool {
                            Value::Bool(*x != 0)
                        } else {
                            Value::Int(*x)
                        }
                    })
                    .collect(),
            );
        }
        choices.clear();
        unlabelled_choices(
            &mut ctx,
            &first_pass,
            (&vals, &mut next),
            rates,
            &mut choices,
        )?;
        for (a, per) in by_action.iter().enumerate() {
            if synchronised[a] {
                synchronised_choices(
                    &mut ctx,
                    a,
                    per,
                    &mut sync,
                    (&vals, &mut next),
                    rates,
                    &mut choices,
                )?;
            }
        }
        action_rewards(&ctx, &vals, &mut choices)?;
        for (ri, items) in code.rewards.iter().enumerate() {
            let items = items.iter().filter(|it| it.action.is_none());
            out.state_rew[ri].push(reward_sum(&ctx, &vals, items)?);
        }
        let mut is_markov = model_type_rules(mt, rates, nrew, &mut choices);
        if choices.list.is_empty() {
            out.deadlocks.push(s);
            if out.deadlocks.len() <= 3 {
                out.warnings.push(format!(
                    "deadlock in state {}: a self-loop is added",
                    name_of(p, &vals)
                ));
            }
            is_markov = matches!(mt, ModelType::Ctmc | ModelType::Ma);
            let start = choices.open();
            choices.entries.push((s, 1.0));
            choices.close(None, is_markov, start);
            choices.rewards.clear();
            choices.rewards.resize(nrew, 0.0);
        }
        out.markovian.push(is_markov);
        out.push_choices(p, &mut choices);
        s += 1;
    }
    if out.deadlocks.len() > 3 {
        out.warnings.push(format!(
            "{} deadlock states in all: each got a self-loop and the label \"deadlock\"",
            out.deadlocks.len()
        ));
    }

    finish(&ctx, opts, model_name, initial, out)
}

/// The labels (`init`, `deadlock`, the program's), the reward models and the model.
fn finish(
    ctx: &Ctx<'_>,
    opts: &BuildOptions,
    model_name: &str,
    initial: Vec<u32>,
    mut out: Built,
) -> Result<(ExplicitModel, Vec<String>), Diagnostic> {
    let p = ctx.p;
    let mt = p.model_type;
    let mut vals = vec![0i64; p.vars.len()];
    let mut packed = vec![0u64; ctx.layout.words];
    let n = ctx.table.len;
    let mut labels: Vec<(String, Vec<u32>)> = vec![
        ("init".into(), {
            let mut i = initial.clone();
            i.sort_unstable();
            i.dedup();
            i
        }),
        ("deadlock".into(), std::mem::take(&mut out.deadlocks)),
    ];
    for ((name, _), e) in p.labels.iter().zip(&ctx.code.labels) {
        let mut states = Vec::new();
        for st in 0..n {
            packed.copy_from_slice(ctx.table.get(st));
            ctx.layout.unpack(&packed, &mut vals);
            if e.eval_bool(&vals).map_err(|x| ctx.eval_err(x, &vals))? {
                states.push(st);
            }
        }
        labels.push((name.clone(), states));
    }
    let rewards = p
        .rewards
        .iter()
        .enumerate()
        .map(|(k, r)| RewardModel {
            name: r.name.clone(),
            state: r
                .items
                .iter()
                .any(|it| it.action.is_none())
                .then(|| std::mem::take(&mut out.state_rew[k])),
            action: r
                .items
                .iter()
                .any(|it| it.action.is_some())
                .then(|| std::mem::take(&mut out.action_rew[k])),
        })
        .collect();
    let mut init_sorted = initial;
    init_sorted.sort_unstable();
    init_sorted.dedup();
    let model = ExplicitModel {
        model_type: mt,
        name: model_name.to_string(),
        num_states: n,
        initial: init_sorted,
        choice_start: out.choice_start,
        choice_label: out.choice_label,
        entry_start: out.entry_start,
        entry_target: out.entry_target,
        entry_value: out.entry_value,
        markovian: if matches!(mt, ModelType::Ctmc | ModelType::Ma) {
            out.markovian
        } else {
            Vec::new()
        },
        labels,
        rewards,
        valuations: opts.valuations.then(|| Valuations {
            variables: p.vars.iter().map(|v| v.name.clone()).collect(),
            values: out.values_out,
            ranges: Vec::new(),
        }),
        state_names: Vec::new(),
        header: Vec::new(),
        value_notes: Vec::new(),
    };
    Ok((model, out.warnings))
}

/// The model built so far, state by state.
struct Built {
    choice_start: Vec<u32>,
    choice_label: Vec<Option<String>>,
    entry_start: Vec<u32>,
    entry_target: Vec<u32>,
    entry_value: Vec<f64>,
    markovian: Vec<bool>,
    state_rew: Vec<Vec<f64>>,
    action_rew: Vec<Vec<f64>>,
    deadlocks: Vec<u32>,
    warnings: Vec<String>,
    values_out: Vec<Vec<Value>>,
}

impl Built {
    /// Appends the choices of the current state (entries sorted by target, equal
    /// targets summed in their order) and closes the state.
    fn push_choices(&mut self, p: &Program, choices: &mut Choices) {
        let nrew = self.action_rew.len();
        for (i, ch) in choices.list.iter().enumerate() {
            let entries = &mut choices.entries[ch.start as usize..ch.end as usize];
            entries.sort_by_key(|e| e.0);
            let mut last: Option<u32> = None;
            for &(t, v) in entries.iter() {
                if last == Some(t) {
                    *self.entry_value.last_mut().expect("an entry") += v;
                } else {
                    self.entry_target.push(t);
                    self.entry_value.push(v);
                    last = Some(t);
                }
            }
            self.entry_start.push(self.entry_target.len() as u32);
            self.choice_label
                .push(ch.label.map(|a| p.actions[a as usize].clone()));
            for (k, r) in choices.rewards[i * nrew..(i + 1) * nrew].iter().enumerate() {
                self.action_rew[k].push(*r);
            }
        }
        self.choice_start.push(self.choice_label.len() as u32);
    }
}

/// The initial states: the variables' initial values, or every valuation that
/// satisfies the `init` block.
fn initial_states(ctx: &mut Ctx<'_>) -> Result<Vec<u32>, Diagnostic> {
    let p = ctx.p;
    let nv = p.vars.len();
    let src_err = |span: Span, msg: String| Diagnostic::new(&p.source_name, &p.source, span, msg);
    let mut initial: Vec<u32> = Vec::new();
    match (&p.init, &ctx.code.init) {
        (None, _) | (_, None) => {
            let vals: Vec<i64> = p.vars.iter().map(|v| v.init).collect();
            initial.push(ctx.target(&vals)?);
        }
        (Some(e), Some(init)) => {
            let total: f64 = p.vars.iter().map(|v| (v.hi - v.lo + 1) as f64).product();
            // At most 10^8, and no more than the transition budget allows.
            let limit = ctx.max_transitions.min(100_000_000);
            if total > limit as f64 {
                let limit = if limit == 100_000_000 {
                    "10^8".to_string()
                } else {
                    limit.to_string()
                };
                return Err(src_err(
                    e.span,
                    format!(
                        "the `init` block ranges over {total:e} valuations; at most {limit} are enumerated"
                    ),
                ));
            }
            let mut vals: Vec<i64> = p.vars.iter().map(|v| v.lo).collect();
            loop {
                if init.eval_bool(&vals).map_err(|x| ctx.eval_err(x, &vals))? {
                    initial.push(ctx.target(&vals)?);
                }
                let mut i = nv;
                loop {
                    if i == 0 {
                        break;
                    }
                    i -= 1;
                    if vals[i] < p.vars[i].hi {
                        vals[i] += 1;
                        break;
                    }
                    vals[i] = p.vars[i].lo;
                }
                if vals.iter().zip(&p.vars).all(|(x, v)| *x == v.lo) {
                    break;
                }
            }
            if initial.is_empty() {
                return Err(src_err(
                    e.span,
                    "no valuation satisfies the `init` block".into(),
                ));
            }
        }
    }
    Ok(initial)
}

/// `[action][module with the action in its alphabet]`: that module's commands with it.
fn commands_by_action<'c, 'p>(
    p: &Program,
    code: &'c Compiled<'p>,
) -> Vec<Vec<Vec<&'c CodeCommand<'p>>>> {
    let na = p.actions.len();
    let mut by_action: Vec<Vec<Vec<&CodeCommand<'p>>>> = vec![Vec::new(); na];
    for (a, per) in by_action.iter_mut().enumerate() {
        for (m, cmds) in p.modules.iter().zip(&code.modules) {
            if m.alphabet.contains(&(a as u32)) {
                per.push(
                    cmds.iter()
                        .filter(|c| c.c.action == Some(a as u32))
                        .collect(),
                );
            }
        }
    }
    by_action
}

/// The choices of the unlabelled (and unsynchronised) commands `first_pass` enabled
/// in `vals`, module by module.
fn unlabelled_choices(
    ctx: &mut Ctx<'_>,
    first_pass: &[&CodeCommand<'_>],
    (vals, next): (&[i64], &mut [i64]),
    rates: bool,
    choices: &mut Choices,
) -> Result<(), Diagnostic> {
    let p = ctx.p;
    for cc in first_pass {
        let c = cc.c;
        if !cc
            .guard
            .eval_bool(vals)
            .map_err(|e| ctx.eval_err(e, vals))?
        {
            continue;
        }
        ctx.spend(cc.updates.len() as u64, cc.guard.span(), vals)?;
        let start = choices.open();
        let mut sum = 0.0;
        for (prob, assigns) in &cc.updates {
            let pr = prob.eval_real(vals).map_err(|e| ctx.eval_err(e, vals))?;
            check_value(p, c, pr, rates || c.markovian, vals, prob.span())?;
            sum += pr;
            if pr == 0.0 {
                continue;
            }
            let t = successor(ctx, c, assigns, vals, next, true)?;
            choices.entries.push((t, pr));
        }
        if !(rates || c.markovian) {
            check_sum(p, c, sum, vals)?;
        }
        // A rate command whose rates are all 0 has no transition (PRISM drops
        // rate-0 transitions), not a choice with no successor.
        choices.close(c.action, c.markovian, start);
    }
    Ok(())
}

/// Applies the assignments `assigns` of command `c` to `next` (a copy of `vals`
/// first when `fresh`), each checked against its variable's range.
fn apply(
    ctx: &Ctx<'_>,
    c: &CCommand,
    assigns: &[(u32, Code)],
    vals: &[i64],
    next: &mut [i64],
    fresh: bool,
) -> Result<(), Diagnostic> {
    if fresh {
        next.copy_from_slice(vals);
    }
    for (vi, e) in assigns {
        let x = e.eval_int(vals).map_err(|e| ctx.eval_err(e, vals))?;
        next[*vi as usize] = x;
        check_range(ctx.p, c, *vi, x, vals, e.span())?;
    }
    Ok(())
}

/// The index of the successor of `vals` under the assignments `assigns` of `c`.
fn successor(
    ctx: &mut Ctx<'_>,
    c: &CCommand,
    assigns: &[(u32, Code)],
    vals: &[i64],
    next: &mut [i64],
    fresh: bool,
) -> Result<u32, Diagnostic> {
    apply(ctx, c, assigns, vals, next, fresh)?;
    ctx.target(next)
}

/// Buffers of the synchronised product, reused from state to state.
#[derive(Default)]
struct SyncScratch<'c, 'p> {
    /// Per module taking part, its enabled commands.
    enabled: Vec<Vec<&'c CodeCommand<'p>>>,
    /// The combination of commands: an index into `enabled[k]` per module.
    pick: Vec<usize>,
    /// The combination of updates: an index into each picked command's updates.
    upick: Vec<usize>,
    /// The picked commands' probabilities, `probs[prob_start[k] + u]`.
    probs: Vec<f64>,
    prob_start: Vec<usize>,
}

/// The choices of synchronised action `a` in `vals`: every module with the action in
/// its alphabet takes part; the combinations of enabled commands in lexicographic order.
fn synchronised_choices<'c, 'p>(
    ctx: &mut Ctx<'_>,
    a: usize,
    per: &[Vec<&'c CodeCommand<'p>>],
    sc: &mut SyncScratch<'c, 'p>,
    (vals, next): (&[i64], &mut [i64]),
    rates: bool,
    choices: &mut Choices,
) -> Result<(), Diagnostic> {
    let p = ctx.p;
    if per.is_empty() {
        return Ok(());
    }
    if sc.enabled.len() < per.len() {
        sc.enabled.resize_with(per.len(), Vec::new);
    }
    for (k, cmds) in per.iter().enumerate() {
        let en = &mut sc.enabled[k];
        en.clear();
        for c in cmds {
            if c.guard.eval_bool(vals).map_err(|e| ctx.eval_err(e, vals))? {
                en.push(*c);
            }
        }
        if en.is_empty() {
            return Ok(());
        }
    }
    let enabled = &sc.enabled[..per.len()];
    // The combinations, at least: fail before enumerating them when they are too many.
    let combos = enabled
        .iter()
        .fold(1u64, |n, e| n.saturating_mul(e.len() as u64));
    ctx.spend(combos, enabled[0][0].guard.span(), vals)?;
    sc.pick.clear();
    sc.pick.resize(enabled.len(), 0);
    loop {
        // Probabilities of each command's updates, checked.
        sc.probs.clear();
        sc.prob_start.clear();
        for (k, en) in enabled.iter().enumerate() {
            let cc = en[sc.pick[k]];
            sc.prob_start.push(sc.probs.len());
            let mut sum = 0.0;
            for (prob, _) in &cc.updates {
                let pr = prob.eval_real(vals).map_err(|e| ctx.eval_err(e, vals))?;
                check_value(p, cc.c, pr, rates, vals, prob.span())?;
                sum += pr;
                sc.probs.push(pr);
            }
            if !rates {
                check_sum(p, cc.c, sum, vals)?;
            }
        }
        let picked = |k: usize| enabled[k][sc.pick[k]];
        let updates = (0..enabled.len()).fold(1u64, |n, k| {
            n.saturating_mul(picked(k).updates.len() as u64)
        });
        ctx.spend(updates, picked(0).guard.span(), vals)?;
        let start = choices.open();
        sc.upick.clear();
        sc.upick.resize(enabled.len(), 0);
        loop {
            let pr: f64 = (0..enabled.len())
                .map(|k| sc.probs[sc.prob_start[k] + sc.upick[k]])
                .product();
            if pr != 0.0 {
                for k in 0..enabled.len() {
                    let cc = picked(k);
                    let assigns = &cc.updates[sc.upick[k]].1;
                    apply(ctx, cc.c, assigns, vals, next, k == 0)?;
                }
                choices.entries.push((ctx.target(next)?, pr));
            }
            if !advance(&mut sc.upick, |k| picked(k).updates.len()) {
                break;
            }
        }
        // As for unsynchronised commands: rates that are all 0 make no choice.
        choices.close(Some(a as u32), false, start);
        if !advance(&mut sc.pick, |k| enabled[k].len()) {
            break;
        }
    }
    Ok(())
}

/// The action rewards of each choice (before merging): `choices.rewards`.
fn action_rewards(ctx: &Ctx<'_>, vals: &[i64], choices: &mut Choices) -> Result<(), Diagnostic> {
    choices.rewards.clear();
    for ch in &choices.list {
        for items in &ctx.code.rewards {
            let items = items.iter().filter(|it| it.action == Some(ch.label));
            choices.rewards.push(reward_sum(ctx, vals, items)?);
        }
    }
    Ok(())
}

/// The sum of the values of the `items` whose guard holds in `vals`.
fn reward_sum<'a>(
    ctx: &Ctx<'_>,
    vals: &[i64],
    items: impl Iterator<Item = &'a CodeRewardItem>,
) -> Result<f64, Diagnostic> {
    let mut t = 0.0;
    for it in items {
        let eval_err = |e| ctx.eval_err(e, vals);
        if it.guard.eval_bool(vals).map_err(eval_err)? {
            let v = it.value.eval_real(vals).map_err(eval_err)?;
            if !v.is_finite() {
                let p = ctx.p;
                return Err(Diagnostic::new(
                    &p.source_name,
                    &p.source,
                    it.value.span(),
                    format!("reward {v} in state {}", name_of(p, vals)),
                )
                .hint("a reward is a finite number"));
            }
            t += v;
        }
    }
    Ok(t)
}

/// Merges all the choices of the current state into one (entries in choice order
/// scaled by `w`, rewards summed scaled by `w`), unlabelled, `markovian`.
fn merge_all(choices: &mut Choices, nrew: usize, w: f64, markovian: bool) {
    let (first, last) = (choices.list[0], choices.list[choices.list.len() - 1]);
    if w != 1.0 {
        for e in &mut choices.entries[first.start as usize..last.end as usize] {
            e.1 *= w;
        }
    }
    let mut merged = [0.0f64; 8];
    let mut big = Vec::new();
    let sums: &mut [f64] = if nrew <= merged.len() {
        &mut merged[..nrew]
    } else {
        big.resize(nrew, 0.0);
        &mut big
    };
    for i in 0..choices.list.len() {
        for (k, t) in sums.iter_mut().enumerate() {
            *t += choices.rewards[i * nrew + k] * w;
        }
    }
    choices.rewards.clear();
    choices.rewards.extend_from_slice(sums);
    choices.list.clear();
    choices.list.push(Choice {
        label: None,
        markovian,
        start: first.start,
        end: last.end,
    });
}

/// Model-type rules: DTMC mixes all choices uniformly, CTMC adds rates, an MA
/// merges its Markovian commands into one rate choice and drops it when the
/// state has a probabilistic choice (maximal progress). Returns whether the state is
/// Markovian.
fn model_type_rules(mt: ModelType, rates: bool, nrew: usize, choices: &mut Choices) -> bool {
    let mut is_markov = rates;
    match mt {
        ModelType::Dtmc | ModelType::Ctmc if choices.list.len() > 1 => {
            let n = choices.list.len() as f64;
            let w = if mt == ModelType::Dtmc { 1.0 / n } else { 1.0 };
            merge_all(choices, nrew, w, rates);
        }
        ModelType::Ma => {
            if choices.list.iter().any(|c| !c.markovian) {
                let mut kept = 0;
                for i in 0..choices.list.len() {
                    if !choices.list[i].markovian {
                        choices.list[kept] = choices.list[i];
                        choices
                            .rewards
                            .copy_within(i * nrew..(i + 1) * nrew, kept * nrew);
                        kept += 1;
                    }
                }
                choices.list.truncate(kept);
                choices.rewards.truncate(kept * nrew);
            } else if !choices.list.is_empty() {
                is_markov = true;
                merge_all(choices, nrew, 1.0, true);
            }
        }
        _ => {}
    }
    is_markov
}

/// Odometer step over `pick` (last position fastest); `false` after the last.
fn advance(pick: &mut [usize], len: impl Fn(usize) -> usize) -> bool {
    for k in (0..pick.len()).rev() {
        pick[k] += 1;
        if pick[k] < len(k) {
            return true;
        }
        pick[k] = 0;
    }
    false
}

fn check_range(
    p: &Program,
    c: &CCommand,
    vi: u32,
    x: i64,
    state: &[i64],
    span: Span,
) -> Result<(), Diagnostic> {
    let v = &p.vars[vi as usize];
    if x < v.lo || x > v.hi {
        return Err(Diagnostic::new(
            &p.source_name,
            &p.source,
            span,
            format!(
                "the command on line {} sets `{}` to {x}, outside its range [{}..{}], in state {}",
                c.line,
                v.name,
                v.lo,
                v.hi,
                name_of(p, state)
            ),
        ));
    }
    Ok(())
}

fn check_value(
    p: &Program,
    c: &CCommand,
    x: f64,
    rate: bool,
    state: &[i64],
    span: Span,
) -> Result<(), Diagnostic> {
    if !x.is_finite() || x < 0.0 || (!rate && x > 1.0 + SUM_TOLERANCE) {
        return Err(Diagnostic::new(
            &p.source_name,
            &p.source,
            span,
            format!(
                "the command on line {} has {} {x} in state {}",
                c.line,
                if rate { "rate" } else { "probability" },
                name_of(p, state)
            ),
        )
        .hint(if rate {
            "rates are finite and non-negative"
        } else {
            "probabilities lie in [0, 1]; rates belong to ctmc and Markovian (`<>`) ma commands"
        }));
    }
    Ok(())
}

fn check_sum(p: &Program, c: &CCommand, sum: f64, state: &[i64]) -> Result<(), Diagnostic> {
    if (sum - 1.0).abs() > SUM_TOLERANCE {
        let span = c.updates.first().map_or(c.guard.span, |u| u.prob.span);
        return Err(Diagnostic::new(
            &p.source_name,
            &p.source,
            span,
            format!(
                "the probabilities of the command on line {} sum to {sum} in state {}",
                c.line,
                name_of(p, state)
            ),
        )
        .expected([format!("a sum of 1 (tolerance {SUM_TOLERANCE:e})")]));
    }
    Ok(())
}
