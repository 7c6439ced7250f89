//! The blending function α(u): a clamped non-uniform quadratic B-spline (paper §2.4, spec §4.2).
//!
//! L + 1 control values c_0..c_L ∈ [0, 1] and L knots u_1 ≤ … ≤ u_L with u_1 = −π/2 and u_L = π/2
//! fixed; the knot vector is `t = (u1, u1, u1, u2, …, u_{L−1}, uL, uL, uL)` (length L + 4), so
//! `α(u) = Σ c_i N_{i,2}(u)` interpolates the ends (α(u1) = c_0, α(uL) = c_L), is C¹ across simple
//! knots, C⁰ (a corner) at a double knot. A triple interior knot would tear α and is forbidden;
//! movable knots never touch the end knots. Parameters `q_b = (c_0..c_L, u_2..u_{L−1})`: 2L − 1.

use serde::{Deserialize, Serialize};
use std::f64::consts::FRAC_PI_2;

/// Minimum gap δ_k (rad) between a movable knot and an end, and between knots two apart.
pub const KNOT_GAP: f64 = 1e-3;
/// Smallest knot count L (one quadratic span needs L ≥ 2; the paper's torus uses L = 3).
pub const MIN_KNOTS: usize = 2;
/// Largest knot count L for which the no-triple-knot projection is always feasible.
pub const MAX_KNOTS: usize = 1000;

/// Why a blending function is invalid.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BlendError {
    /// Knot count outside [MIN_KNOTS, MAX_KNOTS].
    #[error("knots: L = {0} knots, expected 2..=1000")]
    KnotCount(usize),
    /// controls.len() != L + 1.
    #[error("controls: {got} control values for {knots} knots, expected {expected} (L + 1)")]
    ControlCount {
        /// Number of control values given.
        got: usize,
        /// Number of knots given.
        knots: usize,
        /// L + 1.
        expected: usize,
    },
    /// A control value outside [0, 1] or not finite.
    #[error("controls[{index}] = {value}: control values must be in [0, 1]")]
    Control {
        /// Index of the control value.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// End knots are not −π/2 and π/2.
    #[error("knots: the first and last knot must be -pi/2 and pi/2 (got {first}, {last})")]
    Ends {
        /// First knot.
        first: f64,
        /// Last knot.
        last: f64,
    },
    /// Knots not ordered, a movable knot on an end, a triple knot, or non-finite.
    #[error("knots[{index}] = {value}: {why}")]
    Knot {
        /// Index into the knot list.
        index: usize,
        /// The offending knot.
        value: f64,
        /// What rule it breaks.
        why: &'static str,
    },
}

/// α(u) with its derivatives at one u.
#[derive(Debug, Clone, PartialEq)]
pub struct AlphaEval {
    /// α(u) ∈ [0, 1].
    pub value: f64,
    /// α'(u) (one-sided, from the span containing u, at a double knot).
    pub du: f64,
    /// First control index with a non-zero basis value (k − 2).
    pub first_control: usize,
    /// ∂α/∂c_{first..first+3} (the three non-zero basis values; they sum to 1).
    pub dcontrols: [f64; 3],
    /// ∂α/∂(movable knot j) for j = 0..L−2 (knot u_{j+2} in 1-based paper notation).
    pub dknots: Vec<f64>,
}

/// A clamped quadratic B-spline blending function on [−π/2, π/2].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Spline {
    controls: Vec<f64>,
    knots: Vec<f64>,
}

impl Spline {
    /// α ≡ value with L uniform knots (the paper's initialisation uses value = 0).
    pub fn constant(l: usize, value: f64) -> Result<Self, BlendError> {
        if !(MIN_KNOTS..=MAX_KNOTS).contains(&l) {
            return Err(BlendError::KnotCount(l));
        }
        let knots = (0..l)
            .map(|j| -FRAC_PI_2 + j as f64 * std::f64::consts::PI / (l - 1) as f64)
            .collect::<Vec<_>>();
        let mut knots = knots;
        knots[0] = -FRAC_PI_2;
        knots[l - 1] = FRAC_PI_2;
        Self::new(vec![value; l + 1], knots)
    }

