//! Figures of a learned model, like the paper's: each symbol's distribution over its variables
//! (Figure 2) and, per partition, the θ search's curve with the chosen range (Figure 1).

use std::path::Path;

use anyhow::{Context, Result};
use intersect::cuts::knn_mean;
use parasym::pipeline::Learned;
use parasym::pipeline::symbols::SymbolIndex;
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

/// Writes `symbols.png` (one histogram panel per symbol and variable) and
/// `theta-partitions.png` (each partition's θ search curve). Returns the files written.
pub fn write(learned: &Learned, out: &Path) -> Result<Vec<String>> {
    let mut files = Vec::new();
    symbols(learned, &out.join("symbols.png"))?;
    files.push("symbols.png".to_string());
    if theta_curves(learned, &out.join("theta-partitions.png"))? {
        files.push("theta-partitions.png".to_string());
    }
    Ok(files)
}

fn symbols(learned: &Learned, path: &Path) -> Result<()> {
    let panels: Vec<(usize, usize)> = learned
        .groundings
        .iter()
        .enumerate()
        .flat_map(|(s, g)| (0..learned.factors[g.factor].variables.len()).map(move |c| (s, c)))
        .collect();
    let cols = 4usize;
    let rows = panels.len().div_ceil(cols).max(1);
    let root = BitMapBackend::new(path, (1200, 220 * rows as u32)).into_drawing_area();
    root.fill(&WHITE)?;
    let areas = root.split_evenly((rows, cols));
    for (area, &(s, c)) in areas.iter().zip(&panels) {
        let g = &learned.groundings[s];
        let var = learned.factors[g.factor].variables[c];
        let values: Vec<f64> = g.samples.column(c).to_vec();
        let bins = 30usize;
        let ((lo, hi), counts) = histogram(&values, bins);
        let top = counts.iter().copied().max().unwrap_or(1).max(1);
        let caption = format!(
            "{}: {}",
            learned.model.symbols[s].name,
            learned.state_space.names()[var]
        );
        let mut chart = ChartBuilder::on(area)
            .caption(caption, ("sans-serif", 14))
            .margin(6)
            .x_label_area_size(22)
            .y_label_area_size(30)
            .build_cartesian_2d(lo..hi, 0u32..top + top / 10 + 1)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_labels(4)
            .y_labels(3)
            .label_style(("sans-serif", 10))
            .draw()?;
        let w = (hi - lo) / bins as f64;
        chart.draw_series(counts.iter().enumerate().map(|(k, &n)| {
            let x0 = lo + k as f64 * w;
            Rectangle::new([(x0, 0), (x0 + w, n)], BLUE.mix(0.6).filled())
        }))?;
    }
    root.present()
        .with_context(|| format!("writing {}", path.display()))?;
    Ok(())
}

/// The histogram of `values` over `bins` equal bins: its range (the values' own, widened by
/// 0.05 each side when narrower than 1e-6) and each bin's count (the largest value counted in
/// the last bin).
fn histogram(values: &[f64], bins: usize) -> ((f64, f64), Vec<u32>) {
    let (lo, hi) = values
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let (lo, hi) = if hi - lo < 1e-6 {
        (lo - 0.05, hi + 0.05)
    } else {
        (lo, hi)
    };
    let mut counts = vec![0u32; bins];
    for v in values {
        let k = (((v - lo) / (hi - lo)) * bins as f64).floor() as isize;
        counts[k.clamp(0, bins as isize - 1) as usize] += 1;
    }
    ((lo, hi), counts)
}

