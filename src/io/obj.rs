//! Wavefront OBJ reader: the geometric vertices (`v` lines) only.
//!
//! Hand-written rather than `tobj` 4: we need only the `v` lines, without the material
//! loading, face triangulation and index buffers `tobj` builds, and tested (2026-12) on
//! `v 1 2` and `v 1 x 3` it answers "position parse error" with no line number.
//!
//! `vt`, `vn`, `f`, `g`, `o`, `usemtl`, … are ignored, as are `#` comments, but a keyword
//! holding an ASCII control byte, or `v` followed by anything but a letter (`v\0 1 2 3`), is a
//! [`IoError::BadValue`] at its line, not a line skipped. A `v` line holds x y z, optionally
//! followed by w or by r g b colours, which are ignored (no division by w). A `v` line with
//! fewer than three numbers is a [`IoError::CountMismatch`], a value that is not a number a
//! [`IoError::BadValue`]. Every non-comment line must be UTF-8 text; a UTF-8 byte-order mark
//! opening the file is skipped.

use nalgebra::Vector3;

use super::error::{token_text, IoError, Location};
use super::text::{self, Lines};

/// Parses an OBJ file held in memory; returns every `v` position (finite or not).
pub(crate) fn parse(bytes: &[u8], name: &str) -> Result<Vec<Vector3<f64>>, IoError> {
    let mut points = Vec::new();
    for (line_no, raw) in Lines::new(text::strip_bom(bytes), 1) {
        let line = raw.split(|&b| b == b'#').next().unwrap_or(&[]);
        text::require_utf8(name, line_no, line)?;
        let mut toks = text::words(line);
        let Some(key) = toks.next() else {
            continue;
        };
        if key != b"v" {
            check_keyword(name, line_no, key)?;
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

/// Refuses a keyword that cannot be one, rather than skipping its line as an unknown keyword:
/// one holding an ASCII control byte (NUL and the like: a binary file, or the zero-filled tail
/// of a half-written one), or `v` followed by anything but a letter (`v\0`, `v1`: a vertex
/// line gone wrong). `vt`, `vn`, `vp` and every other keyword of letters pass.
fn check_keyword(name: &str, line_no: usize, key: &[u8]) -> Result<(), IoError> {
    let why = if let Some(b) = key.iter().find(|b| b.is_ascii_control()) {
        format!("control byte 0x{b:02x} in the keyword (not OBJ text)")
    } else if key[0] == b'v' && !key[1].is_ascii_alphabetic() {
        "not an OBJ keyword (a vertex line is 'v x y z')".to_string()
    } else {
        return Ok(());
    };
    Err(IoError::BadValue {
        name: name.to_string(),
        at: Location::LineColumn {
            line: line_no,
            column: 1,
        },
        token: token_text(key.escape_ascii().to_string().as_bytes()),
        why,
    })
}
