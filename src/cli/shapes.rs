//! `mesh`, `sample`, `gallery`.

use super::flags::MeshFormatArg;
use super::{check_folder_files, check_paths, ensure_dir, parse_res, parse_vec3};
use anyhow::{bail, Context, Result};
use blendfit::cloud::PointCloud;
use blendfit::io::model_file::{MeshResolution, ModelFile};
use blendfit::io::{
    is_stdio, write_cloud, write_cloud_stdout, write_mesh, write_object_mesh,
    write_object_mesh_stdout, write_text, CloudFormat, STDOUT_NAME,
};
use blendfit::mesh::{NodeGrid, GALLERY_RESOLUTION};
use blendfit::object::synth::{sample_union_surface, sample_union_view};
use blendfit::object::Object;
use blendfit::synth;
use clap::Args;
use std::path::{Path, PathBuf};

/// `blendfit mesh MODEL.json -o OUT.{obj,ply,stl,glb}`
#[derive(Args)]
pub struct MeshArgs {
    /// Model file (JSON).
    model: PathBuf,
    /// Output mesh (.obj, .ply, .stl or .glb); `-` writes it to standard output as --format.
    #[arg(short, long)]
    output: PathBuf,
    /// The format of `-o -` [default: ply] (a file's format is its extension's).
    #[arg(long, value_enum)]
    format: Option<MeshFormatArg>,
    /// Node mesh NUxNV (default: the model file's).
    #[arg(long)]
    resolution: Option<String>,
    /// Overwrite an existing output file.
    #[arg(long)]
    force: bool,
}

/// `blendfit sample MODEL.json -o POINTS.ply --points N [--view X,Y,Z] [--noise SIGMA] [--seed S]`
#[derive(Args)]
pub struct SampleArgs {
    /// Model file (JSON).
    model: PathBuf,
    /// Output point cloud: .ply (binary, f64), .pcd (binary, f64), .xyz or .txt (x y z lines),
    /// .csv (x,y,z lines) or .obj (v lines); `-` writes it to standard output as --format.
    #[arg(short, long)]
    output: PathBuf,
    /// The format of `-o -` [default: ply] (a file's format is its extension's). PLY is what
    /// `blendfit fit -` tells by its first bytes.
    #[arg(long, value_enum)]
    format: Option<CloudOutArg>,
    /// Number of points, 1 to 100 million.
    #[arg(long, default_value_t = 2000,
          value_parser = clap::value_parser!(u64).range(1..=synth::MAX_SAMPLES as u64))]
    points: u64,
    /// Scanner direction (where the scanner is, seen from the object): first hits only.
    #[arg(long)]
    view: Option<String>,
    /// Gaussian noise standard deviation, in model units: at most the model's size (the
    /// diagonal of its bounding box).
    #[arg(long, default_value_t = 0.0)]
    noise: f64,
    /// Random seed.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Overwrite an existing output file.
    #[arg(long)]
    force: bool,
}

/// `sample --format`: the point-cloud formats written to standard output.
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum CloudOutArg {
    /// PLY, binary little endian, f64.
    Ply,
    /// PCD, binary, f64.
    Pcd,
    /// `x y z` lines.
    Xyz,
    /// `x,y,z` lines.
    Csv,
    /// `v x y z` lines.
    Obj,
}

/// `blendfit gallery -o DIR`
#[derive(Args)]
pub struct GalleryArgs {
    /// Output folder.
    #[arg(short, long)]
    output: PathBuf,
    /// Overwrite existing files.
    #[arg(long)]
    force: bool,
}

/// Checks `-o` as [`check_paths`] does, unless it is `-` (standard output).
fn check_output_arg(model: &Path, output: &Path, force: bool) -> Result<()> {
    if is_stdio(output) {
        return Ok(());
    }
    check_paths(&[("model", model)], &[("-o", output)], force)
}

/// The name `-o` goes by in messages.
fn shown(output: &Path) -> String {
    if is_stdio(output) {
        STDOUT_NAME.to_string()
    } else {
        output.display().to_string()
    }
}

