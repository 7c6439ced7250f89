//! The bench's 2k-point `se+se` case (`benches/fit.rs`) run once: prints its RMS (input units and
//! % of the diagonal), iteration count and wall time, to check that a change keeps the fit.
//!
//! ```text
//! cargo run --release --example bench_fit
//! ```

use blendfit::cloud::PointCloud;
use blendfit::fit::{FitOptions, ModelKind};
use blendfit::gallery::by_name;
use blendfit::synth::sample_surface;

fn main() {
    let m = by_name("bullet").expect("gallery");
    let s = sample_surface(&m, 2000, 0.005 * m.size(), 1).expect("sample");
    let cloud =
        PointCloud::from_points_dropping_nonfinite(s.into_iter().map(|s| s.point).collect()).0;
    let opts = FitOptions::DEFAULT.with_model(ModelKind::SeSe);
    let t = std::time::Instant::now();
    let r = blendfit::fit::fit(&cloud, &opts).expect("fit");
    println!(
        "se+se 2000 points: rms {:e} ({:.4} % of the diagonal), {} iterations, {:.3} s",
        r.report.rms,
        r.report.rms_pct,
        r.report.iterations,
        t.elapsed().as_secs_f64()
    );
}
