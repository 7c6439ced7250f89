//! Synthetic range data: sampling a model's surface like a scanner would (the paper's
//! "CAD generated" data).
//!
//! * [`sample_surface`]: approximately area-uniform samples of the whole surface. A fine
//!   (u, v) grid is weighted by the area of its cells; inside a cell (u, v) is drawn uniformly and
//!   the point is evaluated on the exact surface, so every sample lies on the model.
//! * [`sample_view`]: an orthographic range scanner looking from direction `view`: rays uniform in
//!   the image plane, the first hit of each ray found on a fine triangulation and then refined by
//!   Newton's method on the exact surface, so occlusion is handled and hits are exact.
//!
//! Noise is isotropic Gaussian with standard deviation σ in model units, at most
//! [`MAX_NOISE_PER_SIZE`] times the model's size. Every sample returned is finite.

use crate::math::Vec3;
use crate::model::Model;
use crate::primitive::Uv;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::{FRAC_PI_2, PI};

/// Resolution of the fine parameter grid used by the samplers (cells per side).
const FINE: usize = 160;

/// Why sampling failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SampleError {
    /// The view direction is zero or not finite.
    #[error("view direction {0:?} must be a finite non-zero vector")]
    BadView([f64; 3]),
    /// The noise level is negative or not finite.
    #[error("noise sigma {} must be finite and >= 0", plain(*.0))]
    BadNoise(f64),
    /// No ray hit the model.
    #[error("no ray hit the model after {0} tries")]
    NoHit(usize),
    /// More samples asked for than [`MAX_SAMPLES`].
    #[error("{0} points asked for; at most {MAX_SAMPLES}")]
    TooMany(usize),
    /// The noise level exceeds [`MAX_NOISE_PER_SIZE`] times the model's size.
    #[error(
        "noise sigma {} exceeds the model's size, about {} (the diagonal of its bounding box): \
         the samples would hold no trace of its shape",
        plain(*sigma),
        crate::math::format::format_number(*size)
    )]
    NoiseTooLarge {
        /// The noise level asked for.
        sigma: f64,
        /// The diagonal of the bounding box of the model's surface (model units).
        size: f64,
    },
    /// The model's surface reaches beyond the f64 range: points of the fine (u, v) grid the
    /// samplers weigh and aim by are not finite.
    #[error(
        "the model's surface reaches beyond the f64 range ({count} of the {n} points of the \
         sampling grid are not finite)"
    )]
    SurfaceNotFinite {
        /// How many grid points are not finite.
        count: usize,
        /// How many grid points there are.
        n: usize,
    },
    /// Some samples are not finite: the model, with its noise, reaches beyond the f64 range.
    #[error("{count} of {n} samples are not finite (the model, with its noise, reaches beyond the f64 range)")]
    NotFinite {
        /// How many samples are not finite.
        count: usize,
        /// How many were drawn.
        n: usize,
    },
}

/// `x` in full (shortest round-trip digits), in exponent notation outside 1e-4 ..= 1e6.
fn plain(x: f64) -> String {
    if x == 0.0 || (1e-4..1e6).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// Largest noise σ the samplers accept, as a multiple of the model's size (the diagonal of the
/// bounding box of its surface, sampled on the fine grid): noise beyond the size of the whole
/// model leaves no trace of its shape. With it, the samples of a model whose surface is finite
/// stay finite unless the model reaches within about 40 sizes of the f64 range (±1.8e308);
/// those are refused as [`SampleError::NotFinite`].
pub const MAX_NOISE_PER_SIZE: f64 = 1.0;

/// [`SampleError::SurfaceNotFinite`] when a point of the grid `g` is not finite, and
/// [`SampleError::NoiseTooLarge`] when σ exceeds [`MAX_NOISE_PER_SIZE`] times the diagonal of
/// its bounding box (a diagonal that overflows bounds nothing).
fn check_grid(g: &[Vec3], sigma: f64) -> Result<(), SampleError> {
    let count = g
        .iter()
        .filter(|p| !p.iter().all(|c| c.is_finite()))
        .count();
    if count > 0 {
        return Err(SampleError::SurfaceNotFinite { count, n: g.len() });
    }
    let (mut lo, mut hi) = (Vec3::repeat(f64::INFINITY), Vec3::repeat(f64::NEG_INFINITY));
    for p in g {
        lo = lo.inf(p);
        hi = hi.sup(p);
    }
    // Scaled, so that the squares of a tiny model's extent do not underflow to 0.
    let d = hi - lo;
    let m = d.amax();
    let size = if m > 0.0 { m * (d / m).norm() } else { 0.0 };
    if sigma > MAX_NOISE_PER_SIZE * size {
        return Err(SampleError::NoiseTooLarge { sigma, size });
    }
    Ok(())
}

/// The samples, or [`SampleError::NotFinite`] when any of them is not finite.
fn all_finite(out: Vec<Sample>) -> Result<Vec<Sample>, SampleError> {
    let count = out
        .iter()
        .filter(|s| !s.point.iter().all(|c| c.is_finite()))
        .count();
    if count > 0 {
        return Err(SampleError::NotFinite {
            count,
            n: out.len(),
        });
    }
    Ok(out)
}

/// Most samples one call draws: 100 million points take 2.4 GB as f64 coordinates alone.
pub const MAX_SAMPLES: usize = 100_000_000;

/// [`SampleError::TooMany`] above [`MAX_SAMPLES`].
fn check_count(n: usize) -> Result<(), SampleError> {
    if n > MAX_SAMPLES {
        Err(SampleError::TooMany(n))
    } else {
        Ok(())
    }
}

/// A sample with the material point it came from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// World position (noise included).
    pub point: Vec3,
    /// Where on the model it was taken.
    pub u: f64,
    /// Where on the model it was taken.
    pub v: f64,
}

