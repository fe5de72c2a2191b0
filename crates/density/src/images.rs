//! Equation 2 from the data's images: a plan's open-loop success predicted by carrying states
//! through it, each step's next state drawn from the data's tries of its skill that started
//! nearest.
//!
//! The symbolic model predicts a step's outcome from its operator's probabilities, which are
//! counts over every try the operator's situation holds. When where a skill starts within that
//! situation changes what it does, and the plan arrives somewhere in particular, the counts
//! are the wrong average. In the Treasure Game a jump to a ledge lands on it 0.77 of the time
//! over the data's tries, but 0.61 of the time from where the plan's previous move leaves the
//! player, so the 42-step plan was predicted 0.307 and measures 0.22.
//!
//! The paper's Equation 2 is the product of the skill intersections along the plan, each over
//! the image of the step before (Definition 2): Inter(o_i, θ, o_j, Z) is the probability that
//! o_j runs, and gives its outcome, from a state drawn from o_i's image. [`Images`] estimates
//! the images from the data, as a k-nearest-neighbour conditional density: a state `s` and a
//! step (skill, θ range) give the next state of one of the `k` tries of the skill with θ in
//! the range that started in `s`'s symbols on the factors the step's operator's precondition
//! reads (all such tries when none did) and, among those, nearest `s` on the precondition's
//! variables and on those the plan's earlier steps move (the variables of the symbols their
//! operators add or delete; each in units of its clustering scale). The variables that try changed (beyond
//! six times their sensor noise, `pamdp_core::Dataset::change_noise`, as effect masks count a
//! change) take its next values; the others keep `s`'s (the effect replaces its mask, as an option's subgoal
//! effect does), and a try where the skill could not run leaves `s` as it is. A draw is thus a
//! state the world was seen in, not one blurred by a kernel: [`ConditionalKde`] would
//! add Gaussian noise to a player who lands on a floor or a wall that falls flat, and a
//! blurred state can read as another symbol. Particles drawn from the start
//! states are carried through every step, and the share that ends in the goal's symbols is the
//! prediction. Its Monte-Carlo error is at most `½/√particles` (0.016 for 1,000).
//!
//! The same tries serve the paper's stage traits, so `intersect` can estimate Inter on the
//! data: [`Images::skill_image`] is a skill's [`pamdp_core::ImageModel`] (the tries nearest
//! (s, θ)), [`Images::start_distribution`] the data's start states as Z
//! ([`pamdp_core::StateDistribution`]), and [`SymbolicPrecondition`] an operator's
//! precondition read through the symbols ([`pamdp_core::PreconditionModel`]);
//! `intersect::Intersection::new(&image, &next, &z).estimate(θ, n, seed)` is then
//! Inter(o_i, θ, o_j, Z) of Definition 3.

use pamdp_core::{Dataset, Literal, Plan, SkillId, State, SymbolicModel, ThetaRange};
use rand::RngExt;
use rand_distr::StandardNormal;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::factors::Factor;
use crate::symbols::{SymbolGrounding, SymbolIndex, THIN_SAMPLES};
use crate::{ConditionalKde, Kde};

/// The most tries kept per skill and kind (executed, not executed); a bigger dataset is
/// subsampled (seeded), each kept try standing for the tries of its kind it was drawn from.
pub const MAX_TRIES_PER_KIND: usize = 4_000;

/// The most episode start states kept.
pub const MAX_START_STATES: usize = 1_000;

/// Tries kept per operator θ range ([`Images::from_dataset_for`]) beside the uniform
/// subsample, so that a narrow range of a big dataset still has tries to draw from: at 10⁶
/// catapult shots a range 0.0025 wide holds about 6 of a uniform 4,000 (of which none may start
/// where the step does), and at least this many (or all it holds) with its own stratum.
pub const TRIES_PER_RANGE: usize = 256;

/// The data's tries, kept for predicting a plan's open-loop success (see the module docs).
/// Values are stored in single precision: they are compared for nearness and copied, never
/// summed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Images {
    /// The number of state variables.
    variables: usize,
    /// Per variable, the length one distance unit is: its clustering scale when chosen from
    /// the data, otherwise its standard deviation over the data's start states.
    scale: Vec<f64>,
    /// Per skill (indexed as the dataset's skills), its kept tries.
    skills: Vec<SkillTries>,
    /// Start states of the data's episodes (row-major, `variables` columns).
    starts: Vec<f32>,
}

/// One skill's kept tries.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
struct SkillTries {
    theta_dim: usize,
    /// Row-major start states.
    before: Vec<f32>,
    /// Per try, the variables it changed and their next values (none where the skill did not
    /// run): an option's effect is a few variables, so this is most of a next state's size.
    changes: Vec<Vec<(u32, f32)>>,
    /// Row-major θ, in double precision: ranges are often drawn through the data's own θ
    /// (a box around an outcome's samples), and a rounded θ would fall outside them.
    theta: Vec<f64>,
    executed: Vec<bool>,
    /// How many of the data's tries each kept try stands for: executed, not executed.
    weight: [f64; 2],
    /// Per kept try, how many of the data's tries it stands for, when the executed tries were
    /// kept by range as well as uniformly (the inverse of its chance of being kept, so the
    /// weights of each kind still sum to about its count); empty when [`SkillTries::weight`]
    /// says it.
    #[serde(default)]
    weights: Vec<f64>,
}

impl SkillTries {
    /// The kept tries of skill `k` of `data`: at most [`MAX_TRIES_PER_KIND`] of each kind
    /// (executed, not executed), subsampled with `r`, and of the executed ones also at most
    /// [`TRIES_PER_RANGE`] with θ in each of `ranges` (the skill's operators'; see
    /// [`Images::from_dataset_for`]), in data order; each try's changes are those beyond
    /// `floor` (per variable).
    fn keep(
        data: &Dataset,
        k: usize,
        floor: &[f64],
        ranges: &[&ThetaRange],
        r: &mut pamdp_core::rng::SeedRng,
    ) -> Self {
        let (before, theta) = (data.before(), data.theta());
        let theta_dim = data.skills()[k].parameters.dim();
        let of_skill = |ran: bool| -> Vec<usize> {
            (0..data.len())
                .filter(|&i| data.skill_ids()[i].index() == k && data.executed()[i] == ran)
                .collect()
        };
        let all_ran = of_skill(true);
        let (ran, w_ran, ran_weights) = keep_ran(&all_ran, theta, theta_dim, ranges, r);
        let (not, w_not) = subsample(of_skill(false), MAX_TRIES_PER_KIND, r);
        let mut rows: Vec<(usize, f64)> = ran
            .into_iter()
            .zip(ran_weights.iter().copied().chain(std::iter::repeat(w_ran)))
            .chain(not.into_iter().map(|i| (i, w_not)))
            .collect();
        rows.sort_unstable_by_key(|&(i, _)| i);
        let weights = if ran_weights.is_empty() {
            Vec::new()
        } else {
            rows.iter().map(|&(_, w)| w).collect()
        };
        let rows: Vec<usize> = rows.into_iter().map(|(i, _)| i).collect();
        let executed: Vec<bool> = rows.iter().map(|&i| data.executed()[i]).collect();
        let changes: Vec<Vec<(u32, f32)>> =
            rows.iter().map(|&i| try_changes(data, i, floor)).collect();
        SkillTries {
            theta_dim,
            before: flat_rows(before, &rows),
            changes,
            theta: rows
                .iter()
                .flat_map(|&i| {
                    theta
                        .row(i)
                        .iter()
                        .take(theta_dim)
                        .copied()
                        .collect::<Vec<_>>()
                })
                .collect(),
            executed,
            weight: [w_ran, w_not],
            weights,
        }
    }

    fn len(&self) -> usize {
        self.executed.len()
    }

    /// How many of the data's tries try `i` stands for.
    fn weight_of(&self, i: usize) -> f64 {
        match self.weights.get(i) {
            Some(&w) => w,
            None => self.weight[usize::from(!self.executed[i])],
        }
    }

    /// The tries with θ in `range` (every try when the range has no dimensions, or not as
    /// many as the skill's θ).
    fn in_range(&self, range: &ThetaRange) -> Vec<usize> {
        let d = self.theta_dim;
        (0..self.len())
            .filter(|&i| {
                range.dim() == 0
                    || range.dim() != d
                    || range.contains(&self.theta[i * d..(i + 1) * d])
            })
            .collect()
    }
}

/// Settings of [`Images::open_loop`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct ImageParams {
    /// States carried through the plan (default 1,000); 0 gives no prediction.
    pub particles: usize,
    /// The nearest tries a step's next state is drawn from (default 10; 0 counts as 1).
    pub neighbours: usize,
    /// Seed of the draws: particle `i` draws from `task_rng(seed, i)`.
    pub seed: u64,
    /// The conditional density a step's next state is drawn from (default
    /// [`ImageKind::Nearest`]).
    #[serde(default)]
    pub kind: ImageKind,
}

