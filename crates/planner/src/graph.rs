//! The explored part of a task's state space: stored states and, for expanded states, the
//! applicable actions with their successor distributions (computed once, then reused).

use std::collections::HashMap;

use pamdp_core::task::{Effect, Task};

use crate::store::StateStore;

const NONE: u32 = u32::MAX;

/// States found so far, with a cache of their transitions.
///
/// Everything per action is kept in flat arrays indexed by action (no `Vec` per action):
/// precondition masks, the trigger lists, and the state-independent outcomes.
#[derive(Debug)]
pub struct Graph<'t> {
    /// The task.
    pub task: &'t Task,
    /// The states, numbered in order of discovery (the initial state is 0).
    pub store: StateStore,
    goal: Vec<bool>,
    expansion: Vec<u32>,
    act_start: Vec<u32>,
    acts: Vec<u32>,
    out_start: Vec<u32>,
    /// Per outcome, its probability as an index into `prob_values`: the distinct probabilities
    /// of a task are few, so 4 bytes per outcome instead of 8.
    probs: Vec<u32>,
    prob_values: Vec<f64>,
    prob_index: HashMap<u64, u32>,
    succs: Vec<u32>,
    /// Per action `a`, `pre_words[pre_start[a]..pre_start[a + 1]]` is its precondition: the
    /// atoms it needs true (`set`) and false (`clear`), word by word.
    pre_start: Vec<u32>,
    pre_words: Vec<Word>,
    /// The actions whose first positive precondition is atom `i`:
    /// `trigger_acts[trigger_start[i]..trigger_start[i + 1]]`.
    trigger_start: Vec<u32>,
    trigger_acts: Vec<u32>,
    untriggered: Vec<u32>,
    scratch: Vec<u64>,
    next: Vec<u64>,
    /// Per action whose effect has no `when`: its outcomes, the same in every state, are
    /// `flat_start[a]..flat_start[a + 1]` (empty when it has a `when`, see `flat_ok`).
    flat_start: Vec<u32>,
    flat_ok: Vec<bool>,
    /// Per outcome `o`: its probability, and its adds (`set`) and deletes (`clear`),
    /// `flat_words[flat_mask_start[o]..flat_mask_start[o + 1]]`.
    flat_probs: Vec<f64>,
    flat_mask_start: Vec<u32>,
    flat_words: Vec<Word>,
}

/// One word of a sparse mask over a state's bitset: the word's index, the bits to set (for a
/// precondition: needed true) and the bits to clear (needed false). A mask is a list of these,
/// ascending and without repeats, holding only the words it touches, so an action costs memory
/// by the atoms it names, not by the task's atom count.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Word {
    at: u32,
    set: u64,
    clear: u64,
}

/// The union of two sparse masks.
fn merge(a: &[Word], b: &[Word]) -> Vec<Word> {
    let mut out = Vec::with_capacity(a.len() + b.len());
    let (mut i, mut j) = (0, 0);
    while i < a.len() || j < b.len() {
        match (a.get(i), b.get(j)) {
            (Some(x), Some(y)) if x.at == y.at => {
                out.push(Word {
                    at: x.at,
                    set: x.set | y.set,
                    clear: x.clear | y.clear,
                });
                i += 1;
                j += 1;
            }
            (Some(x), Some(y)) if x.at < y.at => {
                out.push(*x);
                i += 1;
            }
            (Some(_), Some(y)) | (None, Some(y)) => {
                out.push(*y);
                j += 1;
            }
            (Some(x), None) => {
                out.push(*x);
                i += 1;
            }
            (None, None) => break,
        }
    }
    out
}

/// The mask of one atom, set (`true`) or cleared.
fn single(atom: u32, set: bool) -> Vec<Word> {
    let bit = 1u64 << (atom % 64);
    vec![Word {
        at: atom / 64,
        set: if set { bit } else { 0 },
        clear: if set { 0 } else { bit },
    }]
}

