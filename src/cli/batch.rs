//! `batch`: one `fit` per scan over files, folders and globs, with a summary and resume.
//!
//! Each scan is fitted exactly as `blendfit fit SCAN --save DIR/NAME.json --mesh DIR/NAME.obj`
//! with the same options would fit it (the same library call on the same data: a fit does not
//! depend on the thread count, nor on what else runs). Per scan the output folder gets the
//! model file and the mesh; `summary.jsonl` gets one line per finished scan as it finishes
//! (so a killed batch keeps what it did), and at the end `summary.jsonl` and `summary.csv`
//! are written anew with one row per scan.
//!
//! Resume: a scan whose row says it was fitted, and whose outputs are there, is skipped;
//! `--force` redoes it. A scan that failed is tried again.

use super::fit::{fit_loaded, write_object_outputs_to, write_outputs, Outputs, Source};
use super::flags::{options, output_mesh, FitFlags};
use anyhow::{bail, Context, Result};
use blendfit::io::{read_cloud, CloudFormat, MeshFormat};
use blendfit::object::fit::{fit_object, PartCount};
use clap::Args;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

/// The summary files in the output folder.
const SUMMARY_JSONL: &str = "summary.jsonl";
const SUMMARY_CSV: &str = "summary.csv";

/// `blendfit batch INPUT... -o DIR [--jobs N] [fit options]`
#[derive(Args)]
pub struct BatchArgs {
    /// Scans: files, folders (the point-cloud files directly inside, by extension: .ply, .pcd,
    /// .xyz, .csv, .txt, .obj, .stl, .las, .laz) and glob patterns (quoted, e.g. 'scans/*_2k.ply').
    #[arg(required = true)]
    inputs: Vec<String>,
    /// Output folder: NAME.json (model file) and NAME.MESH-FORMAT per scan, summary.jsonl and
    /// summary.csv (one row per scan: file, model, genus, rms, seconds, error).
    #[arg(short, long)]
    output: PathBuf,
    /// How many scans are fitted at once (each fit also uses every core for its own data).
    #[arg(short, long, default_value_t = 1)]
    jobs: usize,
    /// Format of the meshes: obj, ply, stl or glb.
    #[arg(long, default_value = "obj")]
    mesh_format: String,
    #[command(flatten)]
    flags: FitFlags,
    /// Fit each scan as an object of several parts, as `fit --parts` does: the model file is
    /// then version 2 (`parts`), the mesh one closed mesh per part, and the row's `model` the
    /// parts' kinds (`se,se+st`), its `genus`, `rms` and `points` the object's.
    #[arg(long, default_value = "1", value_name = "auto|N")]
    parts: PartCount,
    /// No progress bar and no closing line.
    #[arg(short, long)]
    quiet: bool,
    /// Fit again the scans a previous run fitted, replacing their outputs.
    #[arg(long)]
    force: bool,
}

/// One scan's row of the summary (units: the scan's own length unit, seconds).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
struct Row {
    /// The scan as found (path).
    file: String,
    /// The name of its outputs in the folder (NAME.json, NAME.obj).
    name: String,
    /// The kept model kind (`se`, `se+se`, …), empty on error.
    model: String,
    /// Genus of the fitted model (0 or 1); absent on error.
    genus: Option<u8>,
    /// RMS distance of the data to the model, in the scan's units; absent on error.
    rms: Option<f64>,
    /// The same as a percentage of the data's bounding-box diagonal.
    rms_pct: Option<f64>,
    /// Points in the scan (after dropping non-finite ones).
    points: Option<usize>,
    /// The length unit of the scan (and of `rms`): its header's or `--units`; absent when
    /// unknown (and in rows written before it was recorded).
    #[serde(default)]
    units: Option<String>,
    /// Wall time of this scan (read, fit, write), seconds.
    seconds: f64,
    /// Why the scan failed; absent when it was fitted.
    error: Option<String>,
}

/// The scans named by the command line, sorted and without repeats.
fn scans(inputs: &[String]) -> Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    for arg in inputs {
        let path = Path::new(arg);
        if path.is_dir() {
            let mut found: Vec<PathBuf> = std::fs::read_dir(path)
                .with_context(|| format!("{arg}: cannot list the folder"))?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.is_file() && CloudFormat::from_path(p).is_ok())
                .collect();
            found.sort();
            out.extend(found);
        } else if path.exists() || !arg.contains(['*', '?', '[']) {
            out.push(path.to_path_buf());
        } else {
            let matches = glob::glob(arg).with_context(|| format!("{arg}: not a glob pattern"))?;
            let mut found: Vec<PathBuf> = matches.filter_map(|m| m.ok()).collect();
            if found.is_empty() {
                bail!("{arg}: no file matches this pattern");
            }
            found.sort();
            out.extend(found);
        }
    }
    let mut seen = std::collections::HashSet::new();
    out.retain(|p| seen.insert(p.clone()));
    Ok(out)
}

