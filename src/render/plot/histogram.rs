//! A histogram, e.g. of residual distances.

use super::axes::{nice_ticks, Frame};
use super::{Anchor, Plot, PlotOptions, Shape, Stroke};
use crate::math::format::format_number;

const BAR: [u8; 3] = [90, 140, 200];

/// Plots a histogram of the finite `values` in `bins` (≥ 1; 0 is taken as 1) equal-width bins
/// from their minimum to their maximum (±0.5 around a single value), x labelled `x_label`
/// (put the unit in it), y "count".
///
/// Each bin is a `<rect class="bar" data-lo="…" data-hi="…" data-count="…">` (bin edges in
/// value units; the last bin includes its upper edge). Non-finite values are not counted.
pub fn histogram_plot(values: &[f64], bins: usize, x_label: &str, opts: &PlotOptions) -> Plot {
    let bins = bins.max(1);
    let finite: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
    let lo = finite.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = finite.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let (lo, hi) = if lo > hi {
        (0.0, 1.0)
    } else if lo == hi {
        (lo - 0.5, hi + 0.5)
    } else {
        (lo, hi)
    };
    let width = (hi - lo) / bins as f64;
    let mut counts = vec![0usize; bins];
    for v in &finite {
        let k = (((v - lo) / width).floor() as usize).min(bins - 1);
        counts[k] += 1;
    }
    let top = counts.iter().copied().max().unwrap_or(0).max(1) as f64 * 1.08;
    let mut plot = Plot::new(opts.width, opts.height);
    let f = Frame::new(opts, (lo, hi), (0.0, top), false);
    let x_ticks: Vec<_> = nice_ticks(lo, hi, 7)
        .into_iter()
        .map(|t| (t, format_number(t)))
        .collect();
    let y_ticks: Vec<_> = nice_ticks(0.0, top, 6)
        .into_iter()
        .filter(|t| t.fract() == 0.0)
        .map(|t| (t, format_number(t)))
        .collect();
    f.draw(&mut plot, opts, (x_label, "count"), &x_ticks, &y_ticks);
    for (k, &c) in counts.iter().enumerate() {
        let (b0, b1) = (lo + k as f64 * width, lo + (k + 1) as f64 * width);
        let (x0, x1) = (f.px(b0), f.px(b1));
        let y = f.py(c as f64);
        let r = (x0, y, x1 - x0, f.bottom() - y);
        let stroke = (bins <= 100).then_some(Stroke::solid([255; 3], 0.8));
        let e = plot.push(
            "bar",
            Shape::Rect {
                r,
                fill: Some(BAR),
                stroke,
            },
        );
        e.data = vec![
            ("lo", format!("{b0:?}")),
            ("hi", format!("{b1:?}")),
            ("count", c.to_string()),
        ];
    }
    if finite.is_empty() {
        let at = (f.left + f.width / 2.0, f.top + f.height / 2.0);
        f.text(
            &mut plot,
            "no-data",
            at,
            "no finite values",
            Anchor::Middle,
            false,
        );
    }
    plot
}