/// The outcomes of `e`, each a probability and a sparse mask (adds in `set`, deletes in
/// `clear`), zero-probability ones left out; `None` on a `when` or more than 256 outcomes.
fn flatten(e: &Effect) -> Option<Vec<(f64, Vec<Word>)>> {
    match e {
        Effect::And(es) => {
            let mut acc: Vec<(f64, Vec<Word>)> = vec![(1.0, Vec::new())];
            for x in es {
                let part = flatten(x)?;
                if part.len() == 1 {
                    // One outcome (the usual case): merge in place.
                    let (p, m) = &part[0];
                    for (q, n) in &mut acc {
                        *q *= p;
                        *n = merge(n, m);
                    }
                    continue;
                }
                let mut next = Vec::with_capacity(acc.len() * part.len());
                for (pa, ma) in &acc {
                    for (pb, mb) in &part {
                        next.push((pa * pb, merge(ma, mb)));
                    }
                }
                if next.len() > 256 {
                    return None;
                }
                acc = next;
            }
            Some(acc)
        }
        Effect::Add(a) => Some(vec![(1.0, single(*a, true))]),
        Effect::Del(a) => Some(vec![(1.0, single(*a, false))]),
        Effect::Reward(_) => Some(vec![(1.0, Vec::new())]),
        Effect::When(..) => None,
        Effect::Probabilistic(bs) => {
            let mut out = Vec::new();
            let mut rest = 1.0;
            for (p, x) in bs {
                rest -= p;
                out.extend(flatten(x)?.into_iter().map(|(q, m)| (p * q, m)));
                if out.len() > 256 {
                    return None;
                }
            }
            if rest > 1e-12 {
                out.push((rest, Vec::new()));
            }
            if out.len() > 256 {
                return None;
            }
            out.retain(|(p, _)| *p > 0.0);
            Some(out)
        }
    }
}

/// The probabilities of one entry's outcomes, in outcome order (as stored: indices into the
/// graph's table of distinct probabilities).
#[derive(Clone, Copy, Debug)]
pub struct Probs<'g> {
    ids: &'g [u32],
    values: &'g [f64],
}

impl<'g> Probs<'g> {
    /// The number of outcomes.
    pub fn len(&self) -> usize {
        self.ids.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.ids.is_empty()
    }

    /// The probabilities, in outcome order.
    pub fn iter(&self) -> impl Iterator<Item = &'g f64> + 'g {
        let (ids, values) = (self.ids, self.values);
        ids.iter().map(move |&i| &values[i as usize])
    }
}

impl std::ops::Index<usize> for Probs<'_> {
    type Output = f64;
    fn index(&self, i: usize) -> &f64 {
        &self.values[self.ids[i] as usize]
    }
}

