//! `cargo xtask explore chain|catapult|coffee|treasure [--seeds 1-10]
//! [--family both|plain|sensors] [--budget 20000] [--runs 100] [--target 0.95]
//! [--grid 500,1000,…] [--random-share S] [--initial N] [--round N] [--growth G]
//! [--closed-loop]`:
//! exploration beside random collection at equal budgets.
//!
//! For each world (the chain worlds: each seed, plain and with `sensors`; a built-in domain:
//! each seed of its collection and loop, its goal that of `parasym explore`) it runs the
//! `explore` crate's loop with `parasym learn`'s defaults ([`Preset::Auto`], seed 0) and the
//! world's episode length, until the goal's measured success (`--runs` open-loop runs of the
//! plan) reaches `--target` or `--budget` transitions are spent; the transitions it needed
//! count every executed transition, its measuring runs included. Random collection collects the
//! world's dataset ([`ChainEnv::collect_params`]; for a domain, episodes of its length under
//! the seed) at each size of `--grid` in turn (default: the chain worlds' grid, or doublings
//! from 500 to the budget), learns with the same pipeline, plans with
//! [`parasym::pipeline::Pipeline::plan_goal`] and measures the plan with the same number of
//! open-loop runs ([`success_rate`], its runs not counted); it needs the first size whose plan
//! measures at least the target. `--random-share` sets the loop's `random_share` (default
//! 0.25); `--random-share 1` keeps the loop's schedule and measuring runs but collects no
//! probes, which isolates what the probes add. `--initial`, `--round` and `--growth` set the
//! schedule (`initial_transitions`, `round_transitions`, `growth`; defaults 250, 250 and
//! 1.5). `--closed-loop` measures both strategies' plans closed loop (the model's policy
//! choosing again after every step) instead of open loop.
//!
//! It writes `target/explore/DOMAIN/report.md` (the per-world table and the medians) and
//! `report.json` (with every exploration round) after each world, and at the end
//! `curves-FAMILY.png`: measured success against transitions, both strategies, every world
//! thin and the median bold with its quartiles shaded ([`curves`]).

mod curves;

use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, Result, bail};
use domains::chain::{ChainEnv, ChainWorld};
use explore::{Control, ExploreParams, Goal, RoundReport, StopReason};
use pamdp_core::{Environment, State};
use parasym::pipeline::execute::{Policy, Start, run_closed_loop, run_open_loop, success_rate};
use parasym::pipeline::{Overrides, Pipeline, Predicate, Preset};
use serde::Serialize;

use crate::reproduce::{write, write_json};

/// The options of `cargo xtask explore chain`.
#[derive(Debug, Clone, PartialEq)]
struct Options {
    seeds: Vec<u64>,
    families: Vec<bool>,
    budget: usize,
    runs: usize,
    target: f64,
    grid: Vec<usize>,
    /// Whether `--grid` was given (else the domain's grid is used).
    grid_given: bool,
    /// The loop's schedule and shares (`random_share`, `initial_transitions`,
    /// `round_transitions`, `growth`); the other fields are set per world.
    base: ExploreParams,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            seeds: (1..=10).collect(),
            families: vec![false, true],
            budget: 20_000,
            runs: 100,
            target: 0.95,
            grid: vec![500, 1_000, 2_000, 4_000, 8_000, 16_000, 20_000],
            grid_given: false,
            base: ExploreParams::default(),
        }
    }
}

