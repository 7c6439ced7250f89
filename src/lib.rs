//! # blendfit
//!
//! Blended deformable models (D. DeCarlo and D. Metaxas, *Blended Deformable Models*, IEEE PAMI
//! 18(4), 1996): two parametric primitives — superellipsoids and the paper's supertoroid — blended
//! along u by a quadratic B-spline α(u), placed by a translation and a unit quaternion, and fitted
//! to 3-D range data by physics-based dynamics (or Levenberg–Marquardt) with analytic Jacobians.
//!
//! ## Entry points
//!
//! Read a scan, fit it, write the fitted surface ([`read_cloud`] → [`fit()`] → [`write_mesh`]):
//!
//! ```no_run
//! use blendfit::{fit, read_cloud, write_mesh, FitOptions};
//! let scan = read_cloud("scan.ply".as_ref())?;
//! let r = fit(&scan.cloud, &FitOptions::DEFAULT)?;
//! println!("{} genus {}: rms {:.3e}", r.report.model, r.report.genus, r.report.rms);
//! write_mesh("fit.obj".as_ref(), &r.mesh_at(65, 65)?, false)?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! Sample a model's surface and fit the samples ([`synth::sample_surface`]):
//!
//! ```
//! use blendfit::{fit, gallery, synth, FitOptions, PointCloud};
//! use blendfit::fit::ModelKind;
//! let truth = gallery::by_name("sphere").unwrap();
//! let samples = synth::sample_surface(&truth, 300, 0.0, 1).unwrap();
//! let (cloud, _) = PointCloud::from_points_dropping_nonfinite(samples.iter().map(|s| s.point).collect());
//! let r = fit(&cloud, &FitOptions::DEFAULT.with_model(ModelKind::Se)).unwrap();
//! assert!(r.report.rms < 0.02);
//! ```
//!
//! Mesh a model file (the JSON that `blendfit fit --save` writes, [`io::model_file`]):
//!
//! ```no_run
//! use blendfit::io::model_file::ModelFile;
//! let file = ModelFile::read("fit.json".as_ref())?;
//! blendfit::write_mesh("fit.obj".as_ref(), &file.grid()?.to_trimesh(&file.model), false)?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! ## Modules
//!
//! Modules follow the data's way: [`io`] reads clouds and writes meshes and model files;
//! [`model`] = [`pose`] ∘ [`deform`] ∘ [`blend`] ∘ [`primitive`], plus optional local
//! [`displacement`]s at the nodes; [`mesh`] folds the node grid; [`query`] answers nearest-point
//! and closest-point questions; [`fit`](mod@fit) fits; [`synth`] simulates scanners; [`render`]
//! and [`report`] make pictures.
//!
//! ## Feature flags
//!
//! * `cli` (default): builds the `blendfit` binary (clap, indicatif, anyhow).

#![warn(missing_docs)]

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
pub mod object;
pub mod pose;
pub mod primitive;
pub mod query;
pub mod render;
pub mod report;
pub mod synth;

pub use cloud::PointCloud;
pub use fit::{fit, FitOptions, FitResult};
pub use io::{read_cloud, write_mesh};
pub use model::Model;

#[cfg(test)]
mod tests;