fn theta_curves(learned: &Learned, path: &Path) -> Result<bool> {
    let curves: Vec<(usize, &parasym::pipeline::LearnedPartition)> = learned
        .partitions
        .iter()
        .enumerate()
        // One panel per curve over one θ dimension (a box's curve over two or more is not drawn).
        .filter(|(_, p)| p.theta_curve.first().is_some_and(|(t, _)| t.len() == 1))
        .collect();
    if curves.is_empty() {
        return Ok(false);
    }
    let cols = 4usize;
    let rows = curves.len().div_ceil(cols);
    let root = BitMapBackend::new(path, (1200, 200 * rows as u32)).into_drawing_area();
    root.fill(&WHITE)?;
    let areas = root.split_evenly((rows, cols));
    for (area, (i, p)) in areas.iter().zip(&curves) {
        let r = &p.partition.theta_range;
        let (lo, hi) = (r.lower()[0], r.upper()[0].max(r.lower()[0] + 1e-6));
        let mut chart = ChartBuilder::on(area)
            .caption(format!("partition {i}: P(effect | θ)"), ("sans-serif", 13))
            .margin(6)
            .x_label_area_size(22)
            .y_label_area_size(30)
            .build_cartesian_2d(lo..hi, 0.0..1.05)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_labels(4)
            .y_labels(3)
            .label_style(("sans-serif", 10))
            .draw()?;
        let chosen = &p.theta_range;
        chart.draw_series(std::iter::once(Rectangle::new(
            [(chosen.lower()[0], 0.0), (chosen.upper()[0], 1.05)],
            GREEN.mix(0.2).filled(),
        )))?;
        chart.draw_series(LineSeries::new(
            p.theta_curve.iter().map(|(t, v)| (t[0], *v)),
            RED.stroke_width(2),
        ))?;
    }
    root.present()
        .with_context(|| format!("writing {}", path.display()))?;
    Ok(true)
}

/// One step of a plan for [`plan_steps`]: the plan's name, the plan and the real goal test.
pub struct PlanFigure<'a> {
    /// Shown in each panel's caption.
    pub name: &'a str,
    /// The plan.
    pub plan: &'a pamdp_core::Plan,
    /// Whether a state satisfies the goal.
    pub goal: &'a (dyn Fn(&pamdp_core::State) -> bool + Sync),
}

