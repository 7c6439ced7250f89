//! Robust statistics of residuals: the median, the MAD-to-σ factor, the RMS.

/// Scales a median absolute deviation to the standard deviation of a Gaussian (1/Φ⁻¹(3/4)).
pub const MAD_TO_SIGMA: f64 = 1.4826;

/// The median of `d` (the upper one for an even count; 0 for none).
pub fn median(d: &[f64]) -> f64 {
    if d.is_empty() {
        return 0.0;
    }
    let mut v = d.to_vec();
    let mid = v.len() / 2;
    let (_, m, _) = v.select_nth_unstable_by(mid, f64::total_cmp);
    *m
}

/// Root mean square of distances `d` (0 for none).
pub fn rms(d: &[f64]) -> f64 {
    (d.iter().map(|x| x * x).sum::<f64>() / d.len().max(1) as f64).sqrt()
}
