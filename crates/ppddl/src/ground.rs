//! Grounding: a [`Domain`] and [`ProblemDef`] to the propositional [`Task`] of `pamdp-core`.
//!
//! Grounding is reachability-based, so IPPC problems stay small: predicates no action changes
//! are *static* and are evaluated away; an action is kept only when its precondition holds in
//! the relaxed reachability fixpoint (negative fluent literals assumed satisfiable, every
//! `when` and every probabilistic branch may fire); atoms that are never reached are false.

use std::collections::{HashMap, HashSet};

use pamdp_core::task::{Action, Condition, Effect, Lit, Metric, MetricSense, Task};

use crate::ast::{AtomicFormula, Domain, Eff, Gd, Name, ProblemDef, Term, Typed};
use crate::sexp::Pos;
use crate::{Error, Result};

/// The most disjuncts a precondition's disjunctive normal form may have.
pub const MAX_DISJUNCTS: usize = 4096;
/// The most parameter bindings one action schema may have before static pruning.
pub const MAX_BINDINGS: u64 = 50_000_000;

/// Grounds `problem` over `domain`.
///
/// # Errors
/// [`Error::Unknown`] for an undeclared predicate, type, object or variable (or a wrong number
/// of arguments), [`Error::Unsupported`] for numeric fluents other than `reward`,
/// [`Error::TooLarge`] when an action has too many bindings or precondition disjuncts.
pub fn ground(domain: &Domain, problem: &ProblemDef) -> Result<Task> {
    let _span = tracing::info_span!("ground", problem = %problem.name).entered();
    Grounder::new(domain, problem)?.run()
}

/// A ground atom: predicate index followed by object indices.
type Key = Vec<u32>;

/// A fluent ground atom, interned: an index into [`Grounder::keys`]. Conditions and effects of
/// the candidates refer to atoms by this id, so each atom's key is stored once, not once per
/// occurrence.
type AtomId = u32;

#[derive(Clone, Debug)]
enum GC {
    True,
    False,
    Atom(AtomId, bool),
    And(Vec<GC>),
    Or(Vec<GC>),
}

#[derive(Clone, Debug)]
enum GE {
    And(Vec<GE>),
    Add(AtomId),
    Del(AtomId),
    Reward(f64),
    When(GC, Box<GE>),
    Prob(Vec<(f64, GE)>),
}

fn and(parts: Vec<GC>) -> GC {
    let mut out = Vec::new();
    for p in parts {
        match p {
            GC::True => {}
            GC::False => return GC::False,
            GC::And(inner) => out.extend(inner),
            other => out.push(other),
        }
    }
    match out.len() {
        0 => GC::True,
        1 => out.pop().unwrap_or(GC::True),
        _ => GC::And(out),
    }
}

fn or(parts: Vec<GC>) -> GC {
    let mut out = Vec::new();
    for p in parts {
        match p {
            GC::False => {}
            GC::True => return GC::True,
            GC::Or(inner) => out.extend(inner),
            other => out.push(other),
        }
    }
    match out.len() {
        0 => GC::False,
        1 => out.pop().unwrap_or(GC::False),
        _ => GC::Or(out),
    }
}

struct Grounder<'a> {
    domain: &'a Domain,
    problem: &'a ProblemDef,
    file: String,
    parents: HashMap<&'a str, &'a str>,
    objects: Vec<(Name, Name)>,
    object_index: HashMap<Name, u32>,
    predicates: HashMap<&'a str, (u32, usize)>,
    fluent: Vec<bool>,
    static_true: HashSet<Key>,
    /// Interned fluent atoms: key to id, and the keys by id.
    atom_ids: HashMap<Key, AtomId>,
    keys: Vec<Key>,
    /// The fluent atoms of `:init`, without repeats, in order of appearance.
    fluent_init: Vec<AtomId>,
    /// Reused for the key of the atom being grounded.
    scratch: Key,
}

struct Candidate {
    schema: usize,
    args: Vec<u32>,
    pre: GC,
    eff: GE,
}

