//! `render`, `plot`, and the HTML report of `fit --report`.

use super::{parse_res, parse_vec3};
use anyhow::{bail, Context, Result};
use blendfit::blend::Shape;
use blendfit::cloud::PointCloud;
use blendfit::fit::FitResult;
use blendfit::io::model_file::ModelFile;
use blendfit::io::{read_cloud, write_bytes, write_text};
use blendfit::mesh::NodeGrid;
use blendfit::model::Model;
use blendfit::render::plot::{alpha_plot, convergence_plot, histogram_plot, Plot, PlotOptions};
use blendfit::render::{render, render_views, Image, RenderOptions, Scene};
use blendfit::report::{Figure, FigureKind, ParamRow, Report};
use clap::Args;
use nalgebra::Vector3;
use std::path::{Path, PathBuf};

/// `blendfit render MODEL.json [--points CLOUD] -o OUT.png [--view X,Y,Z | --views N] [--size WxH]`
#[derive(Args)]
pub struct RenderArgs {
    /// Model file (JSON).
    model: PathBuf,
    /// Data points to draw, coloured by their distance to the surface.
    #[arg(long)]
    points: Option<PathBuf>,
    /// Output PNG.
    #[arg(short, long)]
    output: PathBuf,
    /// Direction the camera looks from.
    #[arg(long, conflicts_with = "views")]
    view: Option<String>,
    /// Number of views tiled side by side (1–3).
    #[arg(long)]
    views: Option<usize>,
    /// Image size WxH in pixels (per view).
    #[arg(long, default_value = "640x480")]
    size: String,
    /// Overwrite an existing output file.
    #[arg(long)]
    force: bool,
}

/// `blendfit plot MODEL.json -o ALPHA.{svg,png}`
#[derive(Args)]
pub struct PlotArgs {
    /// Model file (JSON) with a blended shape.
    model: PathBuf,
    /// Output .svg or .png.
    #[arg(short, long)]
    output: PathBuf,
    /// Overwrite an existing output file.
    #[arg(long)]
    force: bool,
}

/// A scene of the model's mesh at 33×33 and optional points with their surface distances.
fn scene_images(
    model: &Model,
    points: &[Vector3<f64>],
    opts: &RenderOptions,
    views: usize,
) -> Image {
    let mesh = NodeGrid::new(33, 33, model.genus)
        .expect("valid grid")
        .to_trimesh(model);
    let mut scene = Scene::with_mesh(&mesh);
    if !points.is_empty() {
        scene.points = points.to_vec();
        scene.point_values = Some(point_distances(model, points));
        scene.value_label = Some("distance (input units)".into());
    }
    if views <= 1 {
        render(&scene, opts)
    } else {
        Image::tile(
            &render_views(&scene, opts, views),
            views,
            4,
            [255, 255, 255],
        )
    }
}

fn point_distances(model: &Model, points: &[Vector3<f64>]) -> Vec<f64> {
    points
        .iter()
        .map(|p| blendfit::fit::surface_rms(model, std::slice::from_ref(p)))
        .collect()
}

pub fn render_cmd(a: RenderArgs) -> Result<()> {
    let f = ModelFile::read(&a.model)?;
    let (w, h) = parse_res(&a.size).context("--size")?;
    let mut opts = RenderOptions::DEFAULT.with_size(w as u32, h as u32)?;
    if let Some(v) = &a.view {
        opts = opts.with_view_dir(Vector3::from(parse_vec3(v).context("--view")?))?;
    }
    let views = a.views.unwrap_or(1);
    if !(1..=3).contains(&views) {
        bail!("--views {views}: expected 1, 2 or 3");
    }
    let points = match &a.points {
        Some(p) => read_cloud(p)?.cloud.points().to_vec(),
        None => Vec::new(),
    };
    let img = scene_images(&f.model, &points, &opts, views);
    write_bytes(&a.output, &img.to_png(), a.force)?;
    eprintln!(
        "wrote {} ({}x{})",
        a.output.display(),
        img.width(),
        img.height()
    );
    Ok(())
}

/// The α(u) plot of a blended model, or `None` for a single primitive.
pub fn alpha_of(model: &Model) -> Option<Plot> {
    let Shape::Blend { alpha, .. } = &model.shape else {
        return None;
    };
    let curve: Vec<(f64, f64)> = (0..=200)
        .map(|k| {
            let u = -std::f64::consts::FRAC_PI_2 + std::f64::consts::PI * k as f64 / 200.0;
            (u, alpha.value(u))
        })
        .collect();
    let controls: Vec<(f64, f64)> = alpha
        .greville()
        .into_iter()
        .zip(alpha.controls().iter().copied())
        .collect();
    Some(alpha_plot(
        &curve,
        alpha.knots(),
        &controls,
        &PlotOptions::DEFAULT,
    ))
}

