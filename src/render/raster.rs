//! A small deterministic software z-buffer renderer for a triangle mesh and data points.
//!
//! Why our own: no maintained pure-Rust 3-D software rasterizer exists (the GPU crates need a
//! device, which CI and headless machines lack), and a z-buffer for one mesh and a point cloud
//! is ~200 lines we can make bit-for-bit deterministic: one thread, a fixed face and point
//! order, no hash maps, no clocks.
//!
//! Pipeline: the orthographic [`Camera`] is fitted to the bounding sphere of mesh vertices and
//! points; faces are rasterized at pixel centres with affine (exact for orthographic)
//! interpolation of depth and per-vertex normals; a face whose geometric normal points away
//! from the camera is a *back face* and is drawn in [`RenderOptions::back_color`]. Shading is
//! Lambert + Blinn highlight from one directional light fixed to the camera (upper left, in
//! front), a weak mirrored fill light and ambient. Points are disc splats, depth-tested against the mesh with a bias, then
//! the image is box-filtered down from [`RenderOptions::supersample`]× resolution and the
//! overlays (axis triad, scale bar, legend) are drawn on it. With a legend, the camera keeps
//! [`LEGEND_STRIP_PX`] free on the right ([`scene_camera`]), so the legend never covers the model.

use nalgebra::Vector3;

use super::camera::{bounding_sphere, Camera};
use super::colormap;
use super::image::Image;
use super::options::RenderOptions;
use super::overlay;
use crate::mesh::TriMesh;

/// What to draw: an optional mesh and data points with optional per-point values.
#[derive(Debug, Clone, Default)]
pub struct Scene<'a> {
    /// The surface, faces counter-clockwise seen from outside (may be absent).
    pub mesh: Option<&'a TriMesh>,
    /// Data points in the same (world) units as the mesh; non-finite points are skipped.
    pub points: Vec<Vector3<f64>>,
    /// One value per point (e.g. distance to the surface, scene units), coloured by
    /// [`colormap::viridis`] over the finite values' `[min, max]`, which the legend shows.
    /// NaN values are drawn grey. `None`: all points in [`RenderOptions::point_color`].
    pub point_values: Option<Vec<f64>>,
    /// What the values are, with unit (e.g. `"distance (m)"`), written beside the legend.
    /// Printable ASCII reads best (the built-in font has no other glyphs but α and π).
    pub value_label: Option<String>,
    /// Fixed colour range `(lo, hi)` for `point_values` instead of their min and max, e.g.
    /// `(0, p95)` so a few far points do not wash out the rest; values outside are clamped and,
    /// when some exceed `hi`, the legend's top label reads `hi+`. `None`: the values' range.
    pub value_range: Option<(f64, f64)>,
}

impl<'a> Scene<'a> {
    /// A scene with just a mesh.
    pub fn with_mesh(mesh: &'a TriMesh) -> Self {
        Scene {
            mesh: Some(mesh),
            ..Scene::default()
        }
    }

    /// The bounding sphere `(centre, radius)` of the mesh's vertices and the points.
    pub fn bounding_sphere(&self) -> (Vector3<f64>, f64) {
        let verts = self.mesh.map(|m| m.vertices.as_slice()).unwrap_or(&[]);
        bounding_sphere(verts.iter().chain(self.points.iter()))
    }
}

/// Renders `scene` from `opts.view_dir`; see the module docs for the pipeline.
///
/// # Panics
/// If `scene.point_values` is `Some` with a length different from `scene.points`.
pub fn render(scene: &Scene, opts: &RenderOptions) -> Image {
    let opts = &opts.sanitized();
    let (c, r) = scene.bounding_sphere();
    render_camera(scene, opts, &scene_camera(scene, opts, c, r, opts.view_dir))
}

/// Width in pixels kept free on the right for the colour legend (see [`legend_strip`]).
pub const LEGEND_STRIP_PX: u32 = 84;

/// The pixels [`render`] keeps free on the right of the image for the colour legend: with the
/// overlay on and per-point values, [`LEGEND_STRIP_PX`] (at most a third of the width), so
/// the legend never covers the model; otherwise 0.
pub fn legend_strip(scene: &Scene, opts: &RenderOptions) -> u32 {
    if opts.overlay && scene.point_values.is_some() {
        LEGEND_STRIP_PX.min(opts.width / 3)
    } else {
        0
    }
}

/// The camera [`render`] uses for `scene` from `view_dir` around the sphere `(c, r)`: fitted
/// to the image less the legend strip, whose centre is the strip-less part's centre.
pub fn scene_camera(
    scene: &Scene,
    opts: &RenderOptions,
    c: Vector3<f64>,
    r: f64,
    view_dir: Vector3<f64>,
) -> Camera {
    Camera::fit_view_reserving(c, r, opts, view_dir, legend_strip(scene, opts))
}

