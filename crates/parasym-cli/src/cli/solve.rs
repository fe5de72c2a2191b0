//! `parasym solve DOMAIN [PROBLEM]`: ground a PPDDL problem and plan for it.

use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context;
use clap::Args;
use planner::{Algorithm, Heuristic, PlanObjective, PlannerParams};

/// Arguments of `parasym solve`.
#[derive(Debug, Args)]
pub struct SolveArgs {
    /// The domain file, or one file holding domain and problem (a lone problem file reads
    /// `domain.pddl` beside it).
    pub domain: PathBuf,
    /// The problem file.
    pub problem: Option<PathBuf>,
    /// zero or min-min.
    #[arg(long, default_value = "zero")]
    pub heuristic: Heuristic,
    /// maxprob or cost (unit cost, dead end 500).
    #[arg(long, default_value = "cost")]
    pub objective: PlanObjective,
    /// lrtdp, rtdp or vi (for the cost objective; maxprob always uses value iteration).
    #[arg(long, default_value = "lrtdp")]
    pub algorithm: Algorithm,
    /// Convergence residual ε.
    #[arg(long, default_value_t = 1e-3)]
    pub epsilon: f64,
    /// Seed of the trials and the simulation.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Monte-Carlo runs of the policy (0: none).
    #[arg(long, default_value_t = 0)]
    pub simulate: usize,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
}

/// Whether the goal of `task` is unreachable: `Some(number of reachable states)` when no state
/// reachable from the initial state by any actions and outcomes of positive probability
/// satisfies it, `None` when one does.
fn unreachable(task: &pamdp_core::Task) -> Option<usize> {
    let mut graph = planner::graph::Graph::new(task);
    let mut s = 0;
    while s < graph.len() as u32 {
        if graph.is_goal(s) {
            return None;
        }
        graph.expand(s);
        s += 1;
    }
    Some(graph.len())
}

/// Runs `parasym solve`.
///
/// # Errors
/// When a file cannot be read or parsed, planning fails, or the goal is unreachable (one line,
/// exit code 1).
pub fn run(args: &SolveArgs) -> anyhow::Result<()> {
    let t0 = Instant::now();
    let (domain, problem) = ppddl::load(&args.domain, args.problem.as_deref())
        .with_context(|| format!("reading {}", args.domain.display()))?;
    let task = ppddl::ground(&domain, &problem)?;
    // The parsed files are not needed once grounded; free them before planning.
    drop((domain, problem));
    let ground_seconds = t0.elapsed().as_secs_f64();
    let params = PlannerParams {
        algorithm: args.algorithm,
        heuristic: args.heuristic,
        objective: args.objective,
        epsilon: args.epsilon,
        seed: args.seed,
        ..PlannerParams::default()
    };
    let t1 = Instant::now();
    let mut sol = planner::solve(&task, &params)?;
    let solve_seconds = t1.elapsed().as_secs_f64();
    let stats = sol.stats();
    let eval = sol.evaluate();
    // A policy that never reaches the goal: when no policy can, say so on one line of stderr
    // (whatever RUST_BACKTRACE says) and exit with 1.
    if eval.goal_probability <= 0.0
        && let Some(states) = unreachable(&task)
    {
        eprintln!(
            "error: goal unreachable: no actions lead from the initial state of problem `{}` (domain `{}`) to its goal ({states} states reachable)",
            task.name, task.domain
        );
        std::process::exit(1);
    }
    let r = planner::Report::new(
        &task,
        &mut sol,
        &stats,
        &eval,
        ground_seconds,
        solve_seconds,
        args.simulate,
        args.seed,
    );
    let mut text = String::new();
    if args.json {
        let out = serde_json::to_value(&r)?;
        let _ = writeln!(text, "{out}");
    } else {
        let _ = writeln!(text, "problem {} (domain {})", r.problem, r.domain);
        let _ = writeln!(
            text,
            "grounded: {} atoms, {} actions in {ground_seconds:.3} s",
            r.atoms, r.actions
        );
        let _ = writeln!(
            text,
            "V(s0) = {:.6}; policy: goal probability {:.6}, expected cost {:.6}",
            r.value_s0, r.goal_probability, r.expected_cost
        );
        let _ = writeln!(
            text,
            "states seen {}, stored {} ({:.1} bytes each), {} iterations, {solve_seconds:.3} s",
            r.states_seen, r.states_stored, r.bytes_per_state, r.iterations
        );
        if let Some(s) = &r.simulation {
            let _ = writeln!(
                text,
                "simulation: {} of {} runs reached the goal, mean cost {:.3}",
                s.successes, s.runs, s.mean_cost
            );
        }
        let _ = writeln!(text, "most likely plan ({} steps):", r.plan.len());
        for a in &r.plan {
            let _ = writeln!(text, "  {a}");
        }
    }
    super::emit(&text)
}
