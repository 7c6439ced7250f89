//! Angles with quadrant-exact cosine and sine (spec §1.4.4).
//!
//! In floating point `cos(π/2) ≈ 6.1e−17`; raised to ε = 0.1 this becomes ≈ 0.025, which turns a
//! superellipsoid pole into a ring. An [`Angle`] therefore stores (cos θ, sin θ) with exact values in
//! {−1, 0, 1} at multiples of π/2: either detected from integers ([`Angle::grid`]) or snapped when
//! the float angle lies within 4 ulp(π) of a quarter turn ([`Angle::new`]).

use std::f64::consts::{FRAC_PI_2, PI};

/// Snapping tolerance: 4 ulp(π) ≈ 1.8e−15 rad. Never loosen it: the jump it introduces is tol^ε.
pub const SNAP_TOL: f64 = 4.0 * 4.440_892_098_500_626e-16;

/// An angle θ with its cosine and sine, exact at multiples of π/2.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Angle {
    /// The angle in radians.
    pub theta: f64,
    /// cos θ (exactly −1, 0 or 1 at quarter turns).
    pub cos: f64,
    /// sin θ (exactly −1, 0 or 1 at quarter turns).
    pub sin: f64,
}

/// (cos, sin) of `k·π/2` for an integer k, exactly.
fn quarter_turn(k: i64) -> (f64, f64) {
    match k.rem_euclid(4) {
        0 => (1.0, 0.0),
        1 => (0.0, 1.0),
        2 => (-1.0, 0.0),
        _ => (0.0, -1.0),
    }
}

impl Angle {
    /// The angle θ; cos and sin are snapped to exact values when `|θ − kπ/2| ≤ SNAP_TOL`.
    ///
    /// k is θ/(π/2) rounded by a truncating conversion (no call of the library's `round`; this
    /// runs for every surface point). It can differ from `round` only where θ/(π/2) is near a
    /// half-integer, far from every quarter turn, where neither k snaps θ: the same angles are
    /// snapped for |θ| < 2⁶² (the fitter's angles stay within a turn).
    pub fn new(theta: f64) -> Self {
        let k = ((theta / FRAC_PI_2) + 0.5_f64.copysign(theta)) as i64 as f64;
        if (theta - k * FRAC_PI_2).abs() <= SNAP_TOL {
            let (cos, sin) = quarter_turn(k as i64);
            return Self { theta, cos, sin };
        }
        Self {
            theta,
            cos: theta.cos(),
            sin: theta.sin(),
        }
    }

    /// The rational angle θ = π·num/den (den > 0), exact whenever 2·num/den is an integer.
    /// Used for mesh nodes, whose quarter turns are detected from the integers, not the floats.
    pub fn grid(num: i64, den: i64) -> Self {
        debug_assert!(den > 0);
        let theta = PI * num as f64 / den as f64;
        if (2 * num) % den == 0 {
            let (cos, sin) = quarter_turn(2 * num / den);
            return Self { theta, cos, sin };
        }
        Self {
            theta,
            cos: theta.cos(),
            sin: theta.sin(),
        }
    }

    /// The doubled angle 2θ, with exactness preserved (cos 2θ = c² − s², sin 2θ = 2sc).
    pub fn doubled(&self) -> Self {
        if self.cos == 0.0 || self.sin == 0.0 {
            // Quarter turn: the double-angle formulas are exact here.
            return Self {
                theta: 2.0 * self.theta,
                cos: self.cos * self.cos - self.sin * self.sin,
                sin: 2.0 * self.sin * self.cos,
            };
        }
        Self::new(2.0 * self.theta)
    }
}