/// The conditional density P(s′ | s, o, θ) a plan step's next state is drawn from.
///
/// Both draw among the same candidates: the kept tries of the step's skill with θ in its
/// range that started in the particle's situation (its symbols on the factors the step's
/// precondition reads; all candidates when none did). They differ in what decides among them.
/// The default was chosen by calibration, |predicted − measured| of the plans `parasym plan`
/// prints, over the chain worlds, the MuJoCo tasks and the catapult (`docs/guide.md`,
/// "Images").
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ImageKind {
    /// One of the `k` candidates that started nearest the particle (module docs): the next
    /// state depends on where in its situation the particle is, and is a state the world was
    /// seen in.
    #[default]
    Nearest,
    /// The paper's θ-conditional image under the parameterized subgoal property (Definition 2):
    /// within a situation s′ depends on θ alone. θ is drawn uniformly from the step's range
    /// (as a plan runs), a candidate with probability ∝ K_{h_θ}(θ − θ_i) by the
    /// [`ConditionalKde`] of the situation's candidates (bandwidths by
    /// its cross-validation on at most [`KERNEL_FIT_TRIES`] of them), and that candidate's
    /// changes are applied with the kernel's N(0, h_s² σ_j²) added to each changed variable j.
    /// For a skill without θ the density is the plain effect KDE Eff(o) of §II-B ([`Kde`],
    /// bandwidth by its own cross-validation): a candidate uniformly, its changes with N(0, h²
    /// σ_j²) added.
    ThetaKernel,
}

/// The most candidates of a situation [`ImageKind::ThetaKernel`] chooses its bandwidths on
/// (a seeded subsample; the kernel then sums over all of them).
pub const KERNEL_FIT_TRIES: usize = 300;

impl Default for ImageParams {
    fn default() -> Self {
        Self {
            particles: 1_000,
            neighbours: 10,
            seed: 0x1_4a6e,
            kind: ImageKind::Nearest,
        }
    }
}

/// What a prediction from the images counts as reaching the goal.
#[derive(Clone, Copy)]
pub enum GoalTest<'a> {
    /// The goal's literals, a state's symbols read as the nearest grounding of each factor.
    Literals(&'a [Literal]),
    /// A test of the state's own values (the goal's predicates, say, each read on the state):
    /// what a run in the world is judged by. It is called from worker threads.
    State(&'a (dyn Fn(&[f64]) -> bool + Sync)),
}

impl std::fmt::Debug for GoalTest<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Literals(goal) => f.debug_tuple("Literals").field(goal).finish(),
            Self::State(_) => f.debug_tuple("State").finish_non_exhaustive(),
        }
    }
}

/// A plan's open-loop success predicted from the data's images.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ImagePrediction {
    /// The share of particles that end in the goal.
    pub success: f64,
    /// Particles carried.
    pub particles: usize,
    /// Per step, Equation 2's running product of intersections: the share of particles whose
    /// state, after this step and after each before it, satisfied the next step's
    /// precondition (the goal, after the last step). A step where this share falls is one
    /// whose image misses the next skill's initiation set.
    pub per_step: Vec<f64>,
    /// Steps whose skill has no kept try with θ in the step's range; such a step leaves the
    /// particles as they are, so the prediction is then not to be trusted.
    pub untried_steps: Vec<usize>,
}

impl Images {
    /// Keeps the tries of `data` (at most [`MAX_TRIES_PER_KIND`] per skill and kind) and its
    /// episodes' start states (at most [`MAX_START_STATES`]), subsampled with `seed`.
    /// `resolution` is the clustering scale of each variable when chosen from the data.
    pub fn from_dataset(data: &Dataset, resolution: Option<&[f64]>, seed: u64) -> Self {
        Self::from_dataset_for(data, resolution, &[], seed)
    }

    /// [`Images::from_dataset`] that also keeps, per θ range of `ranges` (a skill and the
    /// range of one of its operators), at most [`TRIES_PER_RANGE`] of the skill's executed
    /// tries with θ in it, each weighted by the inverse of its chance to be kept: the images
    /// then hold tries for every step a plan over those operators can take, however narrow its
    /// range and however big the data.
    pub fn from_dataset_for(
        data: &Dataset,
        resolution: Option<&[f64]>,
        ranges: &[(SkillId, ThetaRange)],
        seed: u64,
    ) -> Self {
        let before = data.before();
        let variables = before.ncols();
        let scale = distance_scale(before, resolution);
        // A change within the sensor's noise is a reading error, not the try's effect: it is
        // not copied (partition's effect masks draw the same line).
        let floor: Vec<f64> = data
            .change_noise()
            .iter()
            .map(|&sigma| partition::params::DEFAULT_NOISE_SIGMAS * sigma)
            .collect();
        let mut r = pamdp_core::rng::task_rng(seed, 0x1_4a6e);
        let skills = (0..data.skills().len())
            .map(|k| {
                let mut of_skill: Vec<&ThetaRange> = Vec::new();
                for (_, g) in ranges.iter().filter(|(s, _)| s.index() == k) {
                    if !of_skill.contains(&g) {
                        of_skill.push(g);
                    }
                }
                SkillTries::keep(data, k, &floor, &of_skill, &mut r)
            })
            .collect();
        let first: Vec<usize> = (0..data.len()).filter(|&i| data.steps()[i] == 0).collect();
        let (first, _) = subsample(first, MAX_START_STATES, &mut r);
        let starts = flat_rows(before, &first);
        Self {
            variables,
            scale,
            skills,
            starts,
        }
    }

    /// Checks a decoded copy against the model it came in: `variables` state variables and
    /// skills of `theta_dims` θ dimensions; every length matches and every value is finite, so
    /// that [`Images::open_loop`] cannot fail on it.
    ///
    /// # Errors
    /// A sentence naming the first entry at fault.
    pub fn check(&self, variables: usize, theta_dims: &[usize]) -> Result<(), String> {
        if self.variables != variables {
            return Err(format!(
                "they keep states of {} variable(s), the model's state has {variables}",
                self.variables
            ));
        }
        if self.scale.len() != variables || self.scale.iter().any(|&x| !(x.is_finite() && x > 0.0))
        {
            return Err(format!(
                "their {} distance scale(s) are not one finite positive length per state variable",
                self.scale.len()
            ));
        }
        if self.skills.len() != theta_dims.len() {
            return Err(format!(
                "they keep tries of {} skill(s), the model has {}",
                self.skills.len(),
                theta_dims.len()
            ));
        }
        let finite = |x: &[f32]| x.iter().all(|v| v.is_finite());
        for (k, (t, &d)) in self.skills.iter().zip(theta_dims).enumerate() {
            let n = t.len();
            let at = |what: &str| format!("skill {k}'s kept tries: {what}");
            if t.theta_dim != d {
                return Err(at(&format!(
                    "θ of {} dimension(s), the skill has {d}",
                    t.theta_dim
                )));
            }
            if t.before.len() != n * variables || t.theta.len() != n * d || t.changes.len() != n {
                return Err(at(&format!(
                    "{} start value(s), {} θ value(s) and {} change list(s) for {n} tries",
                    t.before.len(),
                    t.theta.len(),
                    t.changes.len()
                )));
            }
            if !finite(&t.before) || t.theta.iter().any(|v| !v.is_finite()) {
                return Err(at("a start value or θ that is not finite"));
            }
            for (i, c) in t.changes.iter().enumerate() {
                if let Some(&(v, x)) = c
                    .iter()
                    .find(|&&(v, x)| v as usize >= variables || !x.is_finite())
                {
                    return Err(at(&format!("try {i} sets state variable {v} to {x}")));
                }
                if !t.executed[i] && !c.is_empty() {
                    return Err(at(&format!("try {i} did not run but changes the state")));
                }
            }
            if t.weight.iter().any(|&w| !(w.is_finite() && w > 0.0)) {
                return Err(at(&format!("weights {:?}", t.weight)));
            }
            if !t.weights.is_empty() && t.weights.len() != n {
                return Err(at(&format!("{} weight(s) for {n} tries", t.weights.len())));
            }
            if let Some(w) = t.weights.iter().find(|&&w| !(w.is_finite() && w > 0.0)) {
                return Err(at(&format!("a try's weight {w}")));
            }
        }
        if variables > 0 && (!self.starts.len().is_multiple_of(variables) || !finite(&self.starts))
        {
            return Err(format!(
                "their {} start value(s) are not whole finite states of {variables} variable(s)",
                self.starts.len()
            ));
        }
        Ok(())
    }

    /// The kept episode start states.
    pub fn start_states(&self) -> Vec<State> {
        self.starts
            .chunks(self.variables.max(1))
            .map(|c| c.iter().map(|&x| f64::from(x)).collect())
            .collect()
    }

    /// The kept episode start states whose symbols (read with `index`) are `symbols`, whatever
    /// their order and repeats.
    pub fn start_states_in(
        &self,
        index: &SymbolIndex,
        symbols: &[pamdp_core::SymbolId],
    ) -> Vec<State> {
        let mut want = symbols.to_vec();
        want.sort_unstable();
        want.dedup();
        self.start_states()
            .into_iter()
            .filter(|s| {
                let mut have = index.symbols(s);
                have.sort_unstable();
                have == want
            })
            .collect()
    }

