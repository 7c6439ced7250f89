//! `fit`: one scan in, a report, mesh, model file and trace out.

use super::flags::{options, output_mesh, CloudFormatArg, FitFlags, MeshFormatArg};
use anyhow::{bail, Context, Result};
use blendfit::fit::{self, FitOptions, FitReport, FitResult, TraceRecord};
use blendfit::io::model_file::{file_sha256, FitRecord, MeshResolution, ModelFile};
use blendfit::io::{
    is_stdio, read_cloud_as, read_cloud_stdin, write_mesh, write_mesh_stdout, write_object_mesh,
    write_object_mesh_stdout, write_text, LoadedCloud, MeshFormat, STDIN_NAME, STDOUT_NAME,
};
use blendfit::object::fit::{fit_object, ObjectFit, PartCount, PARTS_MAX};
use clap::Args;
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};

/// `blendfit fit INPUT [options]`
#[derive(Args)]
pub struct FitArgs {
    /// Point cloud: .ply, .pcd, .xyz, .csv, .txt, .obj, .stl, .las or .laz; `-` reads standard
    /// input (PLY, PCD and LAS/LAZ are told by their first bytes, other formats need --format).
    input: PathBuf,
    /// The input's format, instead of its extension's (standard input: instead of its first
    /// bytes).
    #[arg(long, value_enum)]
    format: Option<CloudFormatArg>,
    #[command(flatten)]
    flags: FitFlags,
    /// Fit the object as several parts, each a blended model of its own (a mug's body and
    /// handle): `auto` adds parts while the criterion `auto` chooses models by falls (at most
    /// 4), a count 1–4 fits that many unless the data show no piece to split off; 1 is the
    /// one-model fit. The report then has `object` and `parts`; --mesh writes one closed mesh
    /// per part with a part id per face.
    #[arg(long, default_value = "1", value_name = "auto|N")]
    parts: PartCount,
    /// Write the fitted closed mesh (.obj, .ply, .stl, .glb), input units and frame; `-`
    /// writes it to standard output as --mesh-format.
    #[arg(long)]
    mesh: Option<PathBuf>,
    /// The format of `--mesh -` [default: ply] (a file's format is its extension's).
    #[arg(long, value_enum)]
    mesh_format: Option<MeshFormatArg>,
    /// Write the model file that `blendfit mesh` reads; `-` writes it to standard output.
    #[arg(long)]
    save: Option<PathBuf>,
    /// Print exactly one JSON object (the report) on stdout.
    #[arg(long)]
    json: bool,
    /// Write an HTML report (renders, α(u), convergence, residuals) into this folder.
    #[arg(long)]
    report: Option<PathBuf>,
    /// Write one JSON line per iteration; `-` writes them to standard output.
    #[arg(long)]
    trace: Option<PathBuf>,
    /// No progress indicator and no summary.
    #[arg(short, long)]
    quiet: bool,
    /// Overwrite existing output files.
    #[arg(long)]
    force: bool,
}

