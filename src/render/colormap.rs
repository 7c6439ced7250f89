//! The colormap for per-point values: viridis (perceptually uniform, readable in grey and by
//! most colour-blind viewers), as a 9-anchor piecewise-linear approximation in sRGB.

/// Viridis at t = 0, 1/8, …, 1 (sRGB, from matplotlib's table).
const VIRIDIS: [[f64; 3]; 9] = [
    [68.0, 1.0, 84.0],
    [71.0, 44.0, 123.0],
    [59.0, 82.0, 139.0],
    [44.0, 114.0, 142.0],
    [33.0, 145.0, 140.0],
    [39.0, 173.0, 129.0],
    [92.0, 200.0, 99.0],
    [170.0, 220.0, 50.0],
    [253.0, 231.0, 37.0],
];

/// Colour for values that are NaN: mid grey.
pub const NO_VALUE: [u8; 3] = [128, 128, 128];

/// Viridis colour of `t ∈ [0, 1]` (clamped; NaN gives [`NO_VALUE`]): dark purple at 0, teal at
/// 0.5, yellow at 1.
pub fn viridis(t: f64) -> [u8; 3] {
    if t.is_nan() {
        return NO_VALUE;
    }
    let x = t.clamp(0.0, 1.0) * 8.0;
    let i = (x.floor() as usize).min(7);
    let f = x - i as f64;
    let (a, b) = (VIRIDIS[i], VIRIDIS[i + 1]);
    [0, 1, 2].map(|k| (a[k] + f * (b[k] - a[k])).round() as u8)
}

/// The range `(lo, hi)` used to normalise `values`: min and max of the finite ones; `(0, 1)`
/// when there are none, and `(v − 0.5, v + 0.5)` when all equal `v`.
pub fn value_range(values: &[f64]) -> (f64, f64) {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for &v in values.iter().filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if lo > hi {
        (0.0, 1.0)
    } else if lo == hi {
        (lo - 0.5, hi + 0.5)
    } else {
        (lo, hi)
    }
}

/// Viridis colour of `v` mapped linearly from `range` onto [0, 1].
pub fn map_value(v: f64, range: (f64, f64)) -> [u8; 3] {
    viridis((v - range.0) / (range.1 - range.0))
}