pub fn mesh(a: MeshArgs) -> Result<()> {
    check_output_arg(&a.model, &a.output, a.force)?;
    super::format_only_for_stdout(a.format.is_some(), Some(&a.output), "--format", "-o")?;
    let mut f = super::read_model(&a.model)?;
    if let Some(r) = &a.resolution {
        let (nu, nv) = parse_res(r)?;
        f.mesh = MeshResolution { nu, nv };
    }
    let grid = f
        .grid()
        .with_context(|| format!("--resolution {}x{}", f.mesh.nu, f.mesh.nv))?;
    let name = super::input_name(&a.model);
    // An object of several parts: one closed mesh per part, with a part id per face.
    let (mesh, ids, genus) = if f.other_parts.is_empty() {
        (f.checked_mesh(&grid, &name)?, None, u8::from(f.model.genus))
    } else {
        let (mesh, ids) = f.checked_object_mesh(&name)?;
        (mesh, Some(ids), Object::new(f.parts()).genus())
    };
    if is_stdio(&a.output) {
        let format = a.format.unwrap_or(MeshFormatArg::Ply).format();
        write_object_mesh_stdout(&mut std::io::stdout().lock(), &mesh, ids.as_deref(), format)?;
    } else if let Some(ids) = &ids {
        write_object_mesh(&a.output, &mesh, ids, a.force)?;
    } else {
        write_mesh(&a.output, &mesh, a.force)?;
    }
    let parts = match f.other_parts.len() {
        0 => String::new(),
        n => format!("{} parts, ", n + 1),
    };
    eprintln!(
        "wrote {} ({parts}{} vertices, {} triangles, genus {genus})",
        shown(&a.output),
        mesh.vertices.len(),
        mesh.faces.len(),
    );
    Ok(())
}

pub fn sample(a: SampleArgs) -> Result<()> {
    check_output_arg(&a.model, &a.output, a.force)?;
    super::format_only_for_stdout(a.format.is_some(), Some(&a.output), "--format", "-o")?;
    if !is_stdio(&a.output) {
        CloudFormat::for_writing(&a.output)?;
    }
    let f = super::read_model(&a.model)?;
    f.checked_mesh(&f.grid()?, &super::input_name(&a.model))?;
    let n = a.points as usize; // 1 ..= MAX_SAMPLES (clap's range)
    let view = a
        .view
        .as_deref()
        .map(parse_vec3)
        .transpose()
        .context("--view")?;
    let points = if f.other_parts.is_empty() {
        match view {
            Some(view) => synth::sample_view(&f.model, n, view, a.noise, a.seed),
            None => synth::sample_surface(&f.model, n, a.noise, a.seed),
        }
        .map(|s| s.iter().map(|s| s.point).collect())
    } else {
        // An object: its union's surface (each part's surface outside the others).
        let o = Object::new(f.parts());
        match view {
            Some(view) => sample_union_view(&o, n, view, a.noise, a.seed),
            None => sample_union_surface(&o, n, a.noise, a.seed),
        }
    }
    .with_context(|| format!("sampling {}", super::input_name(&a.model)))?;
    // Never fewer points than asked without a word: an error, so that a script that checks
    // only the exit status cannot go on with a smaller scan (the samplers' points are finite).
    let (cloud, dropped) = PointCloud::from_points_dropping_nonfinite(points);
    if cloud.len() < n {
        bail!(
            "sampling {}: only {} of the {n} points asked for ({dropped} not finite; a view's \
             rays are given up after 200 per point asked for); nothing written",
            super::input_name(&a.model),
            cloud.len()
        );
    }
    if is_stdio(&a.output) {
        let (format, csv) = match a.format.unwrap_or(CloudOutArg::Ply) {
            CloudOutArg::Ply => (CloudFormat::Ply, false),
            CloudOutArg::Pcd => (CloudFormat::Pcd, false),
            CloudOutArg::Xyz => (CloudFormat::Xyz, false),
            CloudOutArg::Csv => (CloudFormat::Xyz, true),
            CloudOutArg::Obj => (CloudFormat::Obj, false),
        };
        write_cloud_stdout(&mut std::io::stdout().lock(), &cloud, format, csv)?;
    } else {
        write_cloud(&a.output, &cloud, a.force)?;
    }
    eprintln!("wrote {} ({} points)", shown(&a.output), cloud.len());
    Ok(())
}

pub fn gallery(a: GalleryArgs) -> Result<()> {
    let files: Vec<String> = blendfit::gallery::gallery()
        .iter()
        .flat_map(|(name, _)| [format!("{name}.json"), format!("{name}.obj")])
        .collect();
    check_folder_files(&a.output, &files, a.force)?;
    ensure_dir(&a.output)?;
    for (name, model) in blendfit::gallery::gallery() {
        let file = ModelFile::new(
            model,
            MeshResolution {
                nu: GALLERY_RESOLUTION,
                nv: GALLERY_RESOLUTION,
            },
        );
        write_text(
            &a.output.join(format!("{name}.json")),
            &file.to_json(),
            a.force,
        )?;
        let grid = NodeGrid::new(GALLERY_RESOLUTION, GALLERY_RESOLUTION, file.model.genus)?;
        write_mesh(
            &a.output.join(format!("{name}.obj")),
            &grid.to_trimesh(&file.model),
            a.force,
        )?;
        println!("{name}: {}/{name}.json, {name}.obj", a.output.display());
    }
    Ok(())
}
