//! A picture of one catapult shot, like the paper's Figure 4: walls and obstacles before (faint)
//! and after (solid), the ball's path, and θ in the caption.
//!
//! `cargo run -p domains --example catapult_picture -- --theta 0.4 --out shot.png`
//!
//! `--first 0.3 --first 0.4` fires earlier shots first, so the picture shows a later shot of an
//! episode. The caption is drawn with a system font when one is found; without fonts it is
//! drawn from line segments, so the picture never depends on the machine's fonts.
use std::path::PathBuf;

use clap::Parser;
use domains::catapult::{BodyPose, Catapult, CatapultParams, Scene};
use plotters::prelude::*;

#[derive(Parser, Debug)]
struct Args {
    /// Firing angle θ of the pictured shot, in [0, 1.57].
    #[arg(long)]
    theta: f64,
    /// Output PNG file.
    #[arg(long, default_value = "shot.png")]
    out: PathBuf,
    /// Angles of earlier shots of the episode, fired first (repeatable).
    #[arg(long)]
    first: Vec<f64>,
    /// Draw the caption from line segments even when a font is available.
    #[arg(long)]
    no_font: bool,
    /// Wall 1's start x (default: the canonical 4.0).
    #[arg(long)]
    wall1_x: Option<f64>,
}

const X_RANGE: (f64, f64) = (-1.0, 17.0);
const Y_RANGE: (f64, f64) = (-0.5, 8.5);
const WOOD: RGBColor = RGBColor(150, 100, 50);
const STONE: RGBColor = RGBColor(90, 90, 110);
const BALL: RGBColor = RGBColor(200, 30, 30);

fn main() -> anyhow::Result<()> {
    let args = Args::parse();
    let params = CatapultParams::default();
    let mut env = Catapult::new(params.clone())?;
    if let Some(x) = args.wall1_x {
        env.reset_canonical(x);
    }
    for theta in &args.first {
        env.shoot(*theta)?;
    }
    let trace = env.shoot_traced(args.theta)?;
    let caption = format!("shootAtAngle(θ = {:.3})", args.theta);
    let used_font = draw(&args.out, &params, &trace, &caption, !args.no_font)?;
    println!(
        "wrote {} (caption {})",
        args.out.display(),
        if used_font {
            "in a system font"
        } else {
            "drawn from line segments"
        }
    );
    Ok(())
}

type Chart<'a> = ChartContext<
    'a,
    BitMapBackend<'a>,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

fn draw(
    out: &std::path::Path,
    p: &CatapultParams,
    trace: &domains::catapult::ShotTrace,
    caption: &str,
    try_font: bool,
) -> anyhow::Result<bool> {
    let root = BitMapBackend::new(out, (1200, 660)).into_drawing_area();
    root.fill(&WHITE)?;
    let (title, plot) = root.split_vertically(60);
    let mut chart = ChartBuilder::on(&plot)
        .margin(10)
        .build_cartesian_2d(X_RANGE.0..X_RANGE.1, Y_RANGE.0..Y_RANGE.1)?;
    chart.draw_series(std::iter::once(Rectangle::new(
        [(X_RANGE.0, Y_RANGE.0), (X_RANGE.1, 0.0)],
        RGBColor(120, 170, 90).filled(),
    )))?;
    chart.draw_series(std::iter::once(Rectangle::new(
        [(-0.3, 0.0), (0.3, p.launch_height)],
        BLACK.filled(),
    )))?;
    draw_scene(&mut chart, p, &trace.before, 0.2)?;
    draw_scene(&mut chart, p, &trace.after, 1.0)?;
    chart.draw_series(LineSeries::new(
        trace.ball.iter().map(|c| (c[0], c[1])),
        BALL.stroke_width(2),
    ))?;
    if let Some(last) = trace.ball.last() {
        chart.draw_series(std::iter::once(Circle::new(
            (last[0], last[1]),
            (p.ball_radius * 66.0) as i32,
            BALL.filled(),
        )))?;
    }
    let style = ("sans-serif", 36).into_font().color(&BLACK);
    let used_font = try_font && title.draw_text(caption, &style, (20, 12)).is_ok();
    if !used_font {
        segment_caption(&title, caption)?;
    }
    root.present()?;
    Ok(used_font)
}

