//! Kernel benchmarks: the inner passes of a fit, timed alone so that a regression in one shows
//! without a whole fit (`benches/fit.rs`). All on the gallery bullet (an `se+se` blend), 2000
//! data sampled with noise 0.005 of its size (as `benches/fit.rs`), the default 17 × 17 node grid:
//!
//! * `surface tangents 2000`: [`Model::tangents`] at the data's closest points, one pass — the
//!   evaluation the closest-point search repeats (~7 per datum per pass);
//! * `nearest node 2000`: the nearest of the model's nodes to each datum, the seed of each
//!   datum's search from a node;
//! * `closest points cold 2000`: one closest-point pass from the nearest nodes (no previous
//!   matches, as the first iteration of a stage);
//! * `closest points warm 2000`: one pass warm-started from the matches to a model shifted by
//!   1 % of its size (the fitter's usual iteration);
//! * `normal equations 2000`: one assembly of H = Σ w Λᵀ n nᵀ Λ and f = Σ w Λᵀ n nᵀ r over all
//!   parameters, point-to-plane (as each step of the solver does once);
//! * `refit stage 2000`: [`blendfit::fit::refit`] from the true model with 5 iterations per stage
//!   (its `refit` and `final` stages, then the result: the exact report distances and standard
//!   errors). The fitter's stages are crate-private; this is the public way to run a few.
//!
//! ```text
//! cargo bench --bench kernels
//! cargo bench --bench kernels -- "closest points"
//! ```

use blendfit::cloud::PointCloud;
use blendfit::fit::{refit, Correspondence, FitOptions};
use blendfit::gallery::by_name;
use blendfit::math::Vec3;
use blendfit::mesh::NodeGrid;
use blendfit::model::Model;
use blendfit::primitive::Uv;
use blendfit::query::closest::Match;
use blendfit::query::kernels::{correspond_at, normal_equations, Attached, Residual};
use blendfit::query::nearest::PointIndex;
use blendfit::synth::sample_surface;
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;

/// Data on the bullet (2000 points, noise 0.005 of its size, seed 1) and the model.
fn setup() -> (Model, Vec<Vec3>) {
    let m = by_name("bullet").expect("gallery");
    let s = sample_surface(&m, 2000, 0.005 * m.size(), 1).expect("sample");
    (m, s.into_iter().map(|s| s.point).collect())
}

/// One cold closest-point pass of `model` over `data` (matches from the nearest nodes).
fn cold(model: &Model, grid: NodeGrid, data: &[Vec3]) -> Vec<Option<Match>> {
    let nodes = grid.node_positions(model);
    let mut m = Vec::new();
    correspond_at(
        model,
        grid,
        &nodes,
        data,
        Correspondence::Surface,
        &mut m,
        true,
        None,
    );
    m
}

fn bench(c: &mut Criterion) {
    let (model, data) = setup();
    let (nu, nv) = FitOptions::DEFAULT.grid;
    let grid = NodeGrid::new(nu, nv, model.genus).expect("grid");
    let matches = cold(&model, grid, &data);
    let mut shifted = model.clone();
    shifted.pose.center[0] += 0.01 * model.size();
    let uvs: Vec<Uv> = matches
        .iter()
        .map(|m| m.map_or(Uv::new(0.0, 0.0), |m| Uv::new(m.u, m.v)))
        .collect();
    let mut g = c.benchmark_group("kernels");
    g.bench_function("surface tangents 2000", |b| {
        b.iter(|| uvs.iter().map(|uv| model.tangents(uv).x.x).sum::<f64>())
    });
    let nodes0 = grid.node_positions(&model);
    let node_index = PointIndex::new(&nodes0);
    g.bench_function("nearest node 2000", |b| {
        b.iter(|| {
            data.iter()
                .map(|z| node_index.nearest(z).map_or(0, |r| r.0))
                .sum::<usize>()
        })
    });
    g.bench_function("closest points cold 2000", |b| {
        b.iter(|| cold(black_box(&model), grid, &data))
    });
    let nodes = grid.node_positions(&shifted);
    g.bench_function("closest points warm 2000", |b| {
        b.iter(|| {
            let mut m = matches.clone();
            correspond_at(
                black_box(&shifted),
                grid,
                &nodes,
                &data,
                Correspondence::Surface,
                &mut m,
                false,
                None,
            );
            m
        })
    });
    let attached: Vec<Attached> = data
        .iter()
        .zip(&matches)
        .filter_map(|(z, m)| m.map(|m| Attached { z: *z, m, w: 1.0 }))
        .collect();
    let active: Vec<usize> = (0..model.params().len()).collect();
    g.bench_function("normal equations 2000", |b| {
        b.iter(|| normal_equations(black_box(&model), &attached, &active, Residual::Projected))
    });
    let coverage_mesh = NodeGrid::new(33, 33, model.genus)
        .expect("grid")
        .to_trimesh(&model);
    let data_index = PointIndex::new(&data);
    g.bench_function("support measure 33x33 all round", |b| {
        b.iter(|| {
            blendfit::fit::support::measure(black_box(&coverage_mesh), &data_index, None, 0.01)
        })
    });
    let cloud = PointCloud::from_points_dropping_nonfinite(data.clone()).0;
    let mut opts = FitOptions::DEFAULT;
    opts.max_stage_iterations = 5;
    g.sample_size(20);
    g.bench_function("refit stage 2000", |b| {
        b.iter(|| refit(black_box(&model), &cloud, &opts).expect("refit"))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