impl<'a> Grounder<'a> {
    fn new(domain: &'a Domain, problem: &'a ProblemDef) -> Result<Self> {
        let file = format!("domain {} / problem {}", domain.name, problem.name);
        let mut g = Grounder {
            domain,
            problem,
            file,
            parents: HashMap::with_capacity(domain.types.len()),
            objects: Vec::with_capacity(domain.constants.len() + problem.objects.len()),
            object_index: HashMap::with_capacity(domain.constants.len() + problem.objects.len()),
            predicates: HashMap::with_capacity(domain.predicates.len()),
            fluent: Vec::new(),
            static_true: HashSet::new(),
            atom_ids: HashMap::new(),
            keys: Vec::new(),
            fluent_init: Vec::new(),
            scratch: Vec::new(),
        };
        for t in &domain.types {
            g.parents.insert(&t.name, &t.ty);
        }
        for o in domain.constants.iter().chain(&problem.objects) {
            g.check_type(&o.ty, Pos::default())?;
            if !g.object_index.contains_key(o.name.as_str()) {
                g.object_index
                    .insert(o.name.clone(), g.objects.len() as u32);
                g.objects.push((o.name.clone(), o.ty.clone()));
            }
        }
        for (i, p) in domain.predicates.iter().enumerate() {
            for t in &p.parameters {
                g.check_type(&t.ty, Pos::default())?;
            }
            g.predicates.insert(&p.name, (i as u32, p.parameters.len()));
        }
        g.fluent = vec![false; domain.predicates.len()];
        for a in &domain.actions {
            g.mark_fluents(&a.effect)?;
        }
        let mut in_init = Vec::new();
        for atom in &problem.init {
            let key = g.ground_atom(atom, &[])?;
            if g.fluent[key[0] as usize] {
                let id = g.intern(&key);
                if in_init.len() <= id as usize {
                    in_init.resize(id as usize + 1, false);
                }
                if !in_init[id as usize] {
                    in_init[id as usize] = true;
                    g.fluent_init.push(id);
                }
            } else {
                g.static_true.insert(key);
            }
        }
        Ok(g)
    }

    /// The id of fluent atom `key`, interning it if new.
    fn intern(&mut self, key: &[u32]) -> AtomId {
        if let Some(&id) = self.atom_ids.get(key) {
            return id;
        }
        let id = self.keys.len() as AtomId;
        self.keys.push(key.to_vec());
        self.atom_ids.insert(key.to_vec(), id);
        id
    }

    fn unknown(&self, what: &'static str, name: &str, pos: Pos) -> Error {
        Error::Unknown {
            file: self.file.clone(),
            line: pos.line,
            column: pos.column,
            what,
            name: name.into(),
        }
    }

    fn check_type(&self, ty: &str, pos: Pos) -> Result<()> {
        if ty == "object" || self.parents.contains_key(ty) {
            Ok(())
        } else {
            Err(self.unknown("type", ty, pos))
        }
    }

    fn is_subtype(&self, ty: &str, of: &str) -> bool {
        let mut ty = ty.to_string();
        for _ in 0..=self.parents.len() {
            if ty == of {
                return true;
            }
            match self.parents.get(ty.as_str()) {
                Some(p) => ty = (*p).to_string(),
                None => return of == "object",
            }
        }
        false
    }

    fn objects_of(&self, ty: &str) -> Vec<u32> {
        (0..self.objects.len() as u32)
            .filter(|&i| self.is_subtype(&self.objects[i as usize].1, ty))
            .collect()
    }

    fn mark_fluents(&mut self, e: &Eff) -> Result<()> {
        match e {
            Eff::And(es) => es.iter().try_for_each(|e| self.mark_fluents(e)),
            Eff::Add(a) | Eff::Del(a) => {
                let (i, _) = *self
                    .predicates
                    .get(a.predicate.as_str())
                    .ok_or_else(|| self.unknown("predicate", &a.predicate, a.pos))?;
                self.fluent[i as usize] = true;
                Ok(())
            }
            Eff::Forall(_, e) | Eff::When(_, e) => self.mark_fluents(e),
            Eff::Probabilistic(bs) => bs.iter().try_for_each(|(_, e)| self.mark_fluents(e)),
            Eff::Increase(..) => Ok(()),
        }
    }

    fn term(&self, t: &Term, env: &[(&str, u32)], pos: Pos) -> Result<u32> {
        match t {
            Term::Var(v) => env
                .iter()
                .rev()
                .find(|(n, _)| n == v)
                .map(|(_, o)| *o)
                .ok_or_else(|| self.unknown("variable", v, pos)),
            Term::Name(n) => self
                .object_index
                .get(n.as_str())
                .copied()
                .ok_or_else(|| self.unknown("object", n, pos)),
        }
    }

