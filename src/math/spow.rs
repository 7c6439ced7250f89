//! Signed power functions (spec §1): `spow(x, ε) = sgn(x)·|x|^ε`, with the numerically safe forms
//! of spec §1.4 and their derivatives.

/// Floor for |x| in `|x|^(ε−1)` when a finite tangent is required and ε < 1 (spec §1.4.2).
pub const TANGENT_FLOOR: f64 = 1e-9;

/// `spow(x, ε) = sgn(x)·|x|^ε` for ε > 0, with `spow(0, ε) = 0` exactly.
#[inline]
pub fn spow(x: f64, eps: f64) -> f64 {
    if x == 0.0 {
        0.0
    } else {
        (eps * x.abs().ln()).exp().copysign(x)
    }
}

/// [`spow`] with `l = ln|x|` given (shared between the components of a blend; unused at x = 0).
#[inline]
pub fn spow_l(x: f64, l: f64, eps: f64) -> f64 {
    if x == 0.0 {
        0.0
    } else {
        (eps * l).exp().copysign(x)
    }
}

/// `|x|^(ε−1)` for the angle derivatives, made finite: |x| is floored at [`TANGENT_FLOOR`] when
/// ε < 1, so the result is at most `TANGENT_FLOOR^(ε−1)`. Returns 1 for ε = 1 and 0 at x = 0 for ε > 1.
#[inline]
pub fn pow_m1(x: f64, eps: f64) -> f64 {
    let ax = x.abs();
    if eps == 1.0 {
        1.0
    } else if ax == 0.0 && eps > 1.0 {
        0.0
    } else {
        let ax = if eps < 1.0 { ax.max(TANGENT_FLOOR) } else { ax };
        ((eps - 1.0) * ax.ln()).exp()
    }
}

/// `∂ spow(x, ε)/∂ε = spow(x, ε)·ln|x|`, := 0 at x = 0 (the limit for ε > 0).
#[inline]
pub fn dspow_deps(x: f64, eps: f64) -> f64 {
    if x == 0.0 {
        0.0
    } else {
        spow(x, eps) * x.abs().ln()
    }
}

/// Signed power of a cosine and a sine together, with both derivatives in θ and ε.
///
/// For an angle with cosine `c` and sine `s`:
/// * `val = spow(c, ε)` (C) or `spow(s, ε)` (S);
/// * `d_theta`: ∂C/∂θ = −ε|cos θ|^(ε−1) sin θ, ∂S/∂θ = ε|sin θ|^(ε−1) cos θ (floored, spec §1.4.2);
/// * `d_eps`: C·ln|cos θ|, S·ln|sin θ| (0 at the zeros).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SignedPow {
    /// The signed power value.
    pub val: f64,
    /// Derivative with respect to the angle.
    pub d_theta: f64,
    /// Derivative with respect to the exponent.
    pub d_eps: f64,
}

/// Signed power of `x` with its derivatives, from `l = ln|x|` and one exponential:
/// `val = spow(x, ε)`, `d_x = ε|x|^(ε−1)` (floored as in [`pow_m1`]), `d_eps = val·ln|x|`.
#[inline]
fn spow_all(x: f64, l: f64, eps: f64) -> (f64, f64, f64) {
    if x == 0.0 {
        return (0.0, eps * pow_m1(0.0, eps), 0.0);
    }
    let ax = x.abs();
    let mag = (eps * l).exp();
    let dpow = if eps < 1.0 && ax < TANGENT_FLOOR {
        pow_m1(ax, eps)
    } else {
        mag / ax // |x|^(ε−1) = |x|^ε / |x|: no second exponential
    };
    let val = mag.copysign(x);
    (val, eps * dpow, val * l)
}

/// `ln|x|`, or 0 at x = 0 (where the signed powers never use it).
#[inline]
pub fn ln_abs(x: f64) -> f64 {
    if x == 0.0 {
        0.0
    } else {
        x.abs().ln()
    }
}

