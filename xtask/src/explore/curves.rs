//! Learning curves of `cargo xtask explore`: measured success against transitions, exploration
//! beside random collection, one PNG per family.

use std::path::Path;

use anyhow::{Context, Result};
use plotters::prelude::*;

use super::{Options, Row, families};

/// One world's measurements as (transitions spent, measured success) points in order; a round
/// or size without a plan counts 0.
fn explore_points(r: &Row) -> Vec<(f64, f64)> {
    let mut before = 0usize;
    let mut pts = Vec::new();
    for round in &r.rounds {
        if let Some(m) = round.measured_success {
            pts.push(((before + round.measured_transitions) as f64, m));
        }
        before = round.transitions;
    }
    pts
}

fn random_points(r: &Row) -> Vec<(f64, f64)> {
    r.random_measured
        .iter()
        .map(|&(n, m)| (n as f64, m.unwrap_or(0.0)))
        .collect()
}

/// The step function through `pts` at `x`: the last point at or before `x` (0 before the
/// first), carried on after the last, where the run stopped.
fn at(pts: &[(f64, f64)], x: f64) -> f64 {
    pts.iter()
        .take_while(|p| p.0 <= x)
        .last()
        .map_or(0.0, |p| p.1)
}

/// The `q`-quantile of `v` (sorted in place), by linear interpolation.
fn quantile(v: &mut [f64], q: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    let pos = q * (v.len() - 1) as f64;
    let (lo, hi) = (pos.floor() as usize, pos.ceil() as usize);
    v[lo] + (v[hi] - v[lo]) * (pos - lo as f64)
}

/// Writes `curves-FAMILY.png` into `out` per family of `rows`: each world's curve thin, the
/// median over worlds bold with the band between the quartiles, for both strategies.
pub fn write(o: &Options, rows: &[Row], out: &Path) -> Result<()> {
    for family in families(rows) {
        let fam: Vec<&Row> = rows.iter().filter(|r| r.family == family).collect();
        let path = out.join(format!("curves-{family}.png"));
        draw(o, family, &fam, &path).with_context(|| format!("writing {}", path.display()))?;
    }
    Ok(())
}

fn draw(o: &Options, family: &str, rows: &[&Row], path: &Path) -> Result<()> {
    let root = BitMapBackend::new(path, (900, 560)).into_drawing_area();
    root.fill(&WHITE)?;
    let xmax = o.budget as f64 * 1.05;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!(
                "{family}: measured success against transitions ({} worlds)",
                rows.len()
            ),
            ("sans-serif", 20),
        )
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(50)
        .build_cartesian_2d(0f64..xmax, 0f64..1.02)?;
    chart
        .configure_mesh()
        .x_label_formatter(&|x| format!("{x:.0}"))
        .light_line_style(WHITE)
        .x_desc("transitions (exploration: every executed one, its measuring runs included)")
        .y_desc("measured success")
        .draw()?;
    let blue = RGBColor(30, 90, 200);
    let orange = RGBColor(230, 120, 20);
    let xs: Vec<f64> = (0..=200).map(|i| xmax * i as f64 / 200.0).collect();
    for (name, colour, points) in [
        (
            "exploration",
            blue,
            rows.iter().map(|r| explore_points(r)).collect::<Vec<_>>(),
        ),
        (
            "random collection",
            orange,
            rows.iter().map(|r| random_points(r)).collect::<Vec<_>>(),
        ),
    ] {
        for pts in &points {
            let steps: Vec<(f64, f64)> = xs.iter().map(|&x| (x, at(pts, x))).collect();
            chart.draw_series(LineSeries::new(steps, colour.mix(0.25)))?;
        }
        let band: Vec<[f64; 3]> = xs
            .iter()
            .map(|&x| {
                let mut v: Vec<f64> = points.iter().map(|p| at(p, x)).collect();
                [
                    quantile(&mut v, 0.25),
                    quantile(&mut v, 0.5),
                    quantile(&mut v, 0.75),
                ]
            })
            .collect();
        let outline: Vec<(f64, f64)> = xs
            .iter()
            .zip(&band)
            .map(|(&x, b)| (x, b[2]))
            .chain(xs.iter().zip(&band).rev().map(|(&x, b)| (x, b[0])))
            .collect();
        chart.draw_series(std::iter::once(Polygon::new(
            outline,
            colour.mix(0.15).filled(),
        )))?;
        chart
            .draw_series(LineSeries::new(
                xs.iter().zip(&band).map(|(&x, b)| (x, b[1])),
                colour.stroke_width(3),
            ))?
            .label(format!("{name}: median, quartiles shaded"))
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], colour.stroke_width(3)));
    }
    chart
        .draw_series(LineSeries::new(
            [(0.0, o.target), (xmax, o.target)],
            BLACK.mix(0.5),
        ))?
        .label(format!("target {}", o.target))
        .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], BLACK.mix(0.5)));
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::LowerRight)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()?;
    root.present()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_step_function_holds_each_measurement_until_the_next() {
        let pts = [(100.0, 0.2), (300.0, 0.9)];
        assert_eq!(at(&pts, 50.0), 0.0);
        assert_eq!(at(&pts, 100.0), 0.2);
        assert_eq!(at(&pts, 299.0), 0.2);
        assert_eq!(at(&pts, 1e9), 0.9);
        let mut v = [4.0, 1.0, 3.0, 2.0];
        assert_eq!(quantile(&mut v, 0.5), 2.5);
        assert_eq!(quantile(&mut v, 0.0), 1.0);
        assert_eq!(quantile(&mut v, 1.0), 4.0);
    }
}
