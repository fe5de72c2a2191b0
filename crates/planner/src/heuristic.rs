//! Heuristics: `zero` and `min-min`, the all-outcomes determinization solved as a shortest
//! path (every probabilistic outcome becomes a deterministic action of cost 1), which is
//! admissible: no policy reaches the goal in fewer steps than the luckiest outcome sequence.
//!
//! min-min distances are found by A* in the determinization over the shared [`Graph`], with the
//! bounds of earlier searches as its heuristic; after each search every closed state n gets
//! the bound d − g(n) (the RTAA* update of Koenig & Likhachev, which keeps the bounds
//! consistent), and a search that exhausts its space marks every state it closed as a dead end.

use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashMap};

use crate::graph::Graph;

/// Which heuristic initializes the values of new states.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Heuristic {
    /// h = 0 (and dead ends, states without applicable actions, get the dead-end value).
    Zero,
    /// The all-outcomes determinization's shortest distance to the goal.
    MinMin,
}

impl std::str::FromStr for Heuristic {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "zero" => Ok(Heuristic::Zero),
            "min-min" | "minmin" => Ok(Heuristic::MinMin),
            _ => Err(format!("unknown heuristic `{s}` (zero or min-min)")),
        }
    }
}

/// A distance no plan achieves: the goal is unreachable.
pub const DEAD: u32 = u32::MAX;

/// Bounds on determinization distances, per state of a [`Graph`].
#[derive(Debug, Default)]
pub struct MinMin {
    bound: Vec<u32>,
    exact: Vec<bool>,
    /// States expanded by all searches.
    pub expansions: u64,
}

impl MinMin {
    fn fit(&mut self, n: usize) {
        if self.bound.len() < n {
            self.bound.resize(n, 0);
            self.exact.resize(n, false);
        }
    }

    /// The determinization distance from `s` to the goal ([`DEAD`] when unreachable).
    pub fn distance(&mut self, graph: &mut Graph<'_>, s: u32) -> u32 {
        self.fit(graph.len());
        if graph.is_goal(s) {
            return 0;
        }
        if self.exact[s as usize] || self.bound[s as usize] == DEAD {
            return self.bound[s as usize];
        }
        // g and parent of every generated state; closed states in order.
        let mut info: HashMap<u32, (u32, u32)> = HashMap::new();
        let mut closed: Vec<u32> = Vec::new();
        let mut is_closed: HashMap<u32, ()> = HashMap::new();
        let mut open = BinaryHeap::new();
        info.insert(s, (0, s));
        open.push(Reverse((self.bound[s as usize], Reverse(0u32), s)));
        let mut found = None;
        while let Some(Reverse((_, Reverse(g), n))) = open.pop() {
            if is_closed.contains_key(&n) || info.get(&n).is_some_and(|&(gn, _)| gn < g) {
                continue;
            }
            if graph.is_goal(n) {
                found = Some((n, g));
                break;
            }
            if self.exact[n as usize] && n != s {
                // Popped with the least f = g + h*(n): the path through n is optimal.
                found = Some((n, g));
                break;
            }
            is_closed.insert(n, ());
            closed.push(n);
            graph.expand(n);
            self.expansions += 1;
            self.fit(graph.len());
            for k in graph.entries(n) {
                let (_, succs) = graph.outcomes(k);
                for &t in succs {
                    let h = self.bound[t as usize];
                    if h == DEAD || is_closed.contains_key(&t) {
                        continue;
                    }
                    let gt = g + 1;
                    if info.get(&t).is_none_or(|&(old, _)| gt < old) {
                        info.insert(t, (gt, n));
                        let h = if graph.is_goal(t) { 0 } else { h };
                        open.push(Reverse((gt.saturating_add(h), Reverse(gt), t)));
                    }
                }
            }
        }
        match found {
            None => {
                for n in closed {
                    self.bound[n as usize] = DEAD;
                }
                DEAD
            }
            Some((end, g_end)) => {
                let d = g_end.saturating_add(if graph.is_goal(end) {
                    0
                } else {
                    self.bound[end as usize]
                });
                for &n in &closed {
                    let g = info[&n].0;
                    let b = &mut self.bound[n as usize];
                    *b = (*b).max(d - g);
                }
                // States on the path found are exact.
                let mut n = end;
                while n != s {
                    let (g, parent) = info[&n];
                    if !graph.is_goal(n) {
                        self.bound[n as usize] = d - g;
                        self.exact[n as usize] = true;
                    }
                    n = parent;
                }
                self.bound[s as usize] = d;
                self.exact[s as usize] = true;
                d
            }
        }
    }
}
