//! `fit`, `demo`, `experiments`.

use super::{check_folder_files, ensure_dir, parse_res};
use anyhow::{Context, Result};
use blendfit::cloud::PointCloud;
use blendfit::fit::{
    self, Correspondence, FitOptions, FitReport, FitResult, ModelKind, Robust, Solver,
};
use blendfit::io::model_file::{file_sha256, FitRecord, MeshResolution, ModelFile};
use blendfit::io::{read_cloud, write_mesh, write_text, LoadedCloud};
use blendfit::mesh::{NodeGrid, PICTURE_RESOLUTION};
use blendfit::model::Genus;
use blendfit::render::{render, RenderOptions, Scene};
use blendfit::report::{point_radius_for, Figure, FigureKind, Report, Table, TableRow};
use blendfit::synth;
use clap::Args;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};

/// The `--grid` default, [`FitOptions::DEFAULT_GRID`] as `NUxNV`.
fn default_grid() -> String {
    let (nu, nv) = FitOptions::DEFAULT_GRID;
    format!("{nu}x{nv}")
}

/// `blendfit fit INPUT [options]`
#[derive(Args)]
pub struct FitArgs {
    /// Point cloud: .ply, .pcd, .xyz, .csv, .txt, .obj or .stl.
    input: PathBuf,
    #[command(flatten)]
    flags: FitFlags,
    /// Write the fitted closed mesh (.obj, .ply, .stl, .glb), input units and frame.
    #[arg(long)]
    mesh: Option<PathBuf>,
    /// Write the model file that `blendfit mesh` reads.
    #[arg(long)]
    save: Option<PathBuf>,
    /// Print exactly one JSON object (the report) on stdout.
    #[arg(long)]
    json: bool,
    /// Write an HTML report (renders, α(u), convergence, residuals) into this folder.
    #[arg(long)]
    report: Option<PathBuf>,
    /// Write one JSON line per iteration.
    #[arg(long)]
    trace: Option<PathBuf>,
    /// No progress indicator and no summary.
    #[arg(short, long)]
    quiet: bool,
    /// Overwrite existing output files.
    #[arg(long)]
    force: bool,
}

/// `--model`: the model families (help lists them with these lines).
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ModelArg {
    /// One superellipsoid.
    Se,
    /// Two blended superellipsoids (light bulb, sphere/cylinder).
    #[value(name = "se+se")]
    SeSe,
    /// A supertoroid blended with a superellipsoid (genus may change).
    #[value(name = "se+st")]
    SeSt,
    /// One superellipsoid with bending (the same as `se --deform bend`).
    #[value(name = "se+bend")]
    SeBend,
    /// se, se+se, se+st and, without --deform, se+bend; the lowest BIC kept.
    Auto,
}

/// `--solver`.
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum SolverArg {
    /// Levenberg–Marquardt.
    Lm,
    /// The paper's zero-mass dynamics, adaptive Euler.
    Dynamics,
}

/// `--correspondence`.
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum CorrespondenceArg {
    /// The closest point of the surface.
    Surface,
    /// The paper's nearest node.
    Node,
}

/// `--robust`.
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum RobustArg {
    /// Cauchy weights (scale 2.5 robust sigmas).
    Cauchy,
    /// Plain least squares.
    None,
}

/// `--deform`.
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum DeformArg {
    /// Tapering along the axis.
    Taper,
    /// Bending.
    Bend,
}