pub fn plot_cmd(a: PlotArgs) -> Result<()> {
    let f = ModelFile::read(&a.model)?;
    let Some(plot) = alpha_of(&f.model) else {
        bail!(
            "{}: the model has a single primitive, so there is no blending function to plot",
            a.model.display()
        );
    };
    let ext = a
        .output
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    match ext.as_str() {
        "svg" => write_text(&a.output, &plot.to_svg(), a.force)?,
        "png" => write_bytes(&a.output, &plot.to_png(), a.force)?,
        _ => bail!("{}: expected a .svg or .png output", a.output.display()),
    }
    eprintln!("wrote {}", a.output.display());
    Ok(())
}

fn png(caption: String, img: &Image) -> Figure {
    Figure {
        caption,
        kind: FigureKind::Png(img.to_png()),
    }
}

/// Writes `DIR/index.html`: summary, parameters, renders of the initial model and each stage's end,
/// the final fit from three views, α(u), convergence and residual histogram.
pub fn write_fit_report(
    dir: &Path,
    r: &FitResult,
    cloud: &PointCloud,
    title: &str,
    force: bool,
) -> Result<()> {
    let opts = RenderOptions::DEFAULT.with_size(420, 320)?;
    let pts = cloud.points();
    let rep = &r.report;
    let mut figures = Vec::new();
    let model_at = |params: &[f64], genus: u8| {
        let mut m = r.model.clone();
        if m.params().len() == params.len() {
            m.set_params(params);
            m.genus = if genus == 1 {
                blendfit::model::Genus::One
            } else {
                blendfit::model::Genus::Zero
            };
        }
        m
    };
    let mut stage_ends: Vec<&blendfit::fit::TraceRecord> = Vec::new();
    for (i, t) in r.trace.iter().enumerate() {
        if r.trace.get(i + 1).is_none_or(|n| n.stage != t.stage) {
            stage_ends.push(t);
        }
    }
    if let Some(first) = r.trace.first() {
        figures.push(png(
            "after the first iteration".into(),
            &scene_images(&model_at(&first.params, first.genus), pts, &opts, 1),
        ));
    }
    for t in &stage_ends {
        figures.push(png(
            format!(
                "end of stage '{}' (iteration {}, genus {})",
                t.stage, t.iteration, t.genus
            ),
            &scene_images(&model_at(&t.params, t.genus), pts, &opts, 1),
        ));
    }
    figures.push(png(
        "final fit, three views; points coloured by distance to the surface".into(),
        &scene_images(&r.model, pts, &opts, 3),
    ));
    if let Some(p) = alpha_of(&r.model) {
        figures.push(Figure {
            caption: "blending function α(u) with knots and control values".into(),
            kind: FigureKind::Svg(p.to_svg()),
        });
    }
    let series: Vec<(usize, f64)> = r
        .trace
        .iter()
        .map(|t| (t.iteration, t.rms.max(1e-300)))
        .collect();
    let bounds: Vec<(usize, String)> = stage_ends
        .iter()
        .map(|t| (t.iteration, t.stage.clone()))
        .collect();
    figures.push(Figure {
        caption: "RMS residual (input units) of the data in use vs iteration".into(),
        kind: FigureKind::Svg(convergence_plot(&series, &bounds, &PlotOptions::DEFAULT).to_svg()),
    });
    let d = point_distances(&r.model, pts);
    figures.push(Figure {
        caption: "histogram of point-to-surface distances".into(),
        kind: FigureKind::Svg(
            histogram_plot(&d, 40, "distance (input units)", &PlotOptions::DEFAULT).to_svg(),
        ),
    });
    let summary = vec![
        ("model".into(), rep.model.clone()),
        ("genus".into(), rep.genus.to_string()),
        (
            "points".into(),
            format!(
                "{} ({} dropped, {} outliers)",
                rep.points, rep.dropped, rep.outliers
            ),
        ),
        (
            "RMS".into(),
            format!(
                "{:.6} input units ({:.3} % of bbox diagonal)",
                rep.rms, rep.rms_pct
            ),
        ),
        ("MSE".into(), format!("{:.4} %", rep.mse_pct)),
        ("iterations".into(), rep.iterations.to_string()),
        ("time".into(), format!("{:.3} s", rep.seconds)),
    ];
    let parameters = rep
        .parameters
        .iter()
        .map(|p| ParamRow {
            name: p.name.clone(),
            value: p.value,
            std_error: p.std_error,
            unit: p.unit.clone(),
        })
        .collect();
    let report = Report {
        title: title.into(),
        summary,
        parameters,
        figures,
        notes: vec![],
    };
    blendfit::report::write_report(dir, &report, force)?;
    Ok(())
}
