//! Plots of α(u), convergence and residuals, as SVG text and as PNG.
//!
//! A [`Plot`] is a display list in pixel coordinates (origin top left, y down), written out
//! either as hand-made SVG ([`Plot::to_svg`]) or rasterized with tiny-skia and the built-in
//! bitmap font ([`Plot::to_png`]), so both show the same picture. Hand-written SVG rather than
//! plotters' svg_backend: no dependency, and we control every element's `class` and `data-*`
//! attributes, which is what makes the SVG machine-checkable.
//!
//! # Reading data back from the SVG
//! The plot area is a `<rect class="plot-area">` with attributes `x y width height` (pixels)
//! and `data-x-min data-x-max data-y-min data-y-max data-log-y`. A datum `(x, y)` sits at
//!
//! ```text
//! x_svg = x + (x_d − x_min) / (x_max − x_min) · width
//! y_svg = y + height − (Y(y_d) − y_min) / (y_max − y_min) · height,   Y = log10 if data-log-y="true"
//! ```
//!
//! (for log plots `data-y-min`/`data-y-max` are already log10 values). Data-bearing elements
//! also carry their exact data values in `data-*` attributes, documented on each plot function.

mod alpha;
mod axes;
mod convergence;
mod histogram;
mod raster;
mod svg;

pub(crate) use svg::escape;

pub use alpha::alpha_plot;
pub use axes::nice_ticks;
pub use convergence::convergence_plot;
pub use histogram::histogram_plot;

use super::image::Image;
use super::options::{check, OptionError};

/// Size and title of a plot.
#[non_exhaustive]
#[derive(Debug, Clone, PartialEq)]
pub struct PlotOptions {
    /// Width in pixels, 200 ..= 4096. Default value: 640.
    pub width: u32,
    /// Height in pixels, 150 ..= 4096. Default value: 400.
    pub height: u32,
    /// Title above the plot area, or none. Default value: None.
    pub title: Option<String>,
    /// Text under the x axis instead of the plot's own (e.g. "u (rad)"). Default value: None.
    pub x_label: Option<String>,
    /// Text beside the y axis instead of the plot's own (e.g. "error"). Default value: None.
    pub y_label: Option<String>,
}

impl PlotOptions {
    /// The defaults listed on each field.
    pub const DEFAULT: PlotOptions = PlotOptions {
        width: 640,
        height: 400,
        title: None,
        x_label: None,
        y_label: None,
    };

    /// Sets the size in pixels (width 200 ..= 4096, height 150 ..= 4096).
    pub fn with_size(mut self, width: u32, height: u32) -> Result<Self, OptionError> {
        check(
            (200..=4096).contains(&width),
            "width",
            width,
            "200 ..= 4096",
        )?;
        check(
            (150..=4096).contains(&height),
            "height",
            height,
            "150 ..= 4096",
        )?;
        self.width = width;
        self.height = height;
        Ok(self)
    }

    /// Sets the title.
    pub fn with_title(mut self, title: impl Into<String>) -> Self {
        self.title = Some(title.into());
        self
    }

    /// Sets the axis labels, replacing the plot's own (`None` keeps it).
    pub fn with_axis_labels(mut self, x: Option<&str>, y: Option<&str>) -> Self {
        self.x_label = x.map(str::to_string);
        self.y_label = y.map(str::to_string);
        self
    }
}

impl Default for PlotOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// Horizontal placement of a text relative to its anchor point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Anchor {
    Start,
    Middle,
    End,
}

/// How a line is stroked.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Stroke {
    pub color: [u8; 3],
    pub width: f64,
    /// Dash and gap lengths in pixels, or solid.
    pub dash: Option<(f64, f64)>,
}

impl Stroke {
    pub const fn solid(color: [u8; 3], width: f64) -> Stroke {
        Stroke {
            color,
            width,
            dash: None,
        }
    }
    pub const fn dashed(color: [u8; 3], width: f64, dash: f64, gap: f64) -> Stroke {
        Stroke {
            color,
            width,
            dash: Some((dash, gap)),
        }
    }
}