fn grid_u(i: usize) -> f64 {
    -FRAC_PI_2 + PI * i as f64 / FINE as f64
}
fn grid_v(j: usize) -> f64 {
    -PI + 2.0 * PI * j as f64 / FINE as f64
}

/// World positions of the fine (FINE+1)² grid, row-major in u.
fn fine_grid(model: &Model) -> Vec<Vec3> {
    let mut p = Vec::with_capacity((FINE + 1) * (FINE + 1));
    for i in 0..=FINE {
        for j in 0..=FINE {
            p.push(model.position(&Uv::new(grid_u(i), grid_v(j))));
        }
    }
    p
}

/// Standard normal deviate (Box–Muller).
pub(crate) fn gauss(r: &mut ChaCha8Rng) -> f64 {
    let u1: f64 = r.random_range(f64::MIN_POSITIVE..1.0);
    let u2: f64 = r.random();
    (-2.0 * u1.ln()).sqrt() * (2.0 * PI * u2).cos()
}

/// `p` plus Gaussian noise σ on each coordinate (`p` itself for σ = 0).
pub(crate) fn add_noise(p: Vec3, sigma: f64, r: &mut ChaCha8Rng) -> Vec3 {
    if sigma == 0.0 {
        return p;
    }
    p + Vec3::new(gauss(r), gauss(r), gauss(r)) * sigma
}

