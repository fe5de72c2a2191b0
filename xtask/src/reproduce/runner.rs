//! The one runner of the experiments: a learned model with its plans ([`Learnt`]), made by one
//! [`plan`] call per goal, and the runs that measure a plan ([`Runs::measure`]) beside the
//! model's own predictions of it ([`predicted`]). The reports measure these plans; the goldens
//! keep them.

use std::path::Path;
use std::time::Instant;

use pamdp_core::{Dataset, Environment, Plan, Problem, State};
use parasym::pipeline::execute::{
    Policy, Start, run_closed_loop, run_open_loop, state_symbols, success_rate,
};
use parasym::pipeline::images::ImagePrediction;
use parasym::pipeline::{GoalPlan, Learned, Pipeline, PlanBound, Predicate};
use parasym::report::PlanReport;
use serde_json::{Value, json};

/// A plan an experiment made for one goal, or why there is none.
#[derive(Debug)]
pub struct Planned {
    /// The start state whose symbols it planned from; `None`: the data's start symbols.
    pub start: Option<State>,
    /// The goal's predicates.
    pub goal: Vec<Predicate>,
    /// The problem and plan with the model they are over, or the planner's error.
    pub result: Result<GoalPlan, String>,
    /// Seconds the planner took.
    pub seconds: f64,
}

impl Planned {
    /// The problem and the plan, or the planner's error.
    pub fn parts(&self) -> Result<(&Problem, &Plan), &String> {
        self.result.as_ref().map(|g| (&g.problem, &g.plan))
    }

    /// The plan, if there is one.
    pub fn plan(&self) -> Option<&Plan> {
        self.parts().ok().map(|(_, p)| p)
    }

    /// The model extended with goal operators, when the plan is over it.
    pub fn reach(&self) -> Option<&parasym::pipeline::reach::GoalModel> {
        self.result.as_ref().ok()?.reach.as_ref()
    }

    /// The model the plan is over: the one extended with goal operators, or `learned`.
    pub fn model<'a>(&'a self, learned: &'a Learned) -> &'a Learned {
        self.result.as_ref().map_or(learned, |g| g.model(learned))
    }

    /// The plan with its predictions, as `parasym plan --json` prints it.
    pub fn report(&self, learned: &Learned) -> Option<PlanReport> {
        let planned = self.result.as_ref().ok()?;
        Some(PlanReport::for_goal(
            learned,
            planned,
            self.start.as_ref(),
            &self.goal,
        ))
    }
}

/// An experiment's data, pipeline, model and plans, one per goal.
#[derive(Debug)]
pub struct Learnt {
    /// The data it learned from.
    pub data: Dataset,
    /// The pipeline it learned and plans with.
    pub pipeline: Pipeline,
    /// The model.
    pub learned: Learned,
    /// Seconds learning took.
    pub learn_seconds: f64,
    /// Its plans, one per goal.
    pub plans: Vec<Planned>,
}

/// Learns from `data` with `pipeline`, timed.
///
/// # Errors
/// The pipeline's.
pub fn learn(
    pipeline: &Pipeline,
    data: &Dataset,
) -> Result<(Learned, f64), parasym::pipeline::Error> {
    let t = Instant::now();
    let learned = pipeline.learn(data)?;
    Ok((learned, t.elapsed().as_secs_f64()))
}

/// Plans for `goal` from the symbols of `start`, or from the data's start symbols.
pub fn plan(
    pipeline: &Pipeline,
    learned: &Learned,
    goal: &[Predicate],
    start: Option<State>,
) -> Planned {
    let symbols = start.as_ref().map(|s| state_symbols(learned, s));
    let t = Instant::now();
    let result = pipeline
        .plan_goal(learned, goal, symbols.as_deref())
        .map_err(|e| e.to_string());
    Planned {
        start,
        goal: goal.to_vec(),
        result,
        seconds: t.elapsed().as_secs_f64(),
    }
}

/// How an experiment runs its plans back: the environment, the goal as predicates and as a
/// test on the state, how many runs, and the seed of the runs and of the start states the
/// images are read from.
pub struct Runs<'a, E> {
    /// The environment the runs start from (each run on its own clone).
    pub env: &'a E,
    /// The goal as predicates, for the closed loop's planning.
    pub goal: &'a [Predicate],
    /// The goal on the state the environment returns.
    pub reached: &'a (dyn Fn(&State) -> bool + Sync),
    /// Runs open loop, and as many closed loop.
    pub trials: usize,
    /// Open-loop runs use `seed ^ 0x0be1`, closed-loop ones `seed ^ 0xc105`.
    pub seed: u64,
}

/// One experiment's result: the data's model with its plans, and the first plan's runs.
pub struct Outcome {
    /// The data, model and plans; the first plan is the one measured.
    pub learnt: Learnt,
    /// The plan's runs from sampled starts, when there is a plan.
    pub measured: Option<Measured>,
}

impl Outcome {
    /// The plan from the task's start, or why there is none.
    pub fn planned(&self) -> &Planned {
        &self.learnt.plans[0]
    }

    /// The plan, when there is one.
    pub fn plan(&self) -> Option<&Plan> {
        self.planned().plan()
    }

    /// The model's own predictions of the plan.
    pub fn predicted(&self) -> Option<Predicted> {
        let (problem, plan) = self.planned().parts().ok()?;
        Some(predicted(&self.learnt.learned, problem, plan))
    }

    /// The model's probability that the plan as it is reaches the goal.
    pub fn predicted_open(&self) -> Option<f64> {
        self.predicted().map(|p| p.open)
    }