/// The options that choose how a scan is fitted, shared by `fit` and `batch`.
#[derive(Args, Clone)]
pub struct FitFlags {
    /// Model (see the README).
    #[arg(long, value_enum, default_value_t = ModelArg::Auto)]
    model: ModelArg,
    /// Solver.
    #[arg(long, value_enum, default_value_t = SolverArg::Lm)]
    solver: SolverArg,
    /// Correspondences.
    #[arg(long, value_enum, default_value_t = CorrespondenceArg::Surface)]
    correspondence: CorrespondenceArg,
    /// Global deformations to fit, comma separated: taper, bend or taper,bend.
    #[arg(long, value_enum, value_delimiter = ',')]
    deform: Vec<DeformArg>,
    /// Knot count L of the blending function.
    #[arg(long, default_value_t = FitOptions::DEFAULT_KNOTS)]
    knots: usize,
    /// Node mesh NUxNV.
    #[arg(long, default_value_t = default_grid())]
    grid: String,
    /// Robust weights.
    #[arg(long, value_enum, default_value_t = RobustArg::Cauchy)]
    robust: RobustArg,
    /// Disable the automatic genus change.
    #[arg(long)]
    no_genus_change: bool,
    /// Keep a support plane (a table under the object) in the data instead of setting it aside.
    #[arg(long)]
    keep_planes: bool,
    /// Keep isolated points (stray returns far from every other point) instead of setting them aside.
    #[arg(long)]
    keep_sparse: bool,
    /// Do not pull unseen model surface back toward the data on one-view scans (free-space
    /// pulls and the data leash, see docs/decisions.md).
    #[arg(long)]
    no_visibility: bool,
    /// Do not restart a poor fit from turned frames, nor fit it again with plain springs (see
    /// docs/decisions.md).
    #[arg(long)]
    no_restarts: bool,
    /// For `se+se`, do not also fit from the `se` fit split into a blend (the nested start, see
    /// docs/decisions.md).
    #[arg(long)]
    no_nested_start: bool,
    /// Resolution NUxNV of the mesh that `--mesh` writes and `--save` records (the fitted
    /// surface evaluated on a finer node grid than the fit's `--grid`).
    #[arg(long, default_value = OUTPUT_MESH)]
    pub(super) mesh_resolution: String,
    /// Random seed (data subset).
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Stop after this many seconds.
    #[arg(long)]
    max_seconds: Option<f64>,
    /// Stop after this many iterations in all.
    #[arg(long)]
    max_iterations: Option<usize>,
}

/// `blendfit demo [-o DIR]`
#[derive(Args)]
pub struct DemoArgs {
    /// Output folder.
    #[arg(short, long, default_value = "blendfit-demo")]
    output: PathBuf,
    /// Overwrite existing files.
    #[arg(long)]
    force: bool,
}

/// `blendfit experiments [-o DIR] [--quick]`: writes `DIR/index.html` (the Figure 6 table
/// linking one report per fit, `DIR/<name>/index.html`, and real scans under `DIR/real/`),
/// and per experiment the scan `<name>.ply`, the fit `<name>.json`, `.obj` and
/// `<name>.trace.jsonl`.
#[derive(Args)]
pub struct ExperimentArgs {
    /// Output folder for data, models and meshes.
    #[arg(short, long, default_value = "blendfit-experiments")]
    output: PathBuf,
    /// Folder of real scans to fit as well (skipped if missing).
    #[arg(long, default_value = "../shared/data/real")]
    real: PathBuf,
    /// A quarter of the points, at most 150 iterations per fit, no real scans: a fast check
    /// that the pipeline and the reports work (the numbers are not the paper's).
    #[arg(long)]
    quick: bool,
    /// Overwrite existing files.
    #[arg(long)]
    force: bool,
}

