//! A self-contained HTML report of a fit: summary, parameter table, figures, notes.
//!
//! [`write_report`] writes one file, `DIR/index.html`, with inline CSS and every figure
//! embedded as a `data:` URI (PNG as `image/png`, SVG as `image/svg+xml`, both base64), so the
//! file can be moved, mailed or archived alone and opens without any network access. A
//! Content-Security-Policy meta tag forbids the page from loading anything but inline styles,
//! inline script and `data:` images. A small inline script sets
//! `document.body.dataset.imagesOk` (`data-images-ok`) to `"true"` after `load` when every
//! `<img>` decoded (`complete && naturalWidth > 0`), otherwise `"false"`; before `load` it
//! is `"pending"`.
//!
//! ```
//! use blendfit::report::{write_report, Figure, FigureKind, Report};
//!
//! let dir = std::env::temp_dir().join(format!("blendfit-doc-report-{}", std::process::id()));
//! let report = Report {
//!     title: "Fit".into(),
//!     summary: vec![("RMS distance".into(), "0.002 m".into())],
//!     figures: vec![Figure { caption: "nothing much".into(), kind: FigureKind::Svg(
//!         "<svg xmlns='http://www.w3.org/2000/svg' width='10' height='10'/>".into()) }],
//!     ..Report::default()
//! };
//! let index = write_report(&dir, &report, true)?;
//! assert!(std::fs::read_to_string(&index)?.contains("data:image/svg+xml;base64,"));
//! # std::fs::remove_dir_all(&dir)?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#![warn(missing_docs)]

mod base64;
mod html;

use crate::io::IoError;
use std::path::{Path, PathBuf};

pub use html::render_html;

mod fit;
pub mod object;
pub use fit::{
    alpha_plot_of, fit_report, genus_frames, model_at, model_from_record, point_distances,
    point_distances_to_parts, point_radius_for, sequence_image, stage_ends,
};

/// Everything a report shows, in order: title, summary table, parameter table, further tables,
/// figures, notes.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Report {
    /// Page title and top heading.
    pub title: String,
    /// `(name, value with unit)` rows, e.g. `("RMS distance", "0.0021 m")`, shown as given.
    pub summary: Vec<(String, String)>,
    /// Fitted parameters.
    pub parameters: Vec<ParamRow>,
    /// Further tables (e.g. the schedule's stages, or an index of reports), after the
    /// parameters.
    pub tables: Vec<Table>,
    /// Figures, shown in order with their captions.
    pub figures: Vec<Figure>,
    /// Free-text notes (plain text, escaped), shown as a list at the end.
    pub notes: Vec<String>,
}

/// One fitted parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamRow {
    /// Parameter name as in the model (e.g. `a1`, `eps1`, `controls[2]`).
    pub name: String,
    /// Fitted value, in `unit`; shown with 6 significant digits.
    pub value: f64,
    /// One-sigma standard error in `unit`, if known; shown as `± …` or `—`.
    pub std_error: Option<f64>,
    /// The data do not determine the value
    /// ([`Determination::is_undetermined`](crate::fit::Determination::is_undetermined)):
    /// shown as `undetermined` instead of the standard error.
    pub undetermined: bool,
    /// Unit text (e.g. `m`, `rad`, or empty for dimensionless).
    pub unit: String,
}

/// A table with a heading: header cells, then rows of plain-text cells (escaped).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Table {
    /// Heading shown above the table.
    pub title: String,
    /// Column headings.
    pub header: Vec<String>,
    /// The rows, each as many cells as `header`.
    pub rows: Vec<TableRow>,
}

/// One row of a [`Table`].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TableRow {
    /// Cell texts.
    pub cells: Vec<String>,
    /// A relative URL the first cell links to (e.g. `torus/index.html`), or none.
    pub link: Option<String>,
}

/// A figure and its caption.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// Caption shown under the figure (plain text, escaped).
    pub caption: String,
    /// The image itself.
    pub kind: FigureKind,
}

/// The bytes or text of a figure.
#[derive(Debug, Clone, PartialEq)]
pub enum FigureKind {
    /// A PNG file's bytes (e.g. from [`Image::to_png`](crate::render::Image::to_png)).
    Png(Vec<u8>),
    /// An SVG document (e.g. from [`Plot::to_svg`](crate::render::plot::Plot::to_svg)).
    Svg(String),
}

/// Why [`write_report`] failed.
#[non_exhaustive]
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// `path` (the report's `index.html`) exists and overwriting was not asked for.
    #[error("{path} exists; pass overwrite to replace it")]
    Exists {
        /// The existing file.
        path: PathBuf,
    },
    /// Writing `index.html` failed (the error names the file).
    #[error(transparent)]
    Write(IoError),
    /// Creating the directory at `path` failed.
    #[error("cannot write {path}: {source}")]
    Io {
        /// The directory or file that could not be written.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
}

/// Checks, before any work, that [`write_report`] could write `dir/index.html`: `dir` is a
/// folder or can be made, takes new files, and holds no `index.html` unless `overwrite`.
///
/// Errors: those of [`crate::io::check_output_folder`] and [`crate::io::check_output`].
pub fn check_report_dir(dir: &Path, overwrite: bool) -> Result<(), IoError> {
    crate::io::check_output_folder(dir)?;
    if dir.is_dir() {
        crate::io::check_output(&dir.join("index.html"), overwrite)?;
    }
    Ok(())
}

/// Writes `report` as `dir/index.html` and returns that path.
///
/// Creates `dir` (and parents) if missing. If `dir/index.html` already exists the call fails
/// with [`ReportError::Exists`] unless `overwrite` is true. The page is written like every
/// other output ([`crate::io::write_text`]): to an exclusively created temporary file in `dir`
/// that is moved into place, so readers never see a half-written report and a link planted
/// in `dir` is never written through.
pub fn write_report(dir: &Path, report: &Report, overwrite: bool) -> Result<PathBuf, ReportError> {
    std::fs::create_dir_all(dir).map_err(|source| ReportError::Io {
        path: dir.to_path_buf(),
        source,
    })?;
    let target = dir.join("index.html");
    crate::io::write_text(&target, &render_html(report), overwrite).map_err(|e| match e {
        IoError::AlreadyExists { path } => ReportError::Exists { path },
        e => ReportError::Write(e),
    })?;
    Ok(target)
}