/// Refuses to start a long fit whose outputs would be refused at the end: two outputs on
/// standard output, an output that is the input or another output (compared as files, not
/// strings; refused even with `--force`), an existing file or link without `--force` (for
/// `--report`, its `index.html`), a folder that does not exist or takes no files, or a
/// `--mesh` of unknown format.
fn check_outputs(a: &FitArgs) -> Result<()> {
    let files = [
        ("--mesh", a.mesh.as_deref()),
        ("--save", a.save.as_deref()),
        ("--trace", a.trace.as_deref()),
    ];
    let mut on_stdout: Vec<String> = a.json.then(|| "--json".to_string()).into_iter().collect();
    on_stdout.extend(
        files
            .iter()
            .filter(|(_, p)| p.is_some_and(is_stdio))
            .map(|(flag, _)| format!("{flag} -")),
    );
    if on_stdout.len() > 1 {
        let all = if on_stdout.len() == 2 { "both" } else { "all" };
        bail!(
            "{} would {all} write to standard output: send all but one to files (checked \
             before fitting)",
            on_stdout.join(" and ")
        );
    }
    if a.report.as_deref().is_some_and(is_stdio) {
        bail!("--report -: the report is a folder of files, not one stream; name a folder");
    }
    let report_page = a.report.as_ref().map(|d| d.join("index.html"));
    let files: Vec<(&str, &Path)> = files
        .into_iter()
        .filter_map(|(flag, p)| p.map(|p| (flag, p)))
        .filter(|(_, p)| !is_stdio(p))
        .collect();
    let mut all = files.clone();
    if let Some(page) = &report_page {
        all.push(("--report", page));
    }
    let inputs: Vec<(&str, &Path)> = [("input", a.input.as_path())]
        .into_iter()
        .filter(|(_, p)| !is_stdio(p))
        .collect();
    blendfit::io::check_distinct(&inputs, &all)?;
    for (_, p) in &files {
        blendfit::io::check_output(p, a.force)?;
    }
    if let Some(dir) = &a.report {
        blendfit::report::check_report_dir(dir, a.force).context("--report")?;
        // An object's report has a page per part too (`DIR/part_K/index.html`).
        if a.parts != PartCount::Exactly(1) {
            for k in 0..PARTS_MAX {
                let part = dir.join(blendfit::report::object::part_dir(k));
                blendfit::report::check_report_dir(&part, a.force).context("--report")?;
            }
        }
    }
    if let Some(m) = a.mesh.as_deref().filter(|m| !is_stdio(m)) {
        blendfit::io::MeshFormat::from_path(m).context("--mesh")?;
    }
    super::format_only_for_stdout(
        a.mesh_format.is_some(),
        a.mesh.as_deref(),
        "--mesh-format",
        "--mesh",
    )?;
    Ok(())
}

/// Where a scan came from: a file, or standard input (with the SHA-256 of its bytes).
pub(super) enum Source<'a> {
    /// A file, by the path given.
    File(&'a Path),
    /// Standard input, with the SHA-256 of all its bytes.
    Stdin(String),
}

impl Source<'_> {
    /// The name messages and the model file's record give the scan.
    pub(super) fn name(&self) -> String {
        match self {
            Source::File(p) => p.display().to_string(),
            Source::Stdin(_) => STDIN_NAME.to_string(),
        }
    }

    /// The model file's record of a fit of this scan: its name and SHA-256, the fit's
    /// quality and unit from `report`, the model kind `model`.
    fn record(&self, report: &FitReport, model: String) -> Result<FitRecord> {
        Ok(FitRecord {
            input: self.name(),
            input_sha256: self.sha256()?,
            points: report.points,
            rms: report.rms,
            rms_pct: report.rms_pct,
            model,
            blendfit: env!("CARGO_PKG_VERSION").to_string(),
            units: report.units.clone(),
        })
    }

    /// SHA-256 of the scan's bytes.
    fn sha256(&self) -> Result<String> {
        Ok(match self {
            Source::File(p) => file_sha256(p)?,
            Source::Stdin(sha) => sha.clone(),
        })
    }
}

/// Reads the scan `fit` was given: a file, or with `-` standard input (refused when it is a
/// terminal, which would wait for typing). Returns the cloud and, for standard input, the
/// SHA-256 of its bytes.
fn read_input(a: &FitArgs) -> Result<(LoadedCloud, Option<String>)> {
    let format = a.format.map(CloudFormatArg::format);
    if !is_stdio(&a.input) {
        return Ok((read_cloud_as(&a.input, format)?, None));
    }
    let stdin = std::io::stdin();
    if stdin.is_terminal() {
        bail!(
            "{STDIN_NAME}: is a terminal; pipe a point cloud in (e.g. `blendfit fit - < scan.ply`)"
        );
    }
    let (loaded, sha256) = read_cloud_stdin(stdin.lock(), format)?;
    Ok((loaded, Some(sha256)))
}

