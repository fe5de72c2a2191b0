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
    /// The conditional density the prediction from the images draws each step's next state
    /// from (docs/guide.md, "Images"): `nearest` (the default: one of the 10 tries that started
    /// nearest) or `theta-kernel` (the θ-conditional KDE of the tries in the same symbols).
    #[arg(long, value_enum, default_value_t = ImageChoice::Nearest)]
    pub image: ImageChoice,
}

/// `--image` of `parasym plan`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum ImageChoice {
    /// One of the nearest tries.
    Nearest,
    /// The θ-conditional kernel density.
    ThetaKernel,
}

impl ImageChoice {
    fn params(self) -> parasym::pipeline::images::ImageParams {
        use parasym::pipeline::images::{ImageKind, ImageParams};
        ImageParams {
            kind: match self {
                Self::Nearest => ImageKind::Nearest,
                Self::ThetaKernel => ImageKind::ThetaKernel,
            },
            ..ImageParams::default()
        }
    }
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
    // The model's symbol index, which the images' prediction reads states with too: built
    // once.
    let start = start_state
        .as_ref()
        .map(|s| learned.symbol_index().symbols(s));
    let t = Instant::now();
    let planned = match pipe.plan_goal(&learned, &goal, start.as_deref()) {
        Err(parasym::pipeline::Error::Core(pamdp_core::Error::Unreachable { .. })) => {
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
    let (problem, plan) = (&planned.problem, &planned.plan);
    if let Some(file) = &problem_file {
        file.write(&ppddl::write_problem(
            &planned.model(&learned).model,
            problem,
        )?)?;
    }
    let report = parasym::report::PlanReport::for_goal_with(
        &learned,
        &planned,
        start_state.as_ref(),
        &goal,
        &args.image.params(),
    );
    let text = if args.json {
        // The report's own order (its first number the printed plan's prediction), then the
        // time.
        #[derive(serde::Serialize)]
        struct Printed<'a> {
            #[serde(flatten)]
            report: &'a parasym::report::PlanReport,
            plan_seconds: f64,
        }
        let printed = Printed {
            report: &report,
            plan_seconds: seconds,
        };
        format!("{}\n", serde_json::to_string(&printed)?)
    } else {
        describe_plan(&report, plan, seconds)
    };
    super::emit(&text)?;
    Ok(())
}

/// The plan in words: a header with its predictions and time, one line per step, the bound.
fn describe_plan(
    report: &parasym::report::PlanReport,
    plan: &pamdp_core::Plan,
    seconds: f64,
) -> String {
    let mut text = String::new();
    let source = match report.predicted_by {
        parasym::report::PredictedBy::Images => format!(
            "Equation 2 from the data's images; the symbolic model says {:.3}",
            report.predicted_open_loop_symbolic
        ),
        parasym::report::PredictedBy::Symbolic => "the symbolic model".to_string(),
    };
    let _ = writeln!(
        text,
        "plan ({} steps, {:.2} ms): predicted success {:.3} run as printed ({source}):",
        report.plan.len(),
        seconds * 1e3,
        report.predicted_success,
    );
    for (i, (s, step)) in report.plan.iter().zip(&plan.steps).enumerate() {
        let searched = s.lipschitz.zip(s.delta).map_or_else(String::new, |(k, d)| {
            format!("  K = {k:.3}, Δ = {d:.4}, bound {:.3}", s.bound)
        });
        let counted = match s.tries {
            0 => String::new(),
            n => format!(", from {n} tries"),
        };
        let _ = writeln!(
            text,
            "  {}. {}({})  [{}{counted}]{searched}",
            i + 1,
            s.skill,
            step.theta_range,
            s.operator
        );
    }
    if !report.goal_operators.is_empty() {
        let _ = writeln!(
            text,
            "No learned symbol says the goal, or no plan over them reaches it: {} reach it, made \
             from the data's tries that did (docs/guide.md, goals)",
            report.goal_operators.join(", ")
        );
    }
    let _ = writeln!(
        text,
        "Theorem 3 bound on the θ choices (Σ √d·K·Δ/2 over the steps): {:.3}",
        report.theorem3_bound
    );
    let _ = writeln!(
        text,
        "Closed loop, choosing each step again from the symbols reached: {:.3}",
        report.closed_loop_success
    );
    text
}

/// For each variable of `state` that a factor holds and whose value lies outside the range of
/// the symbols' grounding samples on it, a sentence naming the variable, its value and the range.
fn outside_data(learned: &parasym::pipeline::Learned, state: &[f64]) -> Vec<String> {
    let names = learned.state_space.names();
    let mut out = Vec::new();
    for (f, factor) in learned.factors.iter().enumerate() {
        for (col, &v) in factor.variables.iter().enumerate() {
            let (lo, hi) = learned.groundings.iter().filter(|g| g.factor == f).fold(
                (f64::INFINITY, f64::NEG_INFINITY),
                |range, g| {
                    g.samples
                        .column(col)
                        .fold(range, |(lo, hi), &x| (lo.min(x), hi.max(x)))
                },
            );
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
