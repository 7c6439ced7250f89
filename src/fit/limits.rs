//! The fit's fixed limits, one home each: what data it accepts ([`MIN_POINTS`],
//! [`MIN_EXTENT`]..=[`MAX_EXTENT`], checked by [`extent::check`](super::extent::check)) and the
//! bounds of a model's sizes in the normalised frame ([`A_MIN`], [`A_MAX`]).

/// Fewest valid points accepted by [`fit`](super::fit).
pub const MIN_POINTS: usize = 10;

/// Smallest extent (input units) the fit works with: 2⁻⁴⁵⁹ ≈ 6.7e−139 = √(f64::MIN_POSITIVE)/ε,
/// so that the square of a length ε·L, the finest the fit resolves, is still a normal f64 (a
/// sphere of radius 1e−300 squares to 1e−600, which underflows to 0).
pub const MIN_EXTENT: f64 = 6.717876107567089e-139;

/// Largest extent (input units) the fit works with: 2⁴⁵⁹ ≈ 1.5e138, so that the square of a
/// length L/ε = 2⁵¹¹ (sums of squares over many points) is 2¹⁰²², within f64.
pub const MAX_EXTENT: f64 = 1.488565707357403e138;

/// Smallest size a_min in the normalised frame (1e−3 of the RMS radius).
pub const A_MIN: f64 = 1e-3;

/// Largest size in the normalised frame: 10 RMS radii. A semi-axis longer than that reaches far
/// beyond every datum (no surface of the data is that far from their centroid), so no data
/// support it; without the bound a cluttered scan can grow a huge flat side through a table.
pub const A_MAX: f64 = 10.0;
