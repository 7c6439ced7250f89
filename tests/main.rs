//! The one integration-test binary: one module per area.

mod it {
    pub mod batch;
    pub mod cli;
    pub mod demo;
    pub mod fit;
    pub mod genus;
    pub mod io;
    pub mod layering;
    pub mod object;
    pub mod render;
    pub mod report;
    pub mod safety;
    pub mod summary;
    pub mod synth;
}