/// One drawing element; `class` and `data` become SVG attributes.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Shape {
    /// An open polyline.
    Line {
        pts: Vec<(f64, f64)>,
        stroke: Stroke,
    },
    /// A closed polygon, filled and optionally outlined.
    Polygon {
        pts: Vec<(f64, f64)>,
        fill: [u8; 3],
        stroke: Option<Stroke>,
    },
    /// An axis-aligned rectangle `(x, y, w, h)`, filled (or not) and optionally outlined.
    Rect {
        r: (f64, f64, f64, f64),
        fill: Option<[u8; 3]>,
        stroke: Option<Stroke>,
    },
    /// A circle `(cx, cy, radius)`.
    Circle {
        c: (f64, f64, f64),
        fill: [u8; 3],
        stroke: Option<Stroke>,
    },
    /// Text with its baseline anchor; `vertical` rotates it −90° about the anchor.
    Text {
        at: (f64, f64),
        text: String,
        size: f64,
        anchor: Anchor,
        vertical: bool,
        color: [u8; 3],
    },
}

#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Element {
    pub shape: Shape,
    pub class: &'static str,
    pub data: Vec<(&'static str, String)>,
}

/// A finished plot: a display list of a given pixel size, for [`Plot::to_svg`] and
/// [`Plot::to_png`].
#[derive(Debug, Clone, PartialEq)]
pub struct Plot {
    width: u32,
    height: u32,
    elements: Vec<Element>,
}

impl Plot {
    pub(crate) fn new(width: u32, height: u32) -> Plot {
        Plot {
            width,
            height,
            elements: Vec::new(),
        }
    }

    pub(crate) fn push(&mut self, class: &'static str, shape: Shape) -> &mut Element {
        self.elements.push(Element {
            shape,
            class,
            data: Vec::new(),
        });
        self.elements.last_mut().expect("just pushed")
    }

    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// The plot as a standalone SVG document (UTF-8, no external references), `width` ×
    /// `height` user units = pixels. See the module docs for reading data back.
    pub fn to_svg(&self) -> String {
        svg::write(self)
    }

    /// The plot rasterized to an RGB image of `width × height` pixels on white.
    pub fn to_image(&self) -> Image {
        raster::draw(self)
    }

    /// The plot as an 8-bit RGB PNG (same picture as the SVG, bitmap font for text).
    pub fn to_png(&self) -> Vec<u8> {
        self.to_image().to_png()
    }
}

/// `plots` as one SVG document, one above the other, `gap` pixels apart, left-aligned: each
/// plot's own document nested at its place (an SVG reader sees the same elements and
/// classes as in [`Plot::to_svg`]). The width is the widest plot's. One plot is its own
/// document, [`Plot::to_svg`].
pub fn stack_svg(plots: &[Plot], gap: u32) -> String {
    if let [one] = plots {
        return one.to_svg();
    }
    let w = plots.iter().map(|p| p.width).max().unwrap_or(1);
    let h = plots.iter().map(|p| p.height).sum::<u32>() + gap * (plots.len().max(1) as u32 - 1);
    let mut out = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\">\n\
         <rect class=\"background\" x=\"0\" y=\"0\" width=\"{w}\" height=\"{h}\" fill=\"#ffffff\"/>\n"
    );
    let mut y = 0;
    for p in plots {
        // A nested <svg> takes x and y; its own xmlns is redundant there but harmless.
        let doc = p.to_svg();
        out += &doc.replacen("<svg ", &format!("<svg x=\"0\" y=\"{y}\" "), 1);
        y += p.height + gap;
    }
    out.push_str("</svg>\n");
    out
}

/// Joins numbers with spaces using Rust's shortest round-trip formatting.
pub(crate) fn join_exact(v: impl Iterator<Item = f64>) -> String {
    v.map(|x| format!("{x:?}")).collect::<Vec<_>>().join(" ")
}
