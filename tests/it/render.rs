//! The software renderer: coverage, depth order, splats, back faces, determinism.

use std::f64::consts::{PI, TAU};

use blendfit::mesh::TriMesh;
use blendfit::render::camera::{view_basis, Camera};
use blendfit::render::raster::{vertex_normals, view_directions};
use blendfit::render::{
    format_number, render, render_views, round_down_125, Image, RenderOptions, Scene,
};
use nalgebra::Vector3;

/// A UV sphere of radius `r` about the origin, poles on z, outward CCW faces, no normals.
pub fn uv_sphere(r: f64, segments: usize, rings: usize) -> TriMesh {
    let mut v = vec![Vector3::new(0.0, 0.0, r)];
    for i in 1..rings {
        let th = PI * i as f64 / rings as f64;
        for j in 0..segments {
            let ph = TAU * j as f64 / segments as f64;
            v.push(r * Vector3::new(th.sin() * ph.cos(), th.sin() * ph.sin(), th.cos()));
        }
    }
    v.push(Vector3::new(0.0, 0.0, -r));
    let south = (v.len() - 1) as u32;
    let ring = |i: usize, j: usize| (1 + (i - 1) * segments + j % segments) as u32;
    let mut f = Vec::new();
    for j in 0..segments {
        f.push([0, ring(1, j), ring(1, j + 1)]);
        f.push([ring(rings - 1, j), south, ring(rings - 1, j + 1)]);
    }
    for i in 1..rings - 1 {
        for j in 0..segments {
            let (a, b, c, d) = (
                ring(i, j),
                ring(i + 1, j),
                ring(i + 1, j + 1),
                ring(i, j + 1),
            );
            f.push([a, b, c]);
            f.push([a, c, d]);
        }
    }
    TriMesh {
        vertices: v,
        normals: vec![],
        faces: f,
    }
}

/// A torus about z: ring radius `big`, tube radius `small`, outward CCW faces.
pub fn torus(big: f64, small: f64, nu: usize, nv: usize) -> TriMesh {
    let mut v = Vec::new();
    for i in 0..nu {
        let u = TAU * i as f64 / nu as f64;
        for j in 0..nv {
            let w = TAU * j as f64 / nv as f64;
            let rho = big + small * w.cos();
            v.push(Vector3::new(rho * u.cos(), rho * u.sin(), small * w.sin()));
        }
    }
    let id = |i: usize, j: usize| ((i % nu) * nv + j % nv) as u32;
    let mut f = Vec::new();
    for i in 0..nu {
        for j in 0..nv {
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            f.push([a, b, c]);
            f.push([a, c, d]);
        }
    }
    TriMesh {
        vertices: v,
        normals: vec![],
        faces: f,
    }
}

/// An axis-aligned square `[-h, h]²` at height `z`, facing +z (or −z when `flip`).
fn quad(h: f64, z: f64, flip: bool) -> TriMesh {
    let v = vec![
        Vector3::new(-h, -h, z),
        Vector3::new(h, -h, z),
        Vector3::new(h, h, z),
        Vector3::new(-h, h, z),
    ];
    let faces = if flip {
        vec![[0, 2, 1], [0, 3, 2]]
    } else {
        vec![[0, 1, 2], [0, 2, 3]]
    };
    TriMesh {
        vertices: v,
        normals: vec![],
        faces,
    }
}

fn merge(a: &TriMesh, b: &TriMesh) -> TriMesh {
    let mut m = a.clone();
    let off = a.vertices.len() as u32;
    m.vertices.extend_from_slice(&b.vertices);
    m.faces.extend(b.faces.iter().map(|f| f.map(|i| i + off)));
    m
}

/// Seen from +z, no overlay, no supersampling (hard pixels with exact colours).
fn top_view() -> RenderOptions {
    RenderOptions::DEFAULT
        .with_view_dir(Vector3::z())
        .unwrap()
        .with_supersample(1)
        .unwrap()
        .with_overlay(false)
}

fn reddish(c: [u8; 3]) -> bool {
    c[0] as i32 > c[2] as i32 + 40
}

fn bluish(c: [u8; 3]) -> bool {
    c[2] as i32 > c[0] as i32 + 30
}

fn pixel_at(img: &Image, cam: &Camera, p: Vector3<f64>) -> [u8; 3] {
    let (x, y, _) = cam.project(&p);
    img.pixel(x.floor() as u32, y.floor() as u32)
}