/// `C_θ^ε` and its derivatives from (cos θ, sin θ).
#[inline]
pub fn cpow(c: f64, s: f64, eps: f64) -> SignedPow {
    cpow_l(c, s, ln_abs(c), eps)
}

/// [`cpow`] with `lc = ln|cos θ|` given.
#[inline]
pub fn cpow_l(c: f64, s: f64, lc: f64, eps: f64) -> SignedPow {
    let (val, dx, d_eps) = spow_all(c, lc, eps);
    SignedPow {
        val,
        d_theta: -dx * s,
        d_eps,
    }
}

/// `S_θ^ε` and its derivatives from (cos θ, sin θ).
#[inline]
pub fn spow_sin(c: f64, s: f64, eps: f64) -> SignedPow {
    spow_sin_l(c, s, ln_abs(s), eps)
}

/// [`spow_sin`] with `ls = ln|sin θ|` given.
#[inline]
pub fn spow_sin_l(c: f64, s: f64, ls: f64, eps: f64) -> SignedPow {
    let (val, dx, d_eps) = spow_all(s, ls, eps);
    SignedPow {
        val,
        d_theta: dx * c,
        d_eps,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Angle;
    use std::f64::consts::PI;

    #[test]
    fn identities() {
        for i in 0..200 {
            let t = -PI + 2.0 * PI * (i as f64 + 0.37) / 200.0;
            let a = Angle::new(t);
            for eps in [0.1, 0.5, 1.0, 1.7, 2.0] {
                let c = spow(a.cos, eps);
                let s = spow(a.sin, eps);
                let one = c.abs().powf(2.0 / eps) + s.abs().powf(2.0 / eps);
                assert!((one - 1.0).abs() < 1e-12, "θ={t} ε={eps}");
                assert_eq!(spow(-a.cos, eps), -c);
            }
            assert!((spow(a.cos, 1.0) - t.cos()).abs() < 1e-15);
            // spow(x,a)·spow(x,b) = |x|^(a+b)
            let x = a.cos;
            assert!((spow(x, 0.3) * spow(x, 0.4) - x.abs().powf(0.7)).abs() < 1e-14);
        }
    }

    #[test]
    fn exact_zeros() {
        let a = Angle::new(PI / 2.0);
        assert_eq!(spow(a.cos, 0.1), 0.0);
        assert_eq!(spow(Angle::new(PI).sin, 0.1), 0.0);
        assert_eq!(spow(Angle::new(-PI).sin, 0.1), 0.0);
        assert_eq!(dspow_deps(0.0, 0.3), 0.0);
        assert_eq!(dspow_deps(1.0, 0.3), 0.0);
    }

    #[test]
    fn derivatives_match_central_differences() {
        let h = 1e-6;
        for i in 0..100 {
            let t = -PI + 2.0 * PI * (i as f64 + 0.5) / 100.0;
            for eps in [0.3, 1.0, 1.6] {
                let a = Angle::new(t);
                let (ap, am) = (Angle::new(t + h), Angle::new(t - h));
                let c = cpow(a.cos, a.sin, eps);
                let fd = (spow(ap.cos, eps) - spow(am.cos, eps)) / (2.0 * h);
                let tol = 1e-6 * (1.0 + c.d_theta.abs());
                assert!(
                    (c.d_theta - fd).abs() < tol,
                    "C θ={t} ε={eps}: {} vs {fd}",
                    c.d_theta
                );
                let s = spow_sin(a.cos, a.sin, eps);
                let fd = (spow(ap.sin, eps) - spow(am.sin, eps)) / (2.0 * h);
                assert!(
                    (s.d_theta - fd).abs() < 1e-6 * (1.0 + s.d_theta.abs()),
                    "S θ={t}"
                );
                let fde = (spow(a.cos, eps + h) - spow(a.cos, eps - h)) / (2.0 * h);
                assert!((c.d_eps - fde).abs() < 1e-7, "C ε");
                let fde = (spow(a.sin, eps + h) - spow(a.sin, eps - h)) / (2.0 * h);
                assert!((s.d_eps - fde).abs() < 1e-7, "S ε");
            }
        }
    }
}