pub fn fit(a: FitArgs) -> Result<()> {
    let opts = options(&a.flags)?;
    let mesh_res = output_mesh(&a.flags.mesh_resolution)?;
    check_outputs(&a)?;
    let (loaded, stdin_sha256) = read_input(&a)?;
    let source = match stdin_sha256 {
        Some(sha) => Source::Stdin(sha),
        None => Source::File(&a.input),
    };
    let name = source.name();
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
    if a.parts != PartCount::Exactly(1) {
        let result = fit_object(&loaded.cloud, &opts, a.parts).with_context(|| name.clone());
        if let Some(pb) = spinner {
            pb.finish_and_clear();
        }
        return object_outputs(&a, result?, &loaded, &source);
    }
    let result = fit_loaded(&loaded, &opts, &name, a.flags.units.as_deref());
    if let Some(pb) = spinner {
        pb.finish_and_clear();
    }
    let result = result?;
    print_warnings(&result.report, &name, a.quiet);
    let outputs = Outputs {
        mesh: a.mesh.as_deref(),
        mesh_format: a.mesh_format.unwrap_or(MeshFormatArg::Ply).format(),
        save: a.save.as_deref(),
        trace: a.trace.as_deref(),
        mesh_resolution: mesh_res,
        force: a.force,
    };
    write_outputs_to(&result, &source, &outputs)?;
    if let Some(dir) = &a.report {
        super::pictures::write_fit_report(dir, &result, &loaded.cloud, &name, a.force)?;
    }
    // A stream of data on stdout: the summary goes to stderr, so the stream stays whole.
    let data_on_stdout = [&a.mesh, &a.save, &a.trace]
        .iter()
        .any(|p| p.as_deref().is_some_and(is_stdio));
    if a.json {
        println!("{}", serde_json::to_string(&result.report)?);
    } else if !a.quiet {
        let text = summary(&result.report, &name);
        if data_on_stdout {
            eprint!("{text}");
        } else {
            print!("{text}");
        }
    }
    Ok(())
}

/// What `fit --parts` writes and prints for an object.
fn object_outputs(
    a: &FitArgs,
    mut r: ObjectFit,
    loaded: &LoadedCloud,
    source: &Source,
) -> Result<()> {
    let name = source.name();
    let units = a.flags.units.clone().or_else(|| loaded.units.clone());
    for p in &mut r.parts {
        p.report.dropped = loaded.dropped_nonfinite;
        p.report.set_units(units.clone());
        print_warnings(&p.report, &name, a.quiet);
    }
    let outputs = Outputs {
        mesh: a.mesh.as_deref(),
        mesh_format: a.mesh_format.unwrap_or(MeshFormatArg::Ply).format(),
        save: a.save.as_deref(),
        trace: a.trace.as_deref(),
        mesh_resolution: output_mesh(&a.flags.mesh_resolution)?,
        force: a.force,
    };
    write_object_outputs_to(&r, source, &outputs)?;
    if let Some(dir) = &a.report {
        blendfit::report::object::write_object_report(
            dir,
            &r,
            loaded.cloud.points(),
            &name,
            a.force,
        )?;
    }
    let data_on_stdout = [&a.mesh, &a.save, &a.trace]
        .iter()
        .any(|p| p.as_deref().is_some_and(is_stdio));
    if a.json {
        println!("{}", serde_json::to_string(&r.json(units.as_deref()))?);
    } else if !a.quiet {
        let text = object_summary(&r, &name, units.as_deref());
        if data_on_stdout {
            eprint!("{text}");
        } else {
            print!("{text}");
        }
    }
    Ok(())
}

/// The human-readable summary of an object: its figures, the criterion per part count tried,
/// then each part's [`summary`].
fn object_summary(r: &ObjectFit, name: &str, units: Option<&str>) -> String {
    use std::fmt::Write;
    let o = &r.report;
    let length = units.unwrap_or("(input units)");
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{name}: object of {} part{} (genus {} of the union), {} points; {:.3} s",
        o.parts,
        if o.parts == 1 { "" } else { "s" },
        o.genus,
        o.points,
        o.seconds
    );
    let _ = writeln!(
        out,
        "  rms {:.6} {length} = {:.3} % of bbox diagonal; two-sided {:.6} {length}",
        o.rms, o.rms_pct, o.two_sided
    );
    for t in &o.tried {
        let _ = writeln!(
            out,
            "  {}: params {:>3}  rms {:.6}  two-sided {:.6}  bic {:.1}  two_sided_bic {:.1}",
            t.label(),
            t.parameters,
            t.rms,
            t.two_sided,
            t.bic,
            t.two_sided_bic
        );
    }
    let _ = writeln!(
        out,
        "  kept the lowest {} (README: `--parts`)",
        o.selected_by
    );
    for (k, p) in r.parts.iter().enumerate() {
        out += &summary(
            &p.report,
            &format!("part {k} ({} points)", o.part_points[k]),
        );
    }
    out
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
fn print_warnings(r: &blendfit::fit::FitReport, input: &str, quiet: bool) {
    if quiet {
        return;
    }
    for w in &r.warnings {
        eprintln!("warning: {input}: {w}");
    }
}

