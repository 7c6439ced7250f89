//! Geometric queries: distances from points to a model's surface ([`surface`]).

pub mod surface;
