//! `experiments`: the paper's Figure 6 fits beside the paper's numbers, plus real scans.

use super::fit::write_outputs;
use super::flags::{output_mesh, OUTPUT_MESH};
use super::{ensure_dir, synthetic_scan};
use anyhow::Result;
use blendfit::cloud::PointCloud;
use blendfit::fit::{self, FitOptions, FitResult, ModelKind};
use blendfit::io::read_cloud;
use blendfit::mesh::{NodeGrid, PICTURE_RESOLUTION};
use blendfit::render::{render, RenderOptions, Scene};
use blendfit::report::{point_radius_for, Figure, FigureKind, Report, Table, TableRow};
use clap::Args;
use std::path::{Path, PathBuf};

/// `blendfit experiments [-o DIR] [--quick]`: writes `DIR/index.html` (the Figure 6 table
/// linking one report per fit, `DIR/<name>/index.html`, and real scans under `DIR/real/`),
/// and per experiment the scan `<name>.ply`, the fit `<name>.json`, `.obj` and
/// `<name>.trace.jsonl`.
#[derive(Args)]
pub struct ExperimentArgs {
    /// Output folder for data, models and meshes.
    #[arg(short, long, default_value = "blendfit-experiments")]
    output: PathBuf,
    /// Folder of real scans (its `*_2k.ply` files) to fit as well; none by default, skipped if
    /// missing.
    #[arg(long)]
    real: Option<PathBuf>,
    /// A quarter of the points, at most 150 iterations per fit, no real scans: a fast check
    /// that the pipeline and the reports work (the numbers are not the paper's).
    #[arg(long)]
    quick: bool,
    /// Overwrite existing files.
    #[arg(long)]
    force: bool,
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
    let mesh = NodeGrid::new(PICTURE_RESOLUTION, PICTURE_RESOLUTION, model.genus)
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
        let cloud = synthetic_scan(&truth, n, 0.0, 7)?;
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
    println!(
        "(our MSE % is 100 · mean(r²) / S², r the distance to the surface, S² the data's mean \
         squared distance from their centroid; the paper's normalisation is unknown)"
    );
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
                a.real.as_deref().unwrap_or(Path::new("")).display()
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
                "100 · mean(r²) / S², r the distance to the surface, S² the data's mean squared \
                 distance from their centroid; the paper's normalisation is unknown"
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
    let Some(dir) = a.real.as_deref().filter(|d| !a.quick && d.is_dir()) else {
        return Ok(rows);
    };
    println!("\nreal scans in {}:", dir.display());
    let mut files: Vec<_> = std::fs::read_dir(dir)?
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
