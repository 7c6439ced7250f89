//! Issue 19's sweep: spurious surface of fits against the true surface, on the gallery's blends
//! (bullet, light bulb, tapered, torus) and single shapes (box, sphere), full and one-view scans
//! (2 000 points, noise 0.5 % of the size) in random poses and scan seeds.
//!
//! ```text
//! cargo run --release --example spurious [-- --model se+se] [--blend both] [--poses 3] [--seeds 2]
//! ```
//!
//! Per fit: the Chamfer distance, the share of the fitted mesh's area farther than 2 % of the
//! diagonal from the truth (`far%`) and the largest such distance (`max%`), all in % of the
//! truth's bounding-box diagonal, measured as `../shared/tools/score_mesh.py` does (60 000
//! area-uniform samples of the 65 × 65 fitted mesh against 60 000 of the true surface), and the
//! report's own `unsupported_area_pct` and `folded_area_pct`. Then the issue's pass counts:
//! full scans far ≤ 0.5 and max ≤ 1.5 in every case, one view far ≤ 5 and max ≤ 5 in 90 %.

mod common;

use blendfit::cloud::PointCloud;
use blendfit::fit::fit;
use blendfit::gallery::by_name;
use blendfit::mesh::NodeGrid;
use blendfit::model::Model;
use blendfit::pose::Pose;
use blendfit::query::nearest::PointIndex;
use blendfit::synth;
use nalgebra::{UnitQuaternion, Vector3};

const SHAPES: [&str; 6] = ["bullet", "light_bulb", "tapered", "torus", "box", "sphere"];

/// The gallery shape in a pose drawn from `seed`: a turn of (0.4 + 0.9 s) mod 3 rad, s = seed + ½,
/// about an axis made from s.
fn posed(mut m: Model, seed: u64) -> Model {
    let s = seed as f64 + 0.5;
    let axis = Vector3::new((s * 1.7).sin(), (s * 2.3).cos(), (s * 0.9).sin()).normalize();
    m.pose = Pose::new(
        Vector3::new(s.sin(), -0.5, 2.0),
        UnitQuaternion::from_scaled_axis(axis * (0.4 + 0.9 * s).rem_euclid(3.0)),
    );
    m
}

/// A view direction drawn from `seed`.
fn view(seed: u64) -> [f64; 3] {
    let s = seed as f64 + 0.25;
    [
        (s * 2.1).cos(),
        (s * 1.3).sin(),
        0.6 + 0.4 * (s * 0.7).cos(),
    ]
}

struct Score {
    chamfer: f64,
    far: f64,
    max: f64,
}

fn mean(d: &[f64]) -> f64 {
    d.iter().sum::<f64>() / d.len().max(1) as f64
}

fn score(truth: &[Vector3<f64>], fitted: &[Vector3<f64>]) -> Score {
    let (ti, fi) = (PointIndex::new(truth), PointIndex::new(fitted));
    let dist = |i: &PointIndex, p: &Vector3<f64>| i.nearest(p).map_or(f64::NAN, |r| r.1.sqrt());
    let d1: Vec<f64> = fitted.iter().map(|p| dist(&ti, p)).collect();
    let d2: Vec<f64> = truth.iter().map(|p| dist(&fi, p)).collect();
    let (lo, hi) = truth.iter().fold(
        (
            Vector3::repeat(f64::INFINITY),
            Vector3::repeat(f64::NEG_INFINITY),
        ),
        |(lo, hi), p| (lo.inf(p), hi.sup(p)),
    );
    let diag = (hi - lo).norm();
    Score {
        chamfer: 100.0 * 0.5 * (mean(&d1) + mean(&d2)) / diag,
        far: 100.0 * d1.iter().filter(|&&d| d > 0.02 * diag).count() as f64 / d1.len() as f64,
        max: 100.0 * d1.iter().copied().fold(0.0, f64::max) / diag,
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let poses: u64 = common::arg(&args, "--poses").map_or(3, |s| s.parse().expect("--poses N"));
    let seeds: u64 = common::arg(&args, "--seeds").map_or(2, |s| s.parse().expect("--seeds N"));
    let opts = common::options(&args);
    println!(
        "{:<11} {:>4} {:>4} {:>5} {:>9} {:>7} {:>7} {:>8} {:>8} {:>7}",
        "shape", "pose", "seed", "scan", "chamfer%", "far%", "max%", "unsup%", "folded%", "s"
    );
    let (mut full, mut full_pass, mut one, mut one_pass) = (0, 0, 0, 0);
    for name in SHAPES {
        for pose in 0..poses {
            let truth_model = posed(by_name(name).expect("gallery shape"), 17 * pose + 3);
            let fine = NodeGrid::new(129, 129, truth_model.genus)
                .expect("grid")
                .to_trimesh(&truth_model);
            let truth = fine.area_samples(60_000, 11);
            let sigma = 0.005 * truth_model.size();
            for seed in 0..seeds {
                for one_view in [false, true] {
                    let s = if one_view {
                        synth::sample_view(&truth_model, 2000, view(seed + 5 * pose), sigma, seed)
                    } else {
                        synth::sample_surface(&truth_model, 2000, sigma, seed)
                    }
                    .expect("sample");
                    let cloud = PointCloud::from_points_dropping_nonfinite(
                        s.into_iter().map(|s| s.point).collect(),
                    )
                    .0;
                    let r = fit(&cloud, &opts).expect("fit");
                    let mesh = r.mesh_at(65, 65).expect("mesh");
                    let sc = score(&truth, &mesh.area_samples(60_000, 13));
                    let pass = if one_view {
                        one += 1;
                        sc.far <= 5.0 && sc.max <= 5.0
                    } else {
                        full += 1;
                        sc.far <= 0.5 && sc.max <= 1.5
                    };
                    if one_view {
                        one_pass += usize::from(pass);
                    } else {
                        full_pass += usize::from(pass);
                    }
                    println!(
                        "{:<11} {:>4} {:>4} {:>5} {:>9.3} {:>7.2} {:>7.2} {:>8.2} {:>8.2} {:>7.2}{}",
                        name,
                        pose,
                        seed,
                        if one_view { "view" } else { "full" },
                        sc.chamfer,
                        sc.far,
                        sc.max,
                        r.report.unsupported_area_pct,
                        r.report.folded_area_pct,
                        r.report.seconds,
                        if pass { "" } else { "  FAIL" }
                    );
                }
            }
        }
    }
    println!(
        "full scans: {full_pass} of {full} pass (far ≤ 0.5 %, max ≤ 1.5 %); one view: {one_pass} of {one} (far ≤ 5 %, max ≤ 5 %)"
    );
}