    /// The linear ramp α(u) = (u + π/2)/π (0 at the lower end, 1 at the upper) with L uniform
    /// knots: each control value c_i is the ramp at its Greville abscissa ([`Self::greville`]),
    /// and a quadratic B-spline with such controls reproduces a linear function exactly.
    pub fn linear(l: usize) -> Result<Self, BlendError> {
        let mut f = Self::constant(l, 0.0)?;
        for (i, g) in f.greville().into_iter().enumerate() {
            f.set_control(i, (g + FRAC_PI_2) / std::f64::consts::PI);
        }
        Ok(f)
    }

    /// A blending function from L + 1 control values and L knots (validated).
    pub fn new(controls: Vec<f64>, knots: Vec<f64>) -> Result<Self, BlendError> {
        let f = Self { controls, knots };
        f.check()?;
        Ok(f)
    }

    /// Validates counts, ranges and knot order (see the module docs).
    pub fn check(&self) -> Result<(), BlendError> {
        let l = self.knots.len();
        if !(MIN_KNOTS..=MAX_KNOTS).contains(&l) {
            return Err(BlendError::KnotCount(l));
        }
        if self.controls.len() != l + 1 {
            return Err(BlendError::ControlCount {
                got: self.controls.len(),
                knots: l,
                expected: l + 1,
            });
        }
        if let Some((index, &value)) = self
            .controls
            .iter()
            .enumerate()
            .find(|(_, c)| !(0.0..=1.0).contains(*c))
        {
            return Err(BlendError::Control { index, value });
        }
        let (first, last) = (self.knots[0], self.knots[l - 1]);
        if (first + FRAC_PI_2).abs() > 1e-12 || (last - FRAC_PI_2).abs() > 1e-12 {
            return Err(BlendError::Ends { first, last });
        }
        for j in 1..l - 1 {
            let (k, prev) = (self.knots[j], self.knots[j - 1]);
            let bad = |why| {
                Err(BlendError::Knot {
                    index: j,
                    value: k,
                    why,
                })
            };
            if !k.is_finite() {
                return bad("knots must be finite");
            }
            if k < prev {
                return bad("knots must be in non-decreasing order");
            }
            if k <= -FRAC_PI_2 || k >= FRAC_PI_2 {
                return bad("a movable knot may not coincide with an end knot");
            }
            if j >= 2 && k == self.knots[j - 2] {
                return bad("a triple knot would tear the blending function");
            }
        }
        Ok(())
    }

    /// Knot count L.
    pub fn n_knots(&self) -> usize {
        self.knots.len()
    }

    /// Number of parameters 2L − 1.
    pub fn n_params(&self) -> usize {
        2 * self.knots.len() - 1
    }

    /// Control values c_0..c_L.
    pub fn controls(&self) -> &[f64] {
        &self.controls
    }

    /// All L knots (ends included).
    pub fn knots(&self) -> &[f64] {
        &self.knots
    }

    /// Parameters q_b = (c_0..c_L, u_2..u_{L−1}).
    pub fn params(&self) -> Vec<f64> {
        let l = self.knots.len();
        let mut q = self.controls.clone();
        q.extend_from_slice(&self.knots[1..l - 1]);
        q
    }

    /// Sets q_b without projection (call [`Self::project`] after a step).
    pub fn set_params(&mut self, q: &[f64]) {
        let l = self.knots.len();
        self.controls.copy_from_slice(&q[..=l]);
        self.knots[1..l - 1].copy_from_slice(&q[l + 1..]);
    }

    /// Parameter names: `c0..cL`, `knot2..knot{L−1}` (1-based like the paper).
    pub fn param_names(&self) -> Vec<String> {
        let l = self.knots.len();
        (0..=l)
            .map(|i| format!("c{i}"))
            .chain((2..l).map(|j| format!("knot{j}")))
            .collect()
    }

