//! `demo`: a generated scan fitted end to end, no input needed.

use super::fit::{print_summary, write_outputs};
use super::flags::{output_mesh, OUTPUT_MESH};
use super::{check_folder_files, ensure_dir, synthetic_scan};
use anyhow::Result;
use blendfit::fit::{self, FitOptions};
use blendfit::io::write_text;
use clap::Args;
use std::path::PathBuf;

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
    let cloud = synthetic_scan(&truth, 2000, 0.005 * truth.size(), 1)?;
    let scan = a.output.join("scan.ply");
    blendfit::io::write_cloud_ply(&scan, &cloud, a.force)?;
    // The default model (`auto`), as `blendfit fit` would fit the scan.
    let r = fit::fit(&cloud, &FitOptions::DEFAULT)?;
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