/// Fits a scan read from `input` (its name) as `fit` does: the report counts the points the
/// reader dropped and names the unit (`units`, the `--units` override, else the input's own),
/// and an error names the input.
pub(super) fn fit_loaded(
    loaded: &LoadedCloud,
    opts: &FitOptions,
    input: &str,
    units: Option<&str>,
) -> Result<FitResult> {
    let mut r = fit::fit(&loaded.cloud, opts).with_context(|| input.to_string())?;
    r.report.dropped = loaded.dropped_nonfinite;
    r.report
        .set_units(units.map(str::to_string).or_else(|| loaded.units.clone()));
    Ok(r)
}

/// The outputs a fit was asked for (a path `-` is standard output).
pub(super) struct Outputs<'a> {
    /// `--mesh`.
    pub mesh: Option<&'a Path>,
    /// The format of a mesh on standard output.
    pub mesh_format: MeshFormat,
    /// `--save`.
    pub save: Option<&'a Path>,
    /// `--trace`.
    pub trace: Option<&'a Path>,
    /// `--mesh-resolution`, checked.
    pub mesh_resolution: (usize, usize),
    /// `--force`.
    pub force: bool,
}

/// Writes what a fit of the scan `source` was asked for: the mesh at the output resolution,
/// the model file (with its [`FitRecord`]: the input's name and SHA-256, the fit's quality,
/// the unit) and the trace.
pub(super) fn write_outputs_to(r: &FitResult, source: &Source, o: &Outputs) -> Result<()> {
    let (nu, nv) = o.mesh_resolution;
    if let Some(p) = o.mesh {
        let mesh = r.mesh_at(nu, nv).context("--mesh-resolution")?;
        if is_stdio(p) {
            write_mesh_stdout(&mut std::io::stdout().lock(), &mesh, o.mesh_format)?;
        } else {
            write_mesh(p, &mesh, o.force)?;
        }
    }
    if let Some(p) = o.save {
        let mut f = ModelFile::new(r.model.clone(), MeshResolution { nu, nv });
        f.fit = Some(source.record(&r.report, r.report.model.clone())?);
        write_text_to(p, &f.to_json(), o.force)?;
    }
    if let Some(p) = o.trace {
        let mut s = String::new();
        for t in &r.trace {
            s += &serde_json::to_string(t)?;
            s.push('\n');
        }
        write_text_to(p, &s, o.force)?;
    }
    Ok(())
}

/// [`write_outputs_to`] for an object (`--parts`): one closed mesh per part with the part of
/// each face, a version 2 model file (one part: version 1) with the object's record, and every
/// part's trace records, each with its part.
pub(super) fn write_object_outputs_to(r: &ObjectFit, source: &Source, o: &Outputs) -> Result<()> {
    let (nu, nv) = o.mesh_resolution;
    if let Some(p) = o.mesh {
        let (mesh, ids) = r.object().to_trimesh(nu, nv).context("--mesh-resolution")?;
        if is_stdio(p) {
            write_object_mesh_stdout(
                &mut std::io::stdout().lock(),
                &mesh,
                Some(&ids),
                o.mesh_format,
            )?;
        } else {
            write_object_mesh(p, &mesh, &ids, o.force)?;
        }
    }
    if let Some(p) = o.save {
        let mut f = ModelFile::of_parts(r.object().parts, MeshResolution { nu, nv });
        let mut record = source.record(&r.parts[0].report, r.kinds())?;
        (record.points, record.rms, record.rms_pct) =
            (r.report.points, r.report.rms, r.report.rms_pct);
        f.fit = Some(record);
        write_text_to(p, &f.to_json(), o.force)?;
    }
    if let Some(p) = o.trace {
        let mut s = String::new();
        for (k, part) in r.parts.iter().enumerate() {
            for t in &part.trace {
                let t = TraceRecord {
                    part: Some(k),
                    ..t.clone()
                };
                s += &serde_json::to_string(&t)?;
                s.push('\n');
            }
        }
        write_text_to(p, &s, o.force)?;
    }
    Ok(())
}

