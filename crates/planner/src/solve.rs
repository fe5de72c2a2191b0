//! LRTDP, RTDP and value iteration over a [`Graph`], all minimizing
//! V(s) = min(D, minₐ c + Σ P(s′|s,a) V(s′)) with V(goal) = 0 and V(s) = D when no action applies
//! (c = 1, D = dead-end value for the cost objective; c = step cost, D = 1 for maxprob).

use pamdp_core::task::Task;
use rand::RngExt;

use crate::graph::Graph;
use crate::heuristic::{DEAD, Heuristic, MinMin};
use crate::params::{Algorithm, PlanObjective, PlannerParams};
use crate::{Error, Result};

/// The most expected steps the maxprob tie-breaking of value iteration considers.
const PHASE2_CAP: f64 = 1e6;

/// `p` clamped into [0, 1]: floating-point rounding can push a sum of probabilities (e.g.
/// 0.60728 + 0.306086 + 0.086634, exactly 1 in decimal) slightly past 1, and products along a
/// chain compound it. NaN stays NaN.
pub fn clamp_probability(p: f64) -> f64 {
    p.clamp(0.0, 1.0)
}

/// The largest `f32` at most `x`.
fn round_down(x: f64) -> f32 {
    let f = x as f32;
    if f64::from(f) > x { f.next_down() } else { f }
}

/// Counters of one solve.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct Stats {
    /// States given a value by the planner (mini-gpt's "states seen").
    pub states_seen: usize,
    /// States stored, including those only the min-min searches generated.
    pub states_stored: usize,
    /// Words (u64) per stored state.
    pub words_per_state: usize,
    /// Bytes of the state store (arena and hash table) per stored state.
    pub bytes_per_state: f64,
    /// Bytes of the transition cache.
    pub transition_bytes: usize,
    /// All bytes per stored state: the store, values and flags, and the transition cache.
    pub total_bytes_per_state: f64,
    /// Trials run (LRTDP and RTDP) or sweeps (value iteration).
    pub iterations: u64,
    /// States expanded by min-min searches.
    pub heuristic_expansions: u64,
}

/// A solved task: values of the states explored, with the greedy policy they define.
#[derive(Debug)]
pub struct Solution<'t> {
    pub(crate) graph: Graph<'t>,
    pub(crate) value: Vec<f64>,
    pub(crate) solved: Vec<bool>,
    /// States the solver expanded and whose successors it valued.
    pub(crate) ready: Vec<bool>,
    /// For value iteration under maxprob: the exact goal probability of each state.
    pub(crate) goal_prob: Option<Vec<f64>>,
    /// For value iteration under maxprob: per entry (of all states), whether it keeps the
    /// goal probability.
    pub(crate) allowed: Option<Vec<bool>>,
    pub(crate) params: PlannerParams,
    pub(crate) heuristic: MinMin,
    pub(crate) seen: usize,
    pub(crate) iterations: u64,
}

/// Solves `task` with `params`.
///
/// # Errors
/// [`Error::Params`] for bad settings, [`Error::TooManyStates`] beyond `max_states`,
/// [`Error::NotConverged`] when `max_trials` run out.
pub fn solve<'t>(task: &'t Task, params: &PlannerParams) -> Result<Solution<'t>> {
    params.check()?;
    let _span =
        tracing::info_span!("solve", task = %task.name, algorithm = ?params.algorithm).entered();
    let mut sol = Solution {
        graph: Graph::new(task),
        value: Vec::new(),
        solved: Vec::new(),
        ready: Vec::new(),
        goal_prob: None,
        allowed: None,
        params: params.clone(),
        heuristic: MinMin::default(),
        seen: 0,
        iterations: 0,
    };
    match params.algorithm {
        _ if params.objective == PlanObjective::MaxProb => sol.value_iteration()?,
        Algorithm::Lrtdp => sol.lrtdp()?,
        Algorithm::Rtdp => sol.rtdp()?,
        Algorithm::ValueIteration => sol.value_iteration()?,
    }
    Ok(sol)
}

