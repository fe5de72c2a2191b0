//! The explored part of a task's state space: stored states and, for expanded states, the
//! applicable actions with their successor distributions (computed once, then reused).

use pamdp_core::task::{Effect, Task};

use crate::store::StateStore;

const NONE: u32 = u32::MAX;

/// Precondition masks of one action: `state & pos == pos` and `state & neg == 0`.
#[derive(Clone, Debug)]
struct Masks {
    pos: Vec<u64>,
    neg: Vec<u64>,
}

/// States found so far, with a cache of their transitions.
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
    probs: Vec<f64>,
    succs: Vec<u32>,
    masks: Vec<Masks>,
    by_trigger: Vec<Vec<u32>>,
    untriggered: Vec<u32>,
    scratch: Vec<u64>,
    /// Per action, when its effect has no `when`: its outcomes as (probability, add and delete
    /// masks), the same in every state.
    flat: Vec<Option<Vec<Flat>>>,
}

/// One state-independent outcome: its probability and its add masks followed by its delete masks.
type Flat = (f64, Vec<u64>);

/// The outcomes of an effect without `when`, as (probability, adds then deletes); `None` when
/// it has a `when` or more than 256 outcomes.
fn flatten(e: &Effect, words: usize) -> Option<Vec<Flat>> {
    let unit = || vec![(1.0, vec![0u64; 2 * words])];
    Some(match e {
        Effect::And(es) => {
            let mut acc = unit();
            for x in es {
                let part = flatten(x, words)?;
                let mut next = Vec::with_capacity(acc.len() * part.len());
                for (pa, ma) in &acc {
                    for (pb, mb) in &part {
                        next.push((pa * pb, ma.iter().zip(mb).map(|(a, b)| a | b).collect()));
                    }
                }
                if next.len() > 256 {
                    return None;
                }
                acc = next;
            }
            acc
        }
        Effect::Add(a) | Effect::Del(a) => {
            let mut u = unit();
            let offset = if matches!(e, Effect::Add(_)) {
                0
            } else {
                words
            };
            pamdp_core::task::set(&mut u[0].1[offset..], *a, true);
            u
        }
        Effect::Reward(_) => unit(),
        Effect::When(..) => return None,
        Effect::Probabilistic(bs) => {
            let mut out = Vec::new();
            let mut rest = 1.0;
            for (p, x) in bs {
                rest -= p;
                for (q, m) in flatten(x, words)? {
                    out.push((p * q, m));
                }
            }
            if rest > 1e-12 {
                out.push((rest, vec![0u64; 2 * words]));
            }
            if out.len() > 256 {
                return None;
            }
            out.retain(|(p, _)| *p > 0.0);
            out
        }
    })
}

impl<'t> Graph<'t> {
    /// A graph holding only the initial state.
    pub fn new(task: &'t Task) -> Self {
        let words = task.words();
        let mut masks = Vec::with_capacity(task.actions.len());
        let mut by_trigger = vec![Vec::new(); task.atoms.len()];
        let mut untriggered = Vec::new();
        for (i, a) in task.actions.iter().enumerate() {
            let mut m = Masks {
                pos: vec![0; words],
                neg: vec![0; words],
            };
            for l in &a.precondition {
                let target = if l.positive { &mut m.pos } else { &mut m.neg };
                pamdp_core::task::set(target, l.atom, true);
            }
            match a.precondition.iter().find(|l| l.positive) {
                Some(l) => by_trigger[l.atom as usize].push(i as u32),
                None => untriggered.push(i as u32),
            }
            masks.push(m);
        }
        let flat = task
            .actions
            .iter()
            .map(|a| flatten(&a.effect, words))
            .collect();
        let mut g = Graph {
            task,
            store: StateStore::new(words),
            goal: Vec::new(),
            expansion: Vec::new(),
            act_start: vec![0],
            acts: Vec::new(),
            out_start: vec![0],
            probs: Vec::new(),
            succs: Vec::new(),
            masks,
            by_trigger,
            untriggered,
            scratch: Vec::new(),
            flat,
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
        let m = &self.masks[a as usize];
        s.iter()
            .zip(&m.pos)
            .zip(&m.neg)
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
        let mut candidates: Vec<u32> = self.untriggered.clone();
        for (w, &word) in state.iter().enumerate() {
            let mut bits = word;
            while bits != 0 {
                let b = bits.trailing_zeros() as usize;
                bits &= bits - 1;
                if let Some(list) = self.by_trigger.get(w * 64 + b) {
                    candidates.extend_from_slice(list);
                }
            }
        }
        candidates.sort_unstable();
        let flat_all = std::mem::take(&mut self.flat);
        for a in candidates {
            if !self.applicable(a, &state) {
                continue;
            }
            if let Some(flat) = &flat_all[a as usize] {
                // State-independent outcomes: apply the masks (deletes, then adds).
                let words = state.len();
                let mut nexts: Vec<(f64, u32)> = Vec::with_capacity(flat.len());
                let mut next = vec![0u64; words];
                for (p, masks) in flat {
                    let p = *p;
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
                for (p, id) in nexts {
                    self.probs.push(p);
                    self.succs.push(id);
                }
            } else {
                let task = self.task;
                let succ = task.successors(&task.actions[a as usize], &state);
                if succ.len() == 1 && succ[0].state == state {
                    continue;
                }
                self.acts.push(a);
                for o in succ {
                    let id = self.intern(&o.state);
                    self.probs.push(o.probability);
                    self.succs.push(id);
                }
            }
            self.out_start.push(self.probs.len() as u32);
        }
        self.flat = flat_all;
        self.expansion[s as usize] = (self.act_start.len() - 1) as u32;
        self.act_start.push(self.acts.len() as u32);
        self.scratch = state;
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
    pub fn outcomes(&self, k: usize) -> (&[f64], &[u32]) {
        let r = self.out_start[k] as usize..self.out_start[k + 1] as usize;
        (&self.probs[r.clone()], &self.succs[r])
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
            + self.probs.capacity() * 8
            + self.succs.capacity() * 4
            + self.expansion.capacity() * 4
            + self.goal.capacity()
    }
}
