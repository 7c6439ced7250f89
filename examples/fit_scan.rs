//! Fits a scan and writes the fitted surface: reads a point cloud (PLY, PCD, XYZ, CSV, OBJ or
//! STL), fits it with the default options (`--model auto`), prints the report's figures and the
//! fitted parameters, and writes a 65 × 65 mesh.
//!
//! ```text
//! cargo run --release --example fit_scan -- scan.ply fit.obj
//! ```

use blendfit::{fit, read_cloud, write_mesh, FitOptions};
use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args_os().skip(1);
    let Some(input) = args.next().map(PathBuf::from) else {
        eprintln!("usage: fit_scan SCAN [MESH]   (MESH defaults to fit.obj)");
        std::process::exit(2);
    };
    let output = args
        .next()
        .map_or_else(|| PathBuf::from("fit.obj"), PathBuf::from);
    let scan = read_cloud(&input)?;
    let r = fit(&scan.cloud, &FitOptions::DEFAULT)?;
    let rep = &r.report;
    println!(
        "{}: model {}, genus {}, rms {:.4e} ({:.3} % of the diagonal), {} iterations",
        input.display(),
        rep.model,
        rep.genus,
        rep.rms,
        rep.rms_pct,
        rep.iterations
    );
    for p in &rep.parameters {
        let se = p
            .std_error
            .map_or("fixed".to_string(), |s| format!("± {s:.2e}"));
        println!("  {:<16} {:>12.5} {se} ({})", p.name, p.value, p.unit);
    }
    write_mesh(&output, &r.mesh_at(65, 65)?, false)?;
    println!("wrote {}", output.display());
    Ok(())
}