/// The skill intersection along each plan, like the paper's Figure 1: one panel per step with
/// one θ, over the skill's whole Θ, the share of the data's executions from the step's
/// situation (start states whose symbols satisfy the step's precondition) after which the
/// next step's precondition holds — Inter(o_i, θ, o_{i+1}) — or, for the last step, the goal
/// holds; as the mean of the executions nearest each θ (a tenth of them, 3 to 15), with each
/// execution as a dot and the step's θ range shaded. Returns whether any panel was drawn.
pub fn plan_steps(
    learned: &Learned,
    data: &pamdp_core::Dataset,
    plans: &[PlanFigure<'_>],
    path: &Path,
) -> Result<bool> {
    let index = learned.symbol_index();
    let mut panels = Vec::new();
    for fig in plans {
        panels.extend(step_panels(learned, data, index, fig)?);
    }
    if panels.is_empty() {
        return Ok(false);
    }
    let root = BitMapBackend::new(path, (900, 260 * panels.len() as u32)).into_drawing_area();
    root.fill(&WHITE)?;
    let areas = root.split_evenly((panels.len(), 1));
    for (area, panel) in areas.iter().zip(&panels) {
        draw_step_panel(area, panel)?;
    }
    root.present()
        .with_context(|| format!("writing {}", path.display()))?;
    Ok(true)
}

/// A drawing area of a bitmap figure.
type Area<'a> = DrawingArea<BitMapBackend<'a>, Shift>;

/// One panel of [`plan_steps`]: one step of a plan.
struct StepPanel {
    caption: String,
    /// The skill's whole Θ.
    bounds: (f64, f64),
    /// The step's θ range.
    range: (f64, f64),
    /// Per execution from the step's situation, by θ: θ, and 1 where what must hold next
    /// held after it, 0 where it did not.
    points: Vec<(f64, f64)>,
}

/// The panels of `fig`'s steps: each step with one θ whose operator the model has and from
/// whose situation the data holds executions; `index` reads a state's symbols.
fn step_panels(
    learned: &Learned,
    data: &pamdp_core::Dataset,
    index: &SymbolIndex,
    fig: &PlanFigure<'_>,
) -> Result<Vec<StepPanel>> {
    let mut panels = Vec::new();
    let steps = &fig.plan.steps;
    for (i, step) in steps.iter().enumerate() {
        if step.theta_range.dim() != 1 {
            continue;
        }
        let Some(op) = learned.model.operator(&step.operator) else {
            continue;
        };
        let next = steps
            .get(i + 1)
            .and_then(|n| learned.model.operator(&n.operator));
        let sd = data.skill_data(step.skill)?;
        let points = step_points(&sd, index, &op.precondition, next, fig.goal);
        if points.is_empty() {
            continue;
        }
        let space = &learned.skills[step.skill.index()].parameters;
        let bounds = (space.bounds().lower()[0], space.bounds().upper()[0]);
        let then = match next {
            Some(_) => format!("step {} can run", i + 2),
            None => "goal holds".to_string(),
        };
        panels.push(StepPanel {
            caption: format!(
                "{}, step {}: {}; P({then} | θ)",
                fig.name,
                i + 1,
                step.operator
            ),
            bounds,
            range: (step.theta_range.lower()[0], step.theta_range.upper()[0]),
            points,
        });
    }
    Ok(panels)
}

/// The executions in `sd` from states whose symbols (read with `index`) satisfy `pre`, by θ:
/// each one's θ, and 1 where `next`'s precondition (without `next`, `goal`) held after it, 0
/// where it did not.
fn step_points(
    sd: &pamdp_core::SkillData,
    index: &SymbolIndex,
    pre: &[pamdp_core::Literal],
    next: Option<&pamdp_core::Operator>,
    goal: &(dyn Fn(&pamdp_core::State) -> bool + Sync),
) -> Vec<(f64, f64)> {
    let mut points = Vec::new();
    for r in 0..sd.len() {
        let before = sd.before.row(r).to_vec();
        if !sd.executed[r] || !literals_hold(pre, &index.describe(&before)) {
            continue;
        }
        let after = sd.after.row(r).to_vec();
        let value = match next {
            Some(n) => literals_hold(&n.precondition, &index.describe(&after)),
            None => goal(&after),
        };
        points.push((sd.theta[[r, 0]], f64::from(u8::from(value))));
    }
    points.sort_by(|a, b| a.0.total_cmp(&b.0));
    points
}

/// Whether every literal of `lits` holds among the symbols `have`.
fn literals_hold(lits: &[pamdp_core::Literal], have: &[usize]) -> bool {
    lits.iter()
        .all(|l| have.contains(&(l.symbol.0 as usize)) == l.positive)
}

/// Draws one panel of [`plan_steps`] into `area`: the step's θ range shaded, each execution as
/// a dot, and the mean of the executions nearest each θ as a curve.
fn draw_step_panel(area: &Area<'_>, panel: &StepPanel) -> Result<()> {
    let (lo, hi) = (panel.bounds.0, panel.bounds.1.max(panel.bounds.0 + 1e-6));
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.caption, ("sans-serif", 14))
        .margin(8)
        .x_label_area_size(24)
        .y_label_area_size(34)
        .build_cartesian_2d(lo..hi, -0.05..1.05)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("θ")
        .x_labels(8)
        .y_labels(3)
        .label_style(("sans-serif", 11))
        .draw()?;
    chart.draw_series(std::iter::once(Rectangle::new(
        [(panel.range.0, -0.05), (panel.range.1, 1.05)],
        GREEN.mix(0.2).filled(),
    )))?;
    chart.draw_series(
        panel
            .points
            .iter()
            .map(|&(t, v)| Circle::new((t, v), 1, BLUE.mix(0.3).filled())),
    )?;
    let (theta, values): (Vec<f64>, Vec<f64>) = panel.points.iter().copied().unzip();
    let k = (theta.len() / 10).clamp(3, 15).min(theta.len());
    let curve = (0..=300).map(|g| {
        let t = lo + (hi - lo) * g as f64 / 300.0;
        (t, knn_mean(&theta, &values, t, k))
    });
    chart.draw_series(LineSeries::new(curve, RED.stroke_width(2)))?;
    Ok(())
}