    /// Writes the key of `a` under `env` into `key`.
    fn atom_key(&self, a: &AtomicFormula, env: &[(&str, u32)], key: &mut Key) -> Result<()> {
        let (i, arity) = *self
            .predicates
            .get(a.predicate.as_str())
            .ok_or_else(|| self.unknown("predicate", &a.predicate, a.pos))?;
        if a.args.len() != arity {
            return Err(self.unknown(
                "arity of predicate",
                &format!("{} with {} arguments", a.predicate, a.args.len()),
                a.pos,
            ));
        }
        key.clear();
        key.push(i);
        for t in &a.args {
            key.push(self.term(t, env, a.pos)?);
        }
        Ok(())
    }

    fn ground_atom(&self, a: &AtomicFormula, env: &[(&str, u32)]) -> Result<Key> {
        let mut key = Vec::with_capacity(a.args.len() + 1);
        self.atom_key(a, env, &mut key)?;
        Ok(key)
    }

    /// The interned id of fluent atom `a` under `env`, or `None` for a static atom together
    /// with whether it holds.
    fn fluent_atom(
        &mut self,
        a: &AtomicFormula,
        env: &[(&str, u32)],
    ) -> Result<std::result::Result<AtomId, bool>> {
        let mut key = std::mem::take(&mut self.scratch);
        let r = self.atom_key(a, env, &mut key);
        let out = r.map(|()| {
            if self.fluent[key[0] as usize] {
                Ok(self.intern(&key))
            } else {
                Err(self.static_true.contains(&key))
            }
        });
        self.scratch = key;
        out
    }

    /// Every binding of `vars`, in lexicographic object order.
    fn bindings(&self, vars: &[Typed], pos: Pos) -> Result<Bindings> {
        let mut domains = Vec::with_capacity(vars.len());
        let mut count: u64 = 1;
        for v in vars {
            self.check_type(&v.ty, pos)?;
            let objs = self.objects_of(&v.ty);
            count = count.saturating_mul(objs.len() as u64);
            domains.push(objs);
        }
        if count > MAX_BINDINGS {
            return Err(Error::TooLarge {
                action: format!("{} variables at {}:{}", vars.len(), pos.line, pos.column),
                message: format!("{count} bindings"),
            });
        }
        Ok(Bindings {
            domains,
            count: count as usize,
        })
    }