/// Seen along z, the unit sphere's silhouette is its equator, an inscribed 64-gon of radius
/// r_px = s · 1 with s = (1 − margin) · min(W, H)/2 / R the fit scale (R = 1). Its area is
/// π r_px² · (64 / 2π) sin(2π/64). Counting pixel centres inside a convex region of this size
/// errs by O(r_px^(2/3)) ≈ 35 px (Gauss circle problem), 0.03 % of ~140 000 px; the 0.5 %
/// tolerance leaves room for that and still catches a scale error of 0.25 % in r_px.
#[test]
fn sphere_disc_area_matches_projection_scale() {
    let mesh = uv_sphere(1.0, 64, 32);
    let opts = top_view();
    let scene = Scene::with_mesh(&mesh);
    let img = render(&scene, &opts);
    let (c, r) = scene.bounding_sphere();
    assert!(c.norm() < 1e-12 && (r - 1.0).abs() < 1e-12);
    let r_px = (1.0 - opts.margin) * 240.0;
    assert!((Camera::fit(c, r, &opts).scale - r_px).abs() < 1e-9);
    let polygon = PI * r_px * r_px * (64.0 / TAU) * (TAU / 64.0).sin();
    let covered = img.count_not(opts.background) as f64;
    let rel = (covered - polygon).abs() / polygon;
    assert!(
        rel < 0.005,
        "covered {covered} px, expected {polygon:.0} (rel {rel:.4})"
    );
    // centred: the centroid of the covered pixels is the image centre
    let (mut sx, mut sy) = (0.0, 0.0);
    for y in 0..img.height() {
        for x in 0..img.width() {
            if img.pixel(x, y) != opts.background {
                sx += x as f64 + 0.5;
                sy += y as f64 + 0.5;
            }
        }
    }
    assert!((sx / covered - 320.0).abs() < 0.5 && (sy / covered - 240.0).abs() < 0.5);
}

/// Two squares facing the camera at z = 0.5 and z = −0.5; one is wound front (blue-ish), the
/// other back (red-ish) so the colour says which is seen. Both face orders and both windings.
#[test]
fn nearer_surface_hides_farther() {
    let opts = top_view();
    for near_is_back in [false, true] {
        for near_first in [false, true] {
            let near = quad(0.5, 0.5, near_is_back);
            let far = quad(1.0, -0.5, !near_is_back);
            let mesh = if near_first {
                merge(&near, &far)
            } else {
                merge(&far, &near)
            };
            let scene = Scene::with_mesh(&mesh);
            let img = render(&scene, &opts);
            let (c, r) = scene.bounding_sphere();
            let cam = Camera::fit(c, r, &opts);
            let centre = pixel_at(&img, &cam, Vector3::new(0.1, 0.2, 0.0));
            let rim = pixel_at(&img, &cam, Vector3::new(0.8, 0.8, 0.0));
            if near_is_back {
                assert!(reddish(centre) && bluish(rim), "{centre:?} {rim:?}");
            } else {
                assert!(bluish(centre) && reddish(rim), "{centre:?} {rim:?}");
            }
        }
    }
}

#[test]
fn point_behind_mesh_hidden_point_in_front_and_on_surface_shown() {
    let mesh = quad(1.0, 0.0, false);
    let behind = Vector3::new(0.4, 0.4, -0.3);
    let front = Vector3::new(-0.4, -0.4, 0.3);
    let on = Vector3::new(0.4, -0.4, 0.0);
    let scene = Scene {
        mesh: Some(&mesh),
        points: vec![behind, front, on],
        point_values: None,
        value_label: None,
        value_range: None,
    };
    let opts = top_view();
    let img = render(&scene, &opts);
    let (c, r) = scene.bounding_sphere();
    let cam = Camera::fit(c, r, &opts);
    assert_ne!(pixel_at(&img, &cam, behind), opts.point_color);
    assert!(bluish(pixel_at(&img, &cam, behind)));
    assert_eq!(pixel_at(&img, &cam, front), opts.point_color);
    assert_eq!(pixel_at(&img, &cam, on), opts.point_color);
    // without the mesh, the hidden point shows
    let bare = Scene {
        mesh: None,
        ..scene.clone()
    };
    let img = render(&bare, &opts);
    let (c, r) = bare.bounding_sphere();
    let cam = Camera::fit(c, r, &opts);
    assert_eq!(pixel_at(&img, &cam, behind), opts.point_color);
}

