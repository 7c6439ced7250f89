//! blendfit
pub mod cloud;
pub mod io;
pub mod mesh;
pub mod math;
pub mod primitive;
pub mod blend;
pub mod deform;
pub mod model;
pub mod pose;
#[cfg(test)]
mod tests;
pub mod synth;
pub mod spatial;
pub mod fit;
pub mod gallery;
