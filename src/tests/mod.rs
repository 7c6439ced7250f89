//! In-crate tests of the geometry: finite-difference checks of every analytic derivative
//! (spec §10 items 2, 7, 12, 14, 19, 23, 28), closed-form oracles, and local displacements
//! (spec §5.3–5.4).

mod displacement;
pub(crate) mod fd;
mod geometry;
mod mesh;
mod transition;