    /// Projects onto the constraints (spec §4.3): clamp controls to [0, 1]; clamp movable knots to
    /// `[−π/2 + δ, π/2 − δ]`, sort them (α depends only on the sorted multiset), and separate knots
    /// two apart by at least δ (no triple knot), forward then backward.
    pub fn project(&mut self) {
        for c in &mut self.controls {
            *c = if c.is_nan() { 0.0 } else { c.clamp(0.0, 1.0) };
        }
        let l = self.knots.len();
        if l <= 2 {
            return;
        }
        let (lo, hi) = (-FRAC_PI_2 + KNOT_GAP, FRAC_PI_2 - KNOT_GAP);
        let inner = &mut self.knots[1..l - 1];
        for k in inner.iter_mut() {
            *k = if k.is_nan() { 0.0 } else { k.clamp(lo, hi) };
        }
        inner.sort_by(f64::total_cmp);
        for j in 2..inner.len() {
            inner[j] = inner[j].max(inner[j - 2] + KNOT_GAP);
        }
        let m = inner.len();
        for j in (0..m).rev() {
            if j + 2 < m {
                inner[j] = inner[j].min(inner[j + 2] - KNOT_GAP);
            }
            inner[j] = inner[j].min(hi);
        }
    }

    /// Full knot vector entry t_i (0-based, length L + 4).
    fn t(&self, i: usize) -> f64 {
        let l = self.knots.len();
        self.knots[i.saturating_sub(2).min(l - 1)]
    }

    /// The span k ∈ {2..L} with t_k ≤ u < t_{k+1}; at u ≥ u_L the last non-empty span.
    fn span(&self, u: f64) -> usize {
        let l = self.knots.len();
        if u >= self.t(l + 1) {
            return (2..=l)
                .rev()
                .find(|&k| self.t(k) < self.t(k + 1))
                .unwrap_or(l);
        }
        // Binary search over k in [2, L]: largest k with t_k <= u.
        let (mut lo, mut hi) = (2usize, l);
        while lo < hi {
            let mid = (lo + hi).div_ceil(2);
            if self.t(mid) <= u {
                lo = mid;
            } else {
                hi = mid - 1;
            }
        }
        lo
    }

    /// α(u) only (u clamped to [−π/2, π/2]).
    pub fn value(&self, u: f64) -> f64 {
        self.eval_inner(u, false).value
    }

    /// (α(u), α'(u)) without the parameter derivatives (no allocation).
    pub fn value_du(&self, u: f64) -> (f64, f64) {
        let e = self.eval_inner(u, false);
        (e.value, e.du)
    }

    /// α(u) with all derivatives (spec §4.2 closed form for p = 2); u clamped to [−π/2, π/2].
    pub fn eval(&self, u: f64) -> AlphaEval {
        self.eval_inner(u, true)
    }

    /// [`Self::eval`] without allocation: the knot derivatives as the (at most four) non-zero
    /// entries of `dknots`, each `(j, 0 + g)` exactly as [`Self::eval`] accumulates it into its
    /// zeroed vector (the entries are distinct); the other entries of `dknots` are 0.
    pub fn eval_sparse(&self, u: f64) -> (AlphaEval, [Option<(usize, f64)>; 4]) {
        let (e, g) = self.eval_core(u, true);
        let l = self.knots.len();
        let k = e.first_control + 2;
        let sparse = [k - 1, k, k + 1, k + 2]
            .into_iter()
            .zip(g)
            .map(|(i, g)| (3..=l).contains(&i).then(|| (i - 3, 0.0 + g)));
        let mut out = [None; 4];
        for (o, s) in out.iter_mut().zip(sparse) {
            *o = s;
        }
        (e, out)
    }

    /// Inlined so that [`Self::value`] and [`Self::value_du`], on every surface point of a
    /// closest-point search, compile to the value path alone.
    #[inline(always)]
    fn eval_inner(&self, u: f64, with_knots: bool) -> AlphaEval {
        let (mut e, g) = self.eval_core(u, with_knots);
        if with_knots {
            let l = self.knots.len();
            let k = e.first_control + 2;
            e.dknots = vec![0.0; l.saturating_sub(2)];
            // Entry t_i is movable knot j = i − 3 (t_{j+3} = knots[j+1]) for i in 3..=L.
            for (i, g) in [(k - 1, g[0]), (k, g[1]), (k + 1, g[2]), (k + 2, g[3])] {
                if (3..=l).contains(&i) {
                    e.dknots[i - 3] += g;
                }
            }
        }
        e
    }