/// `n` approximately area-uniform samples of the whole surface, with Gaussian noise σ
/// (finite, ≥ 0 and at most [`MAX_NOISE_PER_SIZE`] times the model's size).
///
/// Errors: [`SampleError::BadNoise`], [`SampleError::TooMany`],
/// [`SampleError::SurfaceNotFinite`], [`SampleError::NoiseTooLarge`],
/// [`SampleError::NotFinite`].
pub fn sample_surface(
    model: &Model,
    n: usize,
    sigma: f64,
    seed: u64,
) -> Result<Vec<Sample>, SampleError> {
    if !(sigma >= 0.0 && sigma.is_finite()) {
        return Err(SampleError::BadNoise(sigma));
    }
    check_count(n)?;
    let g = fine_grid(model);
    check_grid(&g, sigma)?;
    let at = |i: usize, j: usize| g[i * (FINE + 1) + j];
    let mut cdf = Vec::with_capacity(FINE * FINE);
    let mut total = 0.0;
    for i in 0..FINE {
        for j in 0..FINE {
            let (a, b, c, d) = (at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
            let area = 0.5 * ((b - a).cross(&(c - a)).norm() + (c - a).cross(&(d - a)).norm());
            total += if area.is_finite() { area } else { 0.0 };
            cdf.push(total);
        }
    }
    let mut r = ChaCha8Rng::seed_from_u64(seed);
    let mut out = Vec::with_capacity(n);
    for _ in 0..n {
        let x = r.random_range(0.0..total.max(f64::MIN_POSITIVE));
        let cell = cdf.partition_point(|&c| c <= x).min(FINE * FINE - 1);
        let (i, j) = (cell / FINE, cell % FINE);
        let u = grid_u(i) + r.random_range(0.0..1.0) * PI / FINE as f64;
        let v = grid_v(j) + r.random_range(0.0..1.0) * 2.0 * PI / FINE as f64;
        let p = model.position(&Uv::new(u, v));
        out.push(Sample {
            point: add_noise(p, sigma, &mut r),
            u,
            v,
        });
    }
    all_finite(out)
}

/// Orthonormal image-plane basis (e1, e2) for a camera looking along −d.
fn view_basis(d: &Vec3) -> (Vec3, Vec3) {
    let helper = if d.z.abs() < 0.9 {
        Vec3::z()
    } else {
        Vec3::x()
    };
    let e1 = helper.cross(d).normalize();
    (e1, d.cross(&e1))
}

struct Triangle {
    ab: [(f64, f64); 3],
    depth: [f64; 3],
    uv: [(f64, f64); 3],
}

/// `n` hits of an orthographic scanner placed in direction `view` (first surface hit per ray),
/// with Gaussian noise σ (finite, ≥ 0 and at most [`MAX_NOISE_PER_SIZE`] times the model's
/// size). Fewer than `n` when the rays keep missing: it gives up after 200 · max(n, 10) rays.
///
/// Errors: [`SampleError::BadView`], [`SampleError::BadNoise`], [`SampleError::TooMany`],
/// [`SampleError::SurfaceNotFinite`], [`SampleError::NoiseTooLarge`], [`SampleError::NoHit`]
/// (not one hit), [`SampleError::NotFinite`].
pub fn sample_view(
    model: &Model,
    n: usize,
    view: [f64; 3],
    sigma: f64,
    seed: u64,
) -> Result<Vec<Sample>, SampleError> {
    let d = Vec3::from(view);
    let big = d.amax();
    if !(big > 0.0 && big.is_finite()) {
        return Err(SampleError::BadView(view));
    }
    check_count(n)?;
    // Scaled by its largest component when its norm overflows (that of (1e200, 0, 0) does) or
    // underflows; otherwise as given, so that every scan drawn before stays the same.
    let d = if d.norm().is_normal() { d } else { d / big };
    if !(sigma >= 0.0 && sigma.is_finite()) {
        return Err(SampleError::BadNoise(sigma));
    }
    let d = d.normalize();
    let (e1, e2) = view_basis(&d);
    let g = fine_grid(model);
    check_grid(&g, sigma)?;
    let proj = |p: &Vec3| (p.dot(&e1), p.dot(&e2));
    let mut tris = Vec::new();
    for i in 0..FINE {
        for j in 0..FINE {
            let idx = [(i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)];
            for t in [[0, 1, 2], [0, 2, 3]] {
                let k = t.map(|m| idx[m]);
                let p = k.map(|(i, j)| g[i * (FINE + 1) + j]);
                tris.push(Triangle {
                    ab: p.map(|q| proj(&q)),
                    depth: p.map(|q| q.dot(&d)),
                    uv: k.map(|(i, j)| (grid_u(i), grid_v(j))),
                });
            }
        }
    }
    let bins = Bins::new(&tris);
    // A model too large for f64 projections has no finite extent to shoot rays over.
    if !(bins.lo.0 < bins.hi.0 && bins.lo.1 < bins.hi.1) {
        return Err(SampleError::NoHit(0));
    }
    let mut r = ChaCha8Rng::seed_from_u64(seed);
    let mut out = Vec::with_capacity(n);
    let max_tries = 200 * n.max(10);
    let mut tries = 0;
    let size = model.size() * 2.0 + 1.0;
    while out.len() < n && tries < max_tries {
        tries += 1;
        let a = r.random_range(bins.lo.0..bins.hi.0);
        let b = r.random_range(bins.lo.1..bins.hi.1);
        let Some((uv0, _)) = bins.first_hit(&tris, a, b) else {
            continue;
        };
        let origin = e1 * a + e2 * b;
        if let Some((u, v)) = refine_hit(model, origin, d, uv0, size) {
            let p = model.position(&Uv::new(u, v));
            out.push(Sample {
                point: add_noise(p, sigma, &mut r),
                u,
                v,
            });
        }
    }
    if out.is_empty() && n > 0 {
        return Err(SampleError::NoHit(tries));
    }
    all_finite(out)
}

/// Newton on `x(u, v) − (o + t d) = 0` from the triangle hit; returns (u, v) when converged.
fn refine_hit(
    model: &Model,
    o: Vec3,
    d: Vec3,
    (mut u, mut v): (f64, f64),
    size: f64,
) -> Option<(f64, f64)> {
    let mut jac = Vec::new();
    for _ in 0..30 {
        let e = model.eval(&Uv::new(u, v), &mut jac);
        let t = (e.x - o).dot(&d);
        let res = e.x - (o + d * t);
        if res.norm() < 1e-12 * size {
            return Some((u, v));
        }
        let m = nalgebra::Matrix3::from_columns(&[e.xu, e.xv, -d]);
        let step = m.lu().solve(&(-res))?;
        u = (u + step.x.clamp(-0.05, 0.05)).clamp(-FRAC_PI_2, FRAC_PI_2);
        v += step.y.clamp(-0.05, 0.05);
    }
    None
}

/// Uniform 2-D binning of projected triangles.
struct Bins {
    lo: (f64, f64),
    hi: (f64, f64),
    n: usize,
    cells: Vec<Vec<u32>>,
}

impl Bins {
    fn new(tris: &[Triangle]) -> Self {
        let mut lo = (f64::INFINITY, f64::INFINITY);
        let mut hi = (f64::NEG_INFINITY, f64::NEG_INFINITY);
        for t in tris {
            for &(a, b) in &t.ab {
                lo = (lo.0.min(a), lo.1.min(b));
                hi = (hi.0.max(a), hi.1.max(b));
            }
        }
        let pad = 1e-9 * (hi.0 - lo.0 + hi.1 - lo.1 + 1.0);
        let (lo, hi) = ((lo.0 - pad, lo.1 - pad), (hi.0 + pad, hi.1 + pad));
        let n = 128;
        let mut cells = vec![Vec::new(); n * n];
        let cell_of = |x: f64, l: f64, h: f64| {
            (((x - l) / (h - l)) * n as f64).clamp(0.0, n as f64 - 1.0) as usize
        };
        for (k, t) in tris.iter().enumerate() {
            let (mut a0, mut a1, mut b0, mut b1) = (n, 0, n, 0);
            for &(a, b) in &t.ab {
                let (ca, cb) = (cell_of(a, lo.0, hi.0), cell_of(b, lo.1, hi.1));
                (a0, a1, b0, b1) = (a0.min(ca), a1.max(ca), b0.min(cb), b1.max(cb));
            }
            for ca in a0..=a1 {
                for cb in b0..=b1 {
                    cells[ca * n + cb].push(k as u32);
                }
            }
        }
        Self { lo, hi, n, cells }
    }

    /// The nearest (largest depth along d) triangle hit at image point (a, b): interpolated (u, v).
    fn first_hit(&self, tris: &[Triangle], a: f64, b: f64) -> Option<((f64, f64), f64)> {
        let n = self.n as f64;
        let ca = (((a - self.lo.0) / (self.hi.0 - self.lo.0)) * n).clamp(0.0, n - 1.0) as usize;
        let cb = (((b - self.lo.1) / (self.hi.1 - self.lo.1)) * n).clamp(0.0, n - 1.0) as usize;
        let mut best: Option<((f64, f64), f64)> = None;
        for &k in &self.cells[ca * self.n + cb] {
            let t = &tris[k as usize];
            let Some(w) = barycentric(t.ab, (a, b)) else {
                continue;
            };
            let depth = w[0] * t.depth[0] + w[1] * t.depth[1] + w[2] * t.depth[2];
            if best.is_none_or(|(_, bd)| depth > bd) {
                let u = w[0] * t.uv[0].0 + w[1] * t.uv[1].0 + w[2] * t.uv[2].0;
                let v = w[0] * t.uv[0].1 + w[1] * t.uv[1].1 + w[2] * t.uv[2].1;
                best = Some(((u, v), depth));
            }
        }
        best
    }
}

/// Barycentric coordinates of p in the 2-D triangle, if inside (and the triangle is not degenerate).
fn barycentric(t: [(f64, f64); 3], p: (f64, f64)) -> Option<[f64; 3]> {
    let [(x0, y0), (x1, y1), (x2, y2)] = t;
    let det = (x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0);
    if det.abs() < 1e-300 {
        return None;
    }
    let l1 = ((p.0 - x0) * (y2 - y0) - (x2 - x0) * (p.1 - y0)) / det;
    let l2 = ((x1 - x0) * (p.1 - y0) - (p.0 - x0) * (y1 - y0)) / det;
    let l0 = 1.0 - l1 - l2;
    (l0 >= 0.0 && l1 >= 0.0 && l2 >= 0.0).then_some([l0, l1, l2])
}