/// Wraps an angle to (−π, π].
///
/// `θ mod 2π` is θ itself (or θ + 2π for θ < 0) when |θ| < 2π, exactly as `rem_euclid` gives
/// it; the floating-point remainder is only taken beyond (a per-iteration cost of the
/// closest-point search otherwise, whose angles stay within one turn).
pub fn wrap_pi(theta: f64) -> f64 {
    let mut t = if theta.abs() < 2.0 * PI {
        if theta < 0.0 {
            theta + 2.0 * PI
        } else {
            theta
        }
    } else {
        theta.rem_euclid(2.0 * PI)
    };
    if t > PI {
        t -= 2.0 * PI;
    }
    if t <= -PI {
        t += 2.0 * PI;
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_4;

    #[test]
    fn quarter_turns_are_exact() {
        for (t, c, s) in [
            (FRAC_PI_2, 0.0, 1.0),
            (-FRAC_PI_2, 0.0, -1.0),
            (PI, -1.0, 0.0),
            (-PI, -1.0, 0.0),
            (0.0, 1.0, 0.0),
        ] {
            let a = Angle::new(t);
            assert_eq!((a.cos, a.sin), (c, s), "θ = {t}");
        }
        let g = Angle::grid(-8, 16); // −π/2
        assert_eq!((g.cos, g.sin), (0.0, -1.0));
        assert_eq!(Angle::grid(1, 2).doubled().sin, 0.0);
    }

    /// The truncating rounding snaps exactly the angles that `round` snaps, to the same values.
    #[test]
    fn snapping_equals_the_round_form() {
        let reference = |theta: f64| {
            let k = (theta / FRAC_PI_2).round();
            ((theta - k * FRAC_PI_2).abs() <= SNAP_TOL).then(|| quarter_turn(k as i64))
        };
        let snapped = |a: Angle| {
            let exact = |x: f64| x == 0.0 || x.abs() == 1.0;
            (exact(a.cos) && exact(a.sin)).then_some((a.cos, a.sin))
        };
        for k in -9..=9 {
            let q = k as f64 * FRAC_PI_2;
            let near = (-400..=400).map(|i| q + i as f64 * SNAP_TOL / 100.0);
            let edges = [
                q + SNAP_TOL,
                q - SNAP_TOL,
                q + FRAC_PI_4,
                q - FRAC_PI_4,
                q + 0.3,
            ];
            for t in near.chain(edges) {
                assert_eq!(snapped(Angle::new(t)), reference(t), "θ = {t:e}");
            }
            for t in [q.next_up(), q.next_down(), 1e-300] {
                assert_eq!(snapped(Angle::new(t)), reference(t), "θ = {t:e}");
            }
        }
    }

    #[test]
    fn snapping_is_tight() {
        let a = Angle::new(FRAC_PI_2 + 1e-12);
        assert!(a.cos != 0.0, "1e-12 away from π/2 must not snap");
        assert!(
            (a.cos + 1e-12).abs() < 1e-15,
            "cos ≈ −1e−12 (rounding of π/2 ≈ 6e−17)"
        );
    }

    /// The within-one-turn shortcut gives the remainder form's values bit for bit.
    #[test]
    fn wrap_equals_the_remainder_form() {
        let reference = |theta: f64| {
            let mut t = theta.rem_euclid(2.0 * PI);
            if t > PI {
                t -= 2.0 * PI;
            }
            if t <= -PI {
                t += 2.0 * PI;
            }
            t
        };
        let edges = [
            -2.0 * PI,
            -PI,
            -PI + 1e-16,
            -1e-300,
            -0.0,
            0.0,
            PI,
            2.0 * PI,
        ];
        let sweep = (0..4001).map(|i| -7.0 + 14.0 * i as f64 / 4000.0);
        for t in edges.into_iter().chain(sweep) {
            for t in [t, t.next_up(), t.next_down()] {
                assert_eq!(wrap_pi(t).to_bits(), reference(t).to_bits(), "θ = {t:e}");
            }
        }
    }

    #[test]
    fn wrap_is_in_range() {
        for t in [-10.0, -PI, PI, 3.5, 0.0, 7.0 * PI] {
            let w = wrap_pi(t);
            assert!(w > -PI && w <= PI, "{t} -> {w}");
            assert!(
                ((w - t) / (2.0 * PI)).fract().abs() < 1e-9
                    || ((w - t) / (2.0 * PI)).fract().abs() > 1.0 - 1e-9
            );
        }
    }
}