/// Points exactly on the unit sphere (outside the inscribed mesh by at most its chordal error
/// 1 − cos(π/48) ≈ 0.2 %) show where the sphere faces the camera and are hidden on the far side.
#[test]
fn points_on_a_sphere_show_in_front_and_hide_behind() {
    let mesh = uv_sphere(1.0, 48, 24);
    let opts = RenderOptions::DEFAULT
        .with_overlay(false)
        .with_supersample(1)
        .unwrap();
    let dirs: Vec<Vector3<f64>> = (0..300)
        .map(|k| {
            let z = 1.0 - 2.0 * (k as f64 + 0.5) / 300.0;
            let ph = k as f64 * 2.399963;
            let s = (1.0 - z * z).sqrt();
            Vector3::new(s * ph.cos(), s * ph.sin(), z)
        })
        .collect();
    let scene = Scene {
        mesh: Some(&mesh),
        points: dirs.clone(),
        ..Scene::default()
    };
    let img = render(&scene, &opts);
    let (c, r) = scene.bounding_sphere();
    let cam = Camera::fit(c, r, &opts);
    let (mut front, mut back) = (0, 0);
    for p in &dirs {
        let facing = p.dot(&cam.back);
        let shown = pixel_at(&img, &cam, *p) == opts.point_color;
        if facing > 0.15 {
            assert!(shown, "front point {p:?} hidden");
            front += 1;
        } else if facing < -0.15 {
            assert!(!shown, "far-side point {p:?} drawn");
            back += 1;
        }
    }
    assert!(front > 100 && back > 100);
}

#[test]
fn options_set_directly_out_of_range_are_clamped() {
    let mut o = RenderOptions::DEFAULT;
    o.width = 0;
    o.margin = f64::NAN;
    o.view_dir = Vector3::zeros();
    let img = render(&Scene::default(), &o);
    assert_eq!((img.width(), img.height()), (16, 480));
    let s = o.sanitized();
    assert_eq!(
        (s.margin, s.view_dir),
        (
            RenderOptions::DEFAULT.margin,
            RenderOptions::DEFAULT.view_dir
        )
    );
}

#[test]
fn back_face_gets_back_colour() {
    let tri = TriMesh {
        vertices: vec![
            Vector3::new(0.0, 0.0, 0.0),
            Vector3::new(1.0, 0.0, 0.0),
            Vector3::new(0.0, 1.0, 0.0),
        ],
        normals: vec![],
        faces: vec![[0, 1, 2]], // normal +z
    };
    let centroid = Vector3::new(1.0 / 3.0, 1.0 / 3.0, 0.0);
    let scene = Scene::with_mesh(&tri);
    let (c, r) = scene.bounding_sphere();
    for (view, back) in [(Vector3::z(), false), (-Vector3::z(), true)] {
        let opts = top_view().with_view_dir(view).unwrap();
        let img = render(&scene, &opts);
        let px = pixel_at(&img, &Camera::fit(c, r, &opts), centroid);
        assert_eq!(reddish(px), back, "view {view:?}: {px:?}");
        assert_eq!(bluish(px), !back, "view {view:?}: {px:?}");
    }
}

fn sphere_with_points() -> (TriMesh, Vec<Vector3<f64>>, Vec<f64>) {
    let mesh = uv_sphere(1.0, 48, 24);
    let mut pts = Vec::new();
    let mut vals = Vec::new();
    for k in 0..400 {
        // golden-angle spiral, radius wobbling by ±5 %
        let z = 1.0 - 2.0 * (k as f64 + 0.5) / 400.0;
        let ph = k as f64 * 2.399963;
        let rr = 1.0 + 0.05 * (7.0 * ph).sin();
        let s = (1.0 - z * z).sqrt();
        pts.push(rr * Vector3::new(s * ph.cos(), s * ph.sin(), z));
        vals.push(rr - 1.0);
    }
    (mesh, pts, vals)
}

#[test]
fn same_input_same_png_bytes() {
    let (mesh, points, vals) = sphere_with_points();
    let scene = Scene {
        mesh: Some(&mesh),
        points,
        point_values: Some(vals),
        value_label: Some("distance (m)".into()),
        value_range: None,
    };
    let a = render(&scene, &RenderOptions::DEFAULT).to_png();
    let b = render(&scene, &RenderOptions::DEFAULT).to_png();
    assert_eq!(a, b);
    let va = Image::tile(
        &render_views(&scene, &RenderOptions::DEFAULT, 3),
        3,
        4,
        [255; 3],
    );
    let vb = Image::tile(
        &render_views(&scene, &RenderOptions::DEFAULT, 3),
        3,
        4,
        [255; 3],
    );
    assert_eq!(va.to_png(), vb.to_png());
    assert_eq!((va.width(), va.height()), (3 * 640 + 8, 480));
    assert_eq!(
        Image::from_png(&a).unwrap(),
        render(&scene, &RenderOptions::DEFAULT)
    );
}

