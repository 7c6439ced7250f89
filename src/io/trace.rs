//! Reading a `fit --trace` file: JSON lines, one [`TraceRecord`] per iteration, blank lines
//! allowed.

use std::path::Path;

use super::error::{token_text, IoError, Location};
use super::limits::MAX_TRACE_BYTES;
use crate::fit::report::TraceRecord;

/// Reads a trace file (a regular file of at most [`MAX_TRACE_BYTES`]).
///
/// Errors: those of [`super::read_regular_file`], then those of [`parse_trace`].
pub fn read_trace(path: &Path) -> Result<Vec<TraceRecord>, IoError> {
    let bytes = super::read_regular_file(path, MAX_TRACE_BYTES, "trace")?;
    parse_trace(&bytes, &path.display().to_string())
}

/// Parses trace lines held in memory; `name` names them in errors.
///
/// Errors: [`IoError::BadValue`] at the first line that is not UTF-8 or not a trace record
/// (its 1-based line number, the line's start and serde's reason).
pub fn parse_trace(bytes: &[u8], name: &str) -> Result<Vec<TraceRecord>, IoError> {
    let bad = |k: usize, line: &[u8], why: String| IoError::BadValue {
        name: name.to_string(),
        at: Location::Line(k + 1),
        token: token_text(line),
        why,
    };
    let mut records = Vec::new();
    for (k, line) in bytes.split(|&b| b == b'\n').enumerate() {
        let text =
            std::str::from_utf8(line).map_err(|e| bad(k, line, format!("not UTF-8 text ({e})")))?;
        if text.trim().is_empty() {
            continue;
        }
        let record = serde_json::from_str(text)
            .map_err(|e| bad(k, line, format!("not a trace record: {e}")))?;
        records.push(record);
    }
    Ok(records)
}