/// The library's options for these flags (validated).
pub fn options(a: &FitFlags) -> Result<FitOptions> {
    let model = match a.model {
        ModelArg::Se | ModelArg::SeBend => ModelKind::Se,
        ModelArg::SeSe => ModelKind::SeSe,
        ModelArg::SeSt => ModelKind::SeSt,
        ModelArg::Auto => ModelKind::Auto,
    };
    let solver = match a.solver {
        SolverArg::Lm => Solver::Lm,
        SolverArg::Dynamics => Solver::Dynamics,
    };
    let corr = match a.correspondence {
        CorrespondenceArg::Surface => Correspondence::Surface,
        CorrespondenceArg::Node => Correspondence::Node,
    };
    let robust = match a.robust {
        RobustArg::Cauchy => Robust::Cauchy {
            k: FitOptions::DEFAULT_CAUCHY_K,
        },
        RobustArg::None => Robust::None,
    };
    let taper = a.deform.contains(&DeformArg::Taper);
    let bend = a.deform.contains(&DeformArg::Bend) || a.model == ModelArg::SeBend;
    let (nu, nv) = parse_res(&a.grid).context("--grid")?;
    let mut o = FitOptions::DEFAULT
        .with_model(model)
        .with_solver(solver)
        .with_correspondence(corr)
        .with_robust(robust)
        .with_deform(taper, bend)
        .with_seed(a.seed)
        .with_genus_change(!a.no_genus_change)
        .with_support_plane_removal(!a.keep_planes)
        .with_sparse_point_removal(!a.keep_sparse)
        .with_visibility(!a.no_visibility)
        .with_restarts(!a.no_restarts)
        .with_nested_start(!a.no_nested_start)
        .with_knots(a.knots)?
        .with_grid(nu, nv)?;
    if let Some(s) = a.max_seconds {
        o = o.with_max_seconds(s)?;
    }
    if let Some(n) = a.max_iterations {
        o = o.with_max_iterations(n)?;
    }
    Ok(o)
}

/// Refuses to start a long fit whose outputs would be refused at the end: an output that is
/// the input or another output (compared as files, not strings; refused even with `--force`),
/// an existing file or link without `--force` (for `--report`, its `index.html`), a folder
/// that does not exist or takes no files, or a `--mesh` of unknown format.
fn check_outputs(a: &FitArgs) -> Result<()> {
    let report_page = a.report.as_ref().map(|d| d.join("index.html"));
    let files = [
        ("--mesh", a.mesh.as_deref()),
        ("--save", a.save.as_deref()),
        ("--trace", a.trace.as_deref()),
    ];
    let files: Vec<(&str, &Path)> = files
        .into_iter()
        .filter_map(|(flag, p)| p.map(|p| (flag, p)))
        .collect();
    let mut all = files.clone();
    if let Some(page) = &report_page {
        all.push(("--report", page));
    }
    blendfit::io::check_distinct(&[("input", a.input.as_path())], &all)?;
    for (_, p) in &files {
        blendfit::io::check_output(p, a.force)?;
    }
    if let Some(dir) = &a.report {
        blendfit::report::check_report_dir(dir, a.force).context("--report")?;
    }
    if let Some(m) = &a.mesh {
        blendfit::io::MeshFormat::from_path(m).context("--mesh")?;
    }
    Ok(())
}

/// The default output mesh resolution of `fit` (and `demo`, `experiments`): 65×65 nodes. A
/// mesh's chord error falls as the square of its node spacing, 16× from the fitter's 17×17
/// node mesh to 65×65 (4 034 vertices on a sphere); the 17×17 mesh of a fit is visibly
/// faceted and adds its chord error to any mesh-to-surface distance (docs/decisions.md, "Output mesh at 65×65").
const OUTPUT_MESH: &str = "65x65";

/// The output mesh resolution `NUxNV` of `--mesh-resolution`, checked.
pub(super) fn output_mesh(s: &str) -> Result<(usize, usize)> {
    let (nu, nv) = parse_res(s).context("--mesh-resolution")?;
    NodeGrid::new(nu, nv, Genus::Zero).context("--mesh-resolution")?;
    Ok((nu, nv))
}