fn draw_scene(
    chart: &mut Chart<'_>,
    p: &CatapultParams,
    scene: &Scene,
    alpha: f64,
) -> anyhow::Result<()> {
    let boxes = scene
        .walls
        .iter()
        .map(|w| (w, p.wall_width, p.wall_height, WOOD))
        .chain(
            scene
                .obstacles
                .iter()
                .map(|o| (o, p.obstacle_width, p.obstacle_height, STONE)),
        );
    for (pose, w, h, colour) in boxes {
        let pts: Vec<(f64, f64)> = BodyPose::corners(pose, w, h)
            .iter()
            .map(|c| (c[0], c[1]))
            .collect();
        chart.draw_series(std::iter::once(Polygon::new(
            pts.clone(),
            colour.mix(alpha).filled(),
        )))?;
        let mut outline = pts;
        outline.push(outline[0]);
        chart.draw_series(std::iter::once(PathElement::new(outline, BLACK.mix(alpha))))?;
    }
    Ok(())
}

/// A line segment between two grid points.
type Segment = ((i32, i32), (i32, i32));

/// Segments of a character on a 2 × 4 cell grid (x right, y down), for the font-free caption.
fn glyph(c: char) -> &'static [Segment] {
    const TOP: Segment = ((0, 0), (2, 0));
    const MID: Segment = ((0, 2), (2, 2));
    const BOT: Segment = ((0, 4), (2, 4));
    const UL: Segment = ((0, 0), (0, 2));
    const UR: Segment = ((2, 0), (2, 2));
    const LL: Segment = ((0, 2), (0, 4));
    const LR: Segment = ((2, 2), (2, 4));
    match c {
        '0' => &[TOP, BOT, UL, UR, LL, LR],
        '1' => &[UR, LR],
        '2' => &[TOP, UR, MID, LL, BOT],
        '3' => &[TOP, UR, MID, LR, BOT],
        '4' => &[UL, UR, MID, LR],
        '5' => &[TOP, UL, MID, LR, BOT],
        '6' => &[TOP, UL, MID, LL, LR, BOT],
        '7' => &[TOP, UR, LR],
        '8' => &[TOP, MID, BOT, UL, UR, LL, LR],
        '9' => &[TOP, MID, BOT, UL, UR, LR],
        '.' => &[((1, 4), (1, 4))],
        '=' => &[((0, 1), (2, 1)), ((0, 3), (2, 3))],
        // θ: a box with a bar.
        'θ' => &[TOP, BOT, UL, UR, LL, LR, MID],
        _ => &[],
    }
}

/// Draws "θ = 0.400" from line segments (the digits and θ of the caption only).
fn segment_caption(
    area: &DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>,
    caption: &str,
) -> anyhow::Result<()> {
    let start = caption.find('θ').unwrap_or(0);
    let text: String = caption[start..]
        .chars()
        .filter(|c| !glyph(*c).is_empty())
        .collect();
    let (unit, x0, y0) = (7, 20, 10);
    for (i, c) in text.chars().enumerate() {
        let ox = x0 + i as i32 * 4 * unit;
        for &((ax, ay), (bx, by)) in glyph(c) {
            let a = (ox + ax * unit, y0 + ay * unit);
            let b = (ox + bx * unit, y0 + by * unit);
            if a == b {
                area.draw(&Circle::new(a, 2, BLACK.filled()))?;
            } else {
                area.draw(&PathElement::new(vec![a, b], BLACK.stroke_width(3)))?;
            }
        }
    }
    Ok(())
}
