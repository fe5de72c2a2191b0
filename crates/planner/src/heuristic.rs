//! Heuristics: `zero` and `min-min`, the all-outcomes determinization solved as a shortest
//! path (every probabilistic outcome becomes a deterministic action of cost 1), which is
//! admissible: no policy reaches the goal in fewer steps than the luckiest outcome sequence.
//!
//! min-min distances are found by A* in the determinization over the shared [`Graph`], with the
//! bounds of earlier searches as its heuristic; after each search every closed state n gets
//! the bound d − g(n) (the RTAA* update of Koenig & Likhachev, which keeps the bounds
//! consistent), and a search that exhausts its space marks every state it closed as a dead end.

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
    /// Per-search scratch, valid where `stamp == search`: g, parent, closed.
    g: Vec<u32>,
    parent: Vec<u32>,
    stamp: Vec<u32>,
    closed_stamp: Vec<u32>,
    search: u32,
    buckets: Vec<Vec<(u32, u32)>>,
    /// States expanded by all searches.
    pub expansions: u64,
}

impl MinMin {
    fn fit(&mut self, n: usize) {
        if self.bound.len() < n {
            self.bound.resize(n, 0);
            self.exact.resize(n, false);
            self.g.resize(n, 0);
            self.parent.resize(n, 0);
            self.stamp.resize(n, 0);
            self.closed_stamp.resize(n, 0);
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
        self.search = self.search.wrapping_add(1);
        if self.search == 0 {
            self.stamp.iter_mut().for_each(|x| *x = 0);
            self.closed_stamp.iter_mut().for_each(|x| *x = 0);
            self.search = 1;
        }
        let id = self.search;
        let mut closed: Vec<u32> = Vec::new();
        // Unit costs: a bucket queue on f, last in first out within a bucket (deeper first).
        let mut open = std::mem::take(&mut self.buckets);
        open.iter_mut().for_each(Vec::clear);
        let mut fmin = self.bound[s as usize] as usize;
        let push = |open: &mut Vec<Vec<(u32, u32)>>, f: usize, g: u32, n: u32| {
            if open.len() <= f {
                open.resize_with(f + 1, Vec::new);
            }
            open[f].push((g, n));
        };
        self.stamp[s as usize] = id;
        self.g[s as usize] = 0;
        self.parent[s as usize] = s;
        push(&mut open, fmin, 0, s);
        let mut found = None;
        loop {
            while fmin < open.len() && open[fmin].is_empty() {
                fmin += 1;
            }
            let Some((g, n)) = open.get_mut(fmin).and_then(Vec::pop) else {
                break;
            };
            let ni = n as usize;
            if self.closed_stamp[ni] == id || self.g[ni] < g {
                continue;
            }
            if graph.is_goal(n) {
                found = Some((n, g));
                break;
            }
            if self.exact[ni] && n != s {
                // Popped with the least f = g + h*(n): the path through n is optimal.
                found = Some((n, g));
                break;
            }
            self.closed_stamp[ni] = id;
            closed.push(n);
            graph.expand(n);
            self.expansions += 1;
            self.fit(graph.len());
            for k in graph.entries(n) {
                let (_, succs) = graph.outcomes(k);
                for &t in succs {
                    let ti = t as usize;
                    let h = self.bound[ti];
                    if h == DEAD || self.closed_stamp[ti] == id {
                        continue;
                    }
                    let gt = g + 1;
                    if self.stamp[ti] != id || gt < self.g[ti] {
                        self.stamp[ti] = id;
                        self.g[ti] = gt;
                        self.parent[ti] = n;
                        let h = if graph.is_goal(t) { 0 } else { h };
                        let f = gt.saturating_add(h) as usize;
                        push(&mut open, f, gt, t);
                        fmin = fmin.min(f);
                    }
                }
            }
        }
        self.buckets = open;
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
                    let g = self.g[n as usize];
                    let b = &mut self.bound[n as usize];
                    *b = (*b).max(d - g);
                }
                // States on the path found are exact.
                let mut n = end;
                while n != s {
                    let (g, parent) = (self.g[n as usize], self.parent[n as usize]);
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