/// Renders `n` views of `scene` at one common scale (the fit depends only on the bounding
/// sphere): `n = 1` is `opts.view_dir`; otherwise front (from −y), side (from +x), oblique
/// (`opts.view_dir`), top (from +z), then further views orbiting z at the oblique elevation.
/// With `opts.overlay` each image is captioned with its view's name (see [`view_names`]), and
/// only the last view carries the colour legend (and its strip); the others are centred in
/// their image at the same scale. Combine them with [`Image::tile`].
pub fn render_views(scene: &Scene, opts: &RenderOptions, n: usize) -> Vec<Image> {
    let opts = &opts.sanitized();
    let (c, r) = scene.bounding_sphere();
    let names = view_names(n);
    view_directions(opts.view_dir, n)
        .into_iter()
        .zip(names)
        .enumerate()
        .map(|(k, (v, name))| {
            let cam = scene_camera(scene, opts, c, r, v);
            let mut img = if k + 1 < n {
                // same scale as the last view, centred, no legend
                let centred = Camera { center: c, ..cam };
                render_camera_legend(scene, opts, &centred, false)
            } else {
                render_camera(scene, opts, &cam)
            };
            if opts.overlay && n > 1 {
                overlay::caption(&mut img, &name, opts.background);
            }
            img
        })
        .collect()
}

/// The names of the views [`render_views`] draws: `front (-y)`, `side (+x)`, `oblique`,
/// `top (+z)`, then `orbit 1`, `orbit 2`, …; `["oblique"]` for `n = 1`.
pub fn view_names(n: usize) -> Vec<String> {
    if n == 1 {
        return vec!["oblique".into()];
    }
    let fixed = ["front (-y)", "side (+x)", "oblique", "top (+z)"];
    (0..n)
        .map(|k| {
            fixed
                .get(k)
                .map(|s| s.to_string())
                .unwrap_or_else(|| format!("orbit {}", k - 3))
        })
        .collect()
}

/// The directions [`render_views`] uses, towards the camera.
pub fn view_directions(oblique: Vector3<f64>, n: usize) -> Vec<Vector3<f64>> {
    if n == 1 {
        return vec![oblique];
    }
    let mut dirs = vec![
        Vector3::new(0.0, -1.0, 0.0),
        Vector3::new(1.0, 0.0, 0.0),
        oblique,
        Vector3::new(0.0, 0.0, 1.0),
    ];
    let o = oblique.normalize();
    let elev = o.z.clamp(-0.99, 0.99);
    let h = (1.0 - elev * elev).sqrt();
    let extra = n.saturating_sub(dirs.len());
    for k in 0..extra {
        let a = std::f64::consts::TAU * (k as f64 + 0.5) / extra as f64;
        dirs.push(Vector3::new(h * a.cos(), h * a.sin(), elev));
    }
    dirs.truncate(n);
    dirs
}

/// Renders with an explicit camera (fit it with the same `opts`, e.g. [`Camera::fit`]).
///
/// # Panics
/// As [`render`].
pub fn render_camera(scene: &Scene, opts: &RenderOptions, cam: &Camera) -> Image {
    render_camera_legend(scene, opts, cam, true)
}

/// [`render_camera`], drawing the colour legend only if `legend` (and the overlay is on).
fn render_camera_legend(scene: &Scene, opts: &RenderOptions, cam: &Camera, legend: bool) -> Image {
    let opts = &opts.sanitized();
    if let Some(v) = &scene.point_values {
        assert_eq!(
            v.len(),
            scene.points.len(),
            "point_values.len() != points.len()"
        );
    }
    // draw at k× resolution, box-filter down; overlays at the final resolution
    let k = opts.supersample;
    let big = RenderOptions {
        width: opts.width * k,
        height: opts.height * k,
        point_radius_px: opts.point_radius_px * k as f64,
        ..opts.clone()
    };
    let big_cam = Camera {
        scale: cam.scale * k as f64,
        size: (big.width, big.height),
        ..cam.clone()
    };
    let mut fb = Frame::new(&big);
    if let Some(mesh) = scene.mesh {
        draw_mesh(&mut fb, mesh, &big_cam, &big);
    }
    let range = scene.point_values.as_deref().map(|v| {
        scene
            .value_range
            .unwrap_or_else(|| colormap::value_range(v))
    });
    draw_points(&mut fb, scene, &big_cam, &big, range, k as f64);
    let mut img = fb.color.downsample(k);
    if opts.overlay {
        overlay::axis_triad(&mut img, cam, opts.background);
        overlay::scale_bar(&mut img, cam, opts.background);
        if let Some(range) = range.filter(|_| legend) {
            let label = scene.value_label.as_deref();
            let over = scene
                .point_values
                .as_deref()
                .is_some_and(|v| v.iter().any(|&x| x > range.1));
            overlay::legend(&mut img, range, over, label, opts.background);
        }
    }
    img
}

