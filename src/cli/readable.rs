//! The parts of `fit`'s text summary that read the model and the schedule for a person: the
//! model in words ([`blendfit::fit::summary::describe`]) and the stage table with why its RMS
//! and the summary's can differ.

use blendfit::fit::FitReport;
use std::fmt::Write;

/// Why the stage table's last RMS can differ from the summary's (README, "Reading the results").
const STAGE_RMS: &str = "a stage's rms is over the data it used (a subset in the coarse stages) \
    at the matches of its last step; the rms above is over all points at their exact closest \
    points on the final model";

/// The model in words, one `  LINE` each, appended to `out` (lengths in `length`, the input's
/// unit).
pub(super) fn write_model(out: &mut String, r: &FitReport, length: &str) {
    for line in blendfit::fit::summary::describe(&r.summary, length) {
        let _ = writeln!(out, "  {line}");
    }
}

/// The stage table: one row per stage (with `auto`, of every candidate, the kept one marked),
/// then the line that says why its RMS can differ from the summary's.
pub(super) fn write_stages(out: &mut String, r: &FitReport) {
    let auto = !r.candidates.is_empty();
    let _ = writeln!(
        out,
        "  {:<10} {:<8} {:>10} {:>9} {:>14}",
        "candidate", "stage", "iterations", "data", "rms at its end"
    );
    for s in &r.stages {
        let kept = if auto && s.candidate == r.model {
            "*"
        } else {
            ""
        };
        let _ = writeln!(
            out,
            "  {:<10} {:<8} {:>10} {:>9} {:>14.6}",
            format!("{}{kept}", s.candidate),
            s.name,
            s.iterations,
            s.points,
            s.rms
        );
    }
    let sum: usize = r.stages.iter().map(|s| s.iterations).sum();
    if auto {
        let _ = writeln!(
            out,
            "  (* the candidate kept; the stages of every candidate add up to {sum} iterations; \
             {STAGE_RMS}, and the last row may be another candidate's)"
        );
    } else {
        let _ = writeln!(
            out,
            "  (the stages add up to {sum} iterations; {STAGE_RMS})"
        );
    }
}

/// The standard-error cell of a parameter: `undetermined`, `fixed` or the error.
pub(super) fn std_error_cell(p: &blendfit::fit::report::ParamReport) -> String {
    match p.std_error {
        _ if p.determination.is_undetermined() => "undetermined".into(),
        Some(s) => format!("{s:.3e}"),
        None => "fixed".into(),
    }
}
