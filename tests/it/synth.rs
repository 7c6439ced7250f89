//! The simulated scanner: samples lie on the surface; with a view, they are visible.

use blendfit::gallery::gallery;
use blendfit::primitive::Uv;
use blendfit::synth::{sample_surface, sample_view, SampleError, MAX_SAMPLES};

#[test]
fn samples_lie_on_the_surface() {
    for (name, m) in gallery() {
        for s in sample_surface(&m, 300, 0.0, 1).unwrap() {
            let p = m.position(&Uv::new(s.u, s.v));
            assert!((p - s.point).norm() <= 1e-9 * m.size(), "{name}");
        }
    }
}

#[test]
fn view_samples_are_the_first_hit_along_their_ray() {
    for (name, m) in gallery() {
        let view = nalgebra::Vector3::new(0.4, -0.7, 0.6).normalize();
        let hits = sample_view(&m, 200, view.into(), 0.0, 2).unwrap();
        assert!(!hits.is_empty(), "{name}");
        // Dense reference samples: none may lie on a hit's ray, nearer to the scanner.
        let dense = sample_surface(&m, 60_000, 0.0, 3).unwrap();
        let tol = 0.01 * m.size();
        for h in &hits {
            let on_surface = (m.position(&Uv::new(h.u, h.v)) - h.point).norm() <= 1e-9 * m.size();
            assert!(on_surface, "{name}: hit on the surface");
            let occluder = dense.iter().any(|d| {
                let rel = d.point - h.point;
                let along = rel.dot(&view);
                along > 5.0 * tol && (rel - view * along).norm() < 0.25 * tol
            });
            assert!(!occluder, "{name}: hit {:?} is hidden", h.point);
        }
    }
}

/// A view direction is a direction whatever its length: components whose squares overflow f64
/// (the norm of (1e200, 0, 0) does) give the samples of the unit vector; a count above
/// `MAX_SAMPLES` is refused before anything is allocated.
#[test]
fn a_huge_view_vector_is_its_direction_and_a_huge_count_is_refused() {
    let m = blendfit::gallery::by_name("bullet").unwrap();
    let unit = sample_view(&m, 50, [1.0, 0.0, 0.0], 0.0, 4).unwrap();
    let huge = sample_view(&m, 50, [1e200, 0.0, 0.0], 0.0, 4).unwrap();
    assert_eq!(unit, huge);
    let diag = sample_view(&m, 50, [1.0, 1.0, 1.0], 0.0, 4).unwrap();
    assert_eq!(
        diag,
        sample_view(&m, 50, [1e308, 1e308, 1e308], 0.0, 4).unwrap()
    );
    let n = MAX_SAMPLES + 1;
    assert!(matches!(sample_surface(&m, n, 0.0, 1), Err(SampleError::TooMany(k)) if k == n));
    assert!(matches!(
        sample_view(&m, n, [0.0, 0.0, 1.0], 0.0, 1),
        Err(SampleError::TooMany(_))
    ));
}

fn sphere_at(radius: f64, center: [f64; 3]) -> blendfit::model::Model {
    use blendfit::primitive::{Primitive, Superellipsoid};
    let mut m =
        blendfit::model::Model::single(Primitive::Superellipsoid(Superellipsoid::sphere(radius)));
    m.pose.center = center;
    m
}

/// Noise is at most the model's size (the diagonal of its bounding box, 2√3 for the unit
/// sphere): `--noise 1e308` used to give 1576 finite points of 2000, the rest infinite.
#[test]
fn noise_beyond_the_model_size_is_refused() {
    let m = sphere_at(1.0, [0.0; 3]);
    let diagonal = 2.0 * 3f64.sqrt();
    for sigma in [1e308, diagonal * (1.0 + 1e-9)] {
        for r in [
            sample_surface(&m, 2000, sigma, 1),
            sample_view(&m, 2000, [1.0, 0.0, 0.0], sigma, 1),
        ] {
            match r {
                Err(SampleError::NoiseTooLarge { sigma: s, size }) => {
                    assert_eq!(s, sigma);
                    assert!((size - diagonal).abs() < 1e-12, "{size}");
                }
                r => panic!("sigma {sigma}: {:?}", r.map(|v| v.len())),
            }
        }
    }
    let e = sample_surface(&m, 10, 1e308, 1).unwrap_err().to_string();
    assert_eq!(
        e,
        "noise sigma 1e308 exceeds the model's size, about 3.46 (the diagonal of its bounding \
         box): the samples would hold no trace of its shape"
    );
    // The size of a tiny model is its own (the squares of 1e-200 underflow to 0, its size
    // does not), and so is the bound.
    let tiny = sphere_at(1e-200, [0.0; 3]);
    assert_eq!(sample_surface(&tiny, 10, 3e-200, 1).unwrap().len(), 10);
    assert!(matches!(
        sample_surface(&tiny, 10, 4e-200, 1),
        Err(SampleError::NoiseTooLarge { .. })
    ));
    // Up to the size itself is fine, and every sample is finite.
    let s = sample_surface(&m, 2000, diagonal * (1.0 - 1e-9), 1).unwrap();
    assert_eq!(s.len(), 2000);
    assert!(s.iter().all(|s| s.point.iter().all(|c| c.is_finite())));
}

/// A model reaching beyond the f64 range, by itself or with its noise, gives an error, not
/// samples at infinity or a part of the surface left out.
#[test]
fn samples_beyond_the_f64_range_are_an_error() {
    // Its far side, 1.75e308 + 1e307, is beyond f64::MAX = 1.797e308.
    let m = sphere_at(1e307, [1.75e308, 0.0, 0.0]);
    // (It used to give 500 finite samples of the near side only: cells with an infinite corner
    // had no weight.)
    for r in [
        sample_surface(&m, 500, 0.0, 1),
        sample_view(&m, 500, [0.0, 0.0, 1.0], 0.0, 1),
    ] {
        match r {
            Err(SampleError::SurfaceNotFinite { count, n }) => {
                assert!(count > 0 && count < n && n == 161 * 161, "{count} of {n}")
            }
            r => panic!("{:?}", r.map(|v| v.len())),
        }
    }
    // Finite, but its noise (sigma 3e306, within its size 3.5e306) carries samples past
    // f64::MAX.
    let m = sphere_at(1e306, [1.7e308, 0.0, 0.0]);
    assert!(sample_surface(&m, 500, 0.0, 1).is_ok());
    assert!(matches!(
        sample_surface(&m, 500, 3e306, 1),
        Err(SampleError::NotFinite { n: 500, .. })
    ));
}