    fn gd(&mut self, g: &'a Gd, env: &mut Vec<(&'a str, u32)>, positive: bool) -> Result<GC> {
        Ok(match g {
            Gd::And(gs) | Gd::Or(gs) => {
                let parts = gs
                    .iter()
                    .map(|x| self.gd(x, env, positive))
                    .collect::<Result<Vec<_>>>()?;
                if matches!(g, Gd::And(_)) == positive {
                    and(parts)
                } else {
                    or(parts)
                }
            }
            Gd::Not(x) => self.gd(x, env, !positive)?,
            Gd::Imply(a, b) => {
                let na = self.gd(a, env, !positive)?;
                let b = self.gd(b, env, positive)?;
                if positive {
                    or(vec![na, b])
                } else {
                    and(vec![na, b])
                }
            }
            Gd::Exists(vars, body) | Gd::Forall(vars, body) => {
                let mut parts = Vec::new();
                let bindings = self.bindings(vars, Pos::default())?;
                let mut b = Vec::with_capacity(vars.len());
                for i in 0..bindings.count {
                    bindings.get(i, &mut b);
                    let depth = env.len();
                    env.extend(vars.iter().map(|v| v.name.as_str()).zip(b.iter().copied()));
                    let part = self.gd(body, env, positive);
                    env.truncate(depth);
                    parts.push(part?);
                }
                if matches!(g, Gd::Forall(..)) == positive {
                    and(parts)
                } else {
                    or(parts)
                }
            }
            Gd::Equal(a, b, pos) => {
                let same = self.term(a, env, *pos)? == self.term(b, env, *pos)?;
                if same == positive {
                    GC::True
                } else {
                    GC::False
                }
            }
            Gd::Atom(a) => match self.fluent_atom(a, env)? {
                Ok(id) => GC::Atom(id, positive),
                Err(holds) if holds == positive => GC::True,
                Err(_) => GC::False,
            },
        })
    }

    fn eff(&mut self, e: &'a Eff, env: &mut Vec<(&'a str, u32)>) -> Result<GE> {
        Ok(match e {
            Eff::And(es) => GE::And(es.iter().map(|x| self.eff(x, env)).collect::<Result<_>>()?),
            // Effects only name fluent predicates (that is what makes them fluent).
            Eff::Add(a) => self
                .fluent_atom(a, env)?
                .map_or_else(|_| GE::And(Vec::new()), GE::Add),
            Eff::Del(a) => self
                .fluent_atom(a, env)?
                .map_or_else(|_| GE::And(Vec::new()), GE::Del),
            Eff::Forall(vars, body) => {
                let mut parts = Vec::new();
                let bindings = self.bindings(vars, Pos::default())?;
                let mut b = Vec::with_capacity(vars.len());
                for i in 0..bindings.count {
                    bindings.get(i, &mut b);
                    let depth = env.len();
                    env.extend(vars.iter().map(|v| v.name.as_str()).zip(b.iter().copied()));
                    let part = self.eff(body, env);
                    env.truncate(depth);
                    parts.push(part?);
                }
                GE::And(parts)
            }
            Eff::When(c, body) => match self.gd(c, env, true)? {
                GC::False => GE::And(Vec::new()),
                GC::True => self.eff(body, env)?,
                c => GE::When(c, Box::new(self.eff(body, env)?)),
            },
            Eff::Probabilistic(bs) => GE::Prob(
                bs.iter()
                    .map(|(p, x)| Ok((*p, self.eff(x, env)?)))
                    .collect::<Result<_>>()?,
            ),
            Eff::Increase(f, v, pos) => {
                if f != "reward" {
                    return Err(Error::Unsupported {
                        file: self.file.clone(),
                        line: pos.line,
                        column: pos.column,
                        message: format!("numeric fluent `{f}` (only `reward` is supported)"),
                    });
                }
                GE::Reward(*v)
            }
        })
    }

    fn run(mut self) -> Result<Task> {
        let domain = self.domain;
        let problem = self.problem;
        let mut candidates = Vec::new();
        for (si, schema) in domain.actions.iter().enumerate() {
            let bindings = self.bindings(&schema.parameters, schema.pos)?;
            let mut b = Vec::with_capacity(schema.parameters.len());
            let mut env: Vec<(&str, u32)> = Vec::new();
            for i in 0..bindings.count {
                bindings.get(i, &mut b);
                env.clear();
                env.extend(
                    schema
                        .parameters
                        .iter()
                        .map(|v| v.name.as_str())
                        .zip(b.iter().copied()),
                );
                let pre = self.gd(&schema.precondition, &mut env, true)?;
                if matches!(pre, GC::False) {
                    continue;
                }
                let eff = self.eff(&schema.effect, &mut env)?;
                candidates.push(Candidate {
                    schema: si,
                    args: b.clone(),
                    pre,
                    eff,
                });
            }
        }
        let goal = self.gd(&problem.goal, &mut Vec::new(), true)?;
        // Relaxed reachability fixpoint over interned atoms.
        let mut reached = vec![false; self.keys.len()];
        for &a in &self.fluent_init {
            reached[a as usize] = true;
        }
        let mut enabled = vec![false; candidates.len()];
        let mut adds = Vec::new();
        loop {
            let mut changed = false;
            for (c, on) in candidates.iter().zip(enabled.iter_mut()) {
                if !*on && relaxed(&c.pre, &reached) {
                    *on = true;
                    changed = true;
                }
                if *on {
                    adds.clear();
                    relaxed_adds(&c.eff, &reached, &mut adds);
                    for &k in &adds {
                        if !reached[k as usize] {
                            reached[k as usize] = true;
                            changed = true;
                        }
                    }
                }
            }
            if !changed {
                break;
            }
        }
        // Reached atoms, numbered in key order; `ids` maps interned ids to them (NONE: never
        // reached, so false).
        let mut order: Vec<AtomId> = (0..self.keys.len() as AtomId)
            .filter(|&i| reached[i as usize])
            .collect();
        order.sort_unstable_by(|&a, &b| self.keys[a as usize].cmp(&self.keys[b as usize]));
        let mut ids = vec![NONE; self.keys.len()];
        for (i, &a) in order.iter().enumerate() {
            ids[a as usize] = i as u32;
        }
        let atoms: Vec<String> = order
            .iter()
            .map(|&a| self.atom_name(&self.keys[a as usize]))
            .collect();
        drop(order);
        self.atom_ids = HashMap::new();
        let mut actions = Vec::new();
        for (c, _) in candidates.into_iter().zip(&enabled).filter(|(_, on)| **on) {
            let schema = &domain.actions[c.schema];
            let mut name = format!("({}", schema.name);
            for &o in &c.args {
                name.push(' ');
                name.push_str(&self.objects[o as usize].0);
            }
            name.push(')');
            let pre = to_condition(&c.pre, &ids);
            let disjuncts = dnf(&pre).ok_or_else(|| Error::TooLarge {
                action: name.clone(),
                message: format!("precondition has over {MAX_DISJUNCTS} disjuncts"),
            })?;
            if disjuncts.is_empty() {
                continue;
            }
            let effect = to_effect(&c.eff, &ids);
            drop(c);
            let last = disjuncts.len() - 1;
            let mut effect = Some(effect);
            for (i, precondition) in disjuncts.into_iter().enumerate() {
                let effect = if i == last {
                    effect.take().unwrap_or_else(Effect::none)
                } else {
                    effect.clone().unwrap_or_else(Effect::none)
                };
                actions.push(Action {
                    name: if i == last {
                        std::mem::take(&mut name)
                    } else {
                        name.clone()
                    },
                    precondition,
                    effect,
                });
            }
        }
        actions.shrink_to_fit();
        let mut init: Vec<u32> = self.fluent_init.iter().map(|&k| ids[k as usize]).collect();
        init.sort_unstable();
        let goal = to_condition(&goal, &ids);
        tracing::debug!(atoms = atoms.len(), actions = actions.len(), "grounded");
        Ok(Task {
            name: problem.name.to_string(),
            domain: domain.name.to_string(),
            atoms,
            actions,
            init,
            goal,
            goal_reward: problem.goal_reward,
            metric: problem.metric.as_ref().map(|m| Metric {
                sense: if m.maximize {
                    MetricSense::Maximize
                } else {
                    MetricSense::Minimize
                },
                expression: m.expression.clone(),
            }),
        })
    }

    fn atom_name(&self, k: &Key) -> String {
        let mut s = format!("({}", self.domain.predicates[k[0] as usize].name);
        for &o in &k[1..] {
            s.push(' ');
            s.push_str(&self.objects[o as usize].0);
        }
        s.push(')');
        s
    }
}

