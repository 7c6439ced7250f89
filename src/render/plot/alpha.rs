//! The blending function α(u) with its knots and control values.

use std::f64::consts::FRAC_PI_2;

use super::axes::{nice_ticks, Frame};
use super::{join_exact, Plot, PlotOptions, Shape, Stroke};
use crate::math::format::format_number;

const CURVE: [u8; 3] = [31, 90, 180];
const KNOT: [u8; 3] = [200, 60, 40];
const CONTROL: [u8; 3] = [20, 140, 70];
const Y_MIN: f64 = -0.16;
const Y_MAX: f64 = 1.05;
/// Vertical distance between stacked coincident knot markers, pixels.
const KNOT_STACK_PX: f64 = 8.0;

/// Plots α(u) over u ∈ [−π/2, π/2] (the blending axis from pole to pole, radians).
///
/// * `curve`: samples `(u, α(u))`, drawn as `<polyline class="alpha-curve">` whose
///   `data-u` / `data-alpha` attributes hold the exact samples (space-separated, in order).
/// * `knots`: knot positions in radians, all of them including repeated end knots; each is a
///   `<polygon class="knot" data-u="…">` triangle just below α = 0, pointing at the axis;
///   coincident knots (closer than 1e-9 rad) are stacked downwards, 8 px apart, so a knot of
///   multiplicity m shows m markers. A dotted guide (`class="knot-line"`) marks each knot.
/// * `controls`: `(Greville abscissa, control value)` pairs, each a
///   `<circle class="control" data-u="…" data-alpha="…">`, joined by a dashed control polygon
///   (`class="control-polygon"`).
///
/// The y axis spans [−0.16, 1.05] so the knot markers have room below α = 0; dashed lines
/// (`class="bound"`) mark α = 0 and α = 1. Axis labels are "u (rad)" and "α(u)". Data-to-pixel
/// transform: see the [module docs](super). Pairs or knots with a non-finite number are left
/// out (of the drawing and of the data attributes).
pub fn alpha_plot(
    curve: &[(f64, f64)],
    knots: &[f64],
    controls: &[(f64, f64)],
    opts: &PlotOptions,
) -> Plot {
    let finite = |p: &(f64, f64)| p.0.is_finite() && p.1.is_finite();
    let curve: Vec<(f64, f64)> = curve.iter().copied().filter(finite).collect();
    let controls: Vec<(f64, f64)> = controls.iter().copied().filter(finite).collect();
    let knots: Vec<f64> = knots.iter().copied().filter(|k| k.is_finite()).collect();
    let mut plot = Plot::new(opts.width, opts.height);
    let f = Frame::new(opts, (-FRAC_PI_2, FRAC_PI_2), (Y_MIN, Y_MAX), false);
    // every half radian, or every radian when the area is too narrow for seven labels
    let all = [-1.5, -1.0, -0.5, 0.0, 0.5, 1.0, 1.5];
    let narrow = [-1.0, 0.0, 1.0];
    let x_ticks: Vec<_> = if f.width >= 330.0 {
        &all[..]
    } else {
        &narrow[..]
    }
    .iter()
    .map(|&u| (u, format_number(u)))
    .collect();
    let y_ticks: Vec<_> = nice_ticks(0.0, 1.0, 6)
        .into_iter()
        .map(|a| (a, format_number(a)))
        .collect();
    f.draw(&mut plot, opts, ("u (rad)", "α(u)"), &x_ticks, &y_ticks);
    for a in [0.0, 1.0] {
        let pts = vec![(f.left, f.py(a)), (f.right(), f.py(a))];
        plot.push(
            "bound",
            Shape::Line {
                pts,
                stroke: Stroke::dashed([150; 3], 1.0, 5.0, 3.0),
            },
        );
    }
    knot_markers(&mut plot, &f, &knots);
    if !controls.is_empty() {
        let pts = controls.iter().map(|&(u, a)| (f.px(u), f.py(a))).collect();
        let stroke = Stroke::dashed(CONTROL, 1.2, 6.0, 4.0);
        plot.push("control-polygon", Shape::Line { pts, stroke });
    }
    if !curve.is_empty() {
        let pts = curve.iter().map(|&(u, a)| (f.px(u), f.py(a))).collect();
        let e = plot.push(
            "alpha-curve",
            Shape::Line {
                pts,
                stroke: Stroke::solid(CURVE, 2.2),
            },
        );
        e.data = vec![
            ("u", join_exact(curve.iter().map(|p| p.0))),
            ("alpha", join_exact(curve.iter().map(|p| p.1))),
        ];
    }
    for &(u, a) in &controls {
        let c = (f.px(u), f.py(a), 4.5);
        let stroke = Some(Stroke::solid([255; 3], 1.2));
        let e = plot.push(
            "control",
            Shape::Circle {
                c,
                fill: CONTROL,
                stroke,
            },
        );
        e.data = vec![("u", format!("{u:?}")), ("alpha", format!("{a:?}"))];
    }
    plot
}

fn knot_markers(plot: &mut Plot, f: &Frame, knots: &[f64]) {
    let mut sorted: Vec<(usize, f64)> = knots.iter().copied().enumerate().collect();
    sorted.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
    let mut prev: Option<f64> = None;
    let mut level = 0;
    for &(_, u) in &sorted {
        if prev.is_some_and(|p| (u - p).abs() < 1e-9) {
            level += 1;
        } else {
            level = 0;
            let pts = vec![(f.px(u), f.top), (f.px(u), f.py(0.0))];
            let stroke = Stroke::dashed([205, 160, 150], 1.0, 2.0, 3.0);
            plot.push("knot-line", Shape::Line { pts, stroke });
        }
        prev = Some(u);
        let (x, y) = (f.px(u), f.py(0.0) + 2.0 + level as f64 * KNOT_STACK_PX);
        let pts = vec![(x, y), (x - 4.5, y + 7.0), (x + 4.5, y + 7.0)];
        let e = plot.push(
            "knot",
            Shape::Polygon {
                pts,
                fill: KNOT,
                stroke: None,
            },
        );
        e.data = vec![
            ("u", format!("{u:?}")),
            ("multiplicity-index", level.to_string()),
        ];
    }
}
