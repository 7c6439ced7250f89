//! Fit benchmarks on synthetic clouds: a 2k-point `se+se` fit, 10k and
//! 100k points (time should grow linearly with the number of points), and a 2k-point fit with
//! the default model (`auto`). Select sizes with a
//! filter, e.g. `cargo bench --bench fit -- "2000 points|10000 points"`; the 100k fit takes seconds per
//! sample.
//!
//! `se+se 1000000 points` (and `auto 1000000 points`) run only when the filter names them (any
//! filter containing `1000000`), so the default run and filters such as `"2000 points"` skip them:
//!
//! ```text
//! cargo bench --bench fit -- "se.se 1000000"
//! ```
//!
//! (The filter is a regular expression: `+` must be escaped or matched by `.`.) Criterion takes
//! at least 10 samples, and a 1M fit takes minutes (`auto` longer), so expect a long run.

use blendfit::cloud::PointCloud;
use blendfit::fit::{fit, FitOptions, ModelKind};
use blendfit::gallery::by_name;
use blendfit::synth::sample_surface;
use criterion::{criterion_group, criterion_main, Criterion};

fn cloud(n: usize) -> PointCloud {
    let m = by_name("bullet").expect("gallery");
    let s = sample_surface(&m, n, 0.005 * m.size(), 1).expect("sample");
    PointCloud::from_points_dropping_nonfinite(s.into_iter().map(|s| s.point).collect()).0
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("fit");
    g.sample_size(10);
    for n in [2_000usize, 10_000, 100_000] {
        let data = cloud(n);
        let opts = FitOptions::DEFAULT.with_model(ModelKind::SeSe);
        g.bench_function(format!("se+se {n} points"), |b| {
            b.iter(|| fit(&data, &opts).expect("fit"))
        });
    }
    // The default model: every family fitted, the lowest BIC kept.
    let data = cloud(2_000);
    g.bench_function("auto 2000 points", |b| {
        b.iter(|| fit(&data, &FitOptions::DEFAULT).expect("fit"))
    });
    g.finish();
    // 1M points: only when the filter asks for them (see the module doc).
    if std::env::args().skip(1).any(|a| a.contains("1000000")) {
        let mut g = c.benchmark_group("fit");
        g.sample_size(10);
        let data = cloud(1_000_000);
        for (name, kind) in [("se+se", ModelKind::SeSe), ("auto", ModelKind::Auto)] {
            let opts = FitOptions::DEFAULT.with_model(kind);
            g.bench_function(format!("{name} 1000000 points"), |b| {
                b.iter(|| fit(&data, &opts).expect("fit"))
            });
        }
        g.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
