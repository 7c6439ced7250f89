//! blendfit
pub mod cloud;
pub mod io;
pub mod mesh;
pub mod render;
pub mod report;