/// Marks an interned atom that was never reached.
const NONE: u32 = u32::MAX;

/// The bindings of a list of variables: the product of their object lists, in lexicographic
/// order, produced one at a time.
struct Bindings {
    domains: Vec<Vec<u32>>,
    count: usize,
}

impl Bindings {
    /// Binding `i` (of `count`) into `out`.
    fn get(&self, mut i: usize, out: &mut Vec<u32>) {
        out.clear();
        out.resize(self.domains.len(), 0);
        for (slot, d) in out.iter_mut().zip(&self.domains).rev() {
            *slot = d[i % d.len()];
            i /= d.len();
        }
    }
}

fn relaxed(c: &GC, reached: &[bool]) -> bool {
    match c {
        GC::True => true,
        GC::False => false,
        GC::Atom(k, true) => reached[*k as usize],
        GC::Atom(_, false) => true,
        GC::And(cs) => cs.iter().all(|c| relaxed(c, reached)),
        GC::Or(cs) => cs.iter().any(|c| relaxed(c, reached)),
    }
}

fn relaxed_adds(e: &GE, reached: &[bool], out: &mut Vec<AtomId>) {
    match e {
        GE::And(es) => es.iter().for_each(|e| relaxed_adds(e, reached, out)),
        GE::Add(k) => out.push(*k),
        GE::Del(_) | GE::Reward(_) => {}
        GE::When(c, e) => {
            if relaxed(c, reached) {
                relaxed_adds(e, reached, out);
            }
        }
        GE::Prob(bs) => bs.iter().for_each(|(_, e)| relaxed_adds(e, reached, out)),
    }
}

fn simplify_and(parts: Vec<Condition>) -> Condition {
    let mut out = Vec::new();
    for p in parts {
        match p {
            Condition::And(inner) => out.extend(inner),
            Condition::Or(ref inner) if inner.is_empty() => return Condition::falsity(),
            other => out.push(other),
        }
    }
    if out.len() == 1 {
        out.pop().unwrap_or_else(Condition::truth)
    } else {
        Condition::And(out)
    }
}

fn simplify_or(parts: Vec<Condition>) -> Condition {
    let mut out = Vec::new();
    for p in parts {
        match p {
            Condition::Or(inner) => out.extend(inner),
            Condition::And(ref inner) if inner.is_empty() => return Condition::truth(),
            other => out.push(other),
        }
    }
    if out.len() == 1 {
        out.pop().unwrap_or_else(Condition::falsity)
    } else {
        Condition::Or(out)
    }
}