    /// Theorem 3's bound on the plan's θ choices.
    pub fn bound(&self) -> Option<f64> {
        self.predicted().map(|p| p.bound.total)
    }

    /// The share of open-loop runs that reached the goal.
    pub fn open_loop(&self) -> Option<f64> {
        self.measured.as_ref().map(|m| m.open_loop)
    }

    /// The share of closed-loop runs that reached the goal.
    pub fn closed_loop(&self) -> Option<f64> {
        self.measured.as_ref().map(|m| m.closed_loop)
    }

    /// The open-loop prediction from the images, from the runs' sampled starts.
    pub fn images_open(&self) -> Option<f64> {
        self.measured.as_ref()?.images.as_ref().map(|p| p.success)
    }
}

/// What a plan was predicted and measured to do from one start.
#[derive(Debug)]
pub struct Measured {
    /// Equation 2 from the images, carried from the runs' start states.
    pub images: Option<ImagePrediction>,
    /// The share of open-loop runs that reached the goal.
    pub open_loop: f64,
    /// The share of closed-loop runs (planning again after every step, at most twice the
    /// plan's length and 3 steps) that reached the goal.
    pub closed_loop: f64,
}

impl<E: Environment> Runs<'_, E> {
    /// Runs `plan` from `start`, open and closed loop, and predicts it from the images.
    ///
    /// # Errors
    /// The environment's.
    pub fn measure(
        &self,
        learnt: &Learnt,
        planned: &Planned,
        (problem, plan): (&Problem, &Plan),
        start: &Start,
    ) -> anyhow::Result<Measured> {
        let starts = super::image_starts(self.env, start, self.seed)?;
        let images = image_prediction(&learnt.learned, planned, (problem, plan), &starts);
        let open = |e: &mut E, s| run_open_loop(e, start, plan, self.reached, s);
        let open_loop = success_rate(self.env, self.trials, self.seed ^ 0x0be1, &open)?.0;
        let closed = |e: &mut E, s| {
            let policy = Policy::for_plan(&learnt.pipeline, &learnt.learned, self.goal, plan);
            run_closed_loop(e, start, &policy, self.reached, s)
        };
        let closed_loop = success_rate(self.env, self.trials, self.seed ^ 0xc105, &closed)?.0;
        Ok(Measured {
            images,
            open_loop,
            closed_loop,
        })
    }
}

/// Equation 2 from the images for `planned`'s plan, carried from `starts`: through the learned
/// model's images, or, for a plan through goal operators, through the extended model's, with
/// the final states judged by the goal's predicates (the goal symbol has no grounding), as
/// `parasym plan` judges them.
pub fn image_prediction(
    learned: &Learned,
    planned: &Planned,
    (problem, plan): (&Problem, &Plan),
    starts: &[State],
) -> Option<ImagePrediction> {
    match planned.reach() {
        None => super::image_open_loop(learned, problem, plan, starts),
        Some(r) => r.learned.image_open_loop_to(
            problem,
            plan,
            Some(starts),
            Some(&planned.goal),
            &parasym::pipeline::images::ImageParams::default(),
        ),
    }
}

/// The model's own predictions of a plan: the planner's (closed loop), the plan's as it is
/// (open loop, by the symbolic model) and Theorem 3's bound.
#[derive(Debug)]
pub struct Predicted {
    /// The planner's probability, re-planning after every step.
    pub closed: f64,
    /// `SymbolicModel::open_loop_success`.
    pub open: f64,
    /// `Learned::plan_bound`.
    pub bound: PlanBound,
}

/// The model's predictions of `plan` for `problem`.
pub fn predicted(learned: &Learned, problem: &Problem, plan: &Plan) -> Predicted {
    Predicted {
        closed: plan.success_probability.get(),
        open: learned
            .model
            .open_loop_success(&problem.start, &problem.goal, plan),
        bound: learned.plan_bound(plan),
    }
}

/// A plan's steps as the reports list them: skill, θ range and operator.
pub fn plan_json(learned: &Learned, plan: &Plan) -> Value {
    plan.steps
        .iter()
        .map(|s| {
            json!({
                "skill": learned.skills[s.skill.index()].name,
                "theta_range": [s.theta_range.lower(), s.theta_range.upper()],
                "operator": s.operator,
            })
        })
        .collect()
}

/// The learning stages' seconds, by name.
pub fn stage_seconds(learned: &Learned) -> serde_json::Map<String, Value> {
    learned
        .stage_seconds
        .0
        .iter()
        .map(|(stage, s)| (stage.to_string(), json!(s)))
        .collect()
}

/// `x` with `places` decimals, or `–`.
pub fn fmt_or_dash(x: Option<f64>, places: usize) -> String {
    x.map_or_else(|| "–".into(), |v| format!("{v:.places$}"))
}

/// Writes `report.json` and `report.md` into `out` and prints the Markdown.
///
/// # Errors
/// A file that cannot be written.
pub fn write_report(out: &Path, json: &Value, md: &str) -> anyhow::Result<()> {
    super::write_json(&out.join("report.json"), json)?;
    super::write(&out.join("report.md"), md)?;
    println!("{md}");
    Ok(())
}

/// Writes `timings.json` and `timings.md` into `out`, prints the Markdown and where the files
/// went.
///
/// # Errors
/// A file that cannot be written.
pub fn write_timings(out: &Path, json: &Value, md: &str) -> anyhow::Result<()> {
    super::write_json(&out.join("timings.json"), json)?;
    super::write(&out.join("timings.md"), md)?;
    println!("{md}");
    println!("wrote {}", out.display());
    Ok(())
}
