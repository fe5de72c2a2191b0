//! The explored part of a task's state space: stored states and, for expanded states, the
//! applicable actions with their successor distributions (computed once, then reused).

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

use pamdp_core::task::{Effect, Task};

use crate::store::StateStore;

const NONE: u32 = u32::MAX;

/// The most outcomes of an action whose effect is flattened (see [`flatten`]).
const MAX_FLAT: usize = 256;

/// The slots of the table of an action's successors (`Graph::seen`): twice [`MAX_FLAT`], so it
/// is at most half full.
const SEEN_BITS: u32 = 9;
const SEEN: usize = 1 << SEEN_BITS;

/// States found so far, with a cache of their transitions.
///
/// Everything per action is kept in flat arrays indexed by action (no `Vec` per action):
/// precondition masks, the trigger lists, and the state-independent outcomes. Actions with the
/// same precondition share one mask, tested once per expanded state; outcomes with the same
/// adds and deletes share one mask, applied once per expanded state.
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
    prob_index: HashMap<u64, u32, BuildHasherDefault<BitsHasher>>,
    succs: Vec<u32>,
    /// The distinct preconditions: precondition `g` is
    /// `pre_words[pre_start[g]..pre_start[g + 1]]`, the atoms it needs true (`set`) and false
    /// (`clear`), word by word, and the actions that have it are
    /// `pre_acts[pre_act_start[g]..pre_act_start[g + 1]]`, ascending.
    pre_start: Vec<u32>,
    pre_words: Vec<Word>,
    /// For a task whose states are one word: precondition `g`'s atoms needed true and false,
    /// `pre_one[g]`, tested without reading `pre_words` (empty for wider states).
    pre_one: Vec<(u64, u64)>,
    pre_act_start: Vec<u32>,
    pre_acts: Vec<u32>,
    /// The preconditions whose lowest positive atom is atom `i`:
    /// `trigger_pres[trigger_start[i]..trigger_start[i + 1]]`; `untriggered` those with none.
    trigger_start: Vec<u32>,
    trigger_pres: Vec<u32>,
    untriggered: Vec<u32>,
    scratch: Vec<u64>,
    next: Vec<u64>,
    /// The applicable actions of the state being expanded.
    applicable_acts: Vec<u32>,
    /// Per action whose effect has no `when`: its outcomes, the same in every state, are
    /// `flat_start[a]..flat_start[a + 1]` (empty when it has a `when`, see `flat_ok`).
    flat_start: Vec<u32>,
    flat_ok: Vec<bool>,
    /// Per outcome `o`: its probability, its index in `prob_values`, and its adds and deletes
    /// as an index into the distinct masks, `mask_words[mask_start[m]..mask_start[m + 1]]`
    /// (adds in `set`, deletes in `clear`).
    flat_probs: Vec<f64>,
    flat_prob_ids: Vec<u32>,
    flat_masks: Vec<u32>,
    mask_start: Vec<u32>,
    mask_words: Vec<Word>,
    /// Per distinct mask, the successor it gave in the state being expanded, valid where
    /// `mask_stamp` holds that state's stamp.
    mask_succ: Vec<u32>,
    mask_stamp: Vec<u32>,
    /// The successors met so far of the action being expanded, an open-addressing table of
    /// [`SEEN`] slots: (stamp, state, position in `nexts`), a slot in use where it holds that
    /// action's stamp.
    seen: Box<[(u32, u32, u32); SEEN]>,
    /// The distinct successors of the action being expanded (at most [`MAX_FLAT`]).
    nexts: Box<[Next; MAX_FLAT]>,
    /// Per outcome `o`: the last sum of probabilities whose first outcome was `o`, as bits,
    /// and its index in `prob_values`. An action's outcomes merge alike in many states, so
    /// this answers most sums without a lookup in `prob_index`.
    sum_ids: Vec<(u64, u32)>,
    /// The stamp of the current expansion (masks) and action (successors); 0 is never used.
    stamp: u32,
}