/// An output name per scan: its file stem, made unique by `-2`, `-3`, … in scan order.
fn names(scans: &[PathBuf]) -> Vec<String> {
    let mut used = std::collections::HashSet::new();
    scans
        .iter()
        .map(|p| {
            let stem = p
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "scan".into());
            let mut name = stem.clone();
            let mut k = 1;
            while !used.insert(name.clone()) {
                k += 1;
                name = format!("{stem}-{k}");
            }
            name
        })
        .collect()
}

/// The rows of an earlier run's `summary.jsonl`, by file (the last row of a file wins).
fn earlier_rows(dir: &Path) -> Result<BTreeMap<String, Row>> {
    let path = dir.join(SUMMARY_JSONL);
    if !path.exists() {
        return Ok(BTreeMap::new());
    }
    let bytes =
        blendfit::io::read_regular_file(&path, blendfit::io::limits::MAX_SUMMARY_BYTES, "summary")?;
    let mut rows = BTreeMap::new();
    for (k, line) in String::from_utf8_lossy(&bytes).lines().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let row: Row = serde_json::from_str(line).with_context(|| {
            format!(
                "{}: line {}: not a summary row (remove the file to start afresh)",
                path.display(),
                k + 1
            )
        })?;
        rows.insert(row.file.clone(), row);
    }
    Ok(rows)
}

/// Fits one scan and writes its outputs; the row says how it went.
fn fit_one(
    scan: &Path,
    name: &str,
    a: &BatchArgs,
    opts: &blendfit::fit::FitOptions,
    overwrite: bool,
) -> Row {
    let start = Instant::now();
    let mut row = Row {
        file: scan.display().to_string(),
        name: name.to_string(),
        model: String::new(),
        genus: None,
        rms: None,
        rms_pct: None,
        points: None,
        units: None,
        seconds: 0.0,
        error: None,
    };
    let work = || -> Result<Fitted> {
        let loaded = read_cloud(scan)?;
        let mesh = a.output.join(format!("{name}.{}", a.mesh_format));
        let save = a.output.join(format!("{name}.json"));
        let res = output_mesh(&a.flags.mesh_resolution)?;
        if a.parts == PartCount::Exactly(1) {
            let r = fit_loaded(&loaded, opts, &row.file, a.flags.units.as_deref())?;
            write_outputs(&r, scan, Some(&mesh), Some(&save), None, res, overwrite)?;
            return Ok(Fitted::of(&r.report));
        }
        let mut r = fit_object(&loaded.cloud, opts, a.parts).with_context(|| row.file.clone())?;
        let units = a.flags.units.clone().or_else(|| loaded.units.clone());
        for p in &mut r.parts {
            p.report.dropped = loaded.dropped_nonfinite;
            p.report.set_units(units.clone());
        }
        let outputs = Outputs {
            mesh: Some(&mesh),
            mesh_format: MeshFormat::Ply,
            save: Some(&save),
            trace: None,
            mesh_resolution: res,
            force: overwrite,
        };
        write_object_outputs_to(&r, &Source::File(scan), &outputs)?;
        let o = &r.report;
        if let [one] = r.parts.as_slice() {
            // One part kept: its own fit's figures, as `fit --parts auto --json` gives them.
            return Ok(Fitted::of(&one.report));
        }
        Ok(Fitted {
            model: r.kinds(),
            genus: o.genus,
            rms: o.rms,
            rms_pct: o.rms_pct,
            points: o.points,
            units,
        })
    };
    // A panic in one fit is that scan's error, not the batch's end.
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(work)) {
        Ok(Ok(f)) => {
            row.model = f.model;
            row.genus = Some(f.genus);
            row.rms = Some(f.rms);
            row.rms_pct = Some(f.rms_pct);
            row.points = Some(f.points);
            row.units = f.units;
        }
        Ok(Err(e)) => row.error = Some(crate::message(&e)),
        Err(p) => {
            let what = p
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default();
            row.error = Some(format!("internal error (please report it): {what}"));
        }
    }
    row.seconds = start.elapsed().as_secs_f64();
    row
}

/// What a scan's row records of its fit (of an object: the object's figures).
struct Fitted {
    model: String,
    genus: u8,
    rms: f64,
    rms_pct: f64,
    points: usize,
    units: Option<String>,
}

impl Fitted {
    /// The figures of one model's fit.
    fn of(rep: &blendfit::fit::FitReport) -> Self {
        Self {
            model: rep.model.clone(),
            genus: rep.genus,
            rms: rep.rms,
            rms_pct: rep.rms_pct,
            points: rep.points,
            units: rep.units.clone(),
        }
    }
}

/// Whether an earlier row says this scan was fitted and its outputs are still there.
fn done(row: Option<&Row>, dir: &Path, name: &str, mesh_format: &str) -> bool {
    row.is_some_and(|r| r.error.is_none() && r.name == name)
        && dir.join(format!("{name}.json")).is_file()
        && dir.join(format!("{name}.{mesh_format}")).is_file()
}