impl<'t> Graph<'t> {
    /// A graph holding only the initial state.
    pub fn new(task: &'t Task) -> Self {
        let words = task.words();
        let n = task.actions.len();
        let mut pre_start = Vec::with_capacity(n + 1);
        let mut pre_words = Vec::new();
        pre_start.push(0u32);
        let mut trigger_count = vec![0u32; task.atoms.len() + 1];
        let mut trigger_of = Vec::with_capacity(n);
        let mut untriggered = Vec::new();
        for (i, a) in task.actions.iter().enumerate() {
            let mut m: Vec<Word> = Vec::new();
            for l in &a.precondition {
                m = merge(&m, &single(l.atom, l.positive));
            }
            pre_words.extend_from_slice(&m);
            pre_start.push(pre_words.len() as u32);
            match a.precondition.iter().find(|l| l.positive) {
                Some(l) if (l.atom as usize) < task.atoms.len() => {
                    trigger_count[l.atom as usize + 1] += 1;
                    trigger_of.push(l.atom);
                }
                _ => {
                    untriggered.push(i as u32);
                    trigger_of.push(u32::MAX);
                }
            }
        }
        // Counting sort of the actions by trigger atom (stable: in action order).
        for i in 1..trigger_count.len() {
            trigger_count[i] += trigger_count[i - 1];
        }
        let trigger_start = trigger_count;
        let mut fill = trigger_start.clone();
        let mut trigger_acts = vec![0u32; trigger_start.last().copied().unwrap_or(0) as usize];
        for (i, &t) in trigger_of.iter().enumerate() {
            if t != u32::MAX {
                trigger_acts[fill[t as usize] as usize] = i as u32;
                fill[t as usize] += 1;
            }
        }
        let mut flat_start = Vec::with_capacity(n + 1);
        let mut flat_ok = Vec::with_capacity(n);
        let mut flat_probs = Vec::new();
        let mut flat_mask_start = vec![0u32];
        let mut flat_words = Vec::new();
        flat_start.push(0u32);
        for a in &task.actions {
            let outcomes = flatten(&a.effect);
            flat_ok.push(outcomes.is_some());
            for (p, m) in outcomes.into_iter().flatten() {
                flat_probs.push(p);
                flat_words.extend_from_slice(&m);
                flat_mask_start.push(flat_words.len() as u32);
            }
            flat_start.push(flat_probs.len() as u32);
        }
        pre_words.shrink_to_fit();
        flat_probs.shrink_to_fit();
        flat_mask_start.shrink_to_fit();
        flat_words.shrink_to_fit();
        let mut g = Graph {
            task,
            store: StateStore::new(words),
            goal: Vec::new(),
            expansion: Vec::new(),
            act_start: vec![0],
            acts: Vec::new(),
            out_start: vec![0],
            probs: Vec::new(),
            prob_values: Vec::new(),
            prob_index: HashMap::new(),
            succs: Vec::new(),
            pre_start,
            pre_words,
            trigger_start,
            trigger_acts,
            untriggered,
            scratch: Vec::new(),
            next: vec![0; words],
            flat_start,
            flat_ok,
            flat_probs,
            flat_mask_start,
            flat_words,
        };
        let s0 = task.initial_state();
        g.intern(&s0);
        g
    }

    fn intern(&mut self, s: &[u64]) -> u32 {
        let (id, new) = self.store.insert(s);
        if new {
            self.goal.push(self.task.is_goal(s));
            self.expansion.push(NONE);
        }
        id
    }

    /// The number of states found.
    pub fn len(&self) -> usize {
        self.store.len()
    }

    /// Whether the graph is empty (never: it holds the initial state).
    pub fn is_empty(&self) -> bool {
        self.store.is_empty()
    }

    /// Whether state `s` satisfies the goal.
    #[inline]
    pub fn is_goal(&self, s: u32) -> bool {
        self.goal[s as usize]
    }

    /// Whether state `s` has been expanded.
    #[inline]
    pub fn is_expanded(&self, s: u32) -> bool {
        self.expansion[s as usize] != NONE
    }

    fn applicable(&self, a: u32, s: &[u64]) -> bool {
        let r = self.pre_start[a as usize] as usize..self.pre_start[a as usize + 1] as usize;
        self.pre_words[r].iter().all(|m| {
            let w = s[m.at as usize];
            w & m.set == m.set && w & m.clear == 0
        })
    }

