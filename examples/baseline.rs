//! Behaviour check for refactors: fits a fixed set of synthetic scans (every model family, the
//! genus change both ways, deformations, the dynamics solver, robust off, clutter) and prints,
//! per fit, the report as JSON without its timing field and every trace record. Run it before
//! and after a change and diff the outputs:
//!
//! ```text
//! cargo run --release --example baseline > before.txt
//! ```

use blendfit::cloud::PointCloud;
use blendfit::fit::{Correspondence, FitOptions, ModelKind, Robust, Solver};
use blendfit::gallery::by_name;
use blendfit::model::Model;
use blendfit::synth;

fn scan(model: &Model, n: usize, view: Option<[f64; 3]>, noise: f64, seed: u64) -> PointCloud {
    let sigma = noise * model.size();
    let s = match view {
        Some(v) => synth::sample_view(model, n, v, sigma, seed).expect("sample"),
        None => synth::sample_surface(model, n, sigma, seed).expect("sample"),
    };
    PointCloud::from_points_dropping_nonfinite(s.into_iter().map(|s| s.point).collect()).0
}

fn print(name: &str, r: &blendfit::fit::FitResult) {
    let mut v = serde_json::to_value(&r.report).expect("report serialises");
    strip_timing(&mut v);
    println!("== {name}");
    println!("{v}");
    for t in &r.trace {
        println!("{}", serde_json::to_string(t).expect("trace serialises"));
    }
}

/// Removes the wall-clock fields (`seconds` anywhere in the report).
fn strip_timing(v: &mut serde_json::Value) {
    match v {
        serde_json::Value::Object(m) => {
            m.remove("seconds");
            m.values_mut().for_each(strip_timing);
        }
        serde_json::Value::Array(a) => a.iter_mut().for_each(strip_timing),
        _ => {}
    }
}

fn main() {
    let only: Option<String> = std::env::args().nth(1);
    let g = |n: &str| by_name(n).expect("gallery model");
    let d = FitOptions::DEFAULT;
    let torus = g("torus");
    // The paper's torus experiment: L = 3, a 16 × 12 mesh.
    let torus_opts = d
        .clone()
        .with_model(ModelKind::SeSt)
        .with_knots(3)
        .unwrap()
        .with_grid(16, 12)
        .unwrap();
    let cases: Vec<(&str, PointCloud, FitOptions)> = vec![
        (
            "sphere se",
            scan(&g("sphere"), 800, None, 0.005, 1),
            d.clone().with_model(ModelKind::Se),
        ),
        (
            "bullet se+se 2k (the bench case)",
            scan(&g("bullet"), 2000, None, 0.005, 1),
            d.clone().with_model(ModelKind::SeSe),
        ),
        (
            "bullet one view se+se",
            scan(&g("bullet"), 1200, Some([0.3, 1.0, 0.2]), 0.005, 3),
            d.clone().with_model(ModelKind::SeSe),
        ),
        (
            "torus se+st (genus 0 -> 1)",
            scan(&torus, 1500, None, 0.005, 11),
            torus_opts.clone(),
        ),
        (
            "torus one view se+st (hole trial)",
            scan(&torus, 1500, Some([0.4, 0.2, 1.0]), 0.005, 11),
            torus_opts.clone(),
        ),
        (
            "box one view auto",
            scan(&g("box"), 1000, Some([1.0, 0.5, 0.7]), 0.005, 2),
            d.clone(),
        ),
        (
            "light bulb auto",
            scan(&g("light_bulb"), 1000, None, 0.005, 4),
            d.clone(),
        ),
        (
            "cylinder se taper+bend",
            scan(&g("cylinder"), 800, None, 0.005, 5),
            d.clone().with_model(ModelKind::Se).with_deform(true, true),
        ),
        (
            "bullet se+se dynamics, robust none",
            scan(&g("bullet"), 800, None, 0.005, 6),
            d.clone()
                .with_model(ModelKind::SeSe)
                .with_solver(Solver::Dynamics)
                .with_robust(Robust::None),
        ),
        (
            "bullet se+se capped at 40 iterations",
            scan(&g("bullet"), 800, None, 0.005, 8),
            d.clone()
                .with_model(ModelKind::SeSe)
                .with_max_iterations(40)
                .unwrap(),
        ),
        (
            "tapered se node correspondence",
            scan(&g("tapered"), 800, Some([0.0, 1.0, 0.3]), 0.005, 9),
            d.clone()
                .with_model(ModelKind::Se)
                .with_correspondence(Correspondence::Node),
        ),
    ];
    for (name, cloud, opts) in &cases {
        if only.as_deref().is_some_and(|o| !name.contains(o)) {
            continue;
        }
        let r = blendfit::fit::fit(cloud, opts).expect("fit");
        print(name, &r);
    }
    // The reverse genus change: a fitted ring refitted to a sphere's data.
    if only.as_deref().is_none_or(|o| "refit".contains(o)) {
        let opts = d
            .with_model(ModelKind::SeSt)
            .with_knots(3)
            .unwrap()
            .with_grid(16, 12)
            .unwrap();
        let ring = blendfit::fit::fit(&scan(&torus, 1500, None, 0.005, 11), &opts).expect("fit");
        let sphere = scan(&g("sphere"), 1200, None, 0.005, 7);
        let r = blendfit::fit::refit(&ring.model, &sphere, &opts).expect("refit");
        print("refit ring to sphere (genus 1 -> 0)", &r);
    }
}
