//! Wavefront OBJ reader: the geometric vertices (`v` lines) only.
//!
//! Hand-written rather than `tobj` 4: we need only the `v` lines, without the material
//! loading, face triangulation and index buffers `tobj` builds, and tested (2026-12) on
//! `v 1 2` and `v 1 x 3` it answers "position parse error" with no line number. `vt`, `vn`, `f`, `g`, `o`, `usemtl`, … are ignored, as are `#`
//! comments. A `v` line holds x y z, optionally followed by w or by r g b colours, which are
//! ignored (no division by w). A `v` line with fewer than three numbers is a
//! [`IoError::CountMismatch`], a value that is not a number a [`IoError::BadValue`]. Every
//! non-comment line must be UTF-8 text.

use nalgebra::Vector3;

use super::error::{IoError, Location};
use super::text::{self, Lines};

/// Parses an OBJ file held in memory; returns every `v` position (finite or not).
pub(crate) fn parse(bytes: &[u8], name: &str) -> Result<Vec<Vector3<f64>>, IoError> {
    let mut points = Vec::new();
    for (line_no, raw) in Lines::new(bytes, 1) {
        let line = raw.split(|&b| b == b'#').next().unwrap_or(&[]);
        text::require_utf8(name, line_no, line)?;
        let mut toks = text::words(line);
        if toks.next() != Some(b"v".as_slice()) {
            continue;
        }
        let vals: Vec<&[u8]> = toks.collect();
        if vals.len() < 3 {
            return Err(IoError::CountMismatch {
                name: name.to_string(),
                at: Location::Line(line_no),
                what: "coordinates on a 'v' line".to_string(),
                expected: 3,
                found: vals.len() as u64,
            });
        }
        let mut v = [0.0; 3];
        for (k, tok) in vals.iter().take(3).enumerate() {
            v[k] = text::parse_f64(tok)
                .ok_or_else(|| text::not_a_number(name, line_no, k + 2, tok))?;
        }
        points.push(Vector3::new(v[0], v[1], v[2]));
    }
    Ok(points)
}
