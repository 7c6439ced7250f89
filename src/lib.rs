//! # blendfit
//!
//! Blended deformable models (D. DeCarlo and D. Metaxas, *Blended Deformable Models*, IEEE PAMI
//! 18(4), 1996): two parametric primitives — superellipsoids and the paper's supertoroid — blended
//! along u by a quadratic B-spline α(u), placed by a translation and a unit quaternion, and fitted
//! to 3-D range data by physics-based dynamics (or Levenberg–Marquardt) with analytic Jacobians.
//!
//! ```
//! use blendfit::{fit, gallery, synth, cloud::PointCloud};
//! let truth = gallery::by_name("sphere").unwrap();
//! let pts = synth::sample_surface(&truth, 300, 0.0, 1).unwrap();
//! let (cloud, _) = PointCloud::from_points_dropping_nonfinite(pts.iter().map(|s| s.point).collect());
//! let opts = fit::FitOptions::DEFAULT.with_model(fit::ModelKind::Se);
//! let r = fit::fit(&cloud, &opts).unwrap();
//! assert!(r.report.rms < 0.02);
//! ```
//!
//! Modules follow the data's way: [`io`] reads clouds and writes meshes and model files;
//! [`model`] = [`pose`] ∘ [`deform`] ∘ [`blend`] ∘ [`primitive`], plus optional local
//! [`displacement`]s at the nodes; [`mesh`] folds the node grid;
//! [`fit`] fits; [`synth`] simulates scanners; [`render`] and [`report`] make pictures.
//!
//! Feature flags: `cli` (default) builds the `blendfit` binary (clap, indicatif, anyhow).

pub mod blend;
pub mod cloud;
pub mod deform;
pub mod displacement;
pub mod fit;
pub mod gallery;
pub mod io;
pub mod math;
pub mod mesh;
pub mod model;
pub mod pose;
pub mod primitive;
pub mod query;
pub mod render;
pub mod report;
pub mod synth;

#[cfg(test)]
mod tests;
