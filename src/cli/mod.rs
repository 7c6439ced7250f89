//! Subcommands: parse arguments, call the library, print.

mod batch;
mod demo;
mod experiments;
mod fit;
mod flags;
mod pictures;
mod readable;
mod shapes;

use anyhow::{bail, Context, Result};
use blendfit::cloud::PointCloud;
use blendfit::io::model_file::ModelFile;
use blendfit::model::Model;
use blendfit::render::{MAX_SIDE_PX, MIN_SIDE_PX};
use clap::{CommandFactory, Parser, Subcommand};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};

/// Blended deformable models (DeCarlo & Metaxas 1996): fit superellipsoid/supertoroid blends to
/// 3-D range data, and make, mesh and sample such models.
#[derive(Parser)]
#[command(name = "blendfit", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Fit a blended model to a point cloud (PLY, PCD, XYZ/CSV/TXT, OBJ, STL, LAS/LAZ; `-` for
    /// standard input).
    Fit(fit::FitArgs),
    /// Fit many scans (files, folders, globs): a model file and mesh per scan, a summary
    /// (summary.jsonl, summary.csv), resume on a second run.
    Batch(batch::BatchArgs),
    /// Generate a scan, fit it, write model, mesh and report to a folder (no input needed).
    Demo(demo::DemoArgs),
    /// The paper's Figure 6 experiments side by side with the paper's numbers, plus real scans.
    Experiments(experiments::ExperimentArgs),
    /// Write the closed triangle mesh of a model file.
    Mesh(shapes::MeshArgs),
    /// Simulate a range scanner on a model file.
    Sample(shapes::SampleArgs),
    /// Write the paper's example shapes as model files and meshes.
    Gallery(shapes::GalleryArgs),
    /// Render a model (and points) to a PNG.
    Render(pictures::RenderArgs),
    /// Plot a model's blending function α(u) to SVG or PNG.
    Plot(pictures::PlotArgs),
    /// Print a shell completion script on stdout, e.g. `blendfit completions bash >
    /// ~/.local/share/bash-completion/completions/blendfit`.
    Completions {
        /// The shell.
        shell: clap_complete::Shell,
    },
    /// Print the manual page (roff) on stdout, e.g. `blendfit man | man -l -`.
    Man,
}

/// Runs the command line.
pub fn run() -> Result<()> {
    match Cli::parse().command {
        Command::Fit(a) => fit::fit(a),
        Command::Batch(a) => batch::batch(a),
        Command::Demo(a) => demo::demo(a),
        Command::Experiments(a) => experiments::experiments(a),
        Command::Mesh(a) => shapes::mesh(a),
        Command::Sample(a) => shapes::sample(a),
        Command::Gallery(a) => shapes::gallery(a),
        Command::Render(a) => pictures::render_cmd(a),
        Command::Plot(a) => pictures::plot_cmd(a),
        Command::Completions { shell } => {
            clap_complete::generate(
                shell,
                &mut Cli::command(),
                "blendfit",
                &mut std::io::stdout(),
            );
            Ok(())
        }
        Command::Man => clap_mangen::Man::new(Cli::command())
            .render(&mut std::io::stdout())
            .context("writing the manual page"),
    }
}

/// Parses `NUxNV`.
pub fn parse_res(s: &str) -> Result<(usize, usize)> {
    let (a, b) = s
        .split_once(['x', 'X'])
        .with_context(|| format!("resolution '{s}': expected NUxNV, e.g. 17x17"))?;
    let a = a
        .trim()
        .parse()
        .with_context(|| format!("resolution '{s}': NU is not a whole number"))?;
    let b = b
        .trim()
        .parse()
        .with_context(|| format!("resolution '{s}': NV is not a whole number"))?;
    Ok((a, b))
}

/// Parses `render --size WxH`: two whole numbers of pixels, each in
/// [`MIN_SIDE_PX`] ..= [`MAX_SIDE_PX`] (a number too large for any integer type is out of range
/// too, never wrapped).
pub fn parse_size(s: &str) -> Result<(u32, u32)> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .with_context(|| format!("--size '{s}': expected WxH in pixels, e.g. 640x480"))?;
    let side = |t: &str, what: &str| -> Result<u32> {
        let t = t.trim();
        if t.is_empty() || !t.bytes().all(|b| b.is_ascii_digit()) {
            bail!("--size '{s}': the {what} '{t}' is not a whole number of pixels");
        }
        match t.parse::<u32>() {
            Ok(v) if (MIN_SIDE_PX..=MAX_SIDE_PX).contains(&v) => Ok(v),
            _ => bail!(
                "--size '{s}': the {what} {t} is outside {MIN_SIDE_PX} ..= {MAX_SIDE_PX} pixels \
                 (the renderer's limit per view)"
            ),
        }
    };
    Ok((side(w, "width")?, side(h, "height")?))
}