/// Pictures of a plan's shots, like the paper's Figure 4: one panel per step, the scene before
/// the shot faint and after it solid, the ball's path in red, θ (drawn from the step's range) in
/// the caption. Returns the θ drawn for each step.
pub fn plan_shots(
    params: &domains::catapult::CatapultParams,
    plan: &pamdp_core::Plan,
    seed: u64,
    path: &Path,
) -> Result<Vec<f64>> {
    let mut env = domains::catapult::Catapult::new(params.clone())?;
    env.reset_canonical(params.wall_x[0]);
    let mut r = pamdp_core::rng::rng(seed);
    let n = plan.steps.len().max(1);
    let root = BitMapBackend::new(path, (900, 330 * n as u32)).into_drawing_area();
    root.fill(&WHITE)?;
    let panels = root.split_evenly((n, 1));
    let mut thetas = Vec::new();
    for (panel, step) in panels.iter().zip(&plan.steps) {
        let theta = step
            .theta_range
            .sample(&mut r)
            .first()
            .copied()
            .unwrap_or(0.0);
        let trace = env.shoot_traced(theta)?;
        thetas.push(theta);
        draw_shot(panel, params, step, theta, &trace)?;
    }
    root.present()
        .with_context(|| format!("writing {}", path.display()))?;
    Ok(thetas)
}

/// Draws one panel of [`plan_shots`] into `panel`: the ground, the scene before `step`'s shot
/// at `theta` (`trace`) faint and after it solid, and the ball's path.
fn draw_shot(
    panel: &Area<'_>,
    params: &domains::catapult::CatapultParams,
    step: &pamdp_core::PlanStep,
    theta: f64,
    trace: &domains::catapult::ShotTrace,
) -> Result<()> {
    let mut chart = ChartBuilder::on(panel)
        .caption(
            format!(
                "{}: shootAtAngle(θ = {theta:.3}), θ range {}",
                step.operator, step.theta_range
            ),
            ("sans-serif", 16),
        )
        .margin(8)
        .build_cartesian_2d(-1.0f64..17.0, -0.5f64..8.5)?;
    chart.draw_series(std::iter::once(Rectangle::new(
        [(-1.0, -0.5), (17.0, 0.0)],
        RGBColor(120, 170, 90).filled(),
    )))?;
    for (scene, alpha) in [(&trace.before, 0.2), (&trace.after, 1.0)] {
        let boxes = scene
            .walls
            .iter()
            .map(|w| {
                (
                    w,
                    params.wall_width,
                    params.wall_height,
                    RGBColor(150, 100, 50),
                )
            })
            .chain(scene.obstacles.iter().map(|o| {
                (
                    o,
                    params.obstacle_width,
                    params.obstacle_height,
                    RGBColor(90, 90, 110),
                )
            }));
        for (pose, w, h, colour) in boxes {
            let pts: Vec<(f64, f64)> = pose.corners(w, h).iter().map(|c| (c[0], c[1])).collect();
            chart.draw_series(std::iter::once(Polygon::new(
                pts,
                colour.mix(alpha).filled(),
            )))?;
        }
    }
    chart.draw_series(LineSeries::new(
        trace.ball.iter().map(|c| (c[0], c[1])),
        RGBColor(200, 30, 30).stroke_width(2),
    ))?;
    Ok(())
}

