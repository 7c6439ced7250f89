//! [`RenderOptions`]: image size, camera direction, colours, splat size; validated builders.

use nalgebra::Vector3;

/// Smallest image side [`RenderOptions::with_size`] accepts, in pixels.
pub const MIN_SIDE_PX: u32 = 16;
/// Largest image side [`RenderOptions::with_size`] accepts, in pixels. Drawing takes about
/// 19 bytes per supersampled pixel (colour and two f64 depth buffers), so about 80 bytes per
/// image pixel at the default supersampling of 2: some 5 GB at 8192 × 8192.
pub const MAX_SIDE_PX: u32 = 8192;

/// A builder was given a value outside its valid range.
///
/// `name` is the option (as in the builder's name), `value` the rejected value as text and
/// `expected` the valid range in words.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("invalid {name} = {value}: expected {expected}")]
pub struct OptionError {
    /// The option's name, e.g. `"width"`.
    pub name: &'static str,
    /// The rejected value, formatted with `{:?}`.
    pub value: String,
    /// The valid range, e.g. `"16 ..= 8192"`.
    pub expected: &'static str,
}

pub(crate) fn check<T: std::fmt::Debug>(
    ok: bool,
    name: &'static str,
    value: T,
    expected: &'static str,
) -> Result<(), OptionError> {
    if ok {
        Ok(())
    } else {
        Err(OptionError {
            name,
            value: format!("{value:?}"),
            expected,
        })
    }
}

/// How [`render`](super::render) draws a scene.
///
/// Start from [`RenderOptions::DEFAULT`] and change fields with the `with_*` builders, which
/// validate. The camera is orthographic and looks at the centre of the scene's bounding sphere
/// from direction `view_dir`; the sphere fills the shorter image side less `margin`.
#[non_exhaustive]
#[derive(Debug, Clone, PartialEq)]
pub struct RenderOptions {
    /// Image width in pixels, 16 ..= 8192. Default value: 640.
    pub width: u32,
    /// Image height in pixels, 16 ..= 8192. Default value: 480.
    pub height: u32,
    /// Direction from the scene centre towards the camera (any length > 0; normalised when
    /// used). Default value: (1, 1, 0.8).
    pub view_dir: Vector3<f64>,
    /// World direction that should point up in the image (any length > 0). When it is parallel
    /// to `view_dir`, +y is used instead (or +x if `view_dir` is along y). Default value: (0, 0, 1).
    pub up: Vector3<f64>,
    /// Background colour (RGB). Default value: (255, 255, 255), white.
    pub background: [u8; 3],
    /// Base colour of front faces (the side the outward normal points to). Default value:
    /// (150, 180, 215), light steel blue.
    pub front_color: [u8; 3],
    /// Base colour of back faces, so that open or inside-out meshes are obvious. Default value:
    /// (215, 90, 75), brick red.
    pub back_color: [u8; 3],
    /// Colour of data points when the scene has no per-point values. Default value:
    /// (255, 140, 0), orange.
    pub point_color: [u8; 3],
    /// Radius of a data-point splat in pixels, 0.5 ..= 50. Default value: 2.5.
    pub point_radius_px: f64,
    /// How far behind the mesh surface (as a fraction of the scene's bounding radius) a point
    /// may lie and still be drawn, so points on the surface are not lost to depth quantisation
    /// or the mesh's chordal error; 0 ..= 1. Default value: 0.02.
    pub point_depth_bias: f64,
    /// Fraction of the half shorter image side left free around the bounding sphere,
    /// 0 ..= 0.9. Default value: 0.12.
    pub margin: f64,
    /// Supersampling factor per axis, 1 ..= 4: the mesh and points are drawn at this many
    /// times the resolution and box-filtered down, which smooths silhouettes (at k² times the
    /// work); 1 gives hard, exactly-coloured pixels. Default value: 2.
    pub supersample: u32,
    /// Draw the axis triad (bottom left), the scale bar (bottom right) and, with per-point
    /// values, the colour legend (right). Default value: true.
    pub overlay: bool,
}

impl RenderOptions {
    /// The defaults listed on each field.
    pub const DEFAULT: RenderOptions = RenderOptions {
        width: 640,
        height: 480,
        view_dir: Vector3::new(1.0, 1.0, 0.8),
        up: Vector3::new(0.0, 0.0, 1.0),
        background: [255, 255, 255],
        front_color: [150, 180, 215],
        back_color: [215, 90, 75],
        point_color: [255, 140, 0],
        point_radius_px: 2.5,
        point_depth_bias: 0.02,
        margin: 0.12,
        supersample: 2,
        overlay: true,
    };

