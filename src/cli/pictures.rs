//! `render`, `plot`, and the HTML report of `fit --report`.

use super::{check_paths, parse_size, parse_vec3};
use anyhow::{bail, Context, Result};
use blendfit::cloud::PointCloud;
use blendfit::fit::FitResult;
use blendfit::io::{
    is_stdio, read_cloud, read_cloud_stdin, read_trace, write_bytes, write_text, STDOUT_NAME,
};
use blendfit::mesh::{NodeGrid, PICTURE_RESOLUTION};
use blendfit::model::Model;
use blendfit::render::plot::PlotOptions;
use blendfit::render::{render, render_views, Image, RenderOptions, Scene};
use blendfit::report::{
    alpha_plot_of, fit_report, point_distances, point_radius_for, sequence_image,
};
use clap::Args;
use nalgebra::Vector3;
use std::io::Write;
use std::path::{Path, PathBuf};

/// `blendfit render MODEL.json [--points CLOUD] -o OUT.png [--view X,Y,Z | --views N | --trace T]
/// [--size WxH]`
#[derive(Args)]
pub struct RenderArgs {
    /// Model file (JSON).
    model: PathBuf,
    /// Data points to draw, coloured by their distance to the surface; `-` reads them from
    /// standard input (PLY, PCD or LAS/LAZ, told by their first bytes).
    #[arg(long)]
    points: Option<PathBuf>,
    /// Output PNG; `-` writes it to standard output.
    #[arg(short, long)]
    output: PathBuf,
    /// Direction the camera looks from.
    #[arg(long, conflicts_with = "views")]
    view: Option<String>,
    /// Number of views tiled side by side (1–3).
    #[arg(long, conflicts_with = "trace")]
    views: Option<usize>,
    /// A `fit --trace` file: draw the sequence of the fit instead (the initial model,
    /// each stage's end, a genus change's pinch and opened hole) side by side, α(u) beneath;
    /// MODEL gives the model family (e.g. the fit's `--save` file).
    #[arg(long, conflicts_with = "view")]
    trace: Option<PathBuf>,
    /// Image size WxH in pixels (per view), each side 16–8192 (drawing takes about 80 bytes a
    /// pixel: some 5 GB at 8192x8192).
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

/// A scene of the model's mesh at 41×41 and optional points coloured by their surface
/// distances (scale 0 to the 95th percentile).
fn scene_images(
    model: &Model,
    points: &[Vector3<f64>],
    opts: &RenderOptions,
    views: usize,
) -> Image {
    let mesh = NodeGrid::new(PICTURE_RESOLUTION, PICTURE_RESOLUTION, model.genus)
        .expect("valid grid")
        .to_trimesh(model);
    let mut scene = Scene::with_mesh(&mesh);
    if !points.is_empty() {
        let d = point_distances(model, points);
        let mut s: Vec<f64> = d.iter().copied().filter(|x| x.is_finite()).collect();
        s.sort_by(f64::total_cmp);
        let hi = s
            .get((s.len().max(1) - 1) * 95 / 100)
            .copied()
            .unwrap_or(1.0);
        scene.points = points.to_vec();
        scene.point_values = Some(d);
        scene.value_range = Some((0.0, if hi > 0.0 { hi } else { 1.0 }));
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

pub fn render_cmd(a: RenderArgs) -> Result<()> {
    let mut inputs = vec![("model", a.model.as_path())];
    inputs.extend(a.points.as_deref().map(|p| ("--points", p)));
    inputs.extend(a.trace.as_deref().map(|p| ("--trace", p)));
    let to_stdout = is_stdio(&a.output);
    if !to_stdout {
        check_paths(&inputs, &[("-o", &a.output)], a.force)?;
    }
    let from_stdin = inputs.iter().filter(|(_, p)| is_stdio(p)).count();
    if from_stdin > 1 || a.trace.as_deref().is_some_and(is_stdio) {
        bail!("only the model or --points can be read from standard input (`-`), once");
    }
    let f = super::read_one_model(&a.model, "render")?;
    f.checked_mesh(&f.grid()?, &super::input_name(&a.model))?;
    let (w, h) = parse_size(&a.size)?;
    let mut opts = RenderOptions::DEFAULT.with_size(w, h)?;
    let points = match &a.points {
        Some(p) if is_stdio(p) => {
            let stdin = super::piped_stdin(
                "a point cloud",
                "blendfit render fit.json --points - -o fit.png < scan.ply",
            )?;
            let (loaded, _) = read_cloud_stdin(stdin, None)?;
            loaded.cloud.points().to_vec()
        }
        Some(p) => read_cloud(p)?.cloud.points().to_vec(),
        None => Vec::new(),
    };
    opts = opts.with_point_radius_px(point_radius_for(points.len(), w, h))?;
    if let Some(v) = &a.view {
        opts = opts.with_view_dir(Vector3::from(parse_vec3(v).context("--view")?))?;
    }
    let views = a.views.unwrap_or(1);
    if !(1..=3).contains(&views) {
        bail!("--views {views}: expected 1, 2 or 3");
    }
    let img = match &a.trace {
        Some(t) => {
            let trace = read_trace(t)?;
            if trace.is_empty() {
                bail!("{}: no trace records", t.display());
            }
            let n = f.model.params().len();
            if let Some(r) = trace.iter().find(|r| r.params.len() != n) {
                bail!(
                    "{}: iteration {} has {} parameters but {} has {}: the trace is not of \
                     this model's family (pass the fit's --save file)",
                    t.display(),
                    r.iteration,
                    r.params.len(),
                    super::input_name(&a.model),
                    n
                );
            }
            sequence_image(&f.model, &trace, &points, (w, h))
        }
        None => scene_images(&f.model, &points, &opts, views),
    };
    let shown = if to_stdout {
        let mut out = std::io::stdout().lock();
        out.write_all(&img.to_png())
            .and_then(|()| out.flush())
            .map_err(|source| blendfit::io::IoError::Unwritable {
                path: STDOUT_NAME.into(),
                source,
            })?;
        STDOUT_NAME.to_string()
    } else {
        write_bytes(&a.output, &img.to_png(), a.force)?;
        a.output.display().to_string()
    };
    eprintln!("wrote {shown} ({}x{})", img.width(), img.height());
    Ok(())
}

pub fn plot_cmd(a: PlotArgs) -> Result<()> {
    check_paths(&[("model", &a.model)], &[("-o", &a.output)], a.force)?;
    let f = super::read_one_model(&a.model, "plot")?;
    let Some(plot) = alpha_plot_of(&f.model, &PlotOptions::DEFAULT) else {
        bail!(
            "{}: the model has a single primitive, so there is no blending function to plot",
            super::input_name(&a.model)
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

/// Writes `DIR/index.html`, the report of [`blendfit::report::fit_report`]: summary, parameter
/// and stage tables, the initial model, at each stage's end (and a genus
/// change's pinch and opened hole) with α(u), the final fit from three views, α(u),
/// convergence and residual histogram.
pub fn write_fit_report(
    dir: &Path,
    r: &FitResult,
    cloud: &PointCloud,
    title: &str,
    force: bool,
) -> Result<()> {
    let report = fit_report(r, cloud.points(), title);
    blendfit::report::write_report(dir, &report, force)?;
    Ok(())
}