/// Writes the make-coffee cup-position symbols (the paper's Figure 6): each symbol over the
/// factor holding `cup.x` and `cup.y`, its grounding samples drawn in image space (pixels / 100),
/// one colour per symbol. Returns `false`, writing nothing,
/// when no factor holds both variables.
pub fn cup_symbols(learned: &Learned, path: &Path) -> Result<bool> {
    let Some(cup) = CupFactor::find(learned) else {
        return Ok(false);
    };
    let (factor, cx, cy) = (cup.factor, cup.cx, cup.cy);
    let root = BitMapBackend::new(path, (800, 640)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "cup-position symbols (image space, pixels / 100)",
            ("sans-serif", 18),
        )
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(44)
        .build_cartesian_2d(-0.2f64..6.4, -0.2f64..4.8)?;
    chart
        .configure_mesh()
        .x_desc("cup.x")
        .y_desc("cup.y")
        .label_style(("sans-serif", 12))
        .draw()?;
    let symbols: Vec<usize> = learned
        .groundings
        .iter()
        .enumerate()
        .filter(|(_, g)| g.factor == factor)
        .map(|(s, _)| s)
        .collect();
    for (k, &s) in symbols.iter().enumerate() {
        let g = &learned.groundings[s];
        let colour = Palette99::pick(k).mix(0.7);
        let points: Vec<(f64, f64)> = g.samples.outer_iter().map(|r| (r[cx], r[cy])).collect();
        let mean = |c: usize| g.samples.column(c).mean().unwrap_or(0.0);
        let label = format!(
            "{}: ({:.2}, {:.2}), {} samples",
            learned.model.symbols[s].name,
            mean(cx),
            mean(cy),
            g.samples.nrows()
        );
        chart
            .draw_series(points.iter().map(|&p| Circle::new(p, 3, colour.filled())))?
            .label(label)
            .legend(move |(a, b)| Circle::new((a + 8, b), 4, colour.filled()));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 13))
        .position(SeriesLabelPosition::UpperRight)
        .draw()?;
    root.present()
        .with_context(|| format!("writing {}", path.display()))?;
    Ok(true)
}

/// The factor [`cup_symbols`] draws: the first that holds both `cup.x` and `cup.y`, and the
/// columns of the two among its variables.
struct CupFactor {
    factor: usize,
    cx: usize,
    cy: usize,
}

impl CupFactor {
    /// The first factor of `learned` that holds both `cup.x` and `cup.y`; `None` when the
    /// state has no such variables or no factor holds both.
    fn find(learned: &Learned) -> Option<Self> {
        let names = learned.state_space.names();
        let find = |n: &str| names.iter().position(|v| v == n);
        let (x, y) = (find("cup.x")?, find("cup.y")?);
        let factor = learned
            .factors
            .iter()
            .position(|f| f.variables.contains(&x) && f.variables.contains(&y))?;
        let vars = &learned.factors[factor].variables;
        Some(Self {
            factor,
            cx: vars.iter().position(|&v| v == x).unwrap_or(0),
            cy: vars.iter().position(|&v| v == y).unwrap_or(0),
        })
    }
}

/// Writes the θ ranges of a task's parameterized skills (`theta-ranges.png` for the make-coffee
/// task): one panel per skill with a one-dimensional θ and a window in `windows`; in it, one row
/// per partition of the skill, its samples' θ as points (filled where the partition's main
/// effect happened) and the range its operators carry as a bar, over the skill's true window
/// shaded. Returns `false`, writing nothing, when no skill qualifies.
pub fn theta_ranges(
    learned: &Learned,
    data: &pamdp_core::Dataset,
    windows: &[(&str, [f64; 2])],
    path: &Path,
) -> Result<bool> {
    let skills: Vec<(usize, [f64; 2])> = windows
        .iter()
        .filter_map(|(name, w)| {
            let k = learned.skills.iter().position(|s| s.name == *name)?;
            (learned.skills[k].parameters.dim() == 1).then_some((k, *w))
        })
        .collect();
    if skills.is_empty() {
        return Ok(false);
    }
    let root = BitMapBackend::new(path, (1000, 300 * skills.len() as u32)).into_drawing_area();
    root.fill(&WHITE)?;
    let panels = root.split_evenly((skills.len(), 1));
    for (panel, &(k, window)) in panels.iter().zip(&skills) {
        let sd = data.skill_data(pamdp_core::SkillId(k as u32))?;
        draw_skill_ranges(panel, learned, k, &sd, window)?;
    }
    root.present()
        .with_context(|| format!("writing {}", path.display()))?;
    Ok(true)
}

