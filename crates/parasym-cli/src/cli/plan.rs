//! `parasym plan MODEL --goal …`: plan for a goal over named state variables.

use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;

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
    /// Write the PPDDL problem here: a new path or a regular file (replaced atomically); a
    /// symbolic link is written through. A folder, a device, a FIFO, a read-only file and the
    /// model file itself are refused before planning.
    #[arg(long)]
    pub problem: Option<PathBuf>,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
}

/// Runs `parasym plan`.
///
/// A `--start` value outside the range of the data on a variable the symbols speak of is
/// warned about on standard error (it is still mapped to the nearest symbol).
///
/// # Errors
/// For a bad model file, a goal that names an unknown variable or that no symbol satisfies, or
/// a goal that cannot be reached (`unreachable`).
pub fn run(args: &PlanArgs) -> anyhow::Result<()> {
    // The output is checked before any work: never a device, a folder or the model itself.
    let problem_file = args
        .problem
        .as_deref()
        .map(|p| super::output::OutputFile::check(p, "--problem", &[&args.model]))
        .transpose()?;
    let learned = super::load_model(&args.model)?;
    let goal: Vec<Predicate> = args
        .goals
        .iter()
        .map(|g| Predicate::parse(g))
        .collect::<Result<_, _>>()?;
    let pipe = parasym::pipeline::Pipeline::builder()?
        .name(learned.model.name.clone())
        .build()?;
    let start_state = match args.start.as_deref() {
        Some(text) => {
            let state = parse_state(text, learned.state_space.names())?;
            for warning in outside_data(&learned, &state) {
                eprintln!("warning: {warning}");
            }
            Some(state)
        }
        None => None,
    };
    let start = start_state
        .as_ref()
        .map(|s| parasym::pipeline::execute::state_symbols(&learned, s));
    let literals = parasym::pipeline::goal::goal_literals(
        &goal,
        &learned.state_space,
        &learned.factors,
        &learned.groundings,
        pipe.goal_fraction,
    )?;
    let problem = pamdp_core::Problem {
        name: format!("{}-problem", learned.model.name),
        start: start.unwrap_or_else(|| learned.start_symbols.clone()),
        goal: literals,
    };
    let t = Instant::now();
    let plan = match planner::SymbolicPlanner::default().plan_task(&learned.model, &problem) {
        Err(planner::Error::Unreachable { .. }) => {
            let from = if args.start.is_some() {
                "the given --start"
            } else {
                "the data's start states"
            };
            anyhow::bail!(
                "unreachable: no plan reaches the goal {} from {from}",
                pamdp_core::io::clip(&args.goals.join(" and "))
            );
        }
        other => other?,
    };
    let seconds = t.elapsed().as_secs_f64();
    if let Some(file) = &problem_file {
        file.write(&ppddl::write_problem(&learned.model, &problem)?)?;
    }
    let skill = |s: pamdp_core::SkillId| {
        learned
            .skills
            .get(s.index())
            .map_or_else(|| format!("skill{}", s.0), |k| k.name.clone())
    };
    let bound = learned.plan_bound(&plan);
    let tries = |name: &str| learned.model.operator(name).map_or(0, |o| o.tries);
    let steps: Vec<serde_json::Value> = plan
        .steps
        .iter()
        .zip(&bound.steps)
        .map(|(s, b)| {
            serde_json::json!({
                "skill": skill(s.skill),
                "theta_range": [s.theta_range.lower(), s.theta_range.upper()],
                "operator": s.operator,
                "tries": tries(&s.operator),
                "lipschitz": b.lipschitz.map(|(k, _)| k),
                "delta": b.lipschitz.map(|(_, d)| d),
                "bound": b.bound,
            })
        })
        .collect();
    let open_loop = learned
        .model
        .open_loop_success(&problem.start, &problem.goal, &plan);
    // Equation 2 from the images, from the given state or the data's start states in the
    // start situation.
    let images = learned.image_open_loop(
        &problem,
        &plan,
        start_state.as_ref().map(std::slice::from_ref),
        &parasym::pipeline::images::ImageParams::default(),
    );
    let mut text = String::new();
    if args.json {
        let _ = writeln!(
            text,
            "{}",
            serde_json::json!({
                "plan": steps,
                "predicted_success": plan.success_probability.get(),
                "predicted_open_loop_success": open_loop,
                "predicted_open_loop_from_images": images.as_ref().map(|p| p.success),
                "images_per_step": images.as_ref().map(|p| p.per_step.clone()),
                "theorem3_bound": bound.total,
                "plan_seconds": seconds,
            })
        );
    } else {
        let from_images = images.as_ref().map_or_else(String::new, |p| {
            format!(" ({:.3} from the images)", p.success)
        });
        let _ = writeln!(
            text,
            "plan ({} steps, predicted success {:.3} closed loop, {:.3} open loop{from_images}, \
             {:.2} ms):",
            plan.steps.len(),
            plan.success_probability.get(),
            open_loop,
            seconds * 1e3
        );
        for (i, (s, b)) in plan.steps.iter().zip(&bound.steps).enumerate() {
            let searched = b.lipschitz.map_or_else(String::new, |(k, d)| {
                format!("  K = {k:.3}, Δ = {d:.4}, bound {:.3}", b.bound)
            });
            let counted = match tries(&s.operator) {
                0 => String::new(),
                n => format!(", from {n} tries"),
            };
            let _ = writeln!(
                text,
                "  {}. {}({})  [{}{counted}]{searched}",
                i + 1,
                skill(s.skill),
                s.theta_range,
                s.operator
            );
        }
        let _ = writeln!(
            text,
            "Theorem 3 bound on the θ choices (Σ √d·K·Δ/2 over the steps): {:.3}",
            bound.total
        );
    }
    super::emit(&text)?;
    Ok(())
}

/// For each variable of `state` that a factor holds and whose value lies outside the range of
/// the symbols' grounding samples on it, a sentence naming the variable, its value and the range.
fn outside_data(learned: &parasym::pipeline::Learned, state: &[f64]) -> Vec<String> {
    let names = learned.state_space.names();
    let mut out = Vec::new();
    for (f, factor) in learned.factors.iter().enumerate() {
        for (col, &v) in factor.variables.iter().enumerate() {
            let (lo, hi) = learned
                .groundings
                .iter()
                .filter(|g| g.factor == f)
                .flat_map(|g| g.samples.column(col).to_vec())
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
                    (lo.min(x), hi.max(x))
                });
            let (Some(&x), Some(name)) = (state.get(v), names.get(v)) else {
                continue;
            };
            if lo <= hi && !(lo..=hi).contains(&x) {
                out.push(format!(
                    "--start `{name}` = {x} lies outside the data's range [{lo}, {hi}]; it is \
                     mapped to the nearest symbol"
                ));
            }
        }
    }
    out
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
