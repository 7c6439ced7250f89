//! Geometric queries: nearest neighbours among points ([`nearest`]), closest points on a model's
//! surface ([`closest`]), and the distances from points to a model ([`surface`]).

pub mod closest;
pub mod nearest;
pub mod surface;