/// A chart over f64 × f64 in a bitmap figure.
type Chart<'a, 'b> =
    ChartContext<'a, BitMapBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Draws skill `k`'s panel of [`theta_ranges`] into `panel`: its true θ `window` shaded and one
/// row per partition of the skill ([`draw_partition_row`]); `sd` is the skill's data.
fn draw_skill_ranges(
    panel: &Area<'_>,
    learned: &Learned,
    k: usize,
    sd: &pamdp_core::SkillData,
    window: [f64; 2],
) -> Result<()> {
    let skill = &learned.skills[k];
    let (ids, parts): (Vec<usize>, Vec<&parasym::pipeline::LearnedPartition>) = learned
        .partitions
        .iter()
        .enumerate()
        .filter(|(_, p)| p.partition.skill.index() == k)
        .unzip();
    let label = |y: &f64| {
        let row = y.round();
        if row >= 0.0 && (row as usize) < ids.len() {
            format!("partition {}", ids[row as usize])
        } else {
            String::new()
        }
    };
    let bounds = skill.parameters.bounds();
    let (lo, hi) = (bounds.lower()[0], bounds.upper()[0]);
    let rows = parts.len().max(1) as f64;
    let mut chart = ChartBuilder::on(panel)
        .caption(
            format!(
                "{}: trials' θ per partition, operator ranges (bars), true window [{}, {}] (shaded)",
                skill.name, window[0], window[1]
            ),
            ("sans-serif", 15),
        )
        .margin(8)
        .x_label_area_size(26)
        .y_label_area_size(80)
        .build_cartesian_2d(lo..hi, -0.6..rows - 0.4)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .y_labels(parts.len().max(1))
        .y_label_formatter(&label)
        .x_desc("θ")
        .label_style(("sans-serif", 11))
        .draw()?;
    chart.draw_series(std::iter::once(Rectangle::new(
        [(window[0], -0.6), (window[1], rows - 0.4)],
        GREEN.mix(0.15).filled(),
    )))?;
    for (row, p) in parts.iter().enumerate() {
        draw_partition_row(&mut chart, row, p, sd)?;
    }
    Ok(())
}

/// Draws partition `p` as row `row` of a [`theta_ranges`] panel: its samples' θ (from `sd`) as
/// points, filled where its main effect happened, and the range its operators carry as a bar.
fn draw_partition_row(
    chart: &mut Chart<'_, '_>,
    row: usize,
    p: &parasym::pipeline::LearnedPartition,
    sd: &pamdp_core::SkillData,
) -> Result<()> {
    let y = row as f64;
    let main = p
        .partition
        .outcomes
        .iter()
        .max_by(|a, b| a.probability.get().total_cmp(&b.probability.get()));
    let hit: std::collections::HashSet<usize> = main
        .map(|o| o.samples.iter().copied().collect())
        .unwrap_or_default();
    let colour = Palette99::pick(row);
    chart.draw_series(p.partition.samples.iter().map(|&i| {
        let style = if hit.contains(&i) {
            colour.filled()
        } else {
            colour.stroke_width(1)
        };
        Circle::new((sd.theta[[i, 0]], y + 0.15), 4, style)
    }))?;
    let r = &p.theta_range;
    chart.draw_series(std::iter::once(Rectangle::new(
        [(r.lower()[0], y - 0.25), (r.upper()[0], y - 0.1)],
        colour.mix(0.8).filled(),
    )))?;
    Ok(())
}
