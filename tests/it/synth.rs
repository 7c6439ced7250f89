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