/// One distinct successor of an action being expanded: its state, its probability, its
/// precomputed index in `prob_values` (`NONE` once two outcomes were summed into it) and its
/// first outcome.
#[derive(Clone, Copy, Debug, Default)]
struct Next {
    id: u32,
    p: f64,
    pid: u32,
    first: u32,
}

/// A hasher for the bit patterns of `f64` keys: one multiply and shift, no per-process key.
#[derive(Clone, Copy, Debug, Default)]
struct BitsHasher(u64);

impl Hasher for BitsHasher {
    fn finish(&self) -> u64 {
        self.0
    }

    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u64(u64::from(b));
        }
    }

    fn write_u64(&mut self, x: u64) {
        let h = (self.0 ^ x).wrapping_mul(0x9e37_79b9_7f4a_7c15);
        self.0 = h ^ (h >> 29);
    }
}

/// One word of a sparse mask over a state's bitset: the word's index, the bits to set (for a
/// precondition: needed true) and the bits to clear (needed false). A mask is a list of these,
/// ascending and without repeats, holding only the words it touches, so an action costs memory
/// by the atoms it names, not by the task's atom count.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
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

/// Adds one atom, set (`true`) or cleared, to a sparse mask: [`merge`] with [`single`], in
/// place.
fn add_atom(m: &mut Vec<Word>, atom: u32, set: bool) {
    let at = atom / 64;
    let bit = 1u64 << (atom % 64);
    let i = m.partition_point(|w| w.at < at);
    if m.get(i).is_none_or(|w| w.at != at) {
        m.insert(
            i,
            Word {
                at,
                set: 0,
                clear: 0,
            },
        );
    }
    if set {
        m[i].set |= bit;
    } else {
        m[i].clear |= bit;
    }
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

/// The index of probability `p` in `values` (bit-exact, through `index`), adding it if new.
fn intern_probability(
    values: &mut Vec<f64>,
    index: &mut HashMap<u64, u32, BuildHasherDefault<BitsHasher>>,
    p: f64,
) -> u32 {
    *index.entry(p.to_bits()).or_insert_with(|| {
        values.push(p);
        (values.len() - 1) as u32
    })
}

/// Items grouped by key, in CSR form: for each key `k` below `keys`, the items whose key is
/// `k` are `items[start[k]..start[k + 1]]`, ascending (a counting sort, stable). Items without
/// a key are left out.
fn group(keys: usize, key_of: impl Iterator<Item = Option<u32>> + Clone) -> (Vec<u32>, Vec<u32>) {
    let mut start = vec![0u32; keys + 1];
    for k in key_of.clone().flatten() {
        start[k as usize + 1] += 1;
    }
    for i in 1..start.len() {
        start[i] += start[i - 1];
    }
    let mut fill = start.clone();
    let mut items = vec![0u32; start[keys] as usize];
    for (i, k) in key_of.enumerate() {
        if let Some(k) = k {
            items[fill[k as usize] as usize] = i as u32;
            fill[k as usize] += 1;
        }
    }
    (start, items)
}

/// The outcomes of `e`, each a probability and a sparse mask (adds in `set`, deletes in
/// `clear`), zero-probability ones left out; `None` on a `when` or more than [`MAX_FLAT`] outcomes.
fn flatten(e: &Effect) -> Option<Vec<(f64, Vec<Word>)>> {
    match e {
        Effect::And(es)
            if es
                .iter()
                .all(|x| matches!(x, Effect::Add(_) | Effect::Del(_) | Effect::Reward(_))) =>
        {
            // Adds, deletes and rewards only (the usual case): one outcome of probability 1,
            // its mask the union of theirs.
            let mut m: Vec<Word> = Vec::new();
            for x in es {
                match *x {
                    Effect::Add(a) => add_atom(&mut m, a, true),
                    Effect::Del(a) => add_atom(&mut m, a, false),
                    _ => {}
                }
            }
            Some(vec![(1.0, m)])
        }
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
                if next.len() > MAX_FLAT {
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
                if out.len() > MAX_FLAT {
                    return None;
                }
            }
            if rest > 1e-12 {
                out.push((rest, Vec::new()));
            }
            if out.len() > MAX_FLAT {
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
        // The distinct preconditions, in order of first use, each with its actions.
        let mut pre_of: HashMap<Vec<Word>, u32> = HashMap::new();
        let mut pre_masks: Vec<Vec<Word>> = Vec::new();
        let mut pre_of_action = Vec::with_capacity(n);
        for a in &task.actions {
            let mut m: Vec<Word> = Vec::new();
            for l in &a.precondition {
                m = merge(&m, &single(l.atom, l.positive));
            }
            let next = pre_masks.len() as u32;
            let g = *pre_of.entry(m.clone()).or_insert(next);
            if g == next {
                pre_masks.push(m);
            }
            pre_of_action.push(g);
        }
        let pres = pre_masks.len();
        let mut pre_start = Vec::with_capacity(pres + 1);
        let mut pre_words = Vec::new();
        pre_start.push(0u32);
        for m in &pre_masks {
            pre_words.extend_from_slice(m);
            pre_start.push(pre_words.len() as u32);
        }
        let (pre_act_start, pre_acts) = group(pres, pre_of_action.iter().map(|&g| Some(g)));
        let pre_one = if words == 1 {
            pre_masks
                .iter()
                .map(|m| {
                    m.iter()
                        .fold((0, 0), |(set, clear), w| (set | w.set, clear | w.clear))
                })
                .collect()
        } else {
            Vec::new()
        };
        // Each precondition is triggered by its lowest positive atom: it can hold only where
        // that atom is true.
        let atoms = task.atoms.len();
        let trigger_of: Vec<Option<u32>> = pre_masks
            .iter()
            .map(|m| {
                m.iter()
                    .find(|w| w.set != 0)
                    .map(|w| w.at * 64 + w.set.trailing_zeros())
                    .filter(|&atom| (atom as usize) < atoms)
            })
            .collect();
        let (trigger_start, trigger_pres) = group(atoms, trigger_of.iter().copied());
        let untriggered = (0..pres as u32)
            .filter(|&g| trigger_of[g as usize].is_none())
            .collect();
        let mut flat_start = Vec::with_capacity(n + 1);
        let mut flat_ok = Vec::with_capacity(n);
        let mut flat_probs = Vec::new();
        let mut flat_masks = Vec::new();
        let mut mask_of: HashMap<Vec<Word>, u32> = HashMap::new();
        let mut mask_start = vec![0u32];
        let mut mask_words = Vec::new();
        flat_start.push(0u32);
        for a in &task.actions {
            let outcomes = flatten(&a.effect);
            flat_ok.push(outcomes.is_some());
            for (p, m) in outcomes.into_iter().flatten() {
                flat_probs.push(p);
                let next = (mask_start.len() - 1) as u32;
                let id = *mask_of.entry(m).or_insert_with_key(|m| {
                    mask_words.extend_from_slice(m);
                    mask_start.push(mask_words.len() as u32);
                    next
                });
                flat_masks.push(id);
            }
            flat_start.push(flat_probs.len() as u32);
        }
        let masks = mask_start.len() - 1;
        pre_words.shrink_to_fit();
        flat_probs.shrink_to_fit();
        flat_masks.shrink_to_fit();
        mask_start.shrink_to_fit();
        mask_words.shrink_to_fit();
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
            prob_index: HashMap::default(),
            succs: Vec::new(),
            pre_start,
            pre_words,
            pre_one,
            pre_act_start,
            pre_acts,
            trigger_start,
            trigger_pres,
            untriggered,
            scratch: Vec::new(),
            next: vec![0; words],
            applicable_acts: Vec::new(),
            flat_start,
            flat_ok,
            flat_probs,
            flat_prob_ids: Vec::new(),
            flat_masks,
            mask_start,
            mask_words,
            mask_succ: vec![0; masks],
            mask_stamp: vec![0; masks],
            seen: Box::new([(0, 0, 0); SEEN]),
            nexts: Box::new([Next::default(); MAX_FLAT]),
            sum_ids: Vec::new(),
            stamp: 0,
        };
        let ids = (0..g.flat_probs.len())
            .map(|o| g.prob_id(g.flat_probs[o]))
            .collect();
        g.flat_prob_ids = ids;
        g.sum_ids = vec![(0, NONE); g.flat_probs.len()];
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

    /// Expands `s` (once): finds its applicable actions and their successors. Actions that
    /// surely leave the state unchanged are left out.
    ///
    /// The applicable actions are those of the preconditions that hold in `s` (each tested
    /// once, where its trigger atom is true), in ascending order. A state-independent outcome
    /// is applied once per distinct mask; successors of one action that coincide are one, their
    /// probabilities summed in outcome order. States are numbered as they are first met:
    /// actions ascending, outcomes in order.
    pub fn expand(&mut self, s: u32) {
        if self.is_expanded(s) {
            return;
        }
        let Graph {
            task,
            store,
            goal,
            expansion,
            act_start,
            acts,
            out_start,
            probs,
            prob_values,
            prob_index,
            succs,
            pre_start,
            pre_words,
            pre_one,
            pre_act_start,
            pre_acts,
            trigger_start,
            trigger_pres,
            untriggered,
            scratch: state,
            next,
            applicable_acts: applicable,
            flat_start,
            flat_ok,
            flat_probs,
            flat_prob_ids,
            flat_masks,
            mask_start,
            mask_words,
            mask_succ,
            mask_stamp,
            seen,
            nexts,
            sum_ids,
            stamp,
        } = self;
        let task: &Task = task;
        state.clear();
        state.extend_from_slice(store.get(s));
        let state = &state[..];
        // The applicable actions.
        applicable.clear();
        let mut groups = 0usize;
        let mut take = |g: u32| {
            let holds = if let [w] = *state {
                // One word: the precondition's two masks, without its word list.
                let (set, clear) = pre_one[g as usize];
                w & set == set && w & clear == 0
            } else {
                let r = pre_start[g as usize] as usize..pre_start[g as usize + 1] as usize;
                pre_words[r].iter().all(|m| {
                    let w = state[m.at as usize];
                    w & m.set == m.set && w & m.clear == 0
                })
            };
            if holds {
                let r = pre_act_start[g as usize] as usize..pre_act_start[g as usize + 1] as usize;
                applicable.extend_from_slice(&pre_acts[r]);
                groups += 1;
            }
        };
        for &g in untriggered.iter() {
            take(g);
        }
        for (w, &word) in state.iter().enumerate() {
            let mut bits = word;
            while bits != 0 {
                let b = bits.trailing_zeros() as usize;
                bits &= bits - 1;
                let atom = w * 64 + b;
                if atom + 1 < trigger_start.len() {
                    let r = trigger_start[atom] as usize..trigger_start[atom + 1] as usize;
                    for &g in &trigger_pres[r] {
                        take(g);
                    }
                }
            }
        }
        if groups > 1 {
            applicable.sort_unstable();
        }
        // A stamp for `mask_stamp` and `seen`; when the counter wraps, both are cleared
        // so that no old stamp can match.
        let mut fresh = |mask_stamp: &mut Vec<u32>, seen: &mut [(u32, u32, u32); SEEN]| {
            if *stamp == u32::MAX {
                mask_stamp.fill(0);
                seen.fill((0, 0, 0));
                *stamp = 0;
            }
            *stamp += 1;
            *stamp
        };
        let state_stamp = fresh(mask_stamp, seen);
        for &a in applicable.iter() {
            let ai = a as usize;
            if flat_ok[ai] {
                // State-independent outcomes: each mask's successor once per state (deletes,
                // then adds), in outcome order; the distinct successors in order of first
                // occurrence, a successor that two outcomes reach given its summed
                // probability's index once all are summed.
                let action_stamp = fresh(mask_stamp, seen);
                let r = flat_start[ai] as usize..flat_start[ai + 1] as usize;
                let outcomes = flat_probs[r.clone()]
                    .iter()
                    .zip(&flat_masks[r.clone()])
                    .zip(&flat_prob_ids[r.clone()]);
                let mut n = 0;
                let mut merged = false;
                for (o, ((&p, &m), &pid)) in r.zip(outcomes) {
                    let m = m as usize;
                    let id = if mask_stamp[m] == state_stamp {
                        mask_succ[m]
                    } else {
                        next.copy_from_slice(state);
                        for w in &mask_words[mask_start[m] as usize..mask_start[m + 1] as usize] {
                            let i = w.at as usize;
                            next[i] = (state[i] & !w.clear) | w.set;
                        }
                        let (id, new) = store.insert(next);
                        if new {
                            goal.push(task.is_goal(next));
                            expansion.push(NONE);
                        }
                        mask_stamp[m] = state_stamp;
                        mask_succ[m] = id;
                        id
                    };
                    let mut slot = (id.wrapping_mul(0x9e37_79b1) >> (32 - SEEN_BITS)) as usize;
                    loop {
                        let (stamp, at, j) = seen[slot];
                        if stamp != action_stamp {
                            seen[slot] = (action_stamp, id, n as u32);
                            nexts[n % MAX_FLAT] = Next {
                                id,
                                p,
                                pid,
                                first: o as u32,
                            };
                            n += 1;
                            break;
                        }
                        if at == id {
                            let e = &mut nexts[j as usize % MAX_FLAT];
                            e.p += p;
                            e.pid = NONE;
                            merged = true;
                            break;
                        }
                        slot = (slot + 1) % SEEN;
                    }
                }
                if n == 1 && nexts[0].id == s {
                    continue;
                }
                let nexts = &mut nexts[..n];
                if merged {
                    for e in nexts.iter_mut().filter(|e| e.pid == NONE) {
                        let (bits, known) = sum_ids[e.first as usize];
                        e.pid = if known != NONE && bits == e.p.to_bits() {
                            known
                        } else {
                            let pid = intern_probability(prob_values, prob_index, e.p);
                            sum_ids[e.first as usize] = (e.p.to_bits(), pid);
                            pid
                        };
                    }
                }
                succs.extend(nexts.iter().map(|e| e.id));
                probs.extend(nexts.iter().map(|e| e.pid));
                acts.push(a);
            } else {
                let succ = task.successors(&task.actions[ai], state);
                if succ.len() == 1 && succ[0].state == state {
                    continue;
                }
                acts.push(a);
                for o in succ {
                    let (id, new) = store.insert(&o.state);
                    if new {
                        goal.push(task.is_goal(&o.state));
                        expansion.push(NONE);
                    }
                    probs.push(intern_probability(prob_values, prob_index, o.probability));
                    succs.push(id);
                }
            }
            out_start.push(probs.len() as u32);
        }
        expansion[s as usize] = (act_start.len() - 1) as u32;
        act_start.push(acts.len() as u32);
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
        intern_probability(&mut self.prob_values, &mut self.prob_index, p)
    }

    /// The number of applicable-action entries of all expanded states (entries are numbered
    /// `0..entry_count()`).
    pub fn entry_count(&self) -> usize {
        self.acts.len()
    }

    /// The number of outcomes of all entries.
    pub fn outcome_count(&self) -> usize {
        self.succs.len()
    }

    /// The number of distinct probabilities of the outcomes.
    pub fn probability_count(&self) -> usize {
        self.prob_values.len()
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
            + SEEN * 12
            + MAX_FLAT * size_of::<Next>()
            + self.sum_ids.capacity() * 16
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use crate::test_tasks::random_task;
    use pamdp_core::task::{Action, Condition, Lit};
    use proptest::prelude::*;

    /// One expanded state: its entries, each an action and its outcomes as (probability bits,
    /// successor).
    type Expanded = Vec<(u32, Vec<(u64, u32)>)>;

    /// The graph of every state reachable from the initial one, made the plain way: every
    /// action tested on its own, in order; each outcome applied and looked up in a map;
    /// coinciding successors found by a linear search. States in order of discovery, goals not
    /// expanded.
    fn reference(task: &Task) -> (Vec<Vec<u64>>, Vec<Option<Expanded>>) {
        let mut ids: HashMap<Vec<u64>, u32> = HashMap::new();
        let mut states = vec![task.initial_state()];
        ids.insert(states[0].clone(), 0);
        let mut intern = |s: Vec<u64>, states: &mut Vec<Vec<u64>>| -> u32 {
            let next = states.len() as u32;
            *ids.entry(s.clone()).or_insert_with(|| {
                states.push(s);
                next
            })
        };
        let mut out = Vec::new();
        let mut i = 0;
        while i < states.len() {
            let s = states[i].clone();
            if task.is_goal(&s) {
                out.push(None);
                i += 1;
                continue;
            }
            let mut entries = Vec::new();
            for (a, action) in task.actions.iter().enumerate() {
                if !action.precondition.iter().all(|l| l.holds(&s)) {
                    continue;
                }
                let mut nexts: Vec<(f64, u32)> = Vec::new();
                match flatten(&action.effect) {
                    Some(outcomes) => {
                        for (p, m) in outcomes {
                            let mut t = s.clone();
                            for w in &m {
                                let k = w.at as usize;
                                t[k] = (s[k] & !w.clear) | w.set;
                            }
                            let id = intern(t, &mut states);
                            match nexts.iter_mut().find(|(_, x)| *x == id) {
                                Some(e) => e.0 += p,
                                None => nexts.push((p, id)),
                            }
                        }
                        if nexts.len() == 1 && nexts[0].1 == i as u32 {
                            continue;
                        }
                    }
                    None => {
                        let succ = task.successors(action, &s);
                        if succ.len() == 1 && succ[0].state == s {
                            continue;
                        }
                        for o in succ {
                            let id = intern(o.state, &mut states);
                            nexts.push((o.probability, id));
                        }
                    }
                }
                let outcomes = nexts.iter().map(|&(p, t)| (p.to_bits(), t)).collect();
                entries.push((a as u32, outcomes));
            }
            out.push(Some(entries));
            i += 1;
        }
        (states, out)
    }

    /// The same, read from a [`Graph`] expanded state by state.
    fn explored(task: &Task) -> (Vec<Vec<u64>>, Vec<Option<Expanded>>) {
        let mut g = Graph::new(task);
        let mut s = 0u32;
        let mut out = Vec::new();
        while (s as usize) < g.len() {
            if g.is_goal(s) {
                out.push(None);
            } else {
                g.expand(s);
                let entries = g
                    .entries(s)
                    .map(|k| {
                        let (ps, ss) = g.outcomes(k);
                        let outcomes = ps.iter().zip(ss).map(|(p, &t)| (p.to_bits(), t));
                        (g.action(k), outcomes.collect())
                    })
                    .collect();
                out.push(Some(entries));
            }
            s += 1;
        }
        let states = (0..g.len() as u32)
            .map(|s| g.store.get(s).to_vec())
            .collect();
        (states, out)
    }

    fn arb_lit(pool: Vec<u32>) -> impl Strategy<Value = Lit> {
        (prop::sample::select(pool), any::<bool>())
            .prop_map(|(atom, positive)| Lit { atom, positive })
    }

    /// Adds and deletes (the learned models' outcomes), sometimes a nested probabilistic
    /// effect, sometimes a `when`.
    fn arb_effect(pool: Vec<u32>) -> impl Strategy<Value = Effect> {
        let atom = prop::sample::select(pool.clone());
        let literal = (atom.clone(), any::<bool>(), 0u8..10).prop_map(|(a, add, r)| match r {
            0 => Effect::Reward(-1.0),
            _ if add => Effect::Add(a),
            _ => Effect::Del(a),
        });
        let branch = (
            prop::collection::vec(literal, 0..5),
            0u8..12,
            arb_lit(pool),
            atom,
        )
            .prop_map(|(mut parts, kind, cond, extra)| {
                match kind {
                    0 => parts.push(Effect::Probabilistic(vec![
                        (0.5, Effect::Add(extra)),
                        (0.25, Effect::Del(extra)),
                    ])),
                    1 => parts.push(Effect::When(
                        Condition::Lit(cond),
                        Box::new(Effect::Add(extra)),
                    )),
                    _ => {}
                }
                Effect::And(parts)
            });
        prop::collection::vec((1u32..6, branch), 1..6).prop_map(|bs| {
            // Weights over a total a little above their sum: some mass is "nothing happens".
            let total: u32 = bs.iter().map(|(w, _)| w).sum::<u32>() + 1;
            Effect::Probabilistic(
                bs.into_iter()
                    .map(|(w, e)| (f64::from(w) / f64::from(total), e))
                    .collect(),
            )
        })
    }

    /// Tasks of up to 70 atoms (states of one word and of two) whose actions name 7 of them,
    /// so that at most 128 states are reachable.
    fn arb_task() -> impl Strategy<Value = Task> {
        (8u32..70)
            .prop_flat_map(|atoms| {
                (
                    Just(atoms),
                    prop::sample::subsequence((0..atoms).collect::<Vec<_>>(), 7),
                )
            })
            .prop_flat_map(|(atoms, pool)| {
                let action = (
                    prop::collection::vec(arb_lit(pool.clone()), 0..4),
                    arb_effect(pool.clone()),
                );
                (
                    prop::collection::vec(action, 1..12),
                    prop::collection::vec(prop::sample::select(pool.clone()), 0..4),
                    arb_lit(pool),
                )
                    .prop_map(move |(actions, init, goal)| {
                        random_task(atoms, actions, init, Condition::Lit(goal))
                    })
            })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(200))]

        /// Shared preconditions and masks, memoised successors and the merge by stamps give
        /// the plain expansion's graph: the same states in the same order, the same entries,
        /// the same probabilities bit for bit.
        #[test]
        fn expansion_matches_the_plain_one(task in arb_task()) {
            let (states, entries) = explored(&task);
            let (want_states, want_entries) = reference(&task);
            prop_assert_eq!(states, want_states);
            prop_assert_eq!(entries, want_entries);
        }
    }

    /// Actions with one precondition share its test, and outcomes with one mask share its
    /// successor; the stamps wrap without a stale match.
    #[test]
    fn shared_preconditions_and_masks_and_wrapping_stamps() {
        let both = |p: f64, a: u32| (p, Effect::Add(a));
        let task = Task {
            name: "shared".into(),
            domain: "shared".into(),
            atoms: (0..3).map(|i| format!("(a{i})")).collect(),
            actions: (0..4)
                .map(|i| Action {
                    name: format!("(act{i})"),
                    precondition: vec![Lit::neg(2)],
                    effect: Effect::Probabilistic(vec![both(0.25, i % 2), both(0.5, 2)]),
                })
                .collect(),
            init: vec![],
            goal: Condition::Lit(Lit::pos(2)),
            goal_reward: None,
            metric: None,
        };
        let mut g = Graph::new(&task);
        assert_eq!(g.pre_start.len() - 1, 1, "one distinct precondition");
        assert_eq!(
            g.mask_start.len() - 1,
            4,
            "masks: add a0, a1 or a2, and none"
        );
        g.stamp = u32::MAX - 2;
        let (states, entries) = {
            let mut s = 0u32;
            while (s as usize) < g.len() {
                if !g.is_goal(s) {
                    g.expand(s);
                }
                s += 1;
            }
            (g.len(), g.entry_count())
        };
        let (want_states, want_entries) = reference(&task);
        assert_eq!(states, want_states.len());
        assert_eq!(
            entries,
            want_entries.iter().flatten().map(Vec::len).sum::<usize>()
        );
        assert!(g.stamp < 100, "the stamp wrapped");
    }
}
