//! Pictures of models and data: a software z-buffer renderer ([`raster`]) writing PNG, and
//! plots ([`plot`]) of α(u), convergence and residuals as SVG and PNG.
//!
//! Everything here takes plain data (a [`TriMesh`](crate::mesh::TriMesh), points, samples) and
//! is deterministic: the same input gives the same bytes.
//!
//! ```
//! use blendfit::mesh::TriMesh;
//! use blendfit::render::{plot, render, RenderOptions, Scene};
//! use nalgebra::Vector3;
//!
//! let mesh = TriMesh {
//!     vertices: vec![Vector3::zeros(), Vector3::x(), Vector3::y()],
//!     normals: vec![],
//!     faces: vec![[0, 1, 2]],
//! };
//! let scene = Scene { points: vec![Vector3::new(0.2, 0.2, 0.1)], ..Scene::with_mesh(&mesh) };
//! let opts = RenderOptions::DEFAULT.with_size(320, 240)?;
//! let png: Vec<u8> = render(&scene, &opts).to_png();
//! assert!(png.starts_with(b"\x89PNG"));
//!
//! let curve = [(-1.5, 0.0), (0.0, 0.5), (1.5, 1.0)];
//! let svg = plot::alpha_plot(&curve, &[], &[], &plot::PlotOptions::DEFAULT).to_svg();
//! assert!(svg.contains("class=\"alpha-curve\""));
//! # Ok::<(), blendfit::render::OptionError>(())
//! ```

#![warn(missing_docs)]

pub mod camera;
pub mod colormap;
pub(crate) mod font;
pub mod image;
pub mod options;
pub(crate) mod overlay;
pub mod plot;
pub mod raster;

pub use crate::math::format::format_number;
pub use image::{Image, PngDecodeError};
pub use options::{OptionError, RenderOptions, MAX_SIDE_PX, MIN_SIDE_PX};
pub use overlay::round_down_125;
pub use raster::{render, render_views, Scene};