/// [`write_outputs_to`] for a scan file and outputs that are files (`demo`, `experiments`).
pub(super) fn write_outputs(
    r: &FitResult,
    input: &Path,
    mesh: Option<&Path>,
    save: Option<&Path>,
    trace: Option<&Path>,
    mesh_resolution: (usize, usize),
    force: bool,
) -> Result<()> {
    let outputs = Outputs {
        mesh,
        mesh_format: MeshFormat::Ply,
        save,
        trace,
        mesh_resolution,
        force,
    };
    write_outputs_to(r, &Source::File(input), &outputs)
}

/// Writes `text` to the file `p`, or with `-` to standard output.
fn write_text_to(p: &Path, text: &str, force: bool) -> Result<()> {
    if is_stdio(p) {
        let mut out = std::io::stdout().lock();
        out.write_all(text.as_bytes())
            .and_then(|()| out.flush())
            .map_err(|source| blendfit::io::IoError::Unwritable {
                path: STDOUT_NAME.into(),
                source,
            })?;
    } else {
        write_text(p, text, force)?;
    }
    Ok(())
}

/// Prints [`summary`] on standard output.
pub fn print_summary(r: &FitReport, name: &str) {
    print!("{}", summary(r, name));
}

/// The human-readable summary (units: the input's length unit, named when known, seconds, %).
pub fn summary(r: &FitReport, name: &str) -> String {
    use std::fmt::Write;
    let mut out = String::new();
    let length = r.units.as_deref().unwrap_or("(input units)");
    let _ = writeln!(
        out,
        "{name}: model {} (genus {}), {} points ({} dropped, {} outliers, {} on a support plane set aside)",
        r.model, r.genus, r.points, r.dropped, r.outliers, r.support_plane
    );
    let _ = writeln!(
        out,
        "  rms {:.6} {length} = {:.3} % of bbox diagonal;  mse {:.4} %",
        r.rms, r.rms_pct, r.mse_pct
    );
    let _ = writeln!(
        out,
        "  {} iterations, {:.3} s, solver {}, stop: {:?}",
        r.iterations, r.seconds, r.solver, r.stop_reason
    );
    let _ = writeln!(
        out,
        "  surface: {:.1} % unsupported, {:.1} % folded, largest excursion {:.6} {length} from the data",
        r.unsupported_area_pct, r.folded_area_pct, r.max_excursion
    );
    super::readable::write_model(&mut out, r, r.units.as_deref().unwrap_or("input units"));
    for e in &r.genus_events {
        let _ = writeln!(
            out,
            "  genus change at iteration {} ({}): {}",
            e.iteration, e.stage, e.trigger
        );
    }
    for c in &r.candidates {
        let _ = writeln!(
            out,
            "  candidate {:<7} genus {} rms {:.6}  two-sided {:.6}  params {:>2}  bic {:.1}  two_sided_bic {:.1}",
            c.model, c.genus, c.rms, c.two_sided, c.parameters, c.bic, c.two_sided_bic
        );
    }
    if let Some(by) = &r.selected_by {
        let _ = writeln!(out, "  kept the lowest {by} (README: `selected_by`)");
    }
    super::readable::write_stages(&mut out, r);
    let _ = writeln!(
        out,
        "  {:<18} {:>14} {:>12}  unit",
        "parameter", "value", "std error"
    );
    for p in &r.parameters {
        let se = super::readable::std_error_cell(p);
        let _ = writeln!(
            out,
            "  {:<18} {:>14.6} {:>12}  {}",
            p.name, p.value, se, p.unit
        );
    }
    out
}