fn parse(args: &[String]) -> Result<Options> {
    let mut o = Options::default();
    let mut it = args.iter();
    while let Some(flag) = it.next() {
        let mut value = || it.next().with_context(|| format!("{flag} needs a value"));
        match flag.as_str() {
            "--seeds" => {
                let v = value()?;
                o.seeds = match v.split_once('-') {
                    Some((a, b)) => (a.parse()?..=b.parse()?).collect(),
                    None => v.split(',').map(str::parse).collect::<Result<_, _>>()?,
                };
            }
            "--family" => {
                o.families = match value()?.as_str() {
                    "both" => vec![false, true],
                    "plain" => vec![false],
                    "sensors" => vec![true],
                    f => bail!("--family {f}: say both, plain or sensors"),
                }
            }
            "--budget" => o.budget = value()?.parse()?,
            "--runs" => o.runs = value()?.parse()?,
            "--target" => o.target = value()?.parse()?,
            "--random-share" => o.base.random_share = value()?.parse()?,
            "--initial" => o.base.initial_transitions = value()?.parse()?,
            "--round" => o.base.round_transitions = value()?.parse()?,
            "--growth" => o.base.growth = value()?.parse()?,
            "--closed-loop" => o.base.closed_loop = true,
            "--grid" => {
                o.grid_given = true;
                o.grid = value()?
                    .split(',')
                    .map(str::parse)
                    .collect::<Result<_, _>>()?
            }
            f => bail!("unknown option {f}"),
        }
    }
    if o.seeds.is_empty() || o.grid.is_empty() || o.runs == 0 {
        bail!("--seeds, --grid and --runs need at least one value");
    }
    Ok(o)
}

/// One world's result.
#[derive(Debug, Clone, Serialize)]
struct Row {
    seed: u64,
    /// `plain` or `sensors` for the chain worlds, else the domain's name.
    family: String,
    /// Transitions exploration needed, `None` if it did not reach the target.
    explore: Option<usize>,
    explore_stop: String,
    explore_final_measured: Option<f64>,
    explore_seconds: f64,
    /// The first grid size at which random collection reached the target.
    random: Option<usize>,
    /// Measured success at each grid size tried (`None`: no plan).
    random_measured: Vec<(usize, Option<f64>)>,
    random_seconds: f64,
    /// Exploration's own computation between rounds: its learns and plans, in seconds.
    between_rounds_seconds: f64,
    /// One learn on exploration's final dataset, in seconds.
    final_learn_seconds: f64,
    rounds: Vec<RoundReport>,
}

const USAGE: &str = "usage: cargo xtask explore chain|catapult|coffee|treasure [--seeds 1-10] \
     [--family both|plain|sensors] [--budget N] [--runs 100] [--target 0.95] \
     [--grid 500,1000,...] [--random-share 0.25] [--initial 250] [--round 250] [--growth 1.5] \
     [--closed-loop]";

/// Runs `cargo xtask explore <domain> ...`.
pub fn run(args: &[String]) -> Result<()> {
    let Some(domain) = args.first().map(String::as_str) else {
        bail!("{USAGE}");
    };
    let mut o = parse(&args[1..])?;
    if !o.grid_given {
        o.grid = default_grid(domain, o.budget);
    }
    match domain {
        "chain" | "catapult" | "coffee" | "treasure" => compare_all(domain, &o),
        d => bail!("explore {d}: {USAGE}"),
    }
}

/// Random collection's sizes: the chain worlds' grid, or doublings from 500 up to the budget.
fn default_grid(domain: &str, budget: usize) -> Vec<usize> {
    if domain == "chain" {
        return Options::default().grid;
    }
    let mut g: Vec<usize> = std::iter::successors(Some(500usize), |n| Some(n * 2))
        .take_while(|&n| n < budget)
        .collect();
    g.push(budget);
    g
}

fn pipeline() -> Result<Pipeline> {
    Ok(Preset::Auto
        .builder(&Overrides::default())?
        .seed(0)
        .build()?)
}