pub fn fit(a: FitArgs) -> Result<()> {
    let opts = options(&a.flags)?;
    let mesh_res = output_mesh(&a.flags.mesh_resolution)?;
    check_outputs(&a)?;
    let loaded = read_cloud(&a.input)?;
    let spinner = (!a.quiet && !a.json && std::io::stderr().is_terminal()).then(|| {
        let pb = indicatif::ProgressBar::new_spinner();
        pb.set_message(format!(
            "fitting {} ({} points)",
            opts.model.name(),
            loaded.cloud.len()
        ));
        pb.enable_steady_tick(std::time::Duration::from_millis(100));
        pb
    });
    let result = fit_loaded(&loaded, &opts, &a.input);
    if let Some(pb) = spinner {
        pb.finish_and_clear();
    }
    let result = result?;
    write_outputs(
        &result,
        &a.input,
        a.mesh.as_deref(),
        a.save.as_deref(),
        a.trace.as_deref(),
        mesh_res,
        a.force,
    )?;
    if let Some(dir) = &a.report {
        super::pictures::write_fit_report(
            dir,
            &result,
            &loaded.cloud,
            &a.input.display().to_string(),
            a.force,
        )?;
    }
    if a.json {
        println!("{}", serde_json::to_string(&result.report)?);
    } else if !a.quiet {
        print_summary(&result.report, &a.input.display().to_string());
    }
    Ok(())
}

/// Fits a scan read from `input` as `fit` does: the report counts the points the reader
/// dropped, and an error names the file.
pub(super) fn fit_loaded(
    loaded: &LoadedCloud,
    opts: &FitOptions,
    input: &Path,
) -> Result<FitResult> {
    let mut r = fit::fit(&loaded.cloud, opts).with_context(|| input.display().to_string())?;
    r.report.dropped = loaded.dropped_nonfinite;
    Ok(r)
}

/// Writes what a fit of the scan `input` was asked for: the mesh at the output resolution, the
/// model file (with its [`FitRecord`]: the input's name and SHA-256, the fit's quality) and the
/// trace.
pub(super) fn write_outputs(
    r: &FitResult,
    input: &Path,
    mesh: Option<&Path>,
    save: Option<&Path>,
    trace: Option<&Path>,
    (nu, nv): (usize, usize),
    force: bool,
) -> Result<()> {
    if let Some(p) = mesh {
        write_mesh(p, &r.mesh_at(nu, nv).context("--mesh-resolution")?, force)?;
    }
    if let Some(p) = save {
        let mut f = ModelFile::new(r.model.clone(), MeshResolution { nu, nv });
        f.fit = Some(FitRecord {
            input: input.display().to_string(),
            input_sha256: file_sha256(input)?,
            points: r.report.points,
            rms: r.report.rms,
            rms_pct: r.report.rms_pct,
            model: r.report.model.clone(),
            blendfit: env!("CARGO_PKG_VERSION").to_string(),
        });
        write_text(p, &f.to_json(), force)?;
    }
    if let Some(p) = trace {
        let mut s = String::new();
        for t in &r.trace {
            s += &serde_json::to_string(t)?;
            s.push('\n');
        }
        write_text(p, &s, force)?;
    }
    Ok(())
}

/// The human-readable summary (units: the input's length unit, seconds, %).
pub fn print_summary(r: &FitReport, name: &str) {
    println!(
        "{name}: model {} (genus {}), {} points ({} dropped, {} outliers, {} on a support plane set aside)",
        r.model, r.genus, r.points, r.dropped, r.outliers, r.support_plane
    );
    println!(
        "  rms {:.6} (input units) = {:.3} % of bbox diagonal;  mse {:.4} %",
        r.rms, r.rms_pct, r.mse_pct
    );
    println!(
        "  {} iterations, {:.3} s, solver {}, stop: {:?}",
        r.iterations, r.seconds, r.solver, r.stop_reason
    );
    for e in &r.genus_events {
        println!(
            "  genus change at iteration {} ({}): {}",
            e.iteration, e.stage, e.trigger
        );
    }
    for c in &r.candidates {
        println!(
            "  candidate {:<7} genus {} rms {:.6}  two-sided {:.6}  params {:>2}  bic {:.1}  two_sided_bic {:.1}",
            c.model, c.genus, c.rms, c.two_sided, c.parameters, c.bic, c.two_sided_bic
        );
    }
    if let Some(by) = &r.selected_by {
        println!("  kept the lowest {by} (README: `selected_by`)");
    }
    println!(
        "  {:<18} {:>14} {:>12}  unit",
        "parameter", "value", "std error"
    );
    for p in &r.parameters {
        let se = p
            .std_error
            .map_or("fixed".to_string(), |s| format!("{s:.3e}"));
        println!("  {:<18} {:>14.6} {:>12}  {}", p.name, p.value, se, p.unit);
    }
}