    /// Predicts the open-loop success of `plan` (Equation 2 from the images; module docs):
    /// particles start at `starts` in turn and are carried through every step; the share whose
    /// final state satisfies `goal` is returned. A state's symbols are read with `symbols`, the
    /// index of the model's symbols and their groundings (`parasym::pipeline::Learned::symbol_index`).
    /// `None` when `starts` is empty, a start state does not have the model's number of
    /// variables, or `params.particles` is 0.
    pub fn open_loop(
        &self,
        model: &SymbolicModel,
        symbols: (&SymbolIndex, &[SymbolGrounding]),
        starts: &[State],
        plan: &Plan,
        goal: GoalTest<'_>,
        params: &ImageParams,
    ) -> Option<ImagePrediction> {
        if starts.is_empty()
            || params.particles == 0
            || starts.iter().any(|s| s.len() != self.variables)
        {
            return None;
        }
        // A state's symbol is read against every sample of each symbol (the index finds the
        // nearest without testing each). Where two symbols of a factor overlap, a reading
        // against a few samples of each favours the narrower one, whose few samples crowd
        // where the wider one's are spread out: at 10⁶ catapult shots (seed 3) a plan measured
        // 1.000 over 200 runs was predicted 0.369 against 64 samples per symbol, and 1.000
        // against all of them.
        let (index, groundings) = symbols;
        let (mut steps, untried_steps) = self.plan_steps(model, symbols, plan);
        if params.kind == ImageKind::ThetaKernel {
            for (n, (step, planned)) in steps.iter_mut().zip(&plan.steps).enumerate() {
                step.kernels =
                    Kernels::fit(step, &planned.theta_range, self.variables, params.seed, n);
            }
        }
        // What must hold after each step for the plan to go on: the next step's operator's
        // precondition, and the goal after the last.
        let next_needs: Vec<Option<&[Literal]>> = (0..plan.steps.len())
            .map(|n| {
                plan.steps
                    .get(n + 1)
                    .map(|next| precondition(model, &next.operator))
            })
            .collect();
        let carry = Carry {
            index,
            groundings,
            steps,
            next_needs,
            goal,
            k: params.neighbours.max(1),
        };
        let finals: Vec<(bool, Vec<bool>)> = (0..params.particles)
            .into_par_iter()
            .map(|i| {
                let mut r = pamdp_core::rng::task_rng(params.seed, i as u64);
                carry.particle(starts[i % starts.len()].clone(), &mut r)
            })
            .collect();
        let n = finals.len() as f64;
        let success = finals.iter().filter(|(ok, _)| *ok).count() as f64 / n;
        let per_step = (0..carry.steps.len())
            .map(|j| finals.iter().filter(|(_, on)| on[j]).count() as f64 / n)
            .collect();
        Some(ImagePrediction {
            success,
            particles: params.particles,
            per_step,
            untried_steps,
        })
    }

    /// Each step of `plan`'s candidates (the kept tries of its skill with θ in its range, with
    /// what its operator's precondition reads; see [`Step`]), and the steps whose skill has no
    /// such try.
    fn plan_steps(
        &self,
        model: &SymbolicModel,
        symbols: (&SymbolIndex, &[SymbolGrounding]),
        plan: &Plan,
    ) -> (Vec<Step<'_>>, Vec<usize>) {
        let (index, groundings) = symbols;
        let mut untried_steps = Vec::new();
        let mut steps: Vec<Step<'_>> = Vec::with_capacity(plan.steps.len());
        let mut read_tries: std::collections::BTreeMap<(usize, Vec<usize>), Vec<Vec<usize>>> =
            std::collections::BTreeMap::new();
        // The variables the steps so far move (those of the symbols their operators add or
        // delete): where they left them can decide the next step, whatever its precondition
        // reads. After the catapult's first two shots walls 1 and 2 lie down, as the third
        // shot's precondition asks, and where they lie decides whether the ball reaches wall 3:
        // over seed 1's 10,000 shots, the third shot from walls 1 and 2 down topples wall 3 in
        // 41 of 60 tries, and in 199 of 200 runs of the plan; nearest on wall 3's variables alone
        // the images predicted 0.903, nearest on these too 1.000.
        let mut moved: Vec<usize> = Vec::new();
        for (n, step) in plan.steps.iter().enumerate() {
            let Some(tries) = self.skills.get(step.skill.index()) else {
                untried_steps.push(n);
                steps.push(Step::none(&EMPTY));
                continue;
            };
            let rows = tries.in_range(&step.theta_range);
            if rows.is_empty() {
                untried_steps.push(n);
            }
            let pre = precondition(model, &step.operator);
            let mut vars = self.variables_read(model, pre);
            vars.extend(moved.iter().copied());
            vars.sort_unstable();
            vars.dedup();
            moved.extend(self.variables_moved(model, &step.operator));
            let factors = factors_read(groundings, pre);
            // Every try's situation on these factors, once per skill and factor set (steps
            // of one skill often read the same factors).
            let all = read_tries
                .entry((step.skill.index(), factors.clone()))
                .or_insert_with(|| self.situations(index, tries, &factors));
            steps.push(self.step(tries, rows, vars, factors, all));
        }
        (steps, untried_steps)
    }

    /// The state variables of the symbols operator `name` adds or deletes (among the images'
    /// `variables`), ascending.
    fn variables_moved(&self, model: &SymbolicModel, name: &str) -> Vec<usize> {
        let Some(op) = model.operator(name) else {
            return Vec::new();
        };
        self.variables_of(
            model,
            op.outcomes
                .iter()
                .flat_map(|o| o.add.iter().chain(&o.delete)),
        )
    }

    /// The state variables `pre`'s symbols are over (among the images' `variables`), ascending.
    fn variables_read(&self, model: &SymbolicModel, pre: &[Literal]) -> Vec<usize> {
        self.variables_of(model, pre.iter().map(|l| &l.symbol))
    }

    /// The state variables `symbols` are over (among the images' `variables`), ascending.
    fn variables_of<'m>(
        &self,
        model: &SymbolicModel,
        symbols: impl Iterator<Item = &'m pamdp_core::SymbolId>,
    ) -> Vec<usize> {
        let mut vars: Vec<usize> = symbols
            .filter_map(|id| model.symbols.get(id.index()))
            .flat_map(|s| s.variables.iter().copied())
            .filter(|&v| v < self.variables)
            .collect();
        vars.sort_unstable();
        vars.dedup();
        vars
    }

    /// Each of `tries`' situations: the symbols its start state reads as on each of `factors`.
    fn situations(
        &self,
        index: &SymbolIndex,
        tries: &SkillTries,
        factors: &[usize],
    ) -> Vec<Vec<usize>> {
        let v = self.variables;
        (0..tries.len())
            .into_par_iter()
            .map(|i| {
                let b: Vec<f64> = tries.before[i * v..(i + 1) * v]
                    .iter()
                    .map(|&x| f64::from(x))
                    .collect();
                situation(index, &b, factors)
            })
            .collect()
    }

    /// The step whose candidates are `rows` of `tries`, near each other on `vars` and grouped
    /// by their situations on `factors` (`situations`, per try of `tries`).
    fn step<'a>(
        &self,
        tries: &'a SkillTries,
        rows: Vec<usize>,
        vars: Vec<usize>,
        factors: Vec<usize>,
        situations: &[Vec<usize>],
    ) -> Step<'a> {
        let v = self.variables;
        let mut groups: std::collections::BTreeMap<Vec<usize>, Vec<usize>> =
            std::collections::BTreeMap::new();
        for (c, &i) in rows.iter().enumerate() {
            groups.entry(situations[i].clone()).or_default().push(c);
        }
        // The candidates' start states on `vars`, in distance units, row-major.
        let at: Vec<f64> = rows
            .iter()
            .flat_map(|&i| {
                vars.iter()
                    .map(move |&j| f64::from(tries.before[i * v + j]) / self.scale[j])
            })
            .collect();
        let scale: Vec<f64> = vars.iter().map(|&j| self.scale[j]).collect();
        Step {
            tries,
            rows,
            vars,
            scale,
            at,
            factors,
            groups,
            kernels: None,
        }
    }
}

/// One kept try of a skill, whole: θ, the state before and after (the start state with the
/// try's changes), whether it ran, and how many of the data's tries it stands for.
#[derive(Clone, Debug, PartialEq)]
pub struct KeptTry {
    /// θ.
    pub theta: Vec<f64>,
    /// The state it started in.
    pub before: State,
    /// The state it left (the start state where it did not run).
    pub after: State,
    /// Whether the skill ran.
    pub executed: bool,
    /// How many of the data's tries of its kind it stands for.
    pub weight: f64,
}

impl Images {
    /// The kept tries of `skill`, in data order; empty for a skill the images do not hold.
    pub fn kept_tries(&self, skill: SkillId) -> Vec<KeptTry> {
        let Some(t) = self.skills.get(skill.index()) else {
            return Vec::new();
        };
        let (v, d) = (self.variables, t.theta_dim);
        (0..t.len())
            .map(|i| {
                let before: State = t.before[i * v..(i + 1) * v]
                    .iter()
                    .map(|&x| f64::from(x))
                    .collect();
                let mut after = before.clone();
                for &(j, a) in &t.changes[i] {
                    after[j as usize] = f64::from(a);
                }
                KeptTry {
                    theta: t.theta[i * d..(i + 1) * d].to_vec(),
                    before,
                    after,
                    executed: t.executed[i],
                    weight: t.weight_of(i),
                }
            })
            .collect()
    }

    /// Skill `skill`'s image as the paper's stage trait: [`pamdp_core::ImageModel`] by the
    /// `neighbours` tries nearest (s, θ). `None` for a skill the images do not hold.
    pub fn skill_image(&self, skill: SkillId, neighbours: usize) -> Option<SkillImage<'_>> {
        let tries = self.skills.get(skill.index())?;
        let d = tries.theta_dim;
        let theta_scale = (0..d)
            .map(|j| spread((0..tries.len()).map(|i| tries.theta[i * d + j])))
            .collect();
        Some(SkillImage {
            images: self,
            tries,
            theta_scale,
            neighbours: neighbours.max(1),
        })
    }

    /// The kept episode start states as Z, a [`pamdp_core::StateDistribution`] (each drawn
    /// with equal probability). `None` when none is kept.
    pub fn start_distribution(&self) -> Option<StartStates> {
        let states = self.start_states();
        (!states.is_empty()).then_some(StartStates(states))
    }
}