    /// Sets the image size in pixels; each side must be in 16 ..= 8192 ([`MIN_SIDE_PX`],
    /// [`MAX_SIDE_PX`]).
    pub fn with_size(mut self, width: u32, height: u32) -> Result<Self, OptionError> {
        let sides = MIN_SIDE_PX..=MAX_SIDE_PX;
        check(sides.contains(&width), "width", width, "16 ..= 8192")?;
        check(sides.contains(&height), "height", height, "16 ..= 8192")?;
        self.width = width;
        self.height = height;
        Ok(self)
    }

    /// Sets the direction towards the camera; must be finite and non-zero.
    pub fn with_view_dir(mut self, v: Vector3<f64>) -> Result<Self, OptionError> {
        let ok = v.iter().all(|c| c.is_finite()) && v.norm() > 1e-12;
        check(ok, "view_dir", v.as_slice(), "a finite non-zero vector")?;
        self.view_dir = v;
        Ok(self)
    }

    /// Sets the world up direction; must be finite and non-zero.
    pub fn with_up(mut self, v: Vector3<f64>) -> Result<Self, OptionError> {
        let ok = v.iter().all(|c| c.is_finite()) && v.norm() > 1e-12;
        check(ok, "up", v.as_slice(), "a finite non-zero vector")?;
        self.up = v;
        Ok(self)
    }

    /// Sets the background colour.
    pub fn with_background(mut self, c: [u8; 3]) -> Self {
        self.background = c;
        self
    }

    /// Sets the front-face and back-face base colours.
    pub fn with_face_colors(mut self, front: [u8; 3], back: [u8; 3]) -> Self {
        self.front_color = front;
        self.back_color = back;
        self
    }

    /// Sets the colour of points without values.
    pub fn with_point_color(mut self, c: [u8; 3]) -> Self {
        self.point_color = c;
        self
    }

    /// Sets the splat radius in pixels, 0.5 ..= 50.
    pub fn with_point_radius_px(mut self, r: f64) -> Result<Self, OptionError> {
        check(
            (0.5..=50.0).contains(&r),
            "point_radius_px",
            r,
            "0.5 ..= 50",
        )?;
        self.point_radius_px = r;
        Ok(self)
    }

    /// Sets the depth bias as a fraction of the bounding radius, 0 ..= 1.
    pub fn with_point_depth_bias(mut self, b: f64) -> Result<Self, OptionError> {
        check((0.0..=1.0).contains(&b), "point_depth_bias", b, "0 ..= 1")?;
        self.point_depth_bias = b;
        Ok(self)
    }

    /// Sets the margin fraction, 0 ..= 0.9.
    pub fn with_margin(mut self, m: f64) -> Result<Self, OptionError> {
        check((0.0..=0.9).contains(&m), "margin", m, "0 ..= 0.9")?;
        self.margin = m;
        Ok(self)
    }

    /// Sets the supersampling factor, 1 ..= 4.
    pub fn with_supersample(mut self, k: u32) -> Result<Self, OptionError> {
        check((1..=4).contains(&k), "supersample", k, "1 ..= 4")?;
        self.supersample = k;
        Ok(self)
    }

    /// Turns the triad, scale bar and legend on or off.
    pub fn with_overlay(mut self, on: bool) -> Self {
        self.overlay = on;
        self
    }
}

impl RenderOptions {
    /// These options with every field forced into its valid range (fields are public, so a
    /// caller may have set them directly): sizes and numbers are clamped, NaN numbers and
    /// zero or non-finite vectors become their defaults. The renderer uses this copy.
    pub fn sanitized(&self) -> RenderOptions {
        let d = &Self::DEFAULT;
        let num =
            |v: f64, lo: f64, hi: f64, def: f64| if v.is_nan() { def } else { v.clamp(lo, hi) };
        let vec = |v: Vector3<f64>, def: Vector3<f64>| {
            if v.iter().all(|c| c.is_finite()) && v.norm() > 1e-12 {
                v
            } else {
                def
            }
        };
        RenderOptions {
            width: self.width.clamp(16, 8192),
            height: self.height.clamp(16, 8192),
            view_dir: vec(self.view_dir, d.view_dir),
            up: vec(self.up, d.up),
            point_radius_px: num(self.point_radius_px, 0.5, 50.0, d.point_radius_px),
            point_depth_bias: num(self.point_depth_bias, 0.0, 1.0, d.point_depth_bias),
            margin: num(self.margin, 0.0, 0.9, d.margin),
            supersample: self.supersample.clamp(1, 4),
            ..self.clone()
        }
    }
}

impl Default for RenderOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}