#[test]
fn options_builders_validate_and_name_the_parameter() {
    let e = RenderOptions::DEFAULT.with_size(8, 100).unwrap_err();
    assert_eq!(e.name, "width");
    let e = RenderOptions::DEFAULT
        .with_view_dir(Vector3::zeros())
        .unwrap_err();
    assert_eq!(e.name, "view_dir");
    assert!(RenderOptions::DEFAULT.with_point_radius_px(0.1).is_err());
    assert!(RenderOptions::DEFAULT.with_margin(0.95).is_err());
    assert!(RenderOptions::DEFAULT.with_point_depth_bias(-0.1).is_err());
    assert!(e.to_string().contains("view_dir"));
}

#[test]
fn view_basis_is_orthonormal_with_fallback_when_view_parallel_up() {
    for (v, up) in [
        (Vector3::new(1.0, 1.0, 0.8), Vector3::z()),
        (Vector3::z(), Vector3::z()),
        (-Vector3::z(), Vector3::z()),
        (Vector3::y(), Vector3::y()),
    ] {
        let [r, t, b] = view_basis(v, up);
        for (a, c) in [(r, t), (t, b), (b, r)] {
            assert!(a.dot(&c).abs() < 1e-12);
        }
        assert!((r.cross(&t) - b).norm() < 1e-12, "right-handed");
    }
    let [r, t, _] = view_basis(Vector3::z(), Vector3::z());
    assert!((r - Vector3::x()).norm() < 1e-12 && (t - Vector3::y()).norm() < 1e-12);
    assert_eq!(view_directions(Vector3::new(1.0, 1.0, 0.8), 3).len(), 3);
    assert_eq!(view_directions(Vector3::new(1.0, 1.0, 0.8), 6).len(), 6);
}

#[test]
fn computed_vertex_normals_point_outward() {
    let m = uv_sphere(2.0, 16, 8);
    for (n, p) in vertex_normals(&m).iter().zip(&m.vertices) {
        assert!((n.norm() - 1.0).abs() < 1e-9);
        assert!(n.dot(&p.normalize()) > 0.95);
    }
}

#[test]
fn round_lengths_and_labels() {
    assert_eq!(round_down_125(0.37), 0.2);
    assert_eq!(round_down_125(7.0), 5.0);
    assert_eq!(round_down_125(1.0), 1.0);
    assert!((round_down_125(0.0031) - 0.002).abs() < 1e-15);
    assert_eq!(format_number(0.5), "0.5");
    assert_eq!(format_number(1200.0), "1200");
    assert_eq!(format_number(0.0005), "5e-4");
    assert_eq!(format_number(-0.025), "-0.025");
    assert_eq!(format_number(2e6), "2e6");
}

/// Writes the example pictures to the test tmp dir, for a person to look at.
#[test]
fn example_pictures() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("render");
    std::fs::create_dir_all(&dir).unwrap();
    let (mesh, points, vals) = sphere_with_points();
    let scene = Scene {
        mesh: Some(&mesh),
        points,
        point_values: Some(vals),
        value_label: Some("distance (m)".into()),
        value_range: None,
    };
    let img = render(&scene, &RenderOptions::DEFAULT);
    std::fs::write(dir.join("sphere_points.png"), img.to_png()).unwrap();
    let t = torus(1.0, 0.35, 64, 32);
    let mut pts = Vec::new();
    for k in 0..300 {
        // golden-ratio sequences in both angles
        let (u, w) = (k as f64 * 0.618034 * TAU, k as f64 * 0.754878 * TAU);
        let rho = 1.0 + 0.36 * w.cos();
        pts.push(Vector3::new(rho * u.cos(), rho * u.sin(), 0.36 * w.sin()));
    }
    let scene = Scene {
        mesh: Some(&t),
        points: pts,
        point_values: None,
        value_label: None,
        value_range: None,
    };
    let views = render_views(&scene, &RenderOptions::DEFAULT, 3);
    std::fs::write(
        dir.join("torus_views.png"),
        Image::tile(&views, 3, 4, [200; 3]).to_png(),
    )
    .unwrap();
    // an open hemisphere: the inside shows the back colour
    let mut hemi = uv_sphere(1.0, 48, 24);
    hemi.faces
        .retain(|f| f.iter().all(|&i| hemi.vertices[i as usize].z > -1e-9));
    let below = RenderOptions::DEFAULT
        .with_view_dir(Vector3::new(1.0, 1.0, -0.8))
        .unwrap();
    let img = render(&Scene::with_mesh(&hemi), &below);
    std::fs::write(dir.join("open_hemisphere.png"), img.to_png()).unwrap();
}

