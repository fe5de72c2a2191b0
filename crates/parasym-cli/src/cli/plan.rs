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
    /// Plan from this state instead of the data's start states: its values in the manifest's
    /// variable order, comma-separated (`--start=4.0,1.0,0.0,…`).
    #[arg(long, allow_hyphen_values = true)]
    pub start: Option<String>,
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
    let start = args
        .start
        .as_deref()
        .map(|text| parse_state(text, learned.state_space.names()))
        .transpose()?
        .map(|state| parasym::pipeline::execute::state_symbols(&learned, &state));
    let t = Instant::now();
    let (problem, plan) = pipe.plan(&learned, &goal, start.as_deref())?;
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

/// A full state from comma-separated values, one per variable of `names`.
fn parse_state(text: &str, names: &[String]) -> anyhow::Result<Vec<f64>> {
    let values: Vec<&str> = text.split(',').map(str::trim).collect();
    if values.len() != names.len() {
        anyhow::bail!(
            "--start has {} values; the model's state has {} variables ({})",
            values.len(),
            names.len(),
            names.join(", ")
        );
    }
    values
        .iter()
        .zip(names)
        .enumerate()
        .map(|(i, (v, name))| match v.parse::<f64>() {
            Ok(x) if x.is_finite() => Ok(x),
            _ => anyhow::bail!(
                "--start value {} (`{name}`): `{v}` is not a finite number",
                i + 1
            ),
        })
        .collect()
}
