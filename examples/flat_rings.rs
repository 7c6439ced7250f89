//! Issue 19's flat-ring grid: thin flat rings (a washer-like rim) must end genus 1 with no surface
//! across the hole.
//!
//! ```text
//! cargo run --release --example flat_rings [-- --model auto] [--dump DIR]
//! ```
//!
//! With `--dump DIR`, each case's cloud is also written to `DIR/CASE.xyz` (to fit it alone).
//!
//! The grid: square (ε1 = 0.1) and round (ε1 = 1) tube sections; radial tube width 5 and 10 times
//! the tube height; outer-to-hole radius ratios 1.3, 2 and 3; full and one-view scans; with and
//! without a support plane under the ring (a table: points around the ring and inside its hole,
//! half as many as the ring's, and no ring points on its underside); one random pose per case;
//! 2 000 ring points, area-uniform on the true surface (one view: where it faces the sensor,
//! without occlusion), with noise 0.5 % of the size. A case passes when the fit ends genus 1 and
//! at most 0.1 % of the fitted mesh's area lies across the hole (inside the cylinder of 0.9 ×
//! the hole radius, within the ring's height).

mod common;

use blendfit::cloud::PointCloud;
use blendfit::fit::fit;
use blendfit::mesh::NodeGrid;
use blendfit::model::Model;
use blendfit::pose::Pose;
use blendfit::primitive::{Primitive, Supertoroid};
use blendfit::query::nearest::PointIndex;
use nalgebra::{UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};

/// A flat ring of outer radius 1: radial tube width `width` × its height, outer-to-hole radius
/// ratio `hole`, tube squareness `eps1`. The hole radius is `a1 (a4 − 1)/(a4 + 1)`, so
/// `a4 = (hole + 1)/(hole − 1)`; the tube's radial half-width `a1/(a4 + 1)` is `width` × a3.
fn ring(eps1: f64, width: f64, hole: f64) -> Supertoroid {
    let a4 = (hole + 1.0) / (hole - 1.0);
    let half_width = 1.0 / (a4 + 1.0);
    Supertoroid {
        a1: 1.0,
        a2: 1.0,
        a3: half_width / width,
        a4,
        a5: a4,
        eps1,
        eps2: 1.0,
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let opts = common::options(&args);
    let dump = common::arg(&args, "--dump").map(std::path::PathBuf::from);
    println!(
        "{:<7} {:>5} {:>5} {:<5} {:<6} {:<6} {:>5} {:>8} {:>7}",
        "section", "width", "hole", "scan", "plane", "model", "genus", "across%", "s"
    );
    let (mut cases, mut passed, mut seed) = (0, 0, 0u64);
    for (section, eps1) in [("square", 0.1), ("round", 1.0)] {
        for width in [5.0, 10.0] {
            for hole in [1.3, 2.0, 3.0] {
                for one_view in [false, true] {
                    for plane in [false, true] {
                        seed += 1;
                        let t = ring(eps1, width, hole);
                        let mut m = Model::single(Primitive::Supertoroid(t));
                        let s = seed as f64;
                        let axis = Vector3::new((s * 1.7).sin(), (s * 2.3).cos(), (s * 0.9).sin());
                        let pose = Pose::new(
                            Vector3::new(0.3 * s.sin(), -0.2, 1.5),
                            UnitQuaternion::from_scaled_axis(
                                axis.normalize() * (0.3 + 0.7 * s).rem_euclid(3.0),
                            ),
                        );
                        m.pose = pose;
                        let sigma = 0.005 * m.size();
                        // Area-uniform samples of the true surface (the scanner simulation
                        // leaves the flat faces of small ε1 nearly empty) with Gaussian noise;
                        // one view keeps those whose surface faces the sensor (no occlusion).
                        let fine = NodeGrid::new(129, 129, m.genus)
                            .expect("grid")
                            .to_trimesh(&m);
                        let vertex_index = PointIndex::new(&fine.vertices);
                        let up = pose.quaternion() * Vector3::new(0.3, 0.2, 1.0).normalize();
                        let mut noise = rand_chacha::ChaCha8Rng::seed_from_u64(seed + 1000);
                        let mut gauss = || {
                            let u1: f64 = noise.random_range(f64::EPSILON..1.0);
                            let u2: f64 = noise.random_range(0.0..1.0);
                            sigma * (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
                        };
                        let samples: Vec<Vector3<f64>> = fine
                            .area_samples(if one_view { 4000 } else { 2000 }, seed)
                            .into_iter()
                            .filter(|p| {
                                let k = vertex_index.nearest(p).expect("vertices").0;
                                !one_view || fine.normals[k].dot(&up) > 0.1
                            })
                            .take(2000)
                            .collect::<Vec<_>>()
                            .into_iter()
                            .map(|p| p + Vector3::new(gauss(), gauss(), gauss()))
                            .collect();
                        let to_body =
                            |p: &Vector3<f64>| pose.quaternion().inverse() * (p - pose.c());
                        let mut pts: Vec<Vector3<f64>> = samples
                            .into_iter()
                            // A ring on a table shows no underside.
                            .filter(|p| !plane || to_body(p).z > -0.9 * t.a3)
                            .collect();
                        if plane {
                            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
                            let hole_r = (t.a4 - 1.0) / (t.a4 + 1.0);
                            let mut table = Vec::new();
                            while table.len() < 1000 {
                                let (x, y) =
                                    (rng.random_range(-1.5..1.5), rng.random_range(-1.5..1.5));
                                let r: f64 = f64::hypot(x, y);
                                if r < 0.98 * hole_r || r > 1.02 {
                                    let z = -t.a3 - sigma * rng.random_range(-1.0..1.0);
                                    table
                                        .push(pose.quaternion() * Vector3::new(x, y, z) + pose.c());
                                }
                            }
                            pts.extend(table);
                        }
                        let cloud = PointCloud::from_points_dropping_nonfinite(pts).0;
                        if let Some(dir) = &dump {
                            let name = format!(
                                "{section}_w{width}_h{hole}_{}_{}.xyz",
                                if one_view { "view" } else { "full" },
                                if plane { "table" } else { "none" }
                            );
                            let text: String = cloud
                                .points()
                                .iter()
                                .map(|p| format!("{} {} {}\n", p.x, p.y, p.z))
                                .collect();
                            std::fs::create_dir_all(dir).expect("dump folder");
                            std::fs::write(dir.join(name), text).expect("dump file");
                        }
                        let r = fit(&cloud, &opts).expect("fit");
                        let mesh = r.mesh_at(65, 65).expect("mesh");
                        let hole_r = (t.a4 - 1.0) / (t.a4 + 1.0);
                        let samples = mesh.area_samples(60_000, 3);
                        let across = samples
                            .iter()
                            .map(to_body)
                            .filter(|p| p.xy().norm() < 0.9 * hole_r && p.z.abs() <= t.a3)
                            .count() as f64
                            / samples.len() as f64
                            * 100.0;
                        let pass = r.report.genus == 1 && across <= 0.1;
                        cases += 1;
                        passed += usize::from(pass);
                        println!(
                            "{:<7} {:>5} {:>5} {:<5} {:<6} {:<6} {:>5} {:>8.2} {:>7.2}{}",
                            section,
                            width,
                            hole,
                            if one_view { "view" } else { "full" },
                            if plane { "table" } else { "none" },
                            r.report.model,
                            r.report.genus,
                            across,
                            r.report.seconds,
                            if pass { "" } else { "  FAIL" }
                        );
                    }
                }
            }
        }
    }
    println!("{passed} of {cases} flat rings end genus 1 with no surface across the hole");
}