fn compare_all(domain: &str, o: &Options) -> Result<()> {
    let out = PathBuf::from("target/explore").join(domain);
    std::fs::create_dir_all(&out)?;
    let pipe = pipeline()?;
    let mut rows = Vec::new();
    let families: Vec<Option<bool>> = if domain == "chain" {
        o.families.iter().map(|&f| Some(f)).collect()
    } else {
        vec![None]
    };
    for &sensors in &families {
        for &seed in &o.seeds {
            let row = match (domain, sensors) {
                ("chain", Some(sensors)) => chain_world(o, &pipe, seed, sensors)?,
                _ => domain_world(o, &pipe, domain, seed)?,
            };
            println!(
                "seed {seed:>3} {:<8} explore {:>6} ({}, {:.0} s)  random {:>6} {:?} ({:.0} s)",
                row.family,
                row.explore.map_or("-".into(), |n| n.to_string()),
                row.explore_stop,
                row.explore_seconds,
                row.random.map_or("-".into(), |n| n.to_string()),
                row.random_measured,
                row.random_seconds,
            );
            rows.push(row);
            write(&out.join("report.md"), &report(domain, o, &rows))?;
            write_json(
                &out.join("report.json"),
                &serde_json::json!({"options": format!("{o:?}"), "worlds": rows}),
            )?;
        }
    }
    curves::write(o, &rows, &out)?;
    print!("{}", report(domain, o, &rows));
    Ok(())
}

/// What a comparison needs of one world: its environment, its goal (predicates and the test
/// of a true state), how random collection collects `n` transitions, and the step cap of the
/// loop's random episodes.
struct Case<'a, E> {
    env: &'a E,
    family: String,
    seed: u64,
    goal: &'a [Predicate],
    reached: &'a (dyn Fn(&State) -> bool + Sync),
    collect: &'a dyn Fn(usize) -> pamdp_core::CollectParams,
    max_steps: u32,
}

fn chain_world(o: &Options, pipe: &Pipeline, seed: u64, sensors: bool) -> Result<Row> {
    let w = ChainWorld::new(seed, sensors);
    let env = ChainEnv::new(w.clone())?;
    let goal: Vec<Predicate> = w
        .goal_predicates()
        .iter()
        .map(|p| Predicate::parse(p))
        .collect::<Result<_, _>>()?;
    let reached = |s: &State| w.goal_reached(s).unwrap_or(false);
    compare(
        o,
        pipe,
        &Case {
            env: &env,
            family: if sensors { "sensors" } else { "plain" }.into(),
            seed,
            goal: &goal,
            reached: &reached,
            collect: &|n| env.collect_params(n),
            max_steps: env.collect_params(1).max_steps_per_episode,
        },
    )
}

/// A built-in domain with its goal: all walls down, the coffee made, the coin brought back.
fn domain_world(o: &Options, pipe: &Pipeline, domain: &str, seed: u64) -> Result<Row> {
    use domains::{catapult, coffee, treasure};
    let (goal, max_steps): (Vec<String>, u32) = match domain {
        "catapult" => (
            catapult::goals::all_walls_down_predicates(),
            catapult::CatapultParams::default().max_shots,
        ),
        "coffee" => (coffee::goal_predicates(), 20),
        _ => (treasure::GOAL_PREDICATES.map(String::from).to_vec(), 1_000),
    };
    let goal: Vec<Predicate> = goal
        .iter()
        .map(|p| Predicate::parse(p))
        .collect::<Result<_, _>>()?;
    let spec = Spec {
        domain,
        seed,
        goal: &goal,
        max_steps,
    };
    match domain {
        "catapult" => on_domain(
            o,
            pipe,
            &catapult::Catapult::new(catapult::CatapultParams::default())?,
            &spec,
        ),
        "coffee" => on_domain(
            o,
            pipe,
            &coffee::Coffee::new(coffee::CoffeeParams::default())?,
            &spec,
        ),
        _ => on_domain(o, pipe, &treasure::Treasure::new()?, &spec),
    }
}

/// A built-in domain's name, seed, goal and episode length.
struct Spec<'a> {
    domain: &'a str,
    seed: u64,
    goal: &'a [Predicate],
    max_steps: u32,
}

/// [`compare`] on a built-in domain: the goal read on the true state, random episodes of the
/// domain's length under the seed.
fn on_domain<E: Environment>(
    o: &Options,
    pipe: &Pipeline,
    env: &E,
    spec: &Spec<'_>,
) -> Result<Row> {
    let reached = |s: &State| parasym::pipeline::goal::all_hold(spec.goal, env.state_space(), s);
    let collect = |n| pamdp_core::CollectParams {
        transitions: n,
        max_steps_per_episode: spec.max_steps,
        seed: spec.seed,
        ..pamdp_core::CollectParams::default()
    };
    compare(
        o,
        pipe,
        &Case {
            env,
            family: spec.domain.into(),
            seed: spec.seed,
            goal: spec.goal,
            reached: &reached,
            collect: &collect,
            max_steps: spec.max_steps,
        },
    )
}

