//! Explicit-state builder: breadth-first exploration from the initial states, states
//! packed into `u64` words and interned in an open-addressing table, choices in the
//! order of Storm's sparse builder.

use super::expr::EvalError;
use super::program::{CCommand, CRewardItem, Program};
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
            if self.get(s) == key {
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

/// A choice under construction: label, rate flag, (target, value) entries, rewards.
struct Pending {
    label: Option<u32>,
    markovian: bool,
    entries: Vec<(u32, f64)>,
    rewards: Vec<f64>,
}

struct Ctx<'a> {
    p: &'a Program,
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
    let mut ctx = Ctx {
        p,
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
    let mut pending: Vec<Pending> = Vec::new();

    let by_action = commands_by_action(p);
    // As Storm's generator: commands whose action no other module has are taken in
    // the first pass with the unlabelled ones (module and command order); only the
    // actions of two or more modules go through the synchronised product.
    let synchronised: Vec<bool> = by_action.iter().map(|per| per.len() > 1).collect();
    let mut enabled_buf: Vec<Vec<&CCommand>> = vec![Vec::new(); p.modules.len()];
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
        pending.clear();
        let rates = mt == ModelType::Ctmc;
        unlabelled_choices(
            &mut ctx,
            &synchronised,
            &vals,
            &mut next,
            rates,
            &mut pending,
        )?;
        for (a, per) in by_action.iter().enumerate() {
            if synchronised[a] {
                synchronised_choices(
                    &mut ctx,
                    a,
                    per,
                    &mut enabled_buf,
                    (&vals, &mut next),
                    rates,
                    &mut pending,
                )?;
            }
        }
        action_rewards(&ctx, &vals, &mut pending)?;
        for (ri, t) in state_rewards(&ctx, &vals)?.into_iter().enumerate() {
            out.state_rew[ri].push(t);
        }
        let mut is_markov = model_type_rules(mt, rates, nrew, &mut pending);
        if pending.is_empty() {
            out.deadlocks.push(s);
            if out.deadlocks.len() <= 3 {
                out.warnings.push(format!(
                    "deadlock in state {}: a self-loop is added",
                    name_of(p, &vals)
                ));
            }
            is_markov = matches!(mt, ModelType::Ctmc | ModelType::Ma);
            pending.push(Pending {
                label: None,
                markovian: is_markov,
                entries: vec![(s, 1.0)],
                rewards: vec![0.0; nrew],
            });
        }
        out.markovian.push(is_markov);
        out.push_choices(p, &mut pending);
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
    for (name, e) in &p.labels {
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
    /// targets summed) and closes the state.
    fn push_choices(&mut self, p: &Program, pending: &mut [Pending]) {
        for ch in pending.iter_mut() {
            ch.entries.sort_by_key(|e| e.0);
            let mut last: Option<u32> = None;
            for &(t, v) in &ch.entries {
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
            for (k, r) in ch.rewards.iter().enumerate() {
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
    match &p.init {
        None => {
            let vals: Vec<i64> = p.vars.iter().map(|v| v.init).collect();
            initial.push(ctx.target(&vals)?);
        }
        Some(e) => {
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
                if e.eval_bool(&vals).map_err(|x| ctx.eval_err(x, &vals))? {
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
fn commands_by_action(p: &Program) -> Vec<Vec<Vec<&CCommand>>> {
    let na = p.actions.len();
    let mut by_action: Vec<Vec<Vec<&CCommand>>> = vec![Vec::new(); na];
    for (a, per) in by_action.iter_mut().enumerate() {
        for m in &p.modules {
            if m.alphabet.contains(&(a as u32)) {
                per.push(
                    m.commands
                        .iter()
                        .filter(|c| c.action == Some(a as u32))
                        .collect(),
                );
            }
        }
    }
    by_action
}

/// The choices of the unlabelled (and unsynchronised) commands enabled in `vals`,
/// module by module.
fn unlabelled_choices(
    ctx: &mut Ctx<'_>,
    synchronised: &[bool],
    vals: &[i64],
    next: &mut [i64],
    rates: bool,
    pending: &mut Vec<Pending>,
) -> Result<(), Diagnostic> {
    let p = ctx.p;
    for m in &p.modules {
        for c in m
            .commands
            .iter()
            .filter(|c| c.action.is_none_or(|a| !synchronised[a as usize]))
        {
            if !c.guard.eval_bool(vals).map_err(|e| ctx.eval_err(e, vals))? {
                continue;
            }
            ctx.spend(c.updates.len() as u64, c.guard.span, vals)?;
            let mut entries = Vec::with_capacity(c.updates.len());
            let mut sum = 0.0;
            for u in &c.updates {
                let pr = u.prob.eval_real(vals).map_err(|e| ctx.eval_err(e, vals))?;
                check_value(p, c, pr, rates || c.markovian, vals, u.prob.span)?;
                sum += pr;
                if pr == 0.0 {
                    continue;
                }
                next.copy_from_slice(vals);
                for (vi, e) in &u.assigns {
                    let x = e.eval(vals).map_err(|e| ctx.eval_err(e, vals))?;
                    next[*vi as usize] = to_int(x);
                    check_range(p, c, *vi, next[*vi as usize], vals, e.span)?;
                }
                entries.push((ctx.target(next)?, pr));
            }
            if !(rates || c.markovian) {
                check_sum(p, c, sum, vals)?;
            }
            // A rate command whose rates are all 0 has no transition (PRISM drops
            // rate-0 transitions), not a choice with no successor.
            if entries.is_empty() {
                continue;
            }
            pending.push(Pending {
                label: c.action,
                markovian: c.markovian,
                entries,
                rewards: Vec::new(),
            });
        }
    }
    Ok(())
}

/// The choices of synchronised action `a` in `vals`: every module with the action in
/// its alphabet takes part; the combinations of enabled commands in lexicographic order.
fn synchronised_choices<'p>(
    ctx: &mut Ctx<'p>,
    a: usize,
    per: &[Vec<&'p CCommand>],
    enabled_buf: &mut [Vec<&'p CCommand>],
    (vals, next): (&[i64], &mut [i64]),
    rates: bool,
    pending: &mut Vec<Pending>,
) -> Result<(), Diagnostic> {
    let p = ctx.p;
    let mut blocked = false;
    for (k, cmds) in per.iter().enumerate() {
        let en = &mut enabled_buf[k];
        en.clear();
        for c in cmds {
            if c.guard.eval_bool(vals).map_err(|e| ctx.eval_err(e, vals))? {
                en.push(*c);
            }
        }
        if en.is_empty() {
            blocked = true;
            break;
        }
    }
    if blocked || per.is_empty() {
        return Ok(());
    }
    let enabled = &enabled_buf[..per.len()];
    // The combinations, at least: fail before enumerating them when they are too many.
    let combos = enabled
        .iter()
        .fold(1u64, |n, e| n.saturating_mul(e.len() as u64));
    ctx.spend(combos, enabled[0][0].guard.span, vals)?;
    let mut pick = vec![0usize; enabled.len()];
    loop {
        let combo: Vec<&CCommand> = pick.iter().zip(enabled).map(|(i, e)| e[*i]).collect();
        // Probabilities of each command's updates, checked.
        let mut probs: Vec<Vec<f64>> = Vec::with_capacity(combo.len());
        for c in &combo {
            let mut ps = Vec::with_capacity(c.updates.len());
            let mut sum = 0.0;
            for u in &c.updates {
                let pr = u.prob.eval_real(vals).map_err(|e| ctx.eval_err(e, vals))?;
                check_value(p, c, pr, rates, vals, u.prob.span)?;
                sum += pr;
                ps.push(pr);
            }
            if !rates {
                check_sum(p, c, sum, vals)?;
            }
            probs.push(ps);
        }
        let updates = combo
            .iter()
            .fold(1u64, |n, c| n.saturating_mul(c.updates.len() as u64));
        ctx.spend(updates, combo[0].guard.span, vals)?;
        let mut entries = Vec::new();
        let mut upick = vec![0usize; combo.len()];
        loop {
            let pr: f64 = upick.iter().zip(&probs).map(|(i, ps)| ps[*i]).product();
            if pr != 0.0 {
                next.copy_from_slice(vals);
                for (k, c) in combo.iter().enumerate() {
                    for (vi, e) in &c.updates[upick[k]].assigns {
                        let x = e.eval(vals).map_err(|e| ctx.eval_err(e, vals))?;
                        next[*vi as usize] = to_int(x);
                        check_range(p, c, *vi, next[*vi as usize], vals, e.span)?;
                    }
                }
                entries.push((ctx.target(next)?, pr));
            }
            if !advance(&mut upick, |k| combo[k].updates.len()) {
                break;
            }
        }
        // As for unsynchronised commands: rates that are all 0 make no choice.
        if !entries.is_empty() {
            pending.push(Pending {
                label: Some(a as u32),
                markovian: false,
                entries,
                rewards: Vec::new(),
            });
        }
        if !advance(&mut pick, |k| enabled[k].len()) {
            break;
        }
    }
    Ok(())
}

/// Action rewards per pending choice (before merging).
fn action_rewards(ctx: &Ctx<'_>, vals: &[i64], pending: &mut [Pending]) -> Result<(), Diagnostic> {
    for ch in pending.iter_mut() {
        ch.rewards = ctx
            .p
            .rewards
            .iter()
            .map(|r| {
                let items = r.items.iter().filter(|it| it.action == Some(ch.label));
                reward_sum(ctx, vals, items)
            })
            .collect::<Result<Vec<f64>, Diagnostic>>()?;
    }
    Ok(())
}

/// The state reward of each reward structure in `vals`.
fn state_rewards(ctx: &Ctx<'_>, vals: &[i64]) -> Result<Vec<f64>, Diagnostic> {
    ctx.p
        .rewards
        .iter()
        .map(|r| reward_sum(ctx, vals, r.items.iter().filter(|it| it.action.is_none())))
        .collect()
}

/// The sum of the values of the `items` whose guard holds in `vals`.
fn reward_sum<'a>(
    ctx: &Ctx<'_>,
    vals: &[i64],
    items: impl Iterator<Item = &'a CRewardItem>,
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
                    it.value.span,
                    format!("reward {v} in state {}", name_of(p, vals)),
                )
                .hint("a reward is a finite number"));
            }
            t += v;
        }
    }
    Ok(t)
}

/// Model-type rules: DTMC mixes all choices uniformly, CTMC adds rates, an MA
/// merges its Markovian commands into one rate choice and drops it when the
/// state has a probabilistic choice (maximal progress). Returns whether the state is
/// Markovian.
fn model_type_rules(mt: ModelType, rates: bool, nrew: usize, pending: &mut Vec<Pending>) -> bool {
    let mut is_markov = rates;
    match mt {
        ModelType::Dtmc | ModelType::Ctmc if pending.len() > 1 => {
            let n = pending.len() as f64;
            let w = if mt == ModelType::Dtmc { 1.0 / n } else { 1.0 };
            let mut merged = Pending {
                label: None,
                markovian: rates,
                entries: Vec::new(),
                rewards: vec![0.0; nrew],
            };
            for ch in pending.drain(..) {
                merged
                    .entries
                    .extend(ch.entries.into_iter().map(|(t, v)| (t, v * w)));
                for (k, r) in ch.rewards.into_iter().enumerate() {
                    merged.rewards[k] += r * w;
                }
            }
            pending.push(merged);
        }
        ModelType::Ma => {
            if pending.iter().any(|c| !c.markovian) {
                pending.retain(|c| !c.markovian);
            } else if !pending.is_empty() {
                is_markov = true;
                let mut merged = Pending {
                    label: None,
                    markovian: true,
                    entries: Vec::new(),
                    rewards: vec![0.0; nrew],
                };
                for ch in pending.drain(..) {
                    merged.entries.extend(ch.entries);
                    for (k, r) in ch.rewards.into_iter().enumerate() {
                        merged.rewards[k] += r;
                    }
                }
                pending.push(merged);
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

fn to_int(v: super::expr::Val) -> i64 {
    match v {
        super::expr::Val::Int(i) => i,
        super::expr::Val::Bool(b) => b as i64,
        super::expr::Val::Real(r) => r as i64,
    }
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
