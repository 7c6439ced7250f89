//! Geometric queries: nearest neighbours among points ([`nearest`]), closest points on a model's
//! surface ([`closest`]), and the distances from points to a model ([`surface`]).

pub mod closest;
pub mod nearest;
pub mod surface;

/// The fitter's inner kernels, reachable from `benches/kernels.rs` (a bench is an outside crate
/// and sees only public items). Not part of the API: no stability promise.
#[doc(hidden)]
pub mod kernels {
    pub use crate::fit::correspond::correspond_at;
    pub use crate::fit::solver::{normal_equations, Attached, Residual};
}
