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
    /// Per action `a`, words `2aW..2aW+W` are the atoms its precondition needs true and the
    /// next `W` those it needs false (`W` words per state).
    masks: Vec<u64>,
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
    /// Per outcome: its probability, and its add masks then delete masks (`2W` words).
    flat_probs: Vec<f64>,
    flat_masks: Vec<u64>,
}

/// The outcomes of an effect without `when`, appended to `probs` and `masks` (adds then
/// deletes); `false` (and nothing appended) when it has a `when` or more than 256 outcomes.
fn flatten_into(e: &Effect, words: usize, probs: &mut Vec<f64>, masks: &mut Vec<u64>) -> bool {
    let mut p = Vec::new();
    let mut m = Vec::new();
    if !flatten(e, words, &mut p, &mut m) {
        return false;
    }
    probs.extend_from_slice(&p);
    masks.extend_from_slice(&m);
    true
}

/// The outcomes of `e` into `probs` and `masks` (`2 * words` words each), zero-probability
/// ones included; `false` on a `when` or more than 256 outcomes.
fn flatten(e: &Effect, words: usize, probs: &mut Vec<f64>, masks: &mut Vec<u64>) -> bool {
    let w2 = 2 * words;
    let unit = |probs: &mut Vec<f64>, masks: &mut Vec<u64>| {
        probs.clear();
        probs.push(1.0);
        masks.clear();
        masks.resize(w2, 0);
    };
    match e {
        Effect::And(es) => {
            unit(probs, masks);
            let (mut pp, mut pm) = (Vec::new(), Vec::new());
            for x in es {
                if !flatten(x, words, &mut pp, &mut pm) {
                    return false;
                }
                if pp.len() == 1 {
                    // One outcome (the usual case): merge in place.
                    for p in probs.iter_mut() {
                        *p *= pp[0];
                    }
                    for chunk in masks.chunks_mut(w2) {
                        chunk.iter_mut().zip(&pm).for_each(|(a, b)| *a |= b);
                    }
                    continue;
                }
                let mut np = Vec::with_capacity(probs.len() * pp.len());
                let mut nm = Vec::with_capacity(masks.len() * pp.len());
                for (i, pa) in probs.iter().enumerate() {
                    let ma = &masks[i * w2..(i + 1) * w2];
                    for (j, pb) in pp.iter().enumerate() {
                        let mb = &pm[j * w2..(j + 1) * w2];
                        np.push(pa * pb);
                        nm.extend(ma.iter().zip(mb).map(|(a, b)| a | b));
                    }
                }
                if np.len() > 256 {
                    return false;
                }
                *probs = np;
                *masks = nm;
            }
            true
        }
        Effect::Add(a) | Effect::Del(a) => {
            unit(probs, masks);
            let offset = if matches!(e, Effect::Add(_)) {
                0
            } else {
                words
            };
            pamdp_core::task::set(&mut masks[offset..], *a, true);
            true
        }
        Effect::Reward(_) => {
            unit(probs, masks);
            true
        }
        Effect::When(..) => false,
        Effect::Probabilistic(bs) => {
            probs.clear();
            masks.clear();
            let mut rest = 1.0;
            let (mut bp, mut bm) = (Vec::new(), Vec::new());
            for (p, x) in bs {
                rest -= p;
                if !flatten(x, words, &mut bp, &mut bm) {
                    return false;
                }
                probs.extend(bp.iter().map(|q| p * q));
                masks.extend_from_slice(&bm);
                if probs.len() > 256 {
                    return false;
                }
            }
            if rest > 1e-12 {
                probs.push(rest);
                masks.resize(masks.len() + w2, 0);
            }
            if probs.len() > 256 {
                return false;
            }
            // Drop zero-probability outcomes.
            let mut keep = 0;
            for i in 0..probs.len() {
                if probs[i] > 0.0 {
                    probs[keep] = probs[i];
                    masks.copy_within(i * w2..(i + 1) * w2, keep * w2);
                    keep += 1;
                }
            }
            probs.truncate(keep);
            masks.truncate(keep * w2);
            true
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
        let mut masks = vec![0u64; 2 * words * n];
        let mut trigger_count = vec![0u32; task.atoms.len() + 1];
        let mut trigger_of = Vec::with_capacity(n);
        let mut untriggered = Vec::new();
        for (i, a) in task.actions.iter().enumerate() {
            let m = &mut masks[2 * words * i..2 * words * (i + 1)];
            for l in &a.precondition {
                let offset = if l.positive { 0 } else { words };
                pamdp_core::task::set(&mut m[offset..offset + words], l.atom, true);
            }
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
        let mut flat_masks = Vec::new();
        flat_start.push(0u32);
        for a in &task.actions {
            flat_ok.push(flatten_into(
                &a.effect,
                words,
                &mut flat_probs,
                &mut flat_masks,
            ));
            flat_start.push(flat_probs.len() as u32);
        }
        flat_probs.shrink_to_fit();
        flat_masks.shrink_to_fit();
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
            masks,
            trigger_start,
            trigger_acts,
            untriggered,
            scratch: Vec::new(),
            next: vec![0; words],
            flat_start,
            flat_ok,
            flat_probs,
            flat_masks,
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
        let w = s.len();
        let m = &self.masks[2 * w * a as usize..2 * w * (a as usize + 1)];
        let (pos, neg) = m.split_at(w);
        s.iter()
            .zip(pos)
            .zip(neg)
            .all(|((w, p), n)| w & p == *p && w & n == 0)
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
        let words = state.len();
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
                    let masks = &self.flat_masks[2 * words * o..2 * words * (o + 1)];
                    for w in 0..words {
                        next[w] = (state[w] & !masks[words + w]) | masks[w];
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
