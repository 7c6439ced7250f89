//! Samples a gallery model as a one-view scanner would (noise 0.5 % of its size), fits the
//! samples with `se+se`, and measures how far the fitted surface is from the whole true one.
//!
//! ```text
//! cargo run --release --example sample_and_fit -- bullet
//! ```

use blendfit::fit::ModelKind;
use blendfit::{fit, gallery, synth, FitOptions, PointCloud};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let name = std::env::args().nth(1).unwrap_or_else(|| "bullet".into());
    let Some(truth) = gallery::by_name(&name) else {
        let names: Vec<&str> = gallery::gallery().into_iter().map(|(n, _)| n).collect();
        eprintln!(
            "unknown model '{name}'; the gallery has {}",
            names.join(", ")
        );
        std::process::exit(2);
    };
    let sigma = 0.005 * truth.size();
    let samples = synth::sample_view(&truth, 2000, [0.3, 1.0, 0.4], sigma, 1)?;
    let (cloud, _) =
        PointCloud::from_points_dropping_nonfinite(samples.into_iter().map(|s| s.point).collect());
    let r = fit(&cloud, &FitOptions::DEFAULT.with_model(ModelKind::SeSe))?;
    println!(
        "{name}: {} points, rms {:.4e} = {:.2} σ, {} iterations",
        cloud.len(),
        r.report.rms,
        r.report.rms / sigma,
        r.report.iterations
    );
    // How far the fitted surface is from the whole true one, hidden side included: the RMS
    // distance of noise-free samples of the truth to the fit.
    let all: Vec<_> = synth::sample_surface(&truth, 3000, 0.0, 2)?
        .into_iter()
        .map(|s| s.point)
        .collect();
    let off = blendfit::fit::surface_rms(&r.model, &all);
    println!(
        "truth to fit: rms {off:.4e} = {:.2} % of the size; genus {}",
        100.0 * off / truth.size(),
        r.report.genus
    );
    for p in &r.report.parameters {
        println!("  {:<16} {:>10.4} ({})", p.name, p.value, p.unit);
    }
    Ok(())
}