/// Exploration, then random collection on the grid, on one world.
fn compare<E: Environment>(o: &Options, pipe: &Pipeline, case: &Case<'_, E>) -> Result<Row> {
    let t = Instant::now();
    let params = ExploreParams {
        budget: o.budget,
        target: o.target,
        measure_runs: o.runs,
        max_steps_per_episode: case.max_steps,
        seed: case.seed,
        ..o.base.clone()
    }
    .check()?;
    let run = params.run(
        case.env,
        pipe,
        Goal {
            predicates: case.goal,
            reached: case.reached,
        },
        |_| Control::Continue,
    )?;
    let explore_seconds = t.elapsed().as_secs_f64();
    let last = run.rounds.last();
    let between_rounds_seconds = run
        .rounds
        .iter()
        .map(|r| r.learn_seconds + r.plan_seconds)
        .sum();
    let t = Instant::now();
    // Its result is not needed: this learn only times what one learn on the final data costs.
    let _ = pipe.learn(&run.dataset);
    let final_learn_seconds = t.elapsed().as_secs_f64();

    let t = Instant::now();
    let mut random = None;
    let mut random_measured = Vec::new();
    for &n in &o.grid {
        let data = pamdp_core::collect(case.env, &(case.collect)(n), &|_| {})?;
        let measured = match pipe.learn(&data) {
            Ok(learned) => match pipe.plan_goal(&learned, case.goal, None) {
                Ok(gp) => {
                    let policy = Policy::for_plan(pipe, &learned, case.goal, &gp.plan);
                    let (rate, _) = success_rate(case.env, o.runs, 1, &|e, s| {
                        if o.base.closed_loop {
                            run_closed_loop(e, &Start::Reset, &policy, case.reached, s)
                        } else {
                            run_open_loop(e, &Start::Reset, &gp.plan, case.reached, s)
                        }
                    })?;
                    Some(rate)
                }
                Err(_) => None,
            },
            Err(_) => None,
        };
        random_measured.push((n, measured));
        if measured.is_some_and(|m| m >= o.target) {
            random = Some(n);
            break;
        }
    }
    Ok(Row {
        seed: case.seed,
        family: case.family.clone(),
        explore: (run.stop == StopReason::TargetReached).then(|| run.dataset.len()),
        explore_stop: format!("{:?}", run.stop),
        explore_final_measured: last.and_then(|r| r.measured_success),
        explore_seconds,
        random,
        random_measured,
        random_seconds: t.elapsed().as_secs_f64(),
        between_rounds_seconds,
        final_learn_seconds,
        rounds: run.rounds,
    })
}

/// The median of the values, those not reached counted as above every reached one (`None`
/// when the median itself is not reached).
fn median(values: &[Option<usize>]) -> Option<f64> {
    let mut v: Vec<f64> = values
        .iter()
        .map(|x| x.map_or(f64::INFINITY, |n| n as f64))
        .collect();
    v.sort_by(f64::total_cmp);
    if v.is_empty() {
        return None;
    }
    let m = if v.len() % 2 == 1 {
        v[v.len() / 2]
    } else {
        (v[v.len() / 2 - 1] + v[v.len() / 2]) / 2.0
    };
    m.is_finite().then_some(m)
}

/// The dataset size the model that reached the target was learned on: the data at the start of
/// the last round (`None` when the target was not reached).
fn learned_from(r: &Row) -> Option<usize> {
    r.explore?;
    let n = r.rounds.len();
    Some(if n >= 2 {
        r.rounds[n - 2].transitions
    } else {
        0
    })
}

