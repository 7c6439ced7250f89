//! Issue 20's sweep: objects of several parts with known truth (`blendfit::object::synth`), and
//! single-part gallery shapes, fitted with `--parts auto`; full and one-view scans of 2 000
//! points, noise 0.5 % of the size.
//!
//! ```text
//! cargo run --release --example parts [-- --views 2] [--poses 3] [--only cup]
//! ```
//!
//! Pose 0 is the objects as defined; pose k > 0 turns and moves the whole object by a pose
//! drawn from k (as `examples/spurious.rs` draws its poses). The last lines count, per kind of
//! scan, the fits that found the true number of parts.
//!
//! Per fit: the part count found, each part's kind, data and centre, the object's RMS and the
//! criterion per part count tried (the kept one marked), and the time.

use blendfit::cloud::PointCloud;
use blendfit::fit::FitOptions;
use blendfit::object::fit::{fit_object, PartCount};
use blendfit::object::synth::{objects, sample_union_surface, sample_union_view};
use blendfit::object::Object;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let flag = |name: &str| {
        args.iter()
            .position(|a| a == name)
            .and_then(|i| args.get(i + 1).cloned())
    };
    let views: usize = flag("--views").map_or(1, |v| v.parse().expect("--views N"));
    let poses: u64 = flag("--poses").map_or(1, |v| v.parse().expect("--poses N"));
    let mut right: std::collections::BTreeMap<String, (usize, usize)> = Default::default();
    let only = flag("--only");
    let mut cases: Vec<(String, Object)> = objects()
        .into_iter()
        .map(|(n, o)| (n.to_string(), o))
        .collect();
    for name in ["sphere", "cylinder", "box", "bullet", "torus"] {
        let m = blendfit::gallery::by_name(name).expect("gallery");
        cases.push((name.to_string(), Object::new(vec![m])));
    }
    let dirs = [[0.3, -1.0, 0.4], [-0.8, 0.5, 0.6], [0.2, 0.9, -0.5]];
    for (name, object) in &cases {
        if only.as_ref().is_some_and(|o| o != name) {
            continue;
        }
        for pose in 0..poses {
            let object = &posed(object, pose);
            let size = object.parts.iter().map(|m| m.size()).fold(0.0, f64::max);
            let sigma = 0.005 * size;
            let mut scans = vec![(
                "full".to_string(),
                sample_union_surface(object, 2000, sigma, 1).unwrap(),
            )];
            for (k, d) in dirs.iter().take(views).enumerate() {
                scans.push((
                    format!("view{k}"),
                    sample_union_view(object, 2000, *d, sigma, 2 + k as u64).unwrap(),
                ));
            }
            for (scan, pts) in scans {
                let cloud = PointCloud::from_points_dropping_nonfinite(pts).0;
                let t = std::time::Instant::now();
                let r = fit_object(&cloud, &FitOptions::DEFAULT, PartCount::Auto).unwrap();
                let secs = t.elapsed().as_secs_f64();
                let o = &r.report;
                let kind = if object.parts.len() == 1 {
                    "one part"
                } else {
                    "several parts"
                };
                let e = right.entry(format!("{kind}, {scan}")).or_default();
                e.0 += usize::from(o.parts == object.parts.len());
                e.1 += 1;
                println!(
                "{name:9} pose {pose} {scan:5} truth {} found {} genus {} rms {:.4} two-sided {:.4} {secs:.1} s",
                object.parts.len(),
                o.parts,
                o.genus,
                o.rms,
                o.two_sided
            );
                for (k, p) in r.parts.iter().enumerate() {
                    let c = p.model.pose.center;
                    println!(
                    "    part {k}: {} genus {} points {} rms {:.4} centre ({:.2}, {:.2}, {:.2})",
                    p.report.model,
                    p.report.genus,
                    o.part_points[k],
                    p.report.rms,
                    c[0],
                    c[1],
                    c[2]
                );
                }
                for (k, t) in o.tried.iter().enumerate() {
                    println!(
                        "    {}: p {} rms {:.4} two-sided {:.4} bic {:.0} two-sided bic {:.0}{}",
                        t.label(),
                        t.parameters,
                        t.rms,
                        t.two_sided,
                        t.bic,
                        t.two_sided_bic,
                        if k == o.kept { " (kept)" } else { "" }
                    );
                }
            }
        }
    }
    for (k, (n, of)) in &right {
        println!("{k}: true part count {n} of {of}");
    }
}

/// `o` turned and moved by a pose drawn from `seed` (the identity for 0).
fn posed(o: &Object, seed: u64) -> Object {
    use nalgebra::{Quaternion, UnitQuaternion, Vector3};
    if seed == 0 {
        return o.clone();
    }
    let s = seed as f64 + 0.5;
    let axis = Vector3::new((s * 1.7).sin(), (s * 2.3).cos(), (s * 0.9).sin()).normalize();
    let turn = UnitQuaternion::from_scaled_axis(axis * (0.4 + 0.9 * s).rem_euclid(3.0));
    let shift = Vector3::new(s.sin(), -0.5, 2.0);
    let parts = o
        .parts
        .iter()
        .map(|m| {
            let mut m = m.clone();
            let [w, x, y, z] = m.pose.rotation;
            let q = turn * UnitQuaternion::from_quaternion(Quaternion::new(w, x, y, z));
            let c = turn * Vector3::from(m.pose.center) + shift;
            m.pose.center = [c.x, c.y, c.z];
            m.pose.rotation = [q.w, q.i, q.j, q.k];
            m
        })
        .collect();
    Object::new(parts)
}