    /// Expands `s` (once): finds its applicable actions and their successors. Actions that
    /// surely leave the state unchanged are left out.
    pub fn expand(&mut self, s: u32) {
        if self.is_expanded(s) {
            return;
        }
        self.scratch.clear();
        self.scratch.extend_from_slice(self.store.get(s));
        let state = std::mem::take(&mut self.scratch);
        let mut next = std::mem::take(&mut self.next);
        let mut candidates: Vec<u32> = self.untriggered.clone();
        for (w, &word) in state.iter().enumerate() {
            let mut bits = word;
            while bits != 0 {
                let b = bits.trailing_zeros() as usize;
                bits &= bits - 1;
                let atom = w * 64 + b;
                if atom + 1 < self.trigger_start.len() {
                    let r =
                        self.trigger_start[atom] as usize..self.trigger_start[atom + 1] as usize;
                    candidates.extend_from_slice(&self.trigger_acts[r]);
                }
            }
        }
        candidates.sort_unstable();
        let mut nexts: Vec<(f64, u32)> = Vec::new();
        for a in candidates {
            if !self.applicable(a, &state) {
                continue;
            }
            let ai = a as usize;
            if self.flat_ok[ai] {
                // State-independent outcomes: apply the masks (deletes, then adds).
                nexts.clear();
                for o in self.flat_start[ai] as usize..self.flat_start[ai + 1] as usize {
                    let p = self.flat_probs[o];
                    let r = self.flat_mask_start[o] as usize..self.flat_mask_start[o + 1] as usize;
                    next.copy_from_slice(&state);
                    for m in &self.flat_words[r] {
                        let w = m.at as usize;
                        next[w] = (state[w] & !m.clear) | m.set;
                    }
                    let id = self.intern(&next);
                    match nexts.iter_mut().find(|(_, t)| *t == id) {
                        Some(e) => e.0 += p,
                        None => nexts.push((p, id)),
                    }
                }
                if nexts.len() == 1 && nexts[0].1 == s {
                    continue;
                }
                self.acts.push(a);
                for &(p, id) in &nexts {
                    let p = self.prob_id(p);
                    self.probs.push(p);
                    self.succs.push(id);
                }
            } else {
                let task = self.task;
                let succ = task.successors(&task.actions[ai], &state);
                if succ.len() == 1 && succ[0].state == state {
                    continue;
                }
                self.acts.push(a);
                for o in succ {
                    let id = self.intern(&o.state);
                    let p = self.prob_id(o.probability);
                    self.probs.push(p);
                    self.succs.push(id);
                }
            }
            self.out_start.push(self.probs.len() as u32);
        }
        self.expansion[s as usize] = (self.act_start.len() - 1) as u32;
        self.act_start.push(self.acts.len() as u32);
        self.scratch = state;
        self.next = next;
    }

    /// The applicable-action entries of state `s` (none until it is expanded): indices for
    /// [`Graph::action`] and [`Graph::outcomes`].
    #[inline]
    pub fn entries(&self, s: u32) -> std::ops::Range<usize> {
        let e = self.expansion[s as usize];
        if e == NONE {
            return 0..0;
        }
        let e = e as usize;
        self.act_start[e] as usize..self.act_start[e + 1] as usize
    }

    /// The task action of entry `k`.
    #[inline]
    pub fn action(&self, k: usize) -> u32 {
        self.acts[k]
    }

    /// The successor probabilities and states of entry `k`.
    #[inline]
    pub fn outcomes(&self, k: usize) -> (Probs<'_>, &[u32]) {
        let r = self.out_start[k] as usize..self.out_start[k + 1] as usize;
        (
            Probs {
                ids: &self.probs[r.clone()],
                values: &self.prob_values,
            },
            &self.succs[r],
        )
    }

    /// The index of probability `p` in `prob_values` (bit-exact), adding it if new.
    fn prob_id(&mut self, p: f64) -> u32 {
        let values = &mut self.prob_values;
        *self.prob_index.entry(p.to_bits()).or_insert_with(|| {
            values.push(p);
            (values.len() - 1) as u32
        })
    }

    /// The number of applicable-action entries of all expanded states (entries are numbered
    /// `0..entry_count()`).
    pub fn entry_count(&self) -> usize {
        self.acts.len()
    }

    /// Bytes held by the stored states (arena and hash table).
    pub fn state_bytes(&self) -> usize {
        self.store.bytes()
    }

    /// Bytes held by the transition cache.
    pub fn transition_bytes(&self) -> usize {
        self.act_start.capacity() * 4
            + self.acts.capacity() * 4
            + self.out_start.capacity() * 4
            + self.probs.capacity() * 4
            + self.prob_values.capacity() * 8
            + self.prob_index.capacity() * 12
            + self.succs.capacity() * 4
            + self.expansion.capacity() * 4
            + self.goal.capacity()
    }
}