    /// α(u) and its derivatives with an empty `dknots`, and the derivatives with respect to the
    /// knot-vector entries t_{k−1}, t_k, t_{k+1}, t_{k+2} of the span k (0 unless `with_knots`).
    #[inline(always)]
    fn eval_core(&self, u: f64, with_knots: bool) -> (AlphaEval, [f64; 4]) {
        let u = u.clamp(-FRAC_PI_2, FRAC_PI_2);
        let k = self.span(u);
        let (tkm1, tk, tk1, tk2) = (self.t(k - 1), self.t(k), self.t(k + 1), self.t(k + 2));
        let (d0, d1, d2) = (self.controls[k - 2], self.controls[k - 1], self.controls[k]);
        let a1 = (u - tkm1) / (tk1 - tkm1);
        let a2 = (u - tk) / (tk2 - tk);
        let b = (u - tk) / (tk1 - tk);
        let p1 = (1.0 - a1) * d0 + a1 * d1;
        let p2 = (1.0 - a2) * d1 + a2 * d2;
        let value = (1.0 - b) * p1 + b * p2;
        let du = 2.0 * (p2 - p1) / (tk1 - tk);
        let dcontrols = [
            (1.0 - b) * (1.0 - a1),
            (1.0 - b) * a1 + b * (1.0 - a2),
            b * a2,
        ];
        let mut g = [0.0; 4];
        if with_knots {
            let sq = |x: f64| x * x;
            let g_km1 = (1.0 - b) * (d1 - d0) * (u - tk1) / sq(tk1 - tkm1);
            let g_k =
                (p2 - p1) * (u - tk1) / sq(tk1 - tk) + b * (d2 - d1) * (u - tk2) / sq(tk2 - tk);
            let g_k1 = -(p2 - p1) * (u - tk) / sq(tk1 - tk)
                - (1.0 - b) * (d1 - d0) * (u - tkm1) / sq(tk1 - tkm1);
            let g_k2 = -b * (d2 - d1) * (u - tk) / sq(tk2 - tk);
            g = [g_km1, g_k, g_k1, g_k2];
        }
        let e = AlphaEval {
            value,
            du,
            first_control: k - 2,
            dcontrols,
            dknots: Vec::new(),
        };
        (e, g)
    }

    /// Greville abscissae `(t_{i+1} + t_{i+2})/2` of the control values (where each c_i "sits").
    pub fn greville(&self) -> Vec<f64> {
        (0..self.controls.len())
            .map(|i| 0.5 * (self.t(i + 1) + self.t(i + 2)))
            .collect()
    }

    /// Sets control i (used by the genus switch to snap c_0 = c_L = 1).
    pub fn set_control(&mut self, i: usize, value: f64) {
        self.controls[i] = value.clamp(0.0, 1.0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The sparse knot derivatives are the dense ones, bit for bit (zeros elsewhere), on a
    /// non-uniform spline with a double knot, at knots, ends and between.
    #[test]
    fn sparse_knot_derivatives_equal_the_dense_ones() {
        for l in [2, 3, 9] {
            let mut f = Spline::linear(l).unwrap();
            let mut q = f.params();
            for (i, x) in q.iter_mut().enumerate().skip(l + 1) {
                *x += 0.05 * (i as f64).sin();
            }
            if l == 9 {
                q[l + 3] = q[l + 2]; // a double knot
            }
            f.set_params(&q);
            f.project();
            for k in 0..=400 {
                let u = -FRAC_PI_2 + std::f64::consts::PI * k as f64 / 400.0;
                let dense = f.eval(u);
                let (e, sparse) = f.eval_sparse(u);
                let mut d = vec![0.0; l - 2];
                for &(j, g) in sparse.iter().flatten() {
                    d[j] = g;
                }
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&d), bits(&dense.dknots), "L = {l}, u = {u}");
                assert_eq!(
                    AlphaEval {
                        dknots: dense.dknots.clone(),
                        ..e
                    },
                    dense
                );
            }
        }
    }
}