/// The families of `rows` in the order they first appear.
fn families(rows: &[Row]) -> Vec<&str> {
    let mut f: Vec<&str> = Vec::new();
    for r in rows {
        if !f.contains(&r.family.as_str()) {
            f.push(&r.family);
        }
    }
    f
}

fn report(domain: &str, o: &Options, rows: &[Row]) -> String {
    let mut s = String::new();
    let what = if domain == "chain" {
        "chain worlds"
    } else {
        domain
    };
    let _ = writeln!(
        s,
        "# Exploration beside random collection, {what}\n\n\
         Transitions needed to reach a measured success ≥ {} ({} {} runs), budget {}; \
         random collection on the grid {:?} (`-`: not reached); exploration's random share {}, \
         {} random transitions first, then rounds of {} growing × {}.\n",
        o.target,
        o.runs,
        if o.base.closed_loop {
            "closed-loop"
        } else {
            "open-loop"
        },
        o.budget,
        o.grid,
        o.base.random_share,
        o.base.initial_transitions,
        o.base.round_transitions,
        o.base.growth,
    );
    let _ = writeln!(
        s,
        "| seed | family | explore | learned from | rounds | random | random measured (size: success) | compute between rounds / one final learn |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|");
    let cell = |x: Option<usize>| x.map_or("-".to_string(), |n| n.to_string());
    for r in rows {
        let measured: Vec<String> = r
            .random_measured
            .iter()
            .map(|(n, m)| format!("{n}: {}", m.map_or("no plan".into(), |m| format!("{m:.2}"))))
            .collect();
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} | {:.1} s / {:.1} s |",
            r.seed,
            r.family,
            cell(r.explore),
            cell(learned_from(r)),
            r.rounds.len(),
            cell(r.random),
            measured.join(", "),
            r.between_rounds_seconds,
            r.final_learn_seconds,
        );
    }
    let _ = writeln!(s);
    for family in families(rows) {
        let fam: Vec<&Row> = rows.iter().filter(|r| r.family == family).collect();
        let e: Vec<Option<usize>> = fam.iter().map(|r| r.explore).collect();
        let l: Vec<Option<usize>> = fam.iter().map(|r| learned_from(r)).collect();
        let r: Vec<Option<usize>> = fam.iter().map(|r| r.random).collect();
        let show = |m: Option<f64>| m.map_or("not reached".to_string(), |m| format!("{m:.0}"));
        let _ = writeln!(
            s,
            "{family}: {} worlds; median explore {} (learned from {}), median random {}; reached: explore {}, random {}",
            fam.len(),
            show(median(&e)),
            show(median(&l)),
            show(median(&r)),
            e.iter().flatten().count(),
            r.iter().flatten().count(),
        );
    }
    s
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn options_read_ranges_lists_and_families() {
        let args: Vec<String> = ["--seeds", "3-5", "--family", "plain", "--grid", "100,200"]
            .map(String::from)
            .into();
        let o = parse(&args).unwrap();
        assert_eq!(o.seeds, [3, 4, 5]);
        assert_eq!(o.families, [false]);
        assert_eq!(o.grid, [100, 200]);
        assert_eq!(o.base, ExploreParams::default());
        let o = parse(&["--random-share".to_string(), "1".to_string()]).unwrap();
        assert_eq!(o.base.random_share, 1.0);
        let args: Vec<String> = ["--initial", "250", "--round", "300", "--growth", "2"]
            .map(String::from)
            .into();
        let o = parse(&args).unwrap();
        let b = &o.base;
        assert_eq!(
            (b.initial_transitions, b.round_transitions, b.growth),
            (250, 300, 2.0)
        );
        assert!(parse(&["--random-share".to_string(), "x".to_string()]).is_err());
        assert!(parse(&["--bogus".to_string()]).is_err());
    }

    #[test]
    fn the_median_counts_worlds_not_reached_as_above_all() {
        assert_eq!(median(&[Some(1), Some(3), None]), Some(3.0));
        assert_eq!(median(&[Some(1), None, None]), None);
        assert_eq!(median(&[Some(1), Some(3)]), Some(2.0));
    }
}