#[test]
fn empty_and_points_only_scenes_render() {
    let img = render(&Scene::default(), &RenderOptions::DEFAULT);
    assert_eq!((img.width(), img.height()), (640, 480));
    let bare = render(&Scene::default(), &top_view());
    assert_eq!(
        bare.count_not([255; 3]),
        0,
        "nothing but background without overlay"
    );
    let scene = Scene {
        points: vec![
            Vector3::new(1.0, 2.0, 3.0),
            Vector3::new(f64::NAN, 0.0, 0.0),
        ],
        point_values: Some(vec![f64::NAN, 1.0]),
        ..Scene::default()
    };
    let img = render(&scene, &top_view());
    let (c, r) = scene.bounding_sphere();
    let cam = Camera::fit(c, r, &top_view());
    assert_eq!(
        pixel_at(&img, &cam, scene.points[0]),
        blendfit::render::colormap::NO_VALUE
    );
}

#[test]
#[should_panic(expected = "point_values.len() != points.len()")]
fn mismatched_point_values_panic() {
    let scene = Scene {
        points: vec![Vector3::zeros()],
        point_values: Some(vec![]),
        ..Scene::default()
    };
    render(&scene, &RenderOptions::DEFAULT);
}

/// With the overlay and per-point values, the legend gets its own strip on the right: the
/// model stays left of it, and a fixed `value_range` saturates values above it at yellow.
#[test]
fn legend_strip_keeps_the_model_clear_and_value_range_clamps() {
    use blendfit::render::colormap::viridis;
    use blendfit::render::raster::{legend_strip, scene_camera, LEGEND_STRIP_PX};
    let mesh = uv_sphere(1.0, 48, 24);
    let far = Vector3::new(0.0, 0.0, 1.02);
    let scene = Scene {
        mesh: Some(&mesh),
        points: vec![far],
        point_values: Some(vec![5.0]),
        value_label: Some("distance (m)".into()),
        value_range: Some((0.0, 1.0)),
    };
    let opts = RenderOptions::DEFAULT
        .with_view_dir(Vector3::z())
        .unwrap()
        .with_supersample(1)
        .unwrap()
        .with_point_radius_px(4.0)
        .unwrap();
    assert_eq!(legend_strip(&scene, &opts), LEGEND_STRIP_PX);
    assert_eq!(legend_strip(&scene, &opts.clone().with_overlay(false)), 0);
    let img = render(&scene, &opts);
    let strip_x = opts.width - LEGEND_STRIP_PX;
    let mut blue_in_strip = 0;
    let mut blue_left = 0;
    for y in 0..img.height() {
        for x in 0..img.width() {
            // the legend's bar (12 px, 24 px from the right edge) has bluish viridis colours
            let bar = (opts.width - 36..opts.width - 24).contains(&x);
            if bluish(img.pixel(x, y)) && !bar {
                if x >= strip_x {
                    blue_in_strip += 1;
                } else {
                    blue_left += 1;
                }
            }
        }
    }
    assert!(blue_left > 50_000, "the sphere is drawn ({blue_left} px)");
    assert!(
        blue_in_strip < 50,
        "{blue_in_strip} sphere pixels in the legend strip"
    );
    let (c, r) = scene.bounding_sphere();
    let cam = scene_camera(&scene, &opts, c, r, opts.view_dir);
    // the sphere's centre lands in the middle of the strip-less part
    let (x, y, _) = cam.project(&Vector3::zeros());
    assert!((x - strip_x as f64 / 2.0).abs() < 1e-9 && (y - 240.0).abs() < 1e-9);
    assert_eq!(
        pixel_at(&img, &cam, far),
        viridis(1.0),
        "value 5 > range: yellow"
    );
}

mod plot;
