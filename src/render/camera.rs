//! The orthographic camera: a right-handed view basis and a fit to the scene's bounding sphere.
//!
//! With `b` the unit direction towards the camera (`view_dir`), `r = normalize(up × b)` and
//! `t = b × r`, a world point `p` maps to pixel coordinates
//!
//! ```text
//! x_px = W/2 + s · (p − c)·r        y_px = H/2 − s · (p − c)·t        depth = (p − c)·b
//! ```
//!
//! where `c` is the bounding-sphere centre, `s = (1 − margin) · min(W, H) / 2 / R` pixels per
//! scene unit (`R` the bounding radius) and larger depth is nearer the camera.

use nalgebra::Vector3;

use super::options::RenderOptions;

/// An orthographic camera fitted to a bounding sphere.
#[derive(Debug, Clone, PartialEq)]
pub struct Camera {
    /// Centre of the bounding sphere (scene units); the image centre looks at it.
    pub center: Vector3<f64>,
    /// Radius of the bounding sphere (scene units, > 0).
    pub radius: f64,
    /// Unit image-right direction in the world.
    pub right: Vector3<f64>,
    /// Unit image-up direction in the world.
    pub up: Vector3<f64>,
    /// Unit direction from the scene towards the camera.
    pub back: Vector3<f64>,
    /// Pixels per scene unit.
    pub scale: f64,
    /// Image width and height in pixels.
    pub size: (u32, u32),
}

/// The bounding sphere `(centre, radius)` of `points`: centre of the axis-aligned box, radius
/// the largest distance from it. Non-finite points are skipped; with none left, or radius 0,
/// the radius is 1 (so a lone point still gets a sensible scale).
pub fn bounding_sphere<'a>(
    points: impl Iterator<Item = &'a Vector3<f64>> + Clone,
) -> (Vector3<f64>, f64) {
    let finite = points.filter(|p| p.iter().all(|c| c.is_finite()));
    let mut lo = Vector3::repeat(f64::INFINITY);
    let mut hi = Vector3::repeat(f64::NEG_INFINITY);
    for p in finite.clone() {
        lo = lo.inf(p);
        hi = hi.sup(p);
    }
    if lo.x > hi.x {
        return (Vector3::zeros(), 1.0);
    }
    let c = (lo + hi) / 2.0;
    let r = finite.map(|p| (p - c).norm()).fold(0.0, f64::max);
    (c, if r > 0.0 { r } else { 1.0 })
}

/// The view basis `(right, up, back)` for a direction towards the camera and a world up.
///
/// When `up` is (nearly) parallel to `view_dir` (sine of the angle below 1e-6), the up
/// direction falls back to +y, or to +x when `view_dir` itself is nearly along y.
pub fn view_basis(view_dir: Vector3<f64>, up: Vector3<f64>) -> [Vector3<f64>; 3] {
    let b = view_dir.normalize();
    let mut u = up.normalize();
    if u.cross(&b).norm() < 1e-6 {
        u = if b.y.abs() < 0.9 {
            Vector3::y()
        } else {
            Vector3::x()
        };
    }
    let r = u.cross(&b).normalize();
    let t = b.cross(&r);
    [r, t, b]
}

impl Camera {
    /// Fits the camera of `opts` to the bounding sphere `(center, radius)`.
    pub fn fit(center: Vector3<f64>, radius: f64, opts: &RenderOptions) -> Camera {
        Self::fit_view(center, radius, opts, opts.view_dir)
    }

    /// As [`Camera::fit`] but looking from `view_dir` instead of `opts.view_dir`.
    pub fn fit_view(
        center: Vector3<f64>,
        radius: f64,
        opts: &RenderOptions,
        view_dir: Vector3<f64>,
    ) -> Camera {
        Self::fit_view_reserving(center, radius, opts, view_dir, 0)
    }

    /// As [`Camera::fit_view`] but keeping `right_px` pixels (less than the width) free on the
    /// right: the sphere fills the remaining `W − right_px` × `H` area less the margin, centred
    /// in it. `right_px = 0` is [`Camera::fit_view`].
    pub fn fit_view_reserving(
        center: Vector3<f64>,
        radius: f64,
        opts: &RenderOptions,
        view_dir: Vector3<f64>,
        right_px: u32,
    ) -> Camera {
        let [right, up, back] = view_basis(view_dir, opts.up);
        let strip = right_px.min(opts.width.saturating_sub(1));
        let half = (opts.width - strip).min(opts.height) as f64 / 2.0;
        let scale = (1.0 - opts.margin) * half / radius;
        Camera {
            // shift the looked-at point right so the sphere's centre lands strip/2 px left
            center: center + right * (strip as f64 / 2.0 / scale),
            radius,
            right,
            up,
            back,
            scale,
            size: (opts.width, opts.height),
        }
    }

    /// Pixel coordinates and depth `(x_px, y_px, depth)` of world point `p` (module formula).
    pub fn project(&self, p: &Vector3<f64>) -> (f64, f64, f64) {
        let d = p - self.center;
        (
            self.size.0 as f64 / 2.0 + self.scale * d.dot(&self.right),
            self.size.1 as f64 / 2.0 - self.scale * d.dot(&self.up),
            d.dot(&self.back),
        )
    }

    /// Image-plane direction `(dx, dy)` in pixels (y down) of a world direction `v`, unscaled.
    pub fn screen_dir(&self, v: &Vector3<f64>) -> (f64, f64) {
        (v.dot(&self.right), -v.dot(&self.up))
    }
}
