//! In-crate tests of the geometry: finite-difference checks of every analytic derivative
//! (spec §10 items 2, 7, 12, 14, 19, 23, 28) and closed-form oracles.

mod fd;
mod geometry;
mod mesh;