/// One skill's image from the data's tries (Definition 2, `Image(Z, o, θ)` as a sampler): for a
/// start state s and θ, the next state of one of the `k` kept tries nearest (s, θ) — every
/// state variable in units of its scale, each θ dimension in units of its standard deviation
/// over the tries — drawn with probability proportional to the tries each stands for; the
/// variables that try changed take its next values, the others keep s's. A k-nearest-neighbour
/// conditional density of s′ given (s, θ), so `intersect::Intersection` can estimate
/// Inter(o_i, θ, o_j, Z) on the data itself. A state without the model's number of variables
/// comes back unchanged.
#[derive(Clone, Debug)]
pub struct SkillImage<'a> {
    images: &'a Images,
    tries: &'a SkillTries,
    theta_scale: Vec<f64>,
    neighbours: usize,
}

impl pamdp_core::ImageModel for SkillImage<'_> {
    fn theta_dim(&self) -> usize {
        self.tries.theta_dim
    }

    fn sample_next(&self, state: &[f64], theta: &[f64], rng: &mut dyn rand::Rng) -> State {
        let (v, d) = (self.images.variables, self.tries.theta_dim);
        let mut s = state.to_vec();
        if self.tries.len() == 0 || state.len() != v {
            return s;
        }
        let near: Vec<(f64, usize)> = (0..self.tries.len())
            .map(|i| {
                let ds: f64 = (0..v)
                    .map(|j| {
                        ((f64::from(self.tries.before[i * v + j]) - state[j])
                            / self.images.scale[j])
                            .powi(2)
                    })
                    .sum();
                let dt: f64 = (0..d.min(theta.len()))
                    .map(|j| {
                        ((self.tries.theta[i * d + j] - theta[j]) / self.theta_scale[j]).powi(2)
                    })
                    .sum();
                (ds + dt, i)
            })
            .collect();
        let k = self.neighbours.min(near.len());
        let Some(pick) = pick_near(near, k, |i| self.tries.weight_of(i), rng) else {
            return s;
        };
        for &(j, a) in &self.tries.changes[pick] {
            s[j as usize] = f64::from(a);
        }
        s
    }
}

/// The data's episode start states as Z, an empirical [`pamdp_core::StateDistribution`].
#[derive(Clone, Debug, PartialEq)]
pub struct StartStates(Vec<State>);

impl pamdp_core::StateDistribution for StartStates {
    fn sample(&self, rng: &mut dyn rand::Rng) -> State {
        self.0[rng.random_range(0..self.0.len())].clone()
    }
}

/// An operator's precondition (or a goal) read through the symbols, as a
/// [`pamdp_core::PreconditionModel`]: 1 where the state's symbols satisfy every literal, else
/// 0. With [`SkillImage`] and [`StartStates`] it is the `o_j` of `intersect::Intersection`.
#[derive(Clone, Debug)]
pub struct SymbolicPrecondition {
    literals: Vec<Literal>,
    variables: Vec<usize>,
    index: SymbolIndex,
    groundings: Vec<SymbolGrounding>,
}

impl SymbolicPrecondition {
    /// The conjunction `literals` over the symbols of `factors` and `groundings` (a
    /// `parasym::pipeline::Learned`'s), read against at most 64 samples of each symbol.
    pub fn new(literals: &[Literal], factors: &[Factor], groundings: &[SymbolGrounding]) -> Self {
        let groundings: Vec<SymbolGrounding> =
            groundings.iter().map(|g| g.thinned(THIN_SAMPLES)).collect();
        let mut variables: Vec<usize> = literals
            .iter()
            .filter_map(|l| groundings.get(l.symbol.index()))
            .filter_map(|g| factors.get(g.factor))
            .flat_map(|f| f.variables.iter().copied())
            .collect();
        variables.sort_unstable();
        variables.dedup();
        Self {
            literals: literals.to_vec(),
            variables,
            index: SymbolIndex::new(factors, &groundings),
            groundings,
        }
    }
}

impl pamdp_core::PreconditionModel for SymbolicPrecondition {
    fn variables(&self) -> &[usize] {
        &self.variables
    }

    /// 1 or 0; NaN for a state too short for the variables the literals read.
    fn probability(&self, state: ndarray::ArrayView1<'_, f64>) -> f64 {
        let s = state.to_vec();
        // The literals' factors' variables: all a literal's reading looks at.
        if self.variables.last().is_some_and(|&v| v >= s.len()) {
            return f64::NAN;
        }
        let holds = self
            .literals
            .iter()
            .all(|l| literal_holds(&self.index, &self.groundings, &s, l));
        if holds { 1.0 } else { 0.0 }
    }
}

/// The standard deviation of `values` (over n), or 1 when it is 0 or not finite: the length
/// one distance unit is along a variable or θ dimension.
fn spread(values: impl Iterator<Item = f64> + Clone) -> f64 {
    let n = values.clone().count().max(1) as f64;
    let mean = values.clone().sum::<f64>() / n;
    let sd = (values.map(|x| (x - mean).powi(2)).sum::<f64>() / n).sqrt();
    if sd.is_finite() && sd > 0.0 { sd } else { 1.0 }
}

/// Whether literal `l` holds in state `s`: its symbol is the one nearest `s` on its factor.
fn literal_holds(
    index: &SymbolIndex,
    groundings: &[SymbolGrounding],
    s: &[f64],
    l: &Literal,
) -> bool {
    let nearest = groundings
        .get(l.symbol.index())
        .and_then(|g| index.nearest(g.factor, s));
    (nearest == Some(l.symbol.index())) == l.positive
}

/// Of `near` (distance, try) pairs, one of the `k` nearest (ties at the k-th distance broken
/// by try order), drawn with probability proportional to `weight`; `None` when `near` is
/// empty.
fn pick_near<R: rand::Rng + ?Sized>(
    mut near: Vec<(f64, usize)>,
    k: usize,
    weight: impl Fn(usize) -> f64,
    r: &mut R,
) -> Option<usize> {
    if k < near.len() {
        near.select_nth_unstable_by(k - 1, |a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        near.truncate(k);
    }
    near.sort_unstable_by_key(|&(_, i)| i);
    let total: f64 = near.iter().map(|&(_, i)| weight(i)).sum();
    let mut x = r.random::<f64>() * total;
    let mut pick = near.last().map(|&(_, i)| i)?;
    for &(_, i) in &near {
        x -= weight(i);
        if x < 0.0 {
            pick = i;
            break;
        }
    }
    Some(pick)
}

/// Per variable, the length one distance unit is: its entry of `resolution` (1 where that is
/// not finite and positive) when `resolution` has one per variable, otherwise the variable's
/// [`spread`] over `before`.
fn distance_scale(before: ndarray::ArrayView2<'_, f64>, resolution: Option<&[f64]>) -> Vec<f64> {
    let variables = before.ncols();
    match resolution {
        Some(r) if r.len() == variables => r
            .iter()
            .map(|&x| if x.is_finite() && x > 0.0 { x } else { 1.0 })
            .collect(),
        _ => (0..variables)
            .map(|v| spread(before.column(v).iter().copied()))
            .collect(),
    }
}

/// At most `max` of `rows`, drawn with `r` and kept in data order, and how many of `rows`
/// each kept one stands for (1 when all are kept).
/// The executed tries `rows` (data indices, ascending) to keep: a uniform subsample of at most
/// [`MAX_TRIES_PER_KIND`], and at most [`TRIES_PER_RANGE`] drawn uniformly among those with θ
/// in each of `ranges` (skipped when all are kept anyway). Returns the kept rows, the uniform
/// weight (n / kept), and, when ranges added tries, each kept row's weight: the inverse of its
/// chance to be kept, 1 − (1 − p₀)·Π (1 − K_R/N_R) over the ranges R that hold its θ, with p₀ the
/// uniform share and K_R of the N_R tries in R drawn (the Horvitz–Thompson weight).
fn keep_ran(
    rows: &[usize],
    theta: ndarray::ArrayView2<'_, f64>,
    theta_dim: usize,
    ranges: &[&ThetaRange],
    r: &mut pamdp_core::rng::SeedRng,
) -> (Vec<usize>, f64, Vec<f64>) {
    let n = rows.len();
    let ranges: Vec<&ThetaRange> = ranges
        .iter()
        .copied()
        .filter(|g| theta_dim > 0 && g.dim() == theta_dim)
        .collect();
    if n <= MAX_TRIES_PER_KIND || ranges.is_empty() {
        let (kept, w) = subsample(rows.to_vec(), MAX_TRIES_PER_KIND, r);
        return (kept, w, Vec::new());
    }
    let (uniform, w) = subsample((0..n).collect(), MAX_TRIES_PER_KIND, r);
    let mut kept = vec![false; n];
    for &p in &uniform {
        kept[p] = true;
    }
    let mut missed = vec![1.0 - 1.0 / w; n];
    for range in ranges {
        let inside: Vec<usize> = (0..n)
            .into_par_iter()
            .filter(|&p| {
                range.contains_row(
                    theta
                        .row(rows[p])
                        .slice(ndarray::s![..theta_dim.min(theta.ncols())]),
                )
            })
            .collect();
        if inside.is_empty() {
            continue;
        }
        let m = inside.len();
        let (drawn, _) = subsample(inside.clone(), TRIES_PER_RANGE, r);
        for &p in &drawn {
            kept[p] = true;
        }
        let stays_out = 1.0 - drawn.len() as f64 / m as f64;
        for &p in &inside {
            missed[p] *= stays_out;
        }
    }
    let positions: Vec<usize> = (0..n).filter(|&p| kept[p]).collect();
    let weights = positions.iter().map(|&p| 1.0 / (1.0 - missed[p])).collect();
    (positions.iter().map(|&p| rows[p]).collect(), w, weights)
}

fn subsample(
    mut rows: Vec<usize>,
    max: usize,
    r: &mut pamdp_core::rng::SeedRng,
) -> (Vec<usize>, f64) {
    let n = rows.len();
    if n <= max {
        return (rows, 1.0);
    }
    // A partial Fisher–Yates shuffle, then the kept rows in data order.
    for i in 0..max {
        let j = r.random_range(i..n);
        rows.swap(i, j);
    }
    rows.truncate(max);
    rows.sort_unstable();
    (rows, n as f64 / max as f64)
}

/// The variables try `i` of `data` changed beyond `floor` (any change where the floor is 0)
/// and their next values; none when the skill did not run.
fn try_changes(data: &Dataset, i: usize, floor: &[f64]) -> Vec<(u32, f32)> {
    if !data.executed()[i] {
        return Vec::new();
    }
    let (before, after) = (data.before(), data.after());
    let (b, a) = (before.row(i), after.row(i));
    (0..b.len())
        .filter(|&v| (a[v] - b[v]).abs() > floor[v] || (floor[v] == 0.0 && a[v] != b[v]))
        .map(|v| (v as u32, a[v] as f32))
        .collect()
}

/// The precondition of `model`'s operator `name` (none when the model has no such operator).
fn precondition<'m>(model: &'m SymbolicModel, name: &str) -> &'m [Literal] {
    model
        .operator(name)
        .map_or(&[][..], |o| o.precondition.as_slice())
}