/// Parses `X,Y,Z`.
pub fn parse_vec3(s: &str) -> Result<[f64; 3]> {
    let v: Vec<f64> = s
        .split(',')
        .map(|t| t.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .with_context(|| format!("'{s}': expected three numbers X,Y,Z"))?;
    if v.len() != 3 || v.iter().any(|x| !x.is_finite()) {
        bail!("'{s}': expected three finite numbers X,Y,Z");
    }
    Ok([v[0], v[1], v[2]])
}

/// Standard input, refused when it is a terminal (reading would wait for typing); `what` and
/// `example` go into that message.
pub fn piped_stdin(what: &str, example: &str) -> Result<std::io::StdinLock<'static>> {
    let stdin = std::io::stdin();
    if stdin.is_terminal() {
        bail!(
            "{}: is a terminal; pipe {what} in (e.g. `{example}`)",
            blendfit::io::STDIN_NAME
        );
    }
    Ok(stdin.lock())
}

/// Reads a model file, or with `-` standard input (at most
/// [`MAX_MODEL_FILE_BYTES`](blendfit::io::limits::MAX_MODEL_FILE_BYTES), refused when it is a
/// terminal).
/// The parts a command draws from a model file (`render`, `plot`), with their indices: every
/// part, or with `--part K` part K alone, refused naming the file and its part count when the
/// file has no part K.
pub fn drawn_parts(f: &ModelFile, path: &Path, part: Option<usize>) -> Result<Vec<(usize, Model)>> {
    let parts: Vec<(usize, Model)> = f.parts().into_iter().enumerate().collect();
    match part {
        None => Ok(parts),
        Some(k) if k < parts.len() => Ok(vec![parts[k].clone()]),
        Some(k) => bail!(
            "{}: --part {k}: the file has {} part{}, numbered from 0 to {}",
            input_name(path),
            parts.len(),
            if parts.len() == 1 { "" } else { "s" },
            parts.len() - 1
        ),
    }
}

pub fn read_model(path: &Path) -> Result<ModelFile> {
    if !blendfit::io::is_stdio(path) {
        return Ok(ModelFile::read(path)?);
    }
    let name = blendfit::io::STDIN_NAME;
    let stdin = piped_stdin(
        "a model file",
        "blendfit fit scan.ply --save - | blendfit mesh - -o fit.obj",
    )?;
    let limit = blendfit::io::limits::MAX_MODEL_FILE_BYTES;
    let bytes = blendfit::io::read_stdin(stdin, limit, name, "model file")?;
    Ok(ModelFile::parse(&String::from_utf8_lossy(&bytes), name)?)
}

/// Refuses a format flag (`flag`) given for an output (`output`) that is not `-`: a file's
/// format is its extension's, and a flag that would be ignored is an error.
pub fn format_only_for_stdout(
    given: bool,
    output: Option<&Path>,
    flag: &str,
    out: &str,
) -> Result<()> {
    match output {
        Some(p) if given && !blendfit::io::is_stdio(p) => bail!(
            "{flag} names the format of `{out} -` only; {} gets the format of its extension",
            p.display()
        ),
        None if given => bail!("{flag} names the format of `{out} -`, but {out} is not given"),
        _ => Ok(()),
    }
}

/// The name an input path goes by in messages: `<stdin>` for `-`.
pub fn input_name(path: &Path) -> String {
    if blendfit::io::is_stdio(path) {
        blendfit::io::STDIN_NAME.to_string()
    } else {
        path.display().to_string()
    }
}

/// Creates a directory (and parents); fine if it exists.
pub fn ensure_dir(d: &PathBuf) -> Result<()> {
    std::fs::create_dir_all(d).with_context(|| format!("{}: cannot create directory", d.display()))
}

/// Checks, before any work, that no output is an input or another output (refused even with
/// `--force`), and that each output can be written: its folder exists and takes files, and it
/// does not exist unless `force`. Items are `(name, path)`, the name as the user gave it
/// (a flag, or "input").
pub fn check_paths(inputs: &[(&str, &Path)], outputs: &[(&str, &Path)], force: bool) -> Result<()> {
    blendfit::io::check_distinct(inputs, outputs)?;
    for (_, p) in outputs {
        blendfit::io::check_output(p, force)?;
    }
    Ok(())
}

/// Checks, before any work, that `dir` can be made or written into and that none of `files`
/// (names inside it) exists unless `force`, so a command that writes several files does not
/// write some of them and then stop at one that exists.
pub fn check_folder_files(dir: &Path, files: &[impl AsRef<Path>], force: bool) -> Result<()> {
    blendfit::io::check_output_folder(dir)?;
    if dir.is_dir() {
        for f in files {
            blendfit::io::check_output(&dir.join(f), force)?;
        }
    }
    Ok(())
}

/// An area-uniform sample of `n` points of `model` with Gaussian noise of standard deviation
/// `noise` (seeded), the scan that `demo` and `experiments` fit.
pub fn synthetic_scan(model: &Model, n: usize, noise: f64, seed: u64) -> Result<PointCloud> {
    let s = blendfit::synth::sample_surface(model, n, noise, seed)?;
    Ok(PointCloud::from_points_dropping_nonfinite(s.iter().map(|s| s.point).collect()).0)
}