impl<'t> Solution<'t> {
    /// The task solved.
    pub fn task(&self) -> &'t Task {
        self.graph.task
    }

    /// The settings used.
    pub fn params(&self) -> &PlannerParams {
        &self.params
    }

    /// The value of the start state: expected cost under the cost objective; under maxprob, the
    /// goal probability.
    pub fn value_s0(&self) -> f64 {
        match (&self.goal_prob, self.params.objective) {
            (Some(p), _) => clamp_probability(p[0]),
            (None, PlanObjective::MaxProb) => clamp_probability(1.0 - self.value[0]),
            (None, PlanObjective::Cost) => self.value[0],
        }
    }

    /// Counters.
    pub fn stats(&self) -> Stats {
        let n = self.graph.len();
        Stats {
            states_seen: self.seen,
            states_stored: n,
            words_per_state: self.graph.store.words(),
            bytes_per_state: self.graph.state_bytes() as f64 / n.max(1) as f64,
            transition_bytes: self.graph.transition_bytes(),
            total_bytes_per_state: (self.graph.state_bytes()
                + self.graph.transition_bytes()
                + self.value.capacity() * 8
                + self.solved.capacity()
                + self.ready.capacity()) as f64
                / n.max(1) as f64,
            iterations: self.iterations,
            heuristic_expansions: self.heuristic.expansions,
        }
    }

    fn check_size(&self) -> Result<()> {
        if self.graph.len() > self.params.max_states {
            Err(Error::TooManyStates {
                task: self.graph.task.name.clone(),
                limit: self.params.max_states,
            })
        } else {
            Ok(())
        }
    }

    /// Gives state `s` its initial value if it has none.
    fn value_state(&mut self, s: u32) {
        if self.value.len() < self.graph.len() {
            self.value.resize(self.graph.len(), f64::NAN);
            self.solved.resize(self.graph.len(), false);
        }
        if !self.value[s as usize].is_nan() {
            return;
        }
        let (c, cap) = self.params.costs();
        let (v, solved) = if self.graph.is_goal(s) {
            (0.0, true)
        } else {
            match self.params.heuristic {
                Heuristic::Zero => (0.0, false),
                Heuristic::MinMin => {
                    let d = self.heuristic.distance(&mut self.graph, s);
                    if d == DEAD {
                        (cap, true)
                    } else {
                        ((d as f64 * c).min(cap), false)
                    }
                }
            }
        };
        if self.value.len() < self.graph.len() {
            self.value.resize(self.graph.len(), f64::NAN);
            self.solved.resize(self.graph.len(), false);
        }
        self.value[s as usize] = v;
        self.solved[s as usize] = solved;
        self.seen += 1;
    }

    /// Expands `s` and values its successors. Returns whether this found `s` a dead end.
    fn ensure(&mut self, s: u32) -> bool {
        self.value_state(s);
        if self.ready.len() < self.graph.len() {
            self.ready.resize(self.graph.len(), false);
        }
        if self.ready[s as usize] {
            return false;
        }
        self.ready[s as usize] = true;
        self.graph.expand(s);
        let mut dead = false;
        if self.graph.entries(s).is_empty() && !self.graph.is_goal(s) {
            // A dead end: no action applies.
            let (_, cap) = self.params.costs();
            dead = self.value[s as usize] != cap || !self.solved[s as usize];
            self.value[s as usize] = cap;
            self.solved[s as usize] = true;
        }
        for k in self.graph.entries(s) {
            let n = self.graph.outcomes(k).1.len();
            for i in 0..n {
                let t = self.graph.outcomes(k).1[i];
                self.value_state(t);
            }
        }
        dead
    }

    /// The best entry of expanded `s` and its Q-value (`None` and the cap when none applies or
    /// giving up is at least as good).
    fn best(&self, s: u32) -> (Option<usize>, f64) {
        let (mut c, mut cap) = self.params.costs();
        if self.allowed.is_some() {
            (c, cap) = (1.0, PHASE2_CAP);
        }
        let mut best = (None, cap);
        for k in self.graph.entries(s) {
            if self
                .allowed
                .as_ref()
                .is_some_and(|a| a.get(k) == Some(&false))
            {
                continue;
            }
            let (ps, ss) = self.graph.outcomes(k);
            let q = c + ps
                .iter()
                .zip(ss)
                .map(|(p, &t)| p * self.value[t as usize])
                .sum::<f64>();
            if q < best.1 {
                best = (Some(k), q);
            }
        }
        best
    }

    /// Bellman update of `s`; returns the residual.
    fn update(&mut self, s: u32) -> f64 {
        if self.graph.is_goal(s) {
            return 0.0;
        }
        self.ensure(s);
        let (_, q) = self.best(s);
        let r = (q - self.value[s as usize]).abs();
        self.value[s as usize] = q;
        r
    }

    /// The greedy task action in `s` (expanding it if needed); `None` at goals, dead ends and
    /// states where giving up is best.
    pub fn greedy_action(&mut self, s: u32) -> Option<u32> {
        if self.graph.is_goal(s) {
            return None;
        }
        self.ensure(s);
        self.greedy_entry(s).map(|k| self.graph.action(k))
    }

    pub(crate) fn greedy_entry(&self, s: u32) -> Option<usize> {
        if let Some(p) = &self.goal_prob
            && p[s as usize] <= 0.0
        {
            return None;
        }
        self.best(s).0
    }

    fn sample(&self, k: usize, rng: &mut impl rand::Rng) -> u32 {
        let (ps, ss) = self.graph.outcomes(k);
        let mut x: f64 = rng.random::<f64>() * ps.iter().sum::<f64>();
        for (p, &t) in ps.iter().zip(ss) {
            x -= p;
            if x <= 0.0 {
                return t;
            }
        }
        ss[ss.len() - 1]
    }

    fn lrtdp(&mut self) -> Result<()> {
        let mut rng = pamdp_core::rng::rng(self.params.seed);
        self.value_state(0);
        let mut mark: Vec<u32> = Vec::new();
        let mut stamp = 0u32;
        while !self.solved[0] {
            if self.iterations >= self.params.max_trials {
                return Err(Error::NotConverged {
                    task: self.graph.task.name.clone(),
                    trials: self.iterations,
                });
            }
            self.iterations += 1;
            // Trial.
            let mut visited = Vec::new();
            let mut s = 0u32;
            while !self.solved[s as usize] {
                visited.push(s);
                self.update(s);
                match self.best(s).0 {
                    Some(k) => s = self.sample(k, &mut rng),
                    None => break,
                }
            }
            self.check_size()?;
            while let Some(s) = visited.pop() {
                if !self.check_solved(s, &mut mark, &mut stamp) {
                    break;
                }
            }
        }
        Ok(())
    }

    /// checkSolved of Bonet & Geffner (2003): labels the greedy graph of `s` solved when every
    /// residual in it is at most ε, else updates its states (in reverse order).
    fn check_solved(&mut self, s: u32, mark: &mut Vec<u32>, stamp: &mut u32) -> bool {
        let eps = self.params.epsilon;
        *stamp += 1;
        let mut rv = true;
        let mut open = Vec::new();
        let mut closed = Vec::new();
        if !self.solved[s as usize] {
            open.push(s);
        }
        let touch = |mark: &mut Vec<u32>, t: u32, stamp: u32| -> bool {
            if mark.len() <= t as usize {
                mark.resize(t as usize + 1, 0);
            }
            let fresh = mark[t as usize] != stamp;
            mark[t as usize] = stamp;
            fresh
        };
        touch(mark, s, *stamp);
        while let Some(n) = open.pop() {
            closed.push(n);
            if self.ensure(n) {
                // A dead end found here raises a value the labelling relied on.
                rv = false;
                continue;
            }
            if self.solved[n as usize] {
                continue;
            }
            let (k, q) = self.best(n);
            if (q - self.value[n as usize]).abs() > eps {
                rv = false;
                continue;
            }
            if let Some(k) = k {
                let (_, ss) = self.graph.outcomes(k);
                for &t in ss {
                    if !self.solved[t as usize] && touch(mark, t, *stamp) {
                        open.push(t);
                    }
                }
            }
        }
        if rv {
            for n in closed {
                self.solved[n as usize] = true;
            }
        } else {
            while let Some(n) = closed.pop() {
                self.update(n);
            }
        }
        rv
    }

    fn rtdp(&mut self) -> Result<()> {
        let mut rng = pamdp_core::rng::rng(self.params.seed);
        self.value_state(0);
        let eps = self.params.epsilon;
        loop {
            for _ in 0..100 {
                self.iterations += 1;
                let mut s = 0u32;
                // Trials end at goals and dead ends, or after a generous depth.
                for _ in 0..100_000 {
                    if self.solved[s as usize] {
                        break;
                    }
                    self.update(s);
                    match self.best(s).0 {
                        Some(k) => s = self.sample(k, &mut rng),
                        None => break,
                    }
                }
                self.check_size()?;
            }
            if self.greedy_residual() <= eps {
                return Ok(());
            }
            if self.iterations >= self.params.max_trials {
                return Err(Error::NotConverged {
                    task: self.graph.task.name.clone(),
                    trials: self.iterations,
                });
            }
        }
    }

    /// The largest residual over the states the greedy policy reaches from s₀.
    fn greedy_residual(&mut self) -> f64 {
        let mut seen = vec![false; self.graph.len()];
        let mut stack = vec![0u32];
        seen[0] = true;
        let mut worst: f64 = 0.0;
        while let Some(n) = stack.pop() {
            if self.solved[n as usize] {
                continue;
            }
            self.ensure(n);
            seen.resize(self.graph.len(), false);
            let (k, q) = self.best(n);
            worst = worst.max((q - self.value[n as usize]).abs());
            if let Some(k) = k {
                let (_, ss) = self.graph.outcomes(k);
                for &t in ss {
                    if !seen[t as usize] {
                        seen[t as usize] = true;
                        stack.push(t);
                    }
                }
            }
        }
        worst
    }

    /// Expands every state reachable from s₀.
    fn explore_all(&mut self) -> Result<()> {
        let mut next = 0u32;
        while (next as usize) < self.graph.len() {
            if !self.graph.is_goal(next) {
                self.graph.expand(next);
            }
            next += 1;
            if next.is_multiple_of(65_536) {
                self.check_size()?;
            }
        }
        self.check_size()
    }

    /// Value iteration over every reachable state, by Gauss–Seidel sweeps. Each backup solves
    /// an action's self-loop exactly (the outcomes that leave the state where it is, as a skill
    /// that changes nothing gives): V = c + m·V + r has the fixed point (c + r)/(1 − m), the
    /// value that the plain backup c + Σ P V approaches only geometrically, at rate m per sweep.
    /// The fixed point, and so the converged values, are the same; the sweeps are fewer.
    ///
    /// A state's backup stops at the first entry that settles it: a goal probability of 1 (no
    /// entry can raise a maximum clamped to 1) or a cost of c (no entry's backup is below c);
    /// the entry that gave the last best goes first, and a state at probability 1 is not
    /// backed up again (values only grow). Every value is the one backing up all entries
    /// gives, bit for bit.
    fn value_iteration(&mut self) -> Result<()> {
        {
            let _span = tracing::debug_span!("explore").entered();
            self.explore_all()?;
        }
        let n = self.graph.len();
        self.seen = n;
        tracing::debug!(
            states = n,
            entries = self.graph.entry_count(),
            outcomes = self.graph.outcome_count(),
            probabilities = self.graph.probability_count(),
            "explored"
        );
        match self.params.objective {
            PlanObjective::Cost => {
                let cap = self.params.dead_end;
                self.value = (0..n as u32)
                    .map(|s| {
                        if self.graph.is_goal(s) {
                            0.0
                        } else if self.graph.entries(s).is_empty() {
                            cap
                        } else {
                            0.0
                        }
                    })
                    .collect();
                self.solved = vec![true; n];
                self.sweeps(1.0, cap, None);
            }
            PlanObjective::MaxProb => {
                // Phase 1: the exact goal probability, from below (the least fixed point).
                let phase1 = tracing::debug_span!("goal_probability").entered();
                let mut p: Vec<f64> = (0..n as u32)
                    .map(|s| if self.graph.is_goal(s) { 1.0 } else { 0.0 })
                    .collect();
                // The entry that gave each state its last maximum, backed up first.
                let mut lead = vec![usize::MAX; n];
                loop {
                    self.iterations += 1;
                    let mut worst: f64 = 0.0;
                    for s in 0..n as u32 {
                        // The probabilities only grow, sweep by sweep, and every rounded step
                        // of a backup is monotone in them: a state at 1 stays at 1.
                        if self.graph.is_goal(s) || p[s as usize] == 1.0 {
                            continue;
                        }
                        let mut best: f64 = 0.0;
                        let entries = self.graph.entries(s);
                        let first = Some(lead[s as usize]).filter(|k| entries.contains(k));
                        let order = first
                            .into_iter()
                            .chain(entries.filter(|&k| Some(k) != first));
                        for k in order {
                            // The fixed point of p = m·p + r over the action's self-loop (m the
                            // mass that stays): r / (1 − m), the value repeated tries converge
                            // to, in one backup instead of many sweeps.
                            let (stay, rest) = self.split_self(k, s, &p);
                            if stay < 1.0 && rest / (1.0 - stay) > best {
                                best = rest / (1.0 - stay);
                                lead[s as usize] = k;
                            }
                            // The best is clamped to 1 below, and the maximum only grows: the
                            // other entries cannot change it.
                            if best >= 1.0 {
                                break;
                            }
                        }
                        // Outcome probabilities that sum to 1 in decimal may sum to a little
                        // more in binary; a probability stays in [0, 1].
                        let best = clamp_probability(best);
                        worst = worst.max(best - p[s as usize]);
                        p[s as usize] = best;
                    }
                    if worst <= self.params.vi_epsilon {
                        break;
                    }
                }
                tracing::debug!(sweeps = self.iterations, "goal probability");
                drop(phase1);
                // Phase 2: among the actions that keep the goal probability, fewest expected
                // steps (states that cannot reach the goal are terminal).
                let tol = self.params.vi_epsilon * 10.0;
                let mut allowed = vec![false; self.graph.entry_count()];
                for s in 0..n as u32 {
                    for k in self.graph.entries(s) {
                        let (ps, ss) = self.graph.outcomes(k);
                        let q: f64 = ps.iter().zip(ss).map(|(a, &t)| a * p[t as usize]).sum();
                        allowed[k] = q >= p[s as usize] - tol;
                    }
                }
                self.value = vec![0.0; n];
                self.solved = vec![true; n];
                self.goal_prob = Some(p);
                let _phase2 = tracing::debug_span!("expected_steps").entered();
                self.sweeps(1.0, PHASE2_CAP, Some(allowed.as_slice()));
                tracing::debug!(sweeps = self.iterations, "expected steps");
                self.allowed = Some(allowed);
            }
        }
        Ok(())
    }

    /// The outcome mass of entry `k` that returns to `s`, and Σ P·v over the other outcomes.
    fn split_self(&self, k: usize, s: u32, v: &[f64]) -> (f64, f64) {
        let (ps, ss) = self.graph.outcomes(k);
        let (mut stay, mut rest) = (0.0, 0.0);
        for (a, &t) in ps.iter().zip(ss) {
            if t == s {
                stay += a;
            } else {
                rest += a * v[t as usize];
            }
        }
        (stay, rest)
    }

    /// Gauss–Seidel sweeps of V(s) = min(cap, minₐ c + Σ P V) until the residual is below
    /// `vi_epsilon`; with `allowed`, only those entries count and states with zero goal
    /// probability stay at 0.
    ///
    /// The values start at or below the fixed point (0, and the cap at dead ends) and so only
    /// grow, sweep by sweep; every rounded step of a backup is monotone in the values, so an
    /// entry's backup is never below one computed before. Each entry's last backup is kept
    /// (rounded down to `f32`) as a bound: an entry whose bound is at least the minimum found
    /// so far cannot lower it and is not backed up again. A state's last best entry goes
    /// first. The values are those of backing up every entry, bit for bit.
    fn sweeps(&mut self, c: f64, cap: f64, allowed: Option<&[bool]>) {
        let n = self.graph.len() as u32;
        let mut bound = vec![f32::NEG_INFINITY; self.graph.entry_count()];
        let mut lead = vec![usize::MAX; n as usize];
        loop {
            self.iterations += 1;
            let mut worst: f64 = 0.0;
            for s in 0..n {
                if self.graph.is_goal(s) {
                    continue;
                }
                let entries = self.graph.entries(s);
                if entries.is_empty() {
                    continue;
                }
                if let (Some(_), Some(p)) = (allowed, &self.goal_prob)
                    && p[s as usize] <= 0.0
                {
                    continue;
                }
                let mut best = cap;
                let first = Some(lead[s as usize]).filter(|k| entries.contains(k));
                let order = first
                    .into_iter()
                    .chain(entries.filter(|&k| Some(k) != first));
                for k in order {
                    if allowed.is_some_and(|a| a.get(k) == Some(&false))
                        || f64::from(bound[k]) >= best
                    {
                        continue;
                    }
                    // As in the first phase: V = c + m·V + r over the self-loop is
                    // (c + r) / (1 − m); an action that always stays never gets anywhere.
                    let (stay, rest) = self.split_self(k, s, &self.value);
                    if stay < 1.0 {
                        let q = (c + rest) / (1.0 - stay);
                        bound[k] = round_down(q);
                        if q < best {
                            best = q;
                            lead[s as usize] = k;
                        }
                    } else {
                        bound[k] = f32::INFINITY;
                    }
                    // No backup is below c: with c + rest ≥ c and 0 < 1 − stay ≤ 1, the
                    // rounded quotient is at least c too, so the minimum cannot fall further.
                    if best <= c {
                        break;
                    }
                }
                worst = worst.max((best - self.value[s as usize]).abs());
                self.value[s as usize] = best;
            }
            if worst <= self.params.vi_epsilon || self.iterations > 1_000_000 {
                break;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use crate::test_tasks::random_task;
    use pamdp_core::task::{Condition, Effect, Lit};
    use proptest::prelude::*;

    /// The value iteration of [`Solution::value_iteration`] backing up every entry of every
    /// state: the goal probabilities, then the costs.
    fn plain(task: &Task, params: &PlannerParams) -> (Vec<f64>, Vec<f64>) {
        let sol = solve(
            task,
            &PlannerParams {
                objective: PlanObjective::Cost,
                ..params.clone()
            },
        )
        .unwrap();
        let n = sol.graph.len();
        let mut p: Vec<f64> = (0..n as u32)
            .map(|s| if sol.graph.is_goal(s) { 1.0 } else { 0.0 })
            .collect();
        loop {
            let mut worst: f64 = 0.0;
            for s in 0..n as u32 {
                if sol.graph.is_goal(s) {
                    continue;
                }
                let mut best: f64 = 0.0;
                for k in sol.graph.entries(s) {
                    let (stay, rest) = sol.split_self(k, s, &p);
                    if stay < 1.0 {
                        best = best.max(rest / (1.0 - stay));
                    }
                }
                let best = clamp_probability(best);
                worst = worst.max(best - p[s as usize]);
                p[s as usize] = best;
            }
            if worst <= params.vi_epsilon {
                break;
            }
        }
        let tol = params.vi_epsilon * 10.0;
        let mut allowed = vec![false; sol.graph.entry_count()];
        for s in 0..n as u32 {
            for k in sol.graph.entries(s) {
                let (ps, ss) = sol.graph.outcomes(k);
                let q: f64 = ps.iter().zip(ss).map(|(a, &t)| a * p[t as usize]).sum();
                allowed[k] = q >= p[s as usize] - tol;
            }
        }
        let mut v = vec![0.0; n];
        for _ in 0..1_000_000 {
            let mut worst: f64 = 0.0;
            for s in 0..n as u32 {
                let entries = sol.graph.entries(s);
                if sol.graph.is_goal(s) || entries.is_empty() || p[s as usize] <= 0.0 {
                    continue;
                }
                let mut best = PHASE2_CAP;
                for k in entries.filter(|&k| allowed[k]) {
                    let (stay, rest) = sol.split_self(k, s, &v);
                    if stay < 1.0 {
                        best = best.min((1.0 + rest) / (1.0 - stay));
                    }
                }
                worst = worst.max((best - v[s as usize]).abs());
                v[s as usize] = best;
            }
            if worst <= params.vi_epsilon {
                break;
            }
        }
        (p, v)
    }

    /// The cost objective's value iteration backing up every entry of every state.
    fn plain_cost(task: &Task, params: &PlannerParams) -> Vec<f64> {
        let sol = solve(task, params).unwrap();
        let n = sol.graph.len();
        let cap = params.dead_end;
        let mut v: Vec<f64> = (0..n as u32)
            .map(|s| {
                if !sol.graph.is_goal(s) && sol.graph.entries(s).is_empty() {
                    cap
                } else {
                    0.0
                }
            })
            .collect();
        for _ in 0..1_000_000 {
            let mut worst: f64 = 0.0;
            for s in 0..n as u32 {
                let entries = sol.graph.entries(s);
                if sol.graph.is_goal(s) || entries.is_empty() {
                    continue;
                }
                let mut best = cap;
                for k in entries {
                    let (stay, rest) = sol.split_self(k, s, &v);
                    if stay < 1.0 {
                        best = best.min((1.0 + rest) / (1.0 - stay));
                    }
                }
                worst = worst.max((best - v[s as usize]).abs());
                v[s as usize] = best;
            }
            if worst <= params.vi_epsilon {
                break;
            }
        }
        v
    }

    fn arb_task() -> impl Strategy<Value = Task> {
        let atoms = 5u32;
        let lit = (0..atoms, any::<bool>()).prop_map(|(atom, positive)| Lit { atom, positive });
        let literal = (0..atoms, any::<bool>())
            .prop_map(|(a, add)| if add { Effect::Add(a) } else { Effect::Del(a) });
        let branch = prop::collection::vec(literal, 0..3).prop_map(Effect::And);
        // Some actions reach the goal for sure, so that backups stop at 1 and at c.
        let effect = prop::collection::vec((1u32..6, branch), 1..4).prop_map(|bs| {
            let total: u32 = bs.iter().map(|(w, _)| w).sum::<u32>();
            Effect::Probabilistic(
                bs.into_iter()
                    .map(|(w, e)| (f64::from(w) / f64::from(total), e))
                    .collect(),
            )
        });
        let action = (prop::collection::vec(lit, 0..3), effect);
        prop::collection::vec(action, 1..8).prop_map(move |actions| {
            random_task(
                atoms,
                actions,
                vec![],
                Condition::And(vec![
                    Condition::Lit(Lit::pos(0)),
                    Condition::Lit(Lit::neg(1)),
                ]),
            )
        })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]

        /// Stopping a backup at the entry that settles it, and skipping entries whose last
        /// backup is no lower than the best so far, change no value.
        #[test]
        fn settled_backups_give_the_values_of_full_ones(task in arb_task()) {
            let params = PlannerParams {
                objective: PlanObjective::MaxProb,
                algorithm: Algorithm::ValueIteration,
                ..PlannerParams::default()
            };
            let sol = solve(&task, &params).unwrap();
            let (p, v) = plain(&task, &params);
            let bits = |x: &[f64]| x.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
            prop_assert_eq!(bits(sol.goal_prob.as_deref().unwrap()), bits(&p));
            prop_assert_eq!(bits(&sol.value), bits(&v));
            let cost = PlannerParams { objective: PlanObjective::Cost, ..params };
            prop_assert_eq!(bits(&solve(&task, &cost).unwrap().value), bits(&plain_cost(&task, &cost)));
        }
    }
}
