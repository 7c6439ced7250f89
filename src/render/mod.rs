//! Pictures of models and data: a software z-buffer renderer ([`raster`]) writing PNG, and
//! plots ([`plot`]) of α(u), convergence and residuals as SVG and PNG.
//!
//! Everything here takes plain data (a [`TriMesh`](crate::mesh::TriMesh), points, samples) and
//! is deterministic: the same input gives the same bytes.

#![warn(missing_docs)]

pub mod camera;
pub mod colormap;
pub(crate) mod font;
pub mod image;
pub mod options;
mod overlay;
pub mod plot;
pub mod raster;

pub use font::format_number;
pub use image::{Image, PngDecodeError};
pub use options::{OptionError, RenderOptions};
pub use overlay::round_down_125;
pub use raster::{render, render_views, Scene};