fn fit_model_cloud(
    model: &blendfit::model::Model,
    n: usize,
    view: Option<[f64; 3]>,
    noise: f64,
    seed: u64,
) -> Result<PointCloud> {
    let s = match view {
        Some(v) => synth::sample_view(model, n, v, noise, seed)?,
        None => synth::sample_surface(model, n, noise, seed)?,
    };
    Ok(PointCloud::from_points_dropping_nonfinite(s.iter().map(|s| s.point).collect()).0)
}

pub fn demo(a: DemoArgs) -> Result<()> {
    let files = [
        "scan.ply",
        "fit.obj",
        "fit.json",
        "trace.jsonl",
        "report.json",
    ];
    check_folder_files(&a.output, &files, a.force)?;
    blendfit::report::check_report_dir(&a.output.join("report"), a.force)?;
    ensure_dir(&a.output)?;
    let truth = blendfit::gallery::by_name("bullet").expect("gallery has a bullet");
    let cloud = fit_model_cloud(&truth, 2000, None, 0.005 * truth.size(), 1)?;
    let scan = a.output.join("scan.ply");
    blendfit::io::write_cloud_ply(&scan, &cloud, a.force)?;
    let opts = FitOptions::DEFAULT.with_model(ModelKind::SeSe);
    let r = fit::fit(&cloud, &opts)?;
    write_outputs(
        &r,
        &scan,
        Some(&a.output.join("fit.obj")),
        Some(&a.output.join("fit.json")),
        Some(&a.output.join("trace.jsonl")),
        output_mesh(OUTPUT_MESH)?,
        a.force,
    )?;
    write_text(
        &a.output.join("report.json"),
        &serde_json::to_string_pretty(&r.report)?,
        a.force,
    )?;
    super::pictures::write_fit_report(
        &a.output.join("report"),
        &r,
        &cloud,
        "blendfit demo: bullet (sphere + cylinder), 2000 points, 0.5 % noise",
        a.force,
    )?;
    print_summary(&r.report, &scan.display().to_string());
    println!(
        "wrote {}/{{scan.ply, fit.obj, fit.json, trace.jsonl, report.json, report/index.html}}",
        a.output.display()
    );
    Ok(())
}

/// One row of the paper's Figure 6.
struct Experiment {
    label: &'static str,
    gallery: &'static str,
    kind: ModelKind,
    knots: usize,
    grid: (usize, usize),
    points: usize,
    paper_mse: f64,
    paper_parm: usize,
    paper_iter: usize,
}

const FIGURE6: [Experiment; 3] = [
    Experiment {
        label: "light bulb",
        gallery: "light_bulb",
        kind: ModelKind::SeSe,
        knots: 9,
        grid: (17, 17),
        points: 2024,
        paper_mse: 1.27,
        paper_parm: 27,
        paper_iter: 150,
    },
    Experiment {
        label: "sphere/cylinder",
        gallery: "bullet",
        kind: ModelKind::SeSe,
        knots: 9,
        grid: (17, 17),
        points: 2015,
        paper_mse: 3.64,
        paper_parm: 27,
        paper_iter: 223,
    },
    Experiment {
        label: "torus",
        gallery: "torus",
        kind: ModelKind::SeSt,
        knots: 3,
        grid: (16, 12),
        points: 1503,
        paper_mse: 0.62,
        paper_parm: 17,
        paper_iter: 147,
    },
];

