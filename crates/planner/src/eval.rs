//! What the greedy policy of a [`Solution`] is worth: exact evaluation over the states it
//! reaches, Monte-Carlo simulation, and its most likely path.

use rand::RngExt;

use crate::solve::{Solution, clamp_probability};

/// The exact worth of a policy from s₀.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Evaluation {
    /// The probability of reaching the goal.
    pub goal_probability: f64,
    /// The expected number of actions, counting a state where the policy stops short of the
    /// goal (a dead end or giving up) as the dead-end value, capped at the dead-end value.
    pub expected_cost: f64,
    /// States the policy reaches.
    pub states: usize,
}

/// Monte-Carlo results of a policy.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Simulation {
    /// Runs made.
    pub runs: usize,
    /// Runs that reached the goal within the horizon.
    pub successes: usize,
    /// Mean cost per run: steps, or the dead-end value for a run that failed.
    pub mean_cost: f64,
}

impl Solution<'_> {
    /// The policy's states reachable from s₀ and the entry chosen in each (`None`: stops).
    fn policy_graph(&mut self) -> (Vec<u32>, Vec<Option<usize>>, Vec<usize>) {
        let mut index = vec![usize::MAX; self.graph.len()];
        let mut states = vec![0u32];
        let mut choice = Vec::new();
        index[0] = 0;
        let mut i = 0;
        while i < states.len() {
            let s = states[i];
            let k = if self.graph.is_goal(s) {
                None
            } else {
                self.greedy_action(s);
                self.greedy_entry(s)
            };
            index.resize(self.graph.len(), usize::MAX);
            if let Some(k) = k {
                let (_, ss) = self.graph.outcomes(k);
                for &t in ss {
                    if index[t as usize] == usize::MAX {
                        index[t as usize] = states.len();
                        states.push(t);
                    }
                }
            }
            choice.push(k);
            i += 1;
        }
        (states, choice, index)
    }

    /// Evaluates the greedy policy exactly (by Gauss–Seidel sweeps to a residual of 1e-12)
    /// over the states it reaches.
    pub fn evaluate(&mut self) -> Evaluation {
        let (states, choice, index) = self.policy_graph();
        let d = self.params.dead_end;
        let n = states.len();
        let mut p = vec![0.0; n];
        let mut c = vec![0.0; n];
        for i in 0..n {
            if self.graph.is_goal(states[i]) {
                p[i] = 1.0;
            } else if choice[i].is_none() {
                c[i] = d;
            }
        }
        for _ in 0..1_000_000 {
            let mut worst: f64 = 0.0;
            for i in 0..n {
                let Some(k) = choice[i] else { continue };
                let (ps, ss) = self.graph.outcomes(k);
                let (mut np, mut nc) = (0.0, 1.0);
                for (q, &t) in ps.iter().zip(ss) {
                    let j = index[t as usize];
                    np += q * p[j];
                    nc += q * c[j];
                }
                let nc = nc.min(d);
                let np = clamp_probability(np);
                worst = worst.max((np - p[i]).abs()).max((nc - c[i]).abs());
                p[i] = np;
                c[i] = nc;
            }
            if worst <= 1e-12 {
                break;
            }
        }
        Evaluation {
            goal_probability: clamp_probability(p[0]),
            expected_cost: c[0],
            states: n,
        }
    }

    /// Runs the greedy policy `runs` times from s₀ for at most `horizon` steps, drawing
    /// outcomes from a generator seeded with `seed`.
    pub fn simulate(&mut self, runs: usize, horizon: usize, seed: u64) -> Simulation {
        let mut rng = pamdp_core::rng::rng(seed);
        let d = self.params.dead_end;
        let (mut successes, mut total) = (0usize, 0.0);
        for _ in 0..runs {
            let mut s = 0u32;
            let mut steps = 0usize;
            let mut reached = self.graph.is_goal(s);
            while !reached && steps < horizon {
                self.greedy_action(s);
                let Some(k) = self.greedy_entry(s) else { break };
                let (ps, ss) = self.graph.outcomes(k);
                let mut x = rng.random::<f64>();
                let mut next = ss[ss.len() - 1];
                for (q, &t) in ps.iter().zip(ss) {
                    x -= q;
                    if x <= 0.0 {
                        next = t;
                        break;
                    }
                }
                s = next;
                steps += 1;
                reached = self.graph.is_goal(s);
            }
            if reached {
                successes += 1;
                total += steps as f64;
            } else {
                total += d;
            }
        }
        Simulation {
            runs,
            successes,
            mean_cost: if runs == 0 { 0.0 } else { total / runs as f64 },
        }
    }

    /// The plan the greedy policy most likely follows from s₀ to a goal: the path of highest
    /// probability (the product of its outcomes' probabilities) through the states the policy
    /// reaches, with outcomes that leave the state unchanged left out, for a failed step is
    /// retried, not a step of the plan. Found by Dijkstra's algorithm on −ln p, ties to the
    /// lower state index, within `max_steps` actions.
    ///
    /// When no goal is reachable within `max_steps`, the path of the policy's most likely
    /// outcomes instead: at each step the chosen action and its most likely outcome, until a
    /// state where the policy stops, a repeated state or `max_steps`. Returns task action
    /// indices.
    pub fn most_likely_plan(&mut self, max_steps: usize) -> Vec<u32> {
        if let Some(plan) = self.most_likely_goal_path(max_steps) {
            return plan;
        }
        self.most_likely_walk(max_steps)
    }

    /// The path of highest probability (the product of its outcomes' probabilities) from s₀
    /// to a goal over *every* applicable action of the states from which the goal can be
    /// reached, not only the policy's: Dijkstra's algorithm on −ln p as in
    /// [`Solution::most_likely_plan`], within `max_steps` actions, outcomes that leave the
    /// state unchanged left out. Task action indices; `None` if no goal is reached.
    ///
    /// The policy maximises the goal probability with retries, then minimises the expected
    /// steps, so its most likely path can be a gamble a retry makes good: a shot that topples
    /// two walls three times in four, where three shots that topple one wall each nearly
    /// always do. A plan run as printed has no retries; this path is a candidate for it
    /// ([`crate::SymbolicPlanner`] prints it when it succeeds more often run as printed).
    pub fn most_probable_path(&mut self, max_steps: usize) -> Option<Vec<u32>> {
        self.goal_path(max_steps, true)
    }

    /// Dijkstra on −ln p over the policy's outcome graph; `None` if no goal is reached.
    fn most_likely_goal_path(&mut self, max_steps: usize) -> Option<Vec<u32>> {
        self.goal_path(max_steps, false)
    }

    /// Dijkstra on −ln p from s₀ to the nearest goal state, within `max_steps` actions: over
    /// the greedy policy's choices, or over every applicable action of the states from which
    /// the goal can be reached (`every_action`). Ties go to the lower state index. The path's
    /// actions; `None` if no goal is reached.
    fn goal_path(&mut self, max_steps: usize, every_action: bool) -> Option<Vec<u32>> {
        use std::cmp::Reverse;
        use std::collections::{BinaryHeap, HashMap};

        #[derive(PartialEq)]
        struct Cost(f64);
        impl Eq for Cost {}
        impl PartialOrd for Cost {
            fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
                Some(self.cmp(other))
            }
        }
        impl Ord for Cost {
            fn cmp(&self, other: &Self) -> std::cmp::Ordering {
                self.0.total_cmp(&other.0)
            }
        }

        // state -> (cost, depth, parent state, action into it)
        let mut best: HashMap<u32, (f64, usize, u32, u32)> = HashMap::new();
        let mut heap = BinaryHeap::new();
        best.insert(0, (0.0, 0, 0, u32::MAX));
        heap.push(Reverse((Cost(0.0), 0u32)));
        let mut moves: Vec<(f64, u32, u32)> = Vec::new();
        while let Some(Reverse((Cost(cost), s))) = heap.pop() {
            let &(c, depth, _, _) = best.get(&s)?;
            if cost > c {
                continue;
            }
            if self.graph.is_goal(s) {
                let mut plan = Vec::with_capacity(depth);
                let mut t = s;
                while plan.len() < depth {
                    let &(_, _, parent, action) = best.get(&t)?;
                    plan.push(action);
                    t = parent;
                }
                plan.reverse();
                return Some(plan);
            }
            if depth >= max_steps {
                continue;
            }
            // The entries searched from `s`: every applicable action's, or the policy's.
            let entries = if every_action {
                if self
                    .goal_prob
                    .as_ref()
                    .is_some_and(|p| p.get(s as usize).is_none_or(|&q| q <= 0.0))
                {
                    continue;
                }
                self.graph.expand(s);
                self.graph.entries(s)
            } else {
                if self.greedy_action(s).is_none() {
                    continue;
                }
                let Some(k) = self.greedy_entry(s) else {
                    continue;
                };
                k..k + 1
            };
            moves.clear();
            for k in entries {
                let a = self.graph.action(k);
                let (ps, ss) = self.graph.outcomes(k);
                moves.extend(
                    ps.iter()
                        .zip(ss)
                        .filter(|&(&p, &t)| p > 0.0 && t != s)
                        .map(|(&p, &t)| (p, t, a)),
                );
            }
            for &(p, t, a) in &moves {
                let nc = cost - p.ln();
                let better = best.get(&t).is_none_or(|&(old, _, _, _)| nc < old);
                if better {
                    best.insert(t, (nc, depth + 1, s, a));
                    heap.push(Reverse((Cost(nc), t)));
                }
            }
        }
        None
    }

    fn most_likely_walk(&mut self, max_steps: usize) -> Vec<u32> {
        let mut plan = Vec::new();
        let mut s = 0u32;
        let mut visited = vec![s];
        while plan.len() < max_steps && !self.graph.is_goal(s) {
            let Some(a) = self.greedy_action(s) else {
                break;
            };
            let Some(k) = self.greedy_entry(s) else { break };
            let (ps, ss) = self.graph.outcomes(k);
            let mut best = 0;
            for i in 1..ps.len() {
                // The most likely outcome, preferring one that moves on.
                let better = ps[i] > ps[best] + 1e-12
                    || ((ps[i] - ps[best]).abs() <= 1e-12 && ss[best] == s && ss[i] != s);
                if better {
                    best = i;
                }
            }
            plan.push(a);
            s = ss[best];
            if visited.contains(&s) {
                break;
            }
            visited.push(s);
        }
        plan
    }
}