struct Frame {
    color: Image,
    zbuf: Vec<f64>,
    pz: Vec<f64>,
    w: usize,
    h: usize,
}

impl Frame {
    fn new(opts: &RenderOptions) -> Frame {
        let (w, h) = (opts.width as usize, opts.height as usize);
        Frame {
            color: Image::new(opts.width, opts.height, opts.background),
            zbuf: vec![f64::NEG_INFINITY; w * h],
            pz: vec![f64::NEG_INFINITY; w * h],
            w,
            h,
        }
    }
}

/// Area-weighted vertex normals: each face adds its unnormalised cross product to its corners.
pub fn vertex_normals(mesh: &TriMesh) -> Vec<Vector3<f64>> {
    if mesh.normals.len() == mesh.vertices.len() {
        return mesh.normals.clone();
    }
    let mut n = vec![Vector3::zeros(); mesh.vertices.len()];
    for f in &mesh.faces {
        let [a, b, c] = f.map(|i| mesh.vertices[i as usize]);
        let fnorm = (b - a).cross(&(c - a));
        for &i in f {
            n[i as usize] += fnorm;
        }
    }
    n.iter()
        .map(|v| v.try_normalize(0.0).unwrap_or_else(Vector3::zeros))
        .collect()
}

fn draw_mesh(fb: &mut Frame, mesh: &TriMesh, cam: &Camera, opts: &RenderOptions) {
    let normals = vertex_normals(mesh);
    let light = light_dir(cam);
    for f in &mesh.faces {
        if f.iter().any(|&i| i as usize >= mesh.vertices.len()) {
            continue;
        }
        let p = f.map(|i| mesh.vertices[i as usize]);
        if p.iter().any(|v| v.iter().any(|c| !c.is_finite())) {
            continue;
        }
        let front = (p[1] - p[0]).cross(&(p[2] - p[0])).dot(&cam.back) >= 0.0;
        let s = p.map(|v| cam.project(&v));
        let n = f.map(|i| normals[i as usize]);
        raster_triangle(fb, &s, |w, depth, fb, idx| {
            if depth <= fb.zbuf[idx] {
                return;
            }
            fb.zbuf[idx] = depth;
            let mut nn = n[0] * w[0] + n[1] * w[1] + n[2] * w[2];
            if !front {
                nn = -nn;
            }
            let base = if front {
                opts.front_color
            } else {
                opts.back_color
            };
            let c = shade(base, nn.try_normalize(1e-12), light, cam.back);
            let (x, y) = ((idx % fb.w) as i64, (idx / fb.w) as i64);
            fb.color.set_pixel(x, y, c);
        });
    }
}

/// Calls `plot(barycentrics, depth, frame, pixel index)` for every pixel centre inside the
/// screen triangle `s` (closed edges; degenerate triangles draw nothing).
fn raster_triangle(
    fb: &mut Frame,
    s: &[(f64, f64, f64); 3],
    mut plot: impl FnMut([f64; 3], f64, &mut Frame, usize),
) {
    let area = edge(s[0], s[1], s[2].0, s[2].1);
    if area.abs() < 1e-12 {
        return;
    }
    let xs = s.map(|v| v.0);
    let ys = s.map(|v| v.1);
    let x0 = (xs.iter().cloned().fold(f64::INFINITY, f64::min) - 0.5)
        .floor()
        .max(0.0) as usize;
    let y0 = (ys.iter().cloned().fold(f64::INFINITY, f64::min) - 0.5)
        .floor()
        .max(0.0) as usize;
    let x1 = (xs.iter().cloned().fold(f64::NEG_INFINITY, f64::max) - 0.5).ceil();
    let y1 = (ys.iter().cloned().fold(f64::NEG_INFINITY, f64::max) - 0.5).ceil();
    let x1 = (x1.max(-1.0) as i64).min(fb.w as i64 - 1);
    let y1 = (y1.max(-1.0) as i64).min(fb.h as i64 - 1);
    for y in y0 as i64..=y1 {
        for x in x0 as i64..=x1 {
            let (px, py) = (x as f64 + 0.5, y as f64 + 0.5);
            let w = [
                edge(s[1], s[2], px, py) / area,
                edge(s[2], s[0], px, py) / area,
                edge(s[0], s[1], px, py) / area,
            ];
            if w.iter().all(|&v| v >= 0.0) {
                let depth = w[0] * s[0].2 + w[1] * s[1].2 + w[2] * s[2].2;
                plot(w, depth, fb, y as usize * fb.w + x as usize);
            }
        }
    }
}

