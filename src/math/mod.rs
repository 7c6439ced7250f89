//! Small numerical building blocks: signed powers, quadrant-exact angles, robust statistics,
//! numbers as short text.

pub mod angle;
pub mod format;
pub mod spow;
pub mod stats;

pub use angle::Angle;

/// 3-vector of `f64`, the type of every position, tangent and force.
pub type Vec3 = nalgebra::Vector3<f64>;
/// 3×3 matrix of `f64`.
pub type Mat3 = nalgebra::Matrix3<f64>;