/// The final fit from the default view, for the index page.
fn thumbnail(r: &FitResult, cloud: &PointCloud, caption: String) -> Result<Figure> {
    let model = &r.model;
    let mesh = blendfit::mesh::NodeGrid::new(PICTURE_RESOLUTION, PICTURE_RESOLUTION, model.genus)
        .expect("valid grid")
        .to_trimesh(model);
    let pts = cloud.points();
    let mut scene = Scene::with_mesh(&mesh);
    scene.points = pts.to_vec();
    let opts = RenderOptions::DEFAULT
        .with_size(360, 280)?
        .with_point_radius_px(point_radius_for(pts.len(), 360, 280))?
        .with_point_color([230, 120, 20]);
    Ok(Figure {
        caption,
        kind: FigureKind::Png(render(&scene, &opts).to_png()),
    })
}

pub fn experiments(a: ExperimentArgs) -> Result<()> {
    blendfit::io::check_output_folder(&a.output)?;
    ensure_dir(&a.output)?;
    println!(
        "{:<16} {:>7} {:>9} {:>9} {:>6} {:>3} {:>6} {:>6} {:>8} {:>5} | paper: {:>6} {:>5} {:>5}",
        "data",
        "points",
        "rms %",
        "MSE %",
        "#parm",
        "L",
        "mesh",
        "iter",
        "time s",
        "genus",
        "MSE %",
        "#parm",
        "iter"
    );
    let mut rows = Vec::new();
    let mut thumbs = Vec::new();
    for e in &FIGURE6 {
        let truth = blendfit::gallery::by_name(e.gallery).expect("gallery model");
        let n = if a.quick {
            (e.points / 4).max(300)
        } else {
            e.points
        };
        let cloud = fit_model_cloud(&truth, n, None, 0.0, 7)?;
        let mut opts = FitOptions::DEFAULT
            .with_model(e.kind)
            .with_knots(e.knots)?
            .with_grid(e.grid.0, e.grid.1)?;
        if a.quick {
            opts = opts.with_max_iterations(150)?;
        }
        let r = fit::fit(&cloud, &opts)?;
        let stem = e.gallery;
        let scan = a.output.join(format!("{stem}.ply"));
        blendfit::io::write_cloud_ply(&scan, &cloud, a.force)?;
        write_outputs(
            &r,
            &scan,
            Some(&a.output.join(format!("{stem}.obj"))),
            Some(&a.output.join(format!("{stem}.json"))),
            Some(&a.output.join(format!("{stem}.trace.jsonl"))),
            output_mesh(OUTPUT_MESH)?,
            a.force,
        )?;
        let title = format!(
            "blendfit experiments: {} ({}, L = {}, mesh {}x{}, {} points, no noise)",
            e.label,
            e.kind.name(),
            e.knots,
            e.grid.0,
            e.grid.1,
            cloud.len()
        );
        super::pictures::write_fit_report(&a.output.join(stem), &r, &cloud, &title, a.force)?;
        let rep = &r.report;
        let mesh = format!("{}x{}", e.grid.0, e.grid.1);
        println!(
            "{:<16} {:>7} {:>9.3} {:>9.4} {:>6} {:>3} {mesh:>6} {:>6} {:>8.3} {:>5} | paper: {:>5.2}% {:>5} {:>5}",
            e.label, rep.points, rep.rms_pct, rep.mse_pct, rep.shape_parameters, e.knots,
            rep.iterations, rep.seconds, rep.genus, e.paper_mse, e.paper_parm, e.paper_iter
        );
        rows.push(TableRow {
            cells: vec![
                e.label.to_string(),
                rep.points.to_string(),
                format!("{:.3}", rep.rms_pct),
                format!("{:.4}", rep.mse_pct),
                rep.shape_parameters.to_string(),
                e.knots.to_string(),
                mesh,
                rep.iterations.to_string(),
                format!("{:.3}", rep.seconds),
                format!("{:.2}", e.paper_mse),
                e.paper_parm.to_string(),
                e.paper_iter.to_string(),
            ],
            link: Some(format!("{stem}/index.html")),
        });
        thumbs.push(thumbnail(
            &r,
            &cloud,
            format!(
                "{}: final {} fit, genus {}, RMS {:.3} % of the bounding-box diagonal",
                e.label, rep.model, rep.genus, rep.rms_pct
            ),
        )?);
    }
    println!("(our MSE % is spec §9's surface-residual definition; the paper's normalisation is unknown)");
    let mut tables = vec![Table {
        title: "Figure 6 of the paper, and ours (each name links to its report)".into(),
        header: [
            "data",
            "points",
            "RMS % of diagonal",
            "MSE %",
            "# Parm",
            "L",
            "mesh",
            "iterations",
            "time (s)",
            "paper: MSE %",
            "paper: # Parm",
            "paper: iterations",
        ]
        .map(String::from)
        .to_vec(),
        rows,
    }];
    let real = real_scans(&a)?;
    if !real.is_empty() {
        tables.push(Table {
            title: format!(
                "Real scans in {} (--model auto; each name links to its report)",
                a.real.display()
            ),
            header: [
                "scan",
                "model",
                "genus",
                "RMS % of diagonal",
                "iterations",
                "time (s)",
            ]
            .map(String::from)
            .to_vec(),
            rows: real,
        });
    }
    let index = Report {
        title: "blendfit experiments: the paper's Figure 6".into(),
        summary: vec![
            (
                "data".into(),
                format!(
                    "noise-free samples of the gallery shapes{}",
                    if a.quick {
                        " (--quick: a quarter of the points, at most 150 iterations)"
                    } else {
                        ""
                    }
                ),
            ),
            (
                "MSE".into(),
                "spec §9's surface-residual definition; the paper's normalisation is unknown"
                    .into(),
            ),
        ],
        tables,
        figures: thumbs,
        ..Report::default()
    };
    blendfit::report::write_report(&a.output, &index, a.force)?;
    println!(
        "wrote {}/index.html and one report per fit ({}/<name>/index.html)",
        a.output.display(),
        a.output.display()
    );
    Ok(())
}