/// The factors `pre`'s symbols are grounded over, ascending.
fn factors_read(groundings: &[SymbolGrounding], pre: &[Literal]) -> Vec<usize> {
    let mut factors: Vec<usize> = pre
        .iter()
        .filter_map(|l| groundings.get(l.symbol.index()).map(|g| g.factor))
        .collect();
    factors.sort_unstable();
    factors.dedup();
    factors
}

/// State `s`'s symbol on each of `factors` (`usize::MAX` where it reads as none).
fn situation(index: &SymbolIndex, s: &[f64], factors: &[usize]) -> Vec<usize> {
    factors
        .iter()
        .map(|&f| index.nearest(f, s).unwrap_or(usize::MAX))
        .collect()
}

fn flat_rows(m: ndarray::ArrayView2<'_, f64>, rows: &[usize]) -> Vec<f32> {
    rows.iter()
        .flat_map(|&i| m.row(i).iter().map(|&x| x as f32).collect::<Vec<_>>())
        .collect()
}

/// A skill with no kept try.
static EMPTY: SkillTries = SkillTries {
    theta_dim: 0,
    before: Vec::new(),
    changes: Vec::new(),
    theta: Vec::new(),
    executed: Vec::new(),
    weight: [1.0, 1.0],
    weights: Vec::new(),
};

/// One plan step's candidates: the kept tries of its skill with θ in its range.
struct Step<'a> {
    tries: &'a SkillTries,
    /// Indices into `tries`.
    rows: Vec<usize>,
    /// The variables that say which are near.
    vars: Vec<usize>,
    /// Their scales.
    scale: Vec<f64>,
    /// The candidates' start states on `vars`, divided by `scale`, row-major.
    at: Vec<f64>,
    /// The factors the precondition reads.
    factors: Vec<usize>,
    /// The candidates (indices into `rows`) by their symbols on `factors`.
    groups: std::collections::BTreeMap<Vec<usize>, Vec<usize>>,
    /// [`ImageKind::ThetaKernel`]'s densities; `None` for [`ImageKind::Nearest`].
    kernels: Option<Kernels>,
}

impl<'a> Step<'a> {
    fn none(tries: &'a SkillTries) -> Self {
        Self {
            tries,
            rows: Vec::new(),
            vars: Vec::new(),
            scale: Vec::new(),
            at: Vec::new(),
            factors: Vec::new(),
            groups: std::collections::BTreeMap::new(),
            kernels: None,
        }
    }

    /// Moves `s` to its next state: the changes of a candidate drawn by the step's image kind
    /// (with the kernel's noise for [`ImageKind::ThetaKernel`]); `s` stays where the draw has no
    /// candidate or the candidate did not run.
    fn advance(&self, s: &mut State, here: &[usize], k: usize, r: &mut pamdp_core::rng::SeedRng) {
        if let Some(kernels) = &self.kernels
            && let Some(kde) = kernels.of(here)
        {
            let pick = kde.draw(self.tries, &self.rows, &kernels.theta_box, r);
            for &(j, a) in &self.tries.changes[pick] {
                let noise = kde.noise(j as usize);
                s[j as usize] = f64::from(a) + noise * r.sample::<f64, _>(StandardNormal);
            }
            return;
        }
        if let Some(pick) = self.draw(s, here, k, r) {
            for &(j, a) in &self.tries.changes[pick] {
                s[j as usize] = f64::from(a);
            }
        }
    }

    /// One of the `k` candidates nearest `s` on the step's variables among those that start
    /// in `s`'s situation (its symbols on the precondition's factors, `here`; all candidates
    /// when none does), drawn with probability proportional to the tries each stands for (ties
    /// at the k-th distance broken by row order); with no variables, any of them. `None`
    /// without candidates.
    fn draw(
        &self,
        s: &[f64],
        here: &[usize],
        k: usize,
        r: &mut pamdp_core::rng::SeedRng,
    ) -> Option<usize> {
        if self.rows.is_empty() {
            return None;
        }
        let m = self.vars.len();
        let all: Vec<usize>;
        let pool: &[usize] = match self.groups.get(here) {
            Some(same) => same,
            None => {
                all = (0..self.rows.len()).collect();
                &all
            }
        };
        let here_at: Vec<f64> = self
            .vars
            .iter()
            .zip(&self.scale)
            .map(|(&j, sc)| s[j] / sc)
            .collect();
        let near: Vec<(f64, usize)> = pool
            .iter()
            .map(|&c| {
                let d = self.at[c * m..(c + 1) * m]
                    .iter()
                    .zip(&here_at)
                    .map(|(a, b)| (a - b).powi(2))
                    .sum::<f64>();
                (d, c)
            })
            .collect();
        let k = if m == 0 {
            near.len()
        } else {
            k.min(near.len())
        };
        let pick = pick_near(near, k, |c| self.tries.weight_of(self.rows[c]), r)?;
        Some(self.rows[pick])
    }
}

/// [`ImageKind::ThetaKernel`]'s densities of one step: a [`ConditionalKde`] (a [`Kde`] for a
/// skill without θ) per situation of its candidates, and one of all of them for a particle in
/// a situation none started in.
struct Kernels {
    /// Where θ is drawn from, uniformly: the step's range, or the candidates' θ hull when the
    /// range does not have the skill's dimensions.
    theta_box: ThetaRange,
    by_situation: std::collections::BTreeMap<Vec<usize>, SituationKernel>,
    all: Option<SituationKernel>,
}

impl Kernels {
    /// The densities of step `n`, `step`, whose planned range is `range`, over states of
    /// `variables` variables; `None` without candidates. The bandwidths are chosen on
    /// subsamples drawn from `task_seed(seed, n)`.
    fn fit(
        step: &Step<'_>,
        range: &ThetaRange,
        variables: usize,
        seed: u64,
        n: usize,
    ) -> Option<Self> {
        if step.rows.is_empty() {
            return None;
        }
        let d = step.tries.theta_dim;
        let theta_of = |c: usize| &step.tries.theta[step.rows[c] * d..(step.rows[c] + 1) * d];
        let theta_box = if range.dim() == d {
            range.clone()
        } else {
            let mut lo = vec![f64::INFINITY; d];
            let mut hi = vec![f64::NEG_INFINITY; d];
            for c in 0..step.rows.len() {
                for (k, &t) in theta_of(c).iter().enumerate() {
                    lo[k] = lo[k].min(t);
                    hi[k] = hi[k].max(t);
                }
            }
            ThetaRange::new(lo, hi).ok()?
        };
        let seed = pamdp_core::rng::task_seed(seed, 0x6b_6465 + n as u64);
        let by_situation = step
            .groups
            .iter()
            .filter_map(|(g, members)| {
                SituationKernel::fit(step, members.clone(), variables, seed).map(|k| (g.clone(), k))
            })
            .collect();
        let all = SituationKernel::fit(step, (0..step.rows.len()).collect(), variables, seed);
        Some(Self {
            theta_box,
            by_situation,
            all,
        })
    }

    /// The density of the candidates that started in situation `here` (all candidates' when
    /// none did); `None` where it could not be fitted (fewer than 2 candidates, or none that
    /// changed a variable), and the step draws as [`ImageKind::Nearest`].
    fn of(&self, here: &[usize]) -> Option<&SituationKernel> {
        self.by_situation.get(here).or(self.all.as_ref())
    }
}

