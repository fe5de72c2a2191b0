//! `parasym plan MODEL --goal …`: plan for a goal over named state variables.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context;
use clap::Args;

use parasym::pipeline::Predicate;

/// Arguments of `parasym plan`.
#[derive(Debug, Args)]
pub struct PlanArgs {
    /// A model written by `parasym learn` (`model.msgpack`).
    pub model: PathBuf,
    /// A goal predicate such as `wall1.phi > 1.2` or `|wall1.phi| > 1.2`; repeat for a
    /// conjunction.
    #[arg(long = "goal", required = true)]
    pub goals: Vec<String>,
    /// Write the PPDDL problem here.
    #[arg(long)]
    pub problem: Option<PathBuf>,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
}

/// Runs `parasym plan`.
///
/// # Errors
/// For a bad model file, a goal that names an unknown variable or that no symbol satisfies, or
/// a goal that cannot be reached.
pub fn run(args: &PlanArgs) -> anyhow::Result<()> {
    let learned = parasym::model::load(&args.model)?;
    let goal: Vec<Predicate> = args
        .goals
        .iter()
        .map(|g| Predicate::parse(g))
        .collect::<Result<_, _>>()?;
    let pipe = parasym::pipeline::Pipeline::builder()?
        .name(learned.model.name.clone())
        .build()?;
    let t = Instant::now();
    let (problem, plan) = pipe.plan(&learned, &goal, None)?;
    let seconds = t.elapsed().as_secs_f64();
    if let Some(path) = &args.problem {
        super::write_text(path, &ppddl::write_problem(&learned.model, &problem)?)
            .with_context(|| format!("writing {}", path.display()))?;
    }
    let steps: Vec<serde_json::Value> = plan
        .steps
        .iter()
        .map(|s| {
            serde_json::json!({
                "skill": learned.skills[s.skill.index()].name,
                "theta_range": [s.theta_range.lower(), s.theta_range.upper()],
                "operator": s.operator,
            })
        })
        .collect();
    if args.json {
        println!(
            "{}",
            serde_json::json!({"plan": steps, "predicted_success": plan.success_probability.get(), "plan_seconds": seconds})
        );
    } else {
        println!(
            "plan ({} steps, predicted success {:.3}, {:.2} ms):",
            plan.steps.len(),
            plan.success_probability.get(),
            seconds * 1e3
        );
        for (i, s) in plan.steps.iter().enumerate() {
            println!(
                "  {}. {}({})  [{}]",
                i + 1,
                learned.skills[s.skill.index()].name,
                s.theta_range,
                s.operator
            );
        }
    }
    Ok(())
}