/// Fits every `*_2k.ply` in `--real` (unless `--quick` or the folder is missing), prints a line
/// and writes a report under `OUTPUT/real/<name>/` for each; returns the index rows.
fn real_scans(a: &ExperimentArgs) -> Result<Vec<TableRow>> {
    let mut rows = Vec::new();
    if a.quick || !a.real.is_dir() {
        return Ok(rows);
    }
    println!("\nreal scans in {}:", a.real.display());
    let mut files: Vec<_> = std::fs::read_dir(&a.real)?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.to_string_lossy().ends_with("_2k.ply"))
        .collect();
    files.sort();
    for f in files {
        let loaded = read_cloud(&f)?;
        let r = fit::fit(
            &loaded.cloud,
            &FitOptions::DEFAULT.with_model(ModelKind::Auto),
        )?;
        let name = f
            .file_name()
            .map(|n| n.to_string_lossy().to_string())
            .unwrap_or_default();
        println!(
            "  {name:<48} {:<6} genus {} rms {:.3} % of diag  {:>5} it  {:.2} s",
            r.report.model, r.report.genus, r.report.rms_pct, r.report.iterations, r.report.seconds
        );
        let stem = name.trim_end_matches(".ply");
        let title = format!("blendfit experiments: real scan {name} (--model auto)");
        super::pictures::write_fit_report(
            &a.output.join("real").join(stem),
            &r,
            &loaded.cloud,
            &title,
            a.force,
        )?;
        rows.push(TableRow {
            cells: vec![
                name.clone(),
                r.report.model.clone(),
                r.report.genus.to_string(),
                format!("{:.3}", r.report.rms_pct),
                r.report.iterations.to_string(),
                format!("{:.2}", r.report.seconds),
            ],
            link: Some(format!("real/{stem}/index.html")),
        });
    }
    Ok(rows)
}