/// A grounded condition with atoms as ids; unreached atoms are false.
fn to_condition(c: &GC, ids: &[u32]) -> Condition {
    match c {
        GC::True => Condition::truth(),
        GC::False => Condition::falsity(),
        GC::Atom(k, positive) => match ids.get(*k as usize).filter(|&&a| a != NONE) {
            Some(&a) => Condition::Lit(Lit {
                atom: a,
                positive: *positive,
            }),
            None if *positive => Condition::falsity(),
            None => Condition::truth(),
        },
        GC::And(cs) => simplify_and(cs.iter().map(|c| to_condition(c, ids)).collect()),
        GC::Or(cs) => simplify_or(cs.iter().map(|c| to_condition(c, ids)).collect()),
    }
}

/// The condition's disjunctive normal form: consistent, sorted, deduplicated conjunctions of
/// literals (none when the condition is unsatisfiable); `None` when it grows too large.
fn dnf(c: &Condition) -> Option<Vec<Vec<Lit>>> {
    let raw = match c {
        Condition::Lit(l) => vec![vec![*l]],
        Condition::Or(cs) => {
            let mut out = Vec::new();
            for c in cs {
                out.extend(dnf(c)?);
                if out.len() > MAX_DISJUNCTS {
                    return None;
                }
            }
            out
        }
        Condition::And(cs) => {
            let mut acc = vec![Vec::new()];
            for c in cs {
                let part = dnf(c)?;
                let mut next = Vec::with_capacity(acc.len() * part.len());
                for a in &acc {
                    for b in &part {
                        let mut x: Vec<Lit> = a.clone();
                        x.extend_from_slice(b);
                        next.push(x);
                    }
                }
                if next.len() > MAX_DISJUNCTS {
                    return None;
                }
                acc = next;
            }
            acc
        }
    };
    let mut out: Vec<Vec<Lit>> = Vec::new();
    for mut conj in raw {
        conj.sort();
        conj.dedup();
        let contradictory = conj
            .windows(2)
            .any(|w| w[0].atom == w[1].atom && w[0].positive != w[1].positive);
        if !contradictory && !out.contains(&conj) {
            out.push(conj);
        }
    }
    Some(out)
}

/// The task atom of interned atom `k`, if it was reached.
fn atom_id(ids: &[u32], k: AtomId) -> Option<u32> {
    ids.get(k as usize).copied().filter(|&a| a != NONE)
}

fn is_none(e: &Effect) -> bool {
    matches!(e, Effect::And(es) if es.is_empty())
}

fn to_effect(e: &GE, ids: &[u32]) -> Effect {
    match e {
        GE::And(es) => {
            let mut out = Vec::new();
            for x in es {
                match to_effect(x, ids) {
                    Effect::And(inner) => out.extend(inner),
                    other => out.push(other),
                }
            }
            if out.len() == 1 {
                out.pop().unwrap_or_else(Effect::none)
            } else {
                Effect::And(out)
            }
        }
        // Every add of an enabled action was reached; deleting a never-reached atom is a no-op.
        GE::Add(k) => atom_id(ids, *k).map_or_else(Effect::none, Effect::Add),
        GE::Del(k) => atom_id(ids, *k).map_or_else(Effect::none, Effect::Del),
        GE::Reward(r) => Effect::Reward(*r),
        GE::When(c, body) => {
            let c = to_condition(c, ids);
            let body = to_effect(body, ids);
            match c {
                _ if is_none(&body) => Effect::none(),
                Condition::Or(ref cs) if cs.is_empty() => Effect::none(),
                Condition::And(ref cs) if cs.is_empty() => body,
                c => Effect::When(c, Box::new(body)),
            }
        }
        GE::Prob(bs) => {
            let branches: Vec<(f64, Effect)> = bs
                .iter()
                .map(|(p, x)| (*p, to_effect(x, ids)))
                .filter(|(p, x)| *p > 0.0 && !is_none(x))
                .collect();
            match branches.as_slice() {
                [] => Effect::none(),
                [(p, _)] if *p >= 1.0 => branches
                    .into_iter()
                    .next()
                    .map_or_else(Effect::none, |b| b.1),
                _ => Effect::Probabilistic(branches),
            }
        }
    }
}
