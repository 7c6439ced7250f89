//! The plot frame: margins, data → pixel transform, ticks, grid, labels.

use super::{Anchor, Plot, PlotOptions, Shape, Stroke};

pub(crate) const INK: [u8; 3] = [40, 40, 40];
const GRID: [u8; 3] = [225, 225, 225];
const FRAME: [u8; 3] = [120, 120, 120];
pub(crate) const FONT: f64 = 13.0;

/// "Nice" tick positions covering `[lo, hi]`: multiples of a step 1, 2 or 5 × 10^k chosen so
/// there are at most `max_n` (≥ 2) ticks inside the range. Empty for an empty or non-finite
/// range.
pub fn nice_ticks(lo: f64, hi: f64, max_n: usize) -> Vec<f64> {
    if !(lo.is_finite() && hi.is_finite()) || hi <= lo {
        return Vec::new();
    }
    let raw = (hi - lo) / (max_n.max(2) - 1) as f64;
    let e = raw.log10().floor() as i32;
    let p = 10f64.powi(e);
    let m = [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .find(|m| m * p >= raw)
        .unwrap_or(10.0);
    let step = m * p;
    // k·m·10^e computed as (k·m) / 10^−e for e < 0, so 0.6 prints as 0.6
    let at = |k: i64| {
        if e < 0 {
            k as f64 * m / 10f64.powi(-e)
        } else {
            k as f64 * m * p
        }
    };
    let first = (lo / step - 1e-9).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    (first..=last).map(at).collect()
}

/// The plot area and its data ranges (`y` in log10 units when `log_y`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Frame {
    pub left: f64,
    pub top: f64,
    pub width: f64,
    pub height: f64,
    pub x: (f64, f64),
    pub y: (f64, f64),
    pub log_y: bool,
}

impl Frame {
    pub fn new(opts: &PlotOptions, x: (f64, f64), y: (f64, f64), log_y: bool) -> Frame {
        let top = if opts.title.is_some() { 36.0 } else { 22.0 };
        let (left, right, bottom) = (78.0, 20.0, 48.0);
        Frame {
            left,
            top,
            width: opts.width as f64 - left - right,
            height: opts.height as f64 - top - bottom,
            x,
            y,
            log_y,
        }
    }

    /// Pixel x of data x.
    pub fn px(&self, x: f64) -> f64 {
        self.left + (x - self.x.0) / (self.x.1 - self.x.0) * self.width
    }

    /// Pixel y of data y (already log10 for log plots).
    pub fn py(&self, y: f64) -> f64 {
        self.top + self.height - (y - self.y.0) / (self.y.1 - self.y.0) * self.height
    }

    pub fn bottom(&self) -> f64 {
        self.top + self.height
    }

    pub fn right(&self) -> f64 {
        self.left + self.width
    }

    /// Draws the area rectangle (with the transform in data attributes), grid lines and tick
    /// labels at `x_ticks` / `y_ticks` (data units, labelled by the given text), axis labels
    /// and the title.
    pub fn draw(
        &self,
        plot: &mut Plot,
        opts: &PlotOptions,
        labels: (&str, &str),
        x_ticks: &[(f64, String)],
        y_ticks: &[(f64, String)],
    ) {
        let area = Shape::Rect {
            r: (self.left, self.top, self.width, self.height),
            fill: None,
            stroke: Some(Stroke::solid(FRAME, 1.0)),
        };
        let e = plot.push("plot-area", area);
        e.data = vec![
            ("x-min", format!("{:?}", self.x.0)),
            ("x-max", format!("{:?}", self.x.1)),
            ("y-min", format!("{:?}", self.y.0)),
            ("y-max", format!("{:?}", self.y.1)),
            ("log-y", self.log_y.to_string()),
        ];
        for (x, label) in x_ticks {
            let px = self.px(*x);
            let grid = vec![(px, self.top), (px, self.bottom())];
            plot.push(
                "grid",
                Shape::Line {
                    pts: grid,
                    stroke: Stroke::solid(GRID, 1.0),
                },
            );
            let tick = vec![(px, self.bottom()), (px, self.bottom() + 5.0)];
            plot.push(
                "tick",
                Shape::Line {
                    pts: tick,
                    stroke: Stroke::solid(FRAME, 1.0),
                },
            );
            self.text(
                plot,
                "tick-label",
                (px, self.bottom() + 19.0),
                label,
                Anchor::Middle,
                false,
            );
        }
        for (y, label) in y_ticks {
            let py = self.py(*y);
            let grid = vec![(self.left, py), (self.right(), py)];
            plot.push(
                "grid",
                Shape::Line {
                    pts: grid,
                    stroke: Stroke::solid(GRID, 1.0),
                },
            );
            let tick = vec![(self.left - 5.0, py), (self.left, py)];
            plot.push(
                "tick",
                Shape::Line {
                    pts: tick,
                    stroke: Stroke::solid(FRAME, 1.0),
                },
            );
            self.text(
                plot,
                "tick-label",
                (self.left - 8.0, py + 5.0),
                label,
                Anchor::End,
                false,
            );
        }
        let xl = (self.left + self.width / 2.0, self.bottom() + 40.0);
        let x_label = opts.x_label.as_deref().unwrap_or(labels.0);
        self.text(plot, "axis-label", xl, x_label, Anchor::Middle, false);
        let yl = (17.0, self.top + self.height / 2.0);
        let y_label = opts.y_label.as_deref().unwrap_or(labels.1);
        self.text(plot, "axis-label", yl, y_label, Anchor::Middle, true);
        if let Some(t) = &opts.title {
            self.text(
                plot,
                "title",
                (opts.width as f64 / 2.0, 22.0),
                t,
                Anchor::Middle,
                false,
            );
        }
    }

    /// Pushes a text element.
    pub fn text(
        &self,
        plot: &mut Plot,
        class: &'static str,
        at: (f64, f64),
        text: &str,
        anchor: Anchor,
        vertical: bool,
    ) {
        plot.push(
            class,
            Shape::Text {
                at,
                text: text.to_string(),
                size: FONT,
                anchor,
                vertical,
                color: INK,
            },
        );
    }
}