pub fn batch(a: BatchArgs) -> Result<()> {
    let opts = options(&a.flags)?;
    output_mesh(&a.flags.mesh_resolution)?;
    if a.jobs == 0 {
        bail!("--jobs 0: expected at least 1");
    }
    let probe = PathBuf::from(format!("mesh.{}", a.mesh_format));
    blendfit::io::MeshFormat::from_path(&probe).context("--mesh-format")?;
    let scans = scans(&a.inputs)?;
    let names = names(&scans);
    blendfit::io::check_output_folder(&a.output)?;
    std::fs::create_dir_all(&a.output)
        .with_context(|| format!("{}: cannot create the folder", a.output.display()))?;
    let earlier = earlier_rows(&a.output)?;
    // A folder with a summary is this command's own: it may replace the outputs it names.
    // Elsewhere an existing output is the user's, kept unless --force.
    let own = a.output.join(SUMMARY_JSONL).exists();
    let mut todo = Vec::new();
    let mut outputs = Vec::new();
    for (scan, name) in scans.iter().zip(&names) {
        let key = scan.display().to_string();
        if !a.force && done(earlier.get(&key), &a.output, name, &a.mesh_format) {
            continue;
        }
        for file in [format!("{name}.json"), format!("{name}.{}", a.mesh_format)] {
            let out = a.output.join(file);
            blendfit::io::check_output(&out, a.force || own)?;
            outputs.push(out);
        }
        todo.push((scan.clone(), name.clone()));
    }
    if !own {
        blendfit::io::check_output(&a.output.join(SUMMARY_CSV), a.force)?;
    }
    let inputs: Vec<(&str, &Path)> = scans.iter().map(|s| ("input", s.as_path())).collect();
    let outs: Vec<(&str, &Path)> = outputs.iter().map(|o| ("output", o.as_path())).collect();
    blendfit::io::check_distinct(&inputs, &outs)?;

    let skipped = scans.len() - todo.len();
    let bar = (!a.quiet && std::io::stderr().is_terminal()).then(|| {
        let pb = indicatif::ProgressBar::new(todo.len() as u64);
        pb.set_style(
            indicatif::ProgressStyle::with_template(
                "{bar:30} {pos}/{len} scans, {elapsed} elapsed, ETA {eta} {msg}",
            )
            .expect("a valid template"),
        );
        pb
    });
    let log = Mutex::new(
        std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(a.output.join(SUMMARY_JSONL))
            .with_context(|| format!("{}: cannot append", a.output.display()))?,
    );
    let next = AtomicUsize::new(0);
    let rows = Mutex::new(Vec::new());
    let overwrite = a.force || own;
    std::thread::scope(|s| {
        for _ in 0..a.jobs.min(todo.len().max(1)) {
            s.spawn(|| loop {
                let k = next.fetch_add(1, Ordering::Relaxed);
                let Some((scan, name)) = todo.get(k) else {
                    break;
                };
                let row = fit_one(scan, name, &a, &opts, overwrite);
                let line = serde_json::to_string(&row).expect("a row serializes") + "\n";
                let mut f = log.lock().expect("summary log");
                let _ = f.write_all(line.as_bytes()).and_then(|()| f.flush());
                drop(f);
                if let Some(pb) = &bar {
                    pb.set_message(format!("last: {}", row.name));
                    pb.inc(1);
                }
                rows.lock().expect("rows").push(row);
            });
        }
    });
    if let Some(pb) = bar {
        pb.finish_and_clear();
    }
    let fresh = rows.into_inner().expect("rows");
    let failed = fresh.iter().filter(|r| r.error.is_some()).count();
    let mut all = earlier;
    for row in fresh {
        all.insert(row.file.clone(), row);
    }
    let listed: Vec<Row> = scans
        .iter()
        .filter_map(|s| all.get(&s.display().to_string()).cloned())
        .collect();
    write_summaries(&a.output, &listed)?;
    if !a.quiet {
        eprintln!(
            "{} scans: {} fitted now, {skipped} done before, {failed} failed; summary in {}",
            scans.len(),
            todo.len() - failed,
            a.output.join(SUMMARY_CSV).display()
        );
    }
    Ok(())
}

/// Writes `summary.jsonl` and `summary.csv` anew, one row per scan in scan order.
fn write_summaries(dir: &Path, rows: &[Row]) -> Result<()> {
    let mut jsonl = String::new();
    for r in rows {
        jsonl += &(serde_json::to_string(r)? + "\n");
    }
    blendfit::io::write_text(&dir.join(SUMMARY_JSONL), &jsonl, true)?;
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in rows {
        w.serialize(r)?;
    }
    let bytes = w.into_inner().context("summary.csv")?;
    blendfit::io::write_bytes(&dir.join(SUMMARY_CSV), &bytes, true)?;
    Ok(())
}
