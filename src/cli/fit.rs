//! `fit`: one scan in, a report, mesh, model file and trace out.

use super::flags::{options, output_mesh, FitFlags};
use anyhow::{Context, Result};
use blendfit::fit::{self, FitOptions, FitReport, FitResult};
use blendfit::io::model_file::{file_sha256, FitRecord, MeshResolution, ModelFile};
use blendfit::io::{read_cloud, write_mesh, write_text, LoadedCloud};
use clap::Args;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};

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
    let opts = match &spinner {
        Some(pb) if loaded.cloud.len() > PROGRESS_POINTS => {
            with_steps(opts, pb.clone(), loaded.cloud.len())
        }
        _ => opts,
    };
    let result = fit_loaded(&loaded, &opts, &a.input);
    if let Some(pb) = spinner {
        pb.finish_and_clear();
    }
    let result = result?;
    print_warnings(&result.report, &a.input, a.quiet);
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

/// Inputs of more than this many points show the fit's steps and the time so far beside the
/// spinner (a fit of millions of points spends seconds preparing before its first iteration).
const PROGRESS_POINTS: usize = 50_000;

/// `opts` reporting the fit's steps ([`fit::Progress`]) to the spinner `pb`, as
/// `[elapsed] fitting MODEL (N points): STEP`.
fn with_steps(opts: FitOptions, pb: indicatif::ProgressBar, n: usize) -> FitOptions {
    if let Ok(style) = indicatif::ProgressStyle::with_template("{spinner} [{elapsed}] {wide_msg}") {
        pb.set_style(style);
    }
    let head = format!("fitting {} ({n} points)", opts.model.name());
    opts.with_progress(fit::Progress::new(move |step| {
        pb.set_message(format!("{head}: {step}"))
    }))
}

/// The report's warnings on stderr, one `warning: INPUT: …` line each: also with `--json`,
/// whose stdout stays one JSON object (which holds them too); not with `--quiet`.
fn print_warnings(r: &blendfit::fit::FitReport, input: &Path, quiet: bool) {
    if quiet {
        return;
    }
    for w in &r.warnings {
        eprintln!("warning: {}: {w}", input.display());
    }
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
    println!(
        "  surface: {:.1} % unsupported, {:.1} % folded, largest excursion {:.6} (input units) from the data",
        r.unsupported_area_pct, r.folded_area_pct, r.max_excursion
    );
    super::readable::print_model(r);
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
    super::readable::print_stages(r);
    println!(
        "  {:<18} {:>14} {:>12}  unit",
        "parameter", "value", "std error"
    );
    for p in &r.parameters {
        let se = super::readable::std_error_cell(p);
        println!("  {:<18} {:>14.6} {:>12}  {}", p.name, p.value, se, p.unit);
    }
}
