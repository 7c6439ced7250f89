//! Error against iteration on a log scale, with the fitting stages marked.

use super::axes::{nice_ticks, Frame, FONT};
use super::{join_exact, Anchor, Plot, PlotOptions, Shape, Stroke};
use crate::math::format::format_number;

const SERIES: [u8; 3] = [31, 90, 180];
const STAGE: [u8; 3] = [170, 90, 40];

/// Plots `series` of `(iteration, error)` with a log10 y axis and each of `stage_boundaries`
/// `(iteration, label)` as a dashed vertical line labelled at the top.
///
/// Errors that are not finite and positive cannot be shown on a log axis and are skipped. The
/// y axis spans whole decades around the data, ticked `1e{k}`. The curve is
/// `<polyline class="series">` with exact `data-iteration` / `data-error` attributes (the
/// shown points only); boundaries are `<polyline class="stage" data-iteration="…">` with
/// `<text class="stage-label">`; labels that would overlap step down a row.
pub fn convergence_plot(
    series: &[(usize, f64)],
    stage_boundaries: &[(usize, String)],
    opts: &PlotOptions,
) -> Plot {
    let shown: Vec<(usize, f64)> = series
        .iter()
        .copied()
        .filter(|(_, e)| e.is_finite() && *e > 0.0)
        .collect();
    let ((x0, x1), (y0, y1)) = ranges(&shown, stage_boundaries);
    let mut plot = Plot::new(opts.width, opts.height);
    let f = Frame::new(opts, (x0 as f64, x1 as f64), (y0, y1), true);
    let x_ticks: Vec<_> = nice_ticks(x0 as f64, x1 as f64, 8)
        .into_iter()
        .filter(|t| t.fract() == 0.0)
        .map(|t| (t, format_number(t)))
        .collect();
    let every = ((y1 - y0) / 8.0).ceil().max(1.0) as i64;
    let y_ticks: Vec<_> = (y0 as i64..=y1 as i64)
        .filter(|k| (k - y0 as i64) % every == 0)
        .map(|k| (k as f64, format!("1e{k}")))
        .collect();
    f.draw(&mut plot, opts, ("iteration", "error"), &x_ticks, &y_ticks);
    stages(&mut plot, &f, stage_boundaries);
    if !shown.is_empty() {
        let pts = shown
            .iter()
            .map(|&(i, e)| (f.px(i as f64), f.py(e.log10())))
            .collect();
        let e = plot.push(
            "series",
            Shape::Line {
                pts,
                stroke: Stroke::solid(SERIES, 2.0),
            },
        );
        e.data = vec![
            ("iteration", join_exact(shown.iter().map(|p| p.0 as f64))),
            ("error", join_exact(shown.iter().map(|p| p.1))),
        ];
    } else {
        let at = (f.left + f.width / 2.0, f.top + f.height / 2.0);
        f.text(
            &mut plot,
            "no-data",
            at,
            "no positive errors to show",
            Anchor::Middle,
            false,
        );
    }
    plot
}

/// Iteration range covering data and boundaries (at least 1 wide) and the whole-decade log10
/// range of the shown errors (at least one decade; 1e-3..1e0 without data), with 0.3 decade
/// of headroom above the data when there are stage labels.
fn ranges(
    shown: &[(usize, f64)],
    stage_boundaries: &[(usize, String)],
) -> ((usize, usize), (f64, f64)) {
    let iters = shown
        .iter()
        .map(|p| p.0)
        .chain(stage_boundaries.iter().map(|s| s.0));
    let (mut x0, mut x1) = iters.fold((usize::MAX, 0), |(lo, hi), i| (lo.min(i), hi.max(i)));
    if x0 > x1 {
        (x0, x1) = (0, 1);
    } else if x0 == x1 {
        x1 = x0 + 1;
    }
    let logs = shown.iter().map(|p| p.1.log10());
    let lo = logs.clone().fold(f64::INFINITY, f64::min);
    let hi = logs.fold(f64::NEG_INFINITY, f64::max);
    // with stage labels, keep a third of a decade above the data for them
    let headroom = if stage_boundaries.is_empty() {
        0.0
    } else {
        0.3
    };
    let (y0, mut y1) = if lo <= hi {
        (lo.floor(), (hi + headroom).ceil())
    } else {
        (-3.0, 0.0)
    };
    if y1 <= y0 {
        y1 = y0 + 1.0;
    }
    ((x0, x1), (y0, y1))
}

fn stages(plot: &mut Plot, f: &Frame, stage_boundaries: &[(usize, String)]) {
    let mut row_end: Vec<f64> = Vec::new(); // right end of the last label in each row
    for (iter, label) in stage_boundaries {
        let x = f.px(*iter as f64);
        let pts = vec![(x, f.top), (x, f.bottom())];
        let e = plot.push(
            "stage",
            Shape::Line {
                pts,
                stroke: Stroke::dashed(STAGE, 1.3, 6.0, 4.0),
            },
        );
        e.data = vec![("iteration", iter.to_string()), ("label", label.clone())];
        let w = label.chars().count() as f64 * 12.0;
        let row = row_end
            .iter()
            .position(|&end| end + 6.0 < x)
            .unwrap_or(row_end.len());
        if row == row_end.len() {
            row_end.push(0.0);
        }
        row_end[row] = x + 4.0 + w;
        let at = (x + 4.0, f.top + FONT + 4.0 + row as f64 * (FONT + 5.0));
        plot.push(
            "stage-label",
            Shape::Text {
                at,
                text: label.clone(),
                size: FONT,
                anchor: Anchor::Start,
                vertical: false,
                color: STAGE,
            },
        );
    }
}