fn edge(a: (f64, f64, f64), b: (f64, f64, f64), x: f64, y: f64) -> f64 {
    (b.0 - a.0) * (y - a.1) - (b.1 - a.1) * (x - a.0)
}

/// The light: a direction fixed to the camera, from the upper left and in front.
fn light_dir(cam: &Camera) -> Vector3<f64> {
    (-0.4 * cam.right + 0.55 * cam.up + 0.75 * cam.back).normalize()
}

const AMBIENT: f64 = 0.28;
const DIFFUSE: f64 = 0.62;
/// A weak fill light from the lower right so the side away from the key light keeps its shape.
const FILL: f64 = 0.22;
const SPECULAR: f64 = 0.18;

/// Colour of a surface of colour `base` with unit normal `n` (towards the viewer's side).
fn shade(
    base: [u8; 3],
    n: Option<Vector3<f64>>,
    light: Vector3<f64>,
    eye: Vector3<f64>,
) -> [u8; 3] {
    let Some(n) = n else {
        return base.map(|c| (c as f64 * AMBIENT) as u8);
    };
    let diff = n.dot(&light).max(0.0);
    let half = (light + eye).normalize();
    let spec = if diff > 0.0 {
        n.dot(&half).max(0.0).powi(40)
    } else {
        0.0
    };
    // the fill light mirrors the key light through the view axis (lower right, in front)
    let fill_dir = 2.0 * light.dot(&eye) * eye - light;
    let k = AMBIENT + DIFFUSE * diff + FILL * n.dot(&fill_dir).max(0.0);
    base.map(|c| {
        (c as f64 * k + 255.0 * SPECULAR * spec)
            .round()
            .clamp(0.0, 255.0) as u8
    })
}

fn draw_points(
    fb: &mut Frame,
    scene: &Scene,
    cam: &Camera,
    opts: &RenderOptions,
    range: Option<(f64, f64)>,
    rim_px: f64,
) {
    let bias = opts.point_depth_bias * cam.radius;
    let r = opts.point_radius_px;
    // A disc pixel other than the centre may sit over steeper surface: allow the depth change
    // of a 60° slope across the splat radius before the mesh hides it.
    let disc_bias = bias + 1.8 * r / cam.scale;
    for (k, p) in scene.points.iter().enumerate() {
        if p.iter().any(|c| !c.is_finite()) {
            continue;
        }
        let (x, y, depth) = cam.project(p);
        let (cx, cy) = (x.floor() as i64, y.floor() as i64);
        let inside = cx >= 0 && cy >= 0 && (cx as usize) < fb.w && (cy as usize) < fb.h;
        if inside && depth + bias < fb.zbuf[cy as usize * fb.w + cx as usize] {
            continue; // behind the mesh
        }
        let color = match (range, &scene.point_values) {
            (Some(range), Some(v)) => colormap::map_value(v[k], range),
            _ => opts.point_color,
        };
        splat(fb, (x, y, depth), (r, rim_px), disc_bias, color);
    }
}

/// Draws a disc of radius `r` px at `(x, y)` with a darker rim `rim` px wide (when r ≥ 2 rim),
/// depth-tested against other points exactly and against the mesh with `mesh_bias` (scene
/// units).
fn splat(
    fb: &mut Frame,
    (x, y, depth): (f64, f64, f64),
    (r, rim_w): (f64, f64),
    mesh_bias: f64,
    color: [u8; 3],
) {
    let rim = color.map(|c| (c as f64 * 0.45) as u8);
    let (cx, cy) = (x.floor() as i64, y.floor() as i64);
    let ri = r.ceil() as i64;
    for yy in (cy - ri).max(0)..=(cy + ri).min(fb.h as i64 - 1) {
        for xx in (cx - ri).max(0)..=(cx + ri).min(fb.w as i64 - 1) {
            let d = ((xx as f64 + 0.5 - x).powi(2) + (yy as f64 + 0.5 - y).powi(2)).sqrt();
            let idx = yy as usize * fb.w + xx as usize;
            if d > r || depth <= fb.pz[idx] || depth + mesh_bias < fb.zbuf[idx] {
                continue;
            }
            fb.pz[idx] = depth;
            let c = if d > r - rim_w && r >= 2.0 * rim_w {
                rim
            } else {
                color
            };
            fb.color.set_pixel(xx, yy, c);
        }
    }
}