/// The density of one situation's candidates: s′ on the variables any of them changed, given θ.
struct SituationKernel {
    kde: Density,
    /// Indices into the step's `rows`, in the KDE's sample order.
    members: Vec<usize>,
    /// The KDE's s′ variables, ascending.
    variables: Vec<usize>,
    /// The largest weight of a member (the tries it stands for), for the rejection step.
    max_weight: f64,
}

impl SituationKernel {
    /// The density of `members` (indices into `step`'s `rows`), states of `v` variables;
    /// `None` for fewer than 2 members, none that changed a variable, or a fit that fails.
    fn fit(step: &Step<'_>, members: Vec<usize>, v: usize, seed: u64) -> Option<Self> {
        let tries = step.tries;
        let mut variables: Vec<usize> = members
            .iter()
            .flat_map(|&c| tries.changes[step.rows[c]].iter().map(|&(j, _)| j as usize))
            .collect();
        variables.sort_unstable();
        variables.dedup();
        if members.len() < 2 || variables.is_empty() {
            return None;
        }
        let d = tries.theta_dim;
        let effect = ndarray::Array2::from_shape_fn((members.len(), variables.len()), |(m, k)| {
            let i = step.rows[members[m]];
            let j = variables[k];
            let next = tries.changes[i].iter().find(|&&(w, _)| w as usize == j);
            f64::from(next.map_or(tries.before[i * v + j], |&(_, a)| a))
        });
        let mut r = pamdp_core::rng::rng(seed);
        let (fit_rows, _) = subsample((0..members.len()).collect(), KERNEL_FIT_TRIES, &mut r);
        let pick = |a: &ndarray::Array2<f64>| a.select(ndarray::Axis(0), &fit_rows);
        let kde = if d == 0 {
            Density::plain(effect.view(), pick(&effect).view(), seed)?
        } else {
            let theta = ndarray::Array2::from_shape_fn((members.len(), d), |(m, k)| {
                tries.theta[step.rows[members[m]] * d + k]
            });
            Density::conditional(
                (effect.view(), theta.view()),
                (pick(&effect).view(), pick(&theta).view()),
                seed,
            )?
        };
        let max_weight = members
            .iter()
            .map(|&c| tries.weight_of(step.rows[c]))
            .fold(0.0, f64::max);
        Some(Self {
            kde,
            members,
            variables,
            max_weight,
        })
    }

    /// A try (an index into `tries`) drawn for θ uniform in `theta_box`: a member with
    /// probability ∝ K_{h_θ}(θ − θ_i) × the tries it stands for (the kernel's draw, accepted
    /// with probability weight / largest weight, at most 64 times).
    fn draw(
        &self,
        tries: &SkillTries,
        rows: &[usize],
        theta_box: &ThetaRange,
        r: &mut pamdp_core::rng::SeedRng,
    ) -> usize {
        let theta = theta_box.sample(r);
        let mut pick = 0;
        for _ in 0..64 {
            pick = self.members[self.kde.draw_index(&theta, r)];
            if r.random::<f64>() * self.max_weight <= tries.weight_of(rows[pick]) {
                break;
            }
        }
        rows[pick]
    }

    /// The kernel noise's standard deviation on state variable `j` (0 for a variable outside
    /// the density's).
    fn noise(&self, j: usize) -> f64 {
        self.variables
            .binary_search(&j)
            .map_or(0.0, |k| self.kde.noise(k))
    }
}

/// A situation's density of s′: the θ-conditional KDE P(s′ | o, θ) of Definition 2, or, for a
/// skill without θ, the plain effect KDE Eff(o) of §II-B (a θ kernel over one constant θ would
/// weigh every try alike, so the conditional density is the plain one). Bandwidths are chosen
/// by cross-validation on a subsample, then the density is built on every candidate.
enum Density {
    Conditional(ConditionalKde),
    Plain(Kde),
}

impl Density {
    /// The plain KDE of `effect`, its bandwidth chosen on `fit` ([`Kde::select_bandwidth`]).
    fn plain(
        effect: ndarray::ArrayView2<'_, f64>,
        fit: ndarray::ArrayView2<'_, f64>,
        seed: u64,
    ) -> Option<Self> {
        let params = crate::KdeParams::default();
        let chosen = Kde::select_bandwidth(fit, &params, seed).ok()?;
        Kde::with_bandwidth(effect, chosen.bandwidth, &params)
            .ok()
            .map(Self::Plain)
    }

    /// The conditional KDE of `(effect, θ)`, its bandwidths chosen on `fit`
    /// ([`ConditionalKde::select_bandwidths`]).
    fn conditional(
        all: (ndarray::ArrayView2<'_, f64>, ndarray::ArrayView2<'_, f64>),
        fit: (ndarray::ArrayView2<'_, f64>, ndarray::ArrayView2<'_, f64>),
        seed: u64,
    ) -> Option<Self> {
        let params = crate::ConditionalKdeParams::default();
        let chosen = ConditionalKde::select_bandwidths(fit.0, fit.1, &params, seed).ok()?;
        ConditionalKde::with_bandwidths(
            all.0,
            all.1,
            chosen.theta_bandwidth,
            chosen.effect_bandwidth,
            &params,
        )
        .ok()
        .map(Self::Conditional)
    }

    /// A training index drawn with probability ∝ its θ-kernel weight at `theta` (uniformly for
    /// the plain KDE, which ignores `theta`).
    fn draw_index(&self, theta: &[f64], r: &mut pamdp_core::rng::SeedRng) -> usize {
        match self {
            Self::Conditional(k) => k.draw_index(theta, r),
            Self::Plain(k) => r.random_range(0..k.len()),
        }
    }

    /// The kernel noise's standard deviation on s′ variable `j`, in original units.
    fn noise(&self, j: usize) -> f64 {
        match self {
            Self::Conditional(k) => k.effect_noise(j),
            Self::Plain(k) => k.noise(j),
        }
    }
}

/// A plan made ready for particles to be carried through it: its steps' candidates, what must
/// hold after each step for the plan to go on (the next step's precondition, `None` after the
/// last: the goal), how a state's symbols and the goal are read, and how many nearest tries a
/// draw is among.
struct Carry<'a> {
    index: &'a SymbolIndex,
    groundings: &'a [SymbolGrounding],
    steps: Vec<Step<'a>>,
    next_needs: Vec<Option<&'a [Literal]>>,
    goal: GoalTest<'a>,
    k: usize,
}

