//! `render`, `plot`, and the HTML report of `fit --report`.

use super::{check_paths, parse_size, parse_vec3};
use anyhow::{bail, Context, Result};
use blendfit::cloud::PointCloud;
use blendfit::fit::FitResult;
use blendfit::io::{
    is_stdio, read_cloud, read_cloud_stdin, read_trace, write_bytes, write_text, STDOUT_NAME,
};
use blendfit::mesh::PICTURE_RESOLUTION;
use blendfit::model::Model;
use blendfit::render::plot::{stack_svg, Plot, PlotOptions};
use blendfit::render::{render, render_views, Image, RenderOptions, Scene};
use blendfit::report::{
    alpha_plot_of, fit_report, point_distances_to_parts, point_radius_for, sequence_image,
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
    /// Of an object of several parts (`fit --parts`), draw part K alone (0 = the part that
    /// claims the most data); without it every part is drawn. `--trace` needs it for an object.
    #[arg(long, value_name = "K")]
    part: Option<usize>,
    /// Overwrite an existing output file.
    #[arg(long)]
    force: bool,
}

/// `blendfit plot MODEL.json -o ALPHA.{svg,png} [--part K]`
#[derive(Args)]
pub struct PlotArgs {
    /// Model file (JSON) with a blended shape; of an object, every blended part's α(u) is
    /// drawn, one plot above the other.
    model: PathBuf,
    /// Output .svg or .png.
    #[arg(short, long)]
    output: PathBuf,
    /// Of an object of several parts, plot part K's α(u) alone (0 = the part that claims the
    /// most data).
    #[arg(long, value_name = "K")]
    part: Option<usize>,
    /// Overwrite an existing output file.
    #[arg(long)]
    force: bool,
}

/// A scene of the parts' meshes at 41×41 and optional points coloured by their distances to
/// the nearest part (scale 0 to the 95th percentile).
fn scene_images(
    parts: &[Model],
    points: &[Vector3<f64>],
    opts: &RenderOptions,
    views: usize,
) -> Image {
    let meshes = blendfit::object::part_meshes(parts, PICTURE_RESOLUTION, PICTURE_RESOLUTION)
        .expect("valid grid");
    let (mesh, _) = blendfit::object::joined(&meshes);
    let mut scene = Scene::with_mesh(&mesh);
    if !points.is_empty() {
        let d = point_distances_to_parts(parts, points);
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
    let f = super::read_model(&a.model)?;
    let name = super::input_name(&a.model);
    f.checked_object_mesh(&name)?;
    let drawn = super::drawn_parts(&f, &a.model, a.part)?;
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
            let [(k, model)] = drawn.as_slice() else {
                bail!(
                    "{name}: an object of {} parts; --trace draws one part's sequence: add \
                     --part K",
                    drawn.len()
                );
            };
            let mut trace = read_trace(t)?;
            // An object's trace holds every part's records, each with its part.
            trace.retain(|r| r.part.unwrap_or(0) == *k);
            if trace.is_empty() {
                bail!("{}: no trace records of part {k}", t.display());
            }
            let n = model.params().len();
            if let Some(r) = trace.iter().find(|r| r.params.len() != n) {
                bail!(
                    "{}: iteration {} has {} parameters but {name} has {}: the trace is not of \
                     this model's family (pass the fit's --save file)",
                    t.display(),
                    r.iteration,
                    r.params.len(),
                    n
                );
            }
            sequence_image(model, &trace, &points, (w, h))
        }
        None => {
            let models: Vec<Model> = drawn.into_iter().map(|(_, m)| m).collect();
            scene_images(&models, &points, &opts, views)
        }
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

/// Pixels between the α(u) plots of an object's parts, one above the other.
const PLOT_GAP: u32 = 8;

pub fn plot_cmd(a: PlotArgs) -> Result<()> {
    check_paths(&[("model", &a.model)], &[("-o", &a.output)], a.force)?;
    let f = super::read_model(&a.model)?;
    let name = super::input_name(&a.model);
    let several = !f.other_parts.is_empty();
    let plots: Vec<Plot> = super::drawn_parts(&f, &a.model, a.part)?
        .into_iter()
        .filter_map(|(k, m)| {
            let opts = if several {
                PlotOptions::DEFAULT.with_title(format!("part {k}: α(u)"))
            } else {
                PlotOptions::DEFAULT
            };
            alpha_plot_of(&m, &opts)
        })
        .collect();
    if plots.is_empty() {
        bail!(
            "{name}: {} a single primitive, so there is no blending function to plot",
            match (several, a.part) {
                (false, _) => "the model has".to_string(),
                (true, Some(k)) => format!("part {k} is"),
                (true, None) => "every part is".to_string(),
            }
        );
    }
    let ext = a
        .output
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    match ext.as_str() {
        "svg" => write_text(&a.output, &stack_svg(&plots, PLOT_GAP), a.force)?,
        "png" => {
            let images: Vec<Image> = plots.iter().map(Plot::to_image).collect();
            write_bytes(
                &a.output,
                &Image::stack(&images, PLOT_GAP, [255; 3]).to_png(),
                a.force,
            )?
        }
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