impl Carry<'_> {
    /// Whether literal `l` holds in state `s`.
    fn holds(&self, s: &[f64], l: &Literal) -> bool {
        literal_holds(self.index, self.groundings, s, l)
    }

    /// Whether state `s` satisfies the goal.
    fn reached(&self, s: &[f64]) -> bool {
        match self.goal {
            GoalTest::Literals(goal) => goal.iter().all(|l| self.holds(s, l)),
            GoalTest::State(holds) => holds(s),
        }
    }

    /// Carries one particle from `s` through every step, drawing with `r`: whether its final
    /// state satisfies the goal, and per step whether it and each step before left a state
    /// that satisfies what must hold next.
    fn particle(&self, mut s: State, r: &mut pamdp_core::rng::SeedRng) -> (bool, Vec<bool>) {
        let mut on_path = Vec::with_capacity(self.steps.len());
        let mut going = true;
        for (n, step) in self.steps.iter().enumerate() {
            let here = situation(self.index, &s, &step.factors);
            step.advance(&mut s, &here, self.k, r);
            going = going
                && match self.next_needs[n] {
                    Some(needs) => needs.iter().all(|l| self.holds(&s, l)),
                    None => self.reached(&s),
                };
            on_path.push(going);
        }
        (self.reached(&s), on_path)
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use pamdp_core::{
        Operator, Outcome, ParameterSpace, PlanStep, Probability, Skill, SkillId, StateSpace,
        Symbol, SymbolId, SymbolKind, ThetaRange, Transition,
    };
    use rand::RngExt;

    /// A world of one place variable x ∈ [0, 1] and a prize flag y. `place` moves x into
    /// [0, 0.2]; `reach` wins the prize with probability 1 for x < 0.5 and 0.2 beyond. Half the
    /// episodes place before reaching, half reach from where they start (x uniform).
    fn world() -> Dataset {
        let mut r = pamdp_core::rng::rng(3);
        let mut ts = Vec::new();
        for episode in 0..600u64 {
            let x: f64 = r.random();
            let mut step = 0;
            let mut at = x;
            if episode % 2 == 0 {
                let placed = 0.2 * r.random::<f64>();
                ts.push(Transition {
                    episode,
                    step,
                    skill: SkillId(0),
                    theta: vec![],
                    before: vec![at, 0.0],
                    after: vec![placed, 0.0],
                    reward: -1.0,
                    executed: true,
                });
                step += 1;
                at = placed;
            }
            let wins = r.random::<f64>() < if at < 0.5 { 1.0 } else { 0.2 };
            ts.push(Transition {
                episode,
                step,
                skill: SkillId(1),
                theta: vec![],
                before: vec![at, 0.0],
                after: vec![at, if wins { 1.0 } else { 0.0 }],
                reward: -1.0,
                executed: true,
            });
        }
        let skills = vec![
            Skill::new("place", ParameterSpace::none()).unwrap(),
            Skill::new("reach", ParameterSpace::none()).unwrap(),
        ];
        Dataset::from_transitions(StateSpace::new(["x", "y"]).unwrap(), skills, &ts).unwrap()
    }

    /// The symbolic model of the world: one symbol for x (anywhere), two for y; `reach` wins
    /// with its data average, 0.6, wherever x is.
    fn model() -> (SymbolicModel, Vec<Factor>, Vec<SymbolGrounding>) {
        let symbol = |i: u32, v: usize| Symbol {
            id: SymbolId(i),
            name: format!("symbol_{i}"),
            kind: SymbolKind::Distributional,
            variables: vec![v],
            description: String::new(),
        };
        let op = |name: &str, skill: u32, pre: Vec<Literal>, p: f64, add, delete| Operator {
            name: name.into(),
            skill: SkillId(skill),
            theta_range: ThetaRange::empty(),
            precondition: pre,
            outcomes: vec![Outcome {
                probability: Probability::new(p).unwrap(),
                add,
                delete,
                reward: -1.0,
            }],
            partitions: vec![],
            tries: 300,
        };
        let model = SymbolicModel {
            name: "world".into(),
            skills: vec!["place".into(), "reach".into()],
            symbols: vec![symbol(0, 0), symbol(1, 1), symbol(2, 1)],
            operators: vec![
                op(
                    "place",
                    0,
                    vec![Literal::pos(SymbolId(0))],
                    1.0,
                    vec![],
                    vec![],
                ),
                op(
                    "reach",
                    1,
                    vec![Literal::pos(SymbolId(0)), Literal::pos(SymbolId(1))],
                    0.6,
                    vec![SymbolId(2)],
                    vec![SymbolId(1)],
                ),
            ],
        };
        let factors = vec![Factor { variables: vec![0] }, Factor { variables: vec![1] }];
        let xs = ndarray::Array2::from_shape_fn((11, 1), |(i, _)| i as f64 / 10.0);
        let groundings = vec![
            SymbolGrounding {
                factor: 0,
                samples: xs,
                sources: vec![],
            },
            SymbolGrounding {
                factor: 1,
                samples: ndarray::arr2(&[[0.0]]),
                sources: vec![],
            },
            SymbolGrounding {
                factor: 1,
                samples: ndarray::arr2(&[[1.0]]),
                sources: vec![],
            },
        ];
        (model, factors, groundings)
    }

    fn plan(skills: &[(u32, &str)]) -> Plan {
        Plan {
            steps: skills
                .iter()
                .map(|&(s, name)| PlanStep {
                    skill: SkillId(s),
                    theta_range: ThetaRange::empty(),
                    operator: name.into(),
                })
                .collect(),
            success_probability: Probability::ONE,
        }
    }

    fn starts() -> Vec<State> {
        (0..200)
            .map(|i| vec![(f64::from(i) + 0.5) / 200.0, 0.0])
            .collect()
    }

    #[test]
    fn the_image_of_the_step_before_decides_the_next_steps_success() {
        let images = Images::from_dataset(&world(), None, 1);
        let (model, factors, groundings) = model();
        let index = SymbolIndex::new(&factors, &groundings);
        let goal = [Literal::pos(SymbolId(2))];
        let params = ImageParams::default();
        let predict = |p: &Plan| {
            images
                .open_loop(
                    &model,
                    (&index, &groundings),
                    &starts(),
                    p,
                    GoalTest::Literals(&goal),
                    &params,
                )
                .unwrap()
        };
        // Placed first, x lies in [0, 0.2], where reaching always wins: the symbolic model
        // says 0.6 (its average over all of the data's reaches), the images 1.
        let placed = plan(&[(0, "place"), (1, "reach")]);
        let symbolic = model.open_loop_success(&[SymbolId(0), SymbolId(1)], &goal, &placed);
        assert!((symbolic - 0.6).abs() < 1e-12);
        let p = predict(&placed);
        assert!(p.success >= 0.98, "{p:?}");
        assert_eq!(p.per_step.len(), 2);
        assert!(p.per_step[0] == 1.0 && p.per_step[1] == p.success);
        // Reaching from uniform x: 0.5 · 1 + 0.5 · 0.2 = 0.6.
        let p = predict(&plan(&[(1, "reach")]));
        assert!((p.success - 0.6).abs() < 0.06, "{p:?}");
        assert!(p.untried_steps.is_empty());
    }

    /// The θ-conditional kernel image draws by θ alone within a situation: after `place`, x
    /// lies where reaching always wins, but the one symbol of x holds the reaches from
    /// everywhere, so the kernel predicts the average of the data's reaches (half of them
    /// placed first, all winning; half from anywhere, 0.6 winning: 0.8), where the nearest
    /// tries say 1.
    #[test]
    fn the_kernel_image_reads_the_situation_not_the_start_within_it() {
        let images = Images::from_dataset(&world(), None, 1);
        let (model, factors, groundings) = model();
        let index = SymbolIndex::new(&factors, &groundings);
        let goal = [Literal::pos(SymbolId(2))];
        let kernel = ImageParams {
            kind: ImageKind::ThetaKernel,
            ..ImageParams::default()
        };
        let placed = plan(&[(0, "place"), (1, "reach")]);
        let p = images
            .open_loop(
                &model,
                (&index, &groundings),
                &starts(),
                &placed,
                GoalTest::Literals(&goal),
                &kernel,
            )
            .unwrap();
        assert!((p.success - 0.8).abs() < 0.05, "{p:?}");
        assert!(p.untried_steps.is_empty());
    }

    /// `place` has no θ, so its kernel image is the plain effect KDE of where it put x, U(0, 0.2)
    /// in the data: nearly every draw lands below 0.25 and about half below 0.1.
    #[test]
    fn the_kernel_image_of_a_skill_without_theta_is_the_plain_effect_kde() {
        let images = Images::from_dataset(&world(), None, 1);
        let (model, factors, groundings) = model();
        let index = SymbolIndex::new(&factors, &groundings);
        let kernel = ImageParams {
            kind: ImageKind::ThetaKernel,
            ..ImageParams::default()
        };
        let placed = plan(&[(0, "place")]);
        let below = |x: f64| {
            let holds = move |s: &[f64]| s[0] < x;
            images
                .open_loop(
                    &model,
                    (&index, &groundings),
                    &starts(),
                    &placed,
                    GoalTest::State(&holds),
                    &kernel,
                )
                .unwrap()
                .success
        };
        assert!(below(0.25) >= 0.97, "{}", below(0.25));
        assert!((below(0.1) - 0.5).abs() < 0.1, "{}", below(0.1));
    }

    /// `n` one-step episodes of a skill `throw` with θ uniform in [0, 1] (a generator seeded
    /// with `seed`) that moves x from 0 to θ, plus uniform noise of width `noise` when it is
    /// not 0: the transitions and their dataset.
    fn throws(n: u64, seed: u64, noise: f64) -> (Vec<Transition>, Dataset) {
        let mut r = pamdp_core::rng::rng(seed);
        let ts: Vec<Transition> = (0..n)
            .map(|episode| {
                let theta: f64 = r.random();
                let landed = if noise == 0.0 {
                    theta
                } else {
                    theta + noise * (r.random::<f64>() - 0.5)
                };
                Transition {
                    episode,
                    step: 0,
                    skill: SkillId(0),
                    theta: vec![theta],
                    before: vec![0.0],
                    after: vec![landed],
                    reward: -1.0,
                    executed: true,
                }
            })
            .collect();
        let skills =
            vec![Skill::new("throw", ParameterSpace::new([("theta", 0.0, 1.0)]).unwrap()).unwrap()];
        let data = Dataset::from_transitions(StateSpace::new(["x"]).unwrap(), skills, &ts).unwrap();
        (ts, data)
    }

    /// A throw lands at x′ = θ (plus 0.01 noise): the kernel image of a range draws θ in it and
    /// the tries thrown near that θ, so a range beyond ½ lands beyond ½ and one below lands
    /// below, with the kernel's noise no wider than the data's spread allows.
    #[test]
    fn the_kernel_image_follows_theta() {
        let (_, data) = throws(400, 9, 0.01);
        let images = Images::from_dataset(&data, None, 1);
        let model = SymbolicModel {
            name: "throw".into(),
            skills: vec!["throw".into()],
            symbols: vec![],
            operators: vec![],
        };
        let index = SymbolIndex::new(&[], &[]);
        let beyond = |s: &[f64]| s[0] > 0.5;
        let kernel = ImageParams {
            kind: ImageKind::ThetaKernel,
            ..ImageParams::default()
        };
        let predict = |lo: f64, hi: f64| {
            let p = Plan {
                steps: vec![PlanStep {
                    skill: SkillId(0),
                    theta_range: ThetaRange::new(vec![lo], vec![hi]).unwrap(),
                    operator: "throw".into(),
                }],
                success_probability: Probability::ONE,
            };
            images
                .open_loop(
                    &model,
                    (&index, &[]),
                    &[vec![0.0]],
                    &p,
                    GoalTest::State(&beyond),
                    &kernel,
                )
                .unwrap()
                .success
        };
        assert!(predict(0.6, 1.0) >= 0.97, "{}", predict(0.6, 1.0));
        assert!(predict(0.0, 0.4) <= 0.03, "{}", predict(0.0, 0.4));
        let half = predict(0.3, 0.7);
        assert!((half - 0.5).abs() < 0.08, "{half}");
    }

    #[test]
    fn a_prediction_is_the_same_whatever_the_thread_count() {
        let images = Images::from_dataset(&world(), None, 1);
        let (model, factors, groundings) = model();
        let index = SymbolIndex::new(&factors, &groundings);
        let goal = [Literal::pos(SymbolId(2))];
        let p = plan(&[(1, "reach")]);
        let run = || {
            images.open_loop(
                &model,
                (&index, &groundings),
                &starts(),
                &p,
                GoalTest::Literals(&goal),
                &ImageParams::default(),
            )
        };
        let one = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap()
            .install(run);
        assert_eq!(one, run());
    }

    #[test]
    fn no_start_no_prediction_and_an_untried_skill_is_named() {
        let images = Images::from_dataset(&world(), None, 1);
        let (model, factors, groundings) = model();
        let index = SymbolIndex::new(&factors, &groundings);
        let goal = [Literal::pos(SymbolId(2))];
        let p = plan(&[(1, "reach")]);
        let symbols = (&index, &groundings[..]);
        let params = ImageParams::default();
        assert!(
            images
                .open_loop(&model, symbols, &[], &p, GoalTest::Literals(&goal), &params)
                .is_none()
        );
        let short = [vec![0.5]];
        assert!(
            images
                .open_loop(
                    &model,
                    symbols,
                    &short,
                    &p,
                    GoalTest::Literals(&goal),
                    &params
                )
                .is_none()
        );
        let none = ImageParams {
            particles: 0,
            ..params
        };
        assert!(
            images
                .open_loop(
                    &model,
                    symbols,
                    &starts(),
                    &p,
                    GoalTest::Literals(&goal),
                    &none
                )
                .is_none()
        );
        // A skill the data never tried leaves the particles where they are.
        let unknown = plan(&[(7, "reach")]);
        let got = images
            .open_loop(
                &model,
                symbols,
                &starts(),
                &unknown,
                GoalTest::Literals(&goal),
                &params,
            )
            .unwrap();
        assert_eq!(got.untried_steps, vec![0]);
        assert_eq!(got.success, 0.0);
    }

    #[test]
    fn the_images_are_the_papers_stages_and_intersect_estimates_inter_on_them() {
        use pamdp_core::{ImageModel, StateDistribution};
        let images = Images::from_dataset(&world(), None, 1);
        let (_, factors, groundings) = model();
        let place = images.skill_image(SkillId(0), 10).unwrap();
        let reach = images.skill_image(SkillId(1), 10).unwrap();
        assert_eq!(place.theta_dim(), 0);
        let mut r = pamdp_core::rng::rng(9);
        // `place` from x = 0.9 lands in [0, 0.2]; `reach` from x = 0.1 always wins.
        for _ in 0..20 {
            let s = place.sample_next(&[0.9, 0.0], &[], &mut r);
            assert!((0.0..=0.2).contains(&s[0]) && s[1] == 0.0, "{s:?}");
            assert_eq!(reach.sample_next(&[0.1, 0.0], &[], &mut r), vec![0.1, 1.0]);
        }
        // Inter(reach, ·, "the prize", Z) with Z the data's start states (x uniform, y = 0):
        // 0.5 · 1 + 0.5 · 0.2 = 0.6, as intersect's Monte-Carlo estimator reads it.
        let prize = SymbolicPrecondition::new(&[Literal::pos(SymbolId(2))], &factors, &groundings);
        let z = images.start_distribution().unwrap();
        let e = intersect::Intersection::new(&reach, &prize, &z)
            .estimate(&[], 4_000, 2)
            .unwrap();
        assert!((e.value - 0.6).abs() < 0.05, "{e:?}");
        // Placing alone wins nothing; reaching from where `place` leaves x (Z the image of
        // `place`, Definition 2) wins always: Equation 2's second factor.
        let placed = intersect::Intersection::new(&place, &prize, &z)
            .estimate(&[], 2_000, 2)
            .unwrap();
        assert_eq!(placed.value, 0.0);
        struct After<'a>(&'a SkillImage<'a>, &'a StartStates);
        impl StateDistribution for After<'_> {
            fn sample(&self, rng: &mut dyn rand::Rng) -> State {
                let s = self.1.sample(rng);
                self.0.sample_next(&s, &[], rng)
            }
        }
        let after = After(&place, &z);
        let e = intersect::Intersection::new(&reach, &prize, &after)
            .estimate(&[], 2_000, 2)
            .unwrap();
        assert!(e.value >= 0.98, "{e:?}");
        assert!(images.skill_image(SkillId(5), 10).is_none());
        // A state too short for the prize's variable has no probability; nor a prediction.
        use pamdp_core::PreconditionModel;
        assert!(prize.probability(ndarray::arr1(&[0.5]).view()).is_nan());
        assert_eq!(prize.probability(ndarray::arr1(&[0.5, 1.0]).view()), 1.0);
    }

    #[test]
    fn a_copy_that_does_not_fit_its_model_is_refused() {
        let images = Images::from_dataset(&world(), None, 1);
        assert_eq!(images.check(2, &[0, 0]), Ok(()));
        let err = |f: &dyn Fn(&mut Images), dims: &[usize]| {
            let mut i = images.clone();
            f(&mut i);
            i.check(2, dims).unwrap_err()
        };
        assert_eq!(
            err(&|_| {}, &[0]),
            "they keep tries of 2 skill(s), the model has 1"
        );
        assert_eq!(
            err(&|_| {}, &[0, 1]),
            "skill 1's kept tries: θ of 0 dimension(s), the skill has 1"
        );
        assert!(
            err(&|i| i.skills[0].before.pop().map_or((), |_| ()), &[0, 0])
                .starts_with("skill 0's kept tries: 599 start value(s), 0 θ value(s) and 300")
        );
        assert_eq!(
            err(&|i| i.skills[1].changes[3] = vec![(7, 1.0)], &[0, 0]),
            "skill 1's kept tries: try 3 sets state variable 7 to 1"
        );
        assert_eq!(
            err(&|i| i.scale[1] = f64::NAN, &[0, 0]),
            "their 2 distance scale(s) are not one finite positive length per state variable"
        );
        assert_eq!(
            err(&|i| i.starts.push(0.5), &[0, 0]),
            "their 1201 start value(s) are not whole finite states of 2 variable(s)"
        );
        assert_eq!(
            images.check(3, &[0, 0]).unwrap_err(),
            "they keep states of 2 variable(s), the model's state has 3"
        );
    }

    /// 20,000 throws with θ uniform in [0, 1]: a uniform 4,000 hold about 200 of the 1,000 in
    /// [0.4, 0.45]; kept by range as well they hold at least 256 there, the weights are the
    /// inverse inclusion chances (a try outside the range stands for 5, one inside for fewer),
    /// and the weights still sum to about the count. A range of fewer than 256 tries keeps
    /// them all.
    #[test]
    fn a_narrow_operator_range_keeps_its_own_tries() {
        let (ts, data) = throws(20_000, 5, 0.0);
        let narrow = ThetaRange::interval(0.4, 0.45).unwrap();
        let in_narrow = |images: &Images| images.skills[0].in_range(&narrow).len();
        let uniform = Images::from_dataset(&data, None, 1);
        assert_eq!(uniform.skills[0].len(), MAX_TRIES_PER_KIND);
        assert!(in_narrow(&uniform) < 300, "{}", in_narrow(&uniform));
        let ranges = [(SkillId(0), narrow.clone())];
        let images = Images::from_dataset_for(&data, None, &ranges, 1);
        let t = &images.skills[0];
        assert!(in_narrow(&images) >= TRIES_PER_RANGE);
        assert_eq!(t.weights.len(), t.len());
        let inside_all = ts.iter().filter(|x| narrow.contains(&x.theta)).count() as f64;
        let p0 = MAX_TRIES_PER_KIND as f64 / 20_000.0;
        let p_in = 1.0 - (1.0 - p0) * (1.0 - TRIES_PER_RANGE as f64 / inside_all);
        for i in 0..t.len() {
            let want = if narrow.contains(&t.theta[i..=i]) {
                1.0 / p_in
            } else {
                1.0 / p0
            };
            assert!(
                (t.weight_of(i) - want).abs() < 1e-9,
                "try {i}: {}",
                t.weight_of(i)
            );
        }
        let total: f64 = (0..t.len()).map(|i| t.weight_of(i)).sum();
        assert!((total - 20_000.0).abs() < 600.0, "{total}");
        assert!(images.check(1, &[1]).is_ok());
        // The same seed keeps the same tries.
        assert_eq!(images, Images::from_dataset_for(&data, None, &ranges, 1));
        let tiny = ThetaRange::interval(0.4, 0.402).unwrap();
        let all_tiny = ts.iter().filter(|x| tiny.contains(&x.theta)).count();
        let images = Images::from_dataset_for(&data, None, &[(SkillId(0), tiny.clone())], 1);
        assert_eq!(images.skills[0].in_range(&tiny).len(), all_tiny);
    }

    #[test]
    fn big_datasets_are_subsampled_and_each_kept_try_stands_for_its_share() {
        let data = world();
        let images = Images::from_dataset(&data, None, 1);
        // 300 `place` and 600 `reach` tries, all executed: kept whole.
        assert_eq!(images.skills[0].len(), 300);
        assert_eq!(images.skills[1].len(), 600);
        assert_eq!(images.skills[1].weight, [1.0, 1.0]);
        assert_eq!(images.start_states().len(), 600);
        // `place` changes x only; `reach` changes y when it wins.
        assert!(
            images.skills[0]
                .changes
                .iter()
                .all(|c| c.len() == 1 && c[0].0 == 0)
        );
        assert!(
            images.skills[1]
                .changes
                .iter()
                .all(|c| c.iter().all(|&(v, _)| v == 1))
        );
    }
}
