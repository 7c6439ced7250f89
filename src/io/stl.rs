//! STL reader (ASCII and binary): the triangles' vertices as a point set.
//!
//! Hand-written rather than `stl_io` 0.11, after testing it (2026-12) on our hostile inputs:
//! it did not panic, but `read_stl` answers a binary file claiming 2^32 − 1 triangles, or an
//! empty file, with a bare "failed to fill whole buffer" (a `std::io::Error` without offset,
//! line or expectation), and builds an indexed mesh we do not need. Here a binary file's
//! triangle count is checked against the file size before anything is allocated.
//!
//! **Duplicates:** every triangle repeats the vertices it shares with its neighbours, so the
//! reader keeps each exactly-equal vertex once (bitwise equal after widening to f64, with
//! -0 equal to +0), in order of first appearance. The cloud thus holds the mesh's distinct
//! vertices, as a PLY or OBJ of the same mesh would.
//!
//! **Which kind:** a file is binary when its size is exactly 84 + 50 × (the count in bytes
//! 80..84); otherwise it is ASCII when it starts with `solid` and its first 512 bytes hold no
//! NUL byte; otherwise it is a broken binary file ([`IoError::Truncated`] or
//! [`IoError::CountMismatch`]). ASCII keywords are case-insensitive and must nest properly
//! (`solid` / `facet normal` / `outer loop` / 3 × `vertex` / `endloop` / `endfacet` /
//! `endsolid`); several solids in one file are allowed. A UTF-8 byte-order mark opening an ASCII
//! file is skipped.

use std::collections::HashSet;

use nalgebra::Vector3;

use super::error::{token_text, IoError, Location};
use super::text::{self, Lines};

/// Parses an STL file held in memory; returns the distinct vertices (finite or not).
pub(crate) fn parse(bytes: &[u8], name: &str) -> Result<Vec<Vector3<f64>>, IoError> {
    let raw = if is_binary(bytes) {
        read_binary(bytes, name)?
    } else {
        read_ascii(text::strip_bom(bytes), name)?
    };
    Ok(dedup(raw))
}

fn is_binary(bytes: &[u8]) -> bool {
    if let Some(n) = binary_count(bytes) {
        if 84 + 50 * n as u64 == bytes.len() as u64 {
            return true;
        }
    }
    let text = text::strip_bom(bytes);
    let start = text
        .iter()
        .position(|b| !b.is_ascii_whitespace())
        .unwrap_or(0);
    let ascii_start =
        text[start..].len() >= 5 && text[start..start + 5].eq_ignore_ascii_case(b"solid");
    let no_nul = !bytes[..bytes.len().min(512)].contains(&0);
    !(ascii_start && no_nul)
}

fn binary_count(bytes: &[u8]) -> Option<u32> {
    let c = bytes.get(80..84)?;
    Some(u32::from_le_bytes([c[0], c[1], c[2], c[3]]))
}

fn read_binary(bytes: &[u8], name: &str) -> Result<Vec<Vector3<f64>>, IoError> {
    let Some(n) = binary_count(bytes) else {
        return Err(IoError::Truncated {
            name: name.to_string(),
            at: Location::Byte(bytes.len() as u64),
            expected: "an 84-byte binary STL header".to_string(),
            found: format!("{} bytes", bytes.len()),
        });
    };
    let need = 84 + 50 * n as u64;
    let have = bytes.len() as u64;
    if need > have {
        return Err(IoError::Truncated {
            name: name.to_string(),
            at: Location::Byte(have),
            expected: format!("{n} triangles ({need} bytes)"),
            found: format!("{have} bytes"),
        });
    }
    if need < have {
        return Err(IoError::CountMismatch {
            name: name.to_string(),
            at: Location::Byte(80),
            what: "triangles (file size is not 84 + 50 × count)".to_string(),
            expected: n as u64,
            found: (have - 84) / 50,
        });
    }
    Ok(bytes[84..].chunks_exact(50).flat_map(corners).collect())
}

/// The three corners of a 50-byte binary triangle record (normal first, then corners).
fn corners(tri: &[u8]) -> [Vector3<f64>; 3] {
    [0, 1, 2].map(|k| {
        let c = |j: usize| {
            let o = 12 + 12 * k + 4 * j;
            f32::from_le_bytes([tri[o], tri[o + 1], tri[o + 2], tri[o + 3]]) as f64
        };
        Vector3::new(c(0), c(1), c(2))
    })
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum State {
    Outside,
    Solid,
    Facet,
    Loop(u8),
    LoopDone,
}

fn read_ascii(bytes: &[u8], name: &str) -> Result<Vec<Vector3<f64>>, IoError> {
    let mut state = State::Outside;
    let mut points = Vec::new();
    let mut last = 0;
    for (line_no, line) in Lines::new(bytes, 1) {
        last = line_no;
        text::require_utf8(name, line_no, line)?;
        let toks: Vec<&[u8]> = text::words(line).collect();
        if !toks.is_empty() {
            state = step(state, &toks, name, line_no, &mut points)?;
        }
    }
    if state != State::Outside {
        return Err(IoError::Truncated {
            name: name.to_string(),
            at: Location::Line(last + 1),
            expected: format!("'{}'", expected(state)),
            found: "end of file".to_string(),
        });
    }
    Ok(points)
}

/// One keyword line of an ASCII STL: the next state, or why the line is out of place.
fn step(
    state: State,
    toks: &[&[u8]],
    name: &str,
    line_no: usize,
    points: &mut Vec<Vector3<f64>>,
) -> Result<State, IoError> {
    let key = toks[0].to_ascii_lowercase();
    Ok(match (state, key.as_slice()) {
        (State::Outside, b"solid") => State::Solid,
        (State::Solid, b"facet") => State::Facet,
        (State::Solid, b"endsolid") => State::Outside,
        (State::Facet, b"outer") => State::Loop(0),
        (State::Loop(k), b"vertex") => {
            points.push(vertex(name, line_no, toks)?);
            State::Loop(k.saturating_add(1))
        }
        (State::Loop(3), b"endloop") => State::LoopDone,
        (State::Loop(k), b"endloop") => {
            return Err(IoError::CountMismatch {
                name: name.to_string(),
                at: Location::Line(line_no),
                what: "vertices in a facet".to_string(),
                expected: 3,
                found: k as u64,
            })
        }
        (State::LoopDone, b"endfacet") => State::Solid,
        (s, _) => {
            return Err(IoError::BadValue {
                name: name.to_string(),
                at: Location::LineColumn {
                    line: line_no,
                    column: 1,
                },
                token: token_text(toks[0]),
                why: format!("unexpected keyword here (expected {})", expected(s)),
            })
        }
    })
}

fn expected(s: State) -> &'static str {
    match s {
        State::Outside => "solid",
        State::Solid => "facet or endsolid",
        State::Facet => "outer loop",
        State::Loop(3) => "endloop",
        State::Loop(_) => "vertex",
        State::LoopDone => "endfacet",
    }
}

fn vertex(name: &str, line: usize, toks: &[&[u8]]) -> Result<Vector3<f64>, IoError> {
    if toks.len() != 4 {
        return Err(IoError::CountMismatch {
            name: name.to_string(),
            at: Location::Line(line),
            what: "coordinates on a 'vertex' line".to_string(),
            expected: 3,
            found: toks.len().saturating_sub(1) as u64,
        });
    }
    let mut v = [0.0; 3];
    for k in 0..3 {
        let t = toks[k + 1];
        v[k] = text::parse_f64(t).ok_or_else(|| text::not_a_number(name, line, k + 2, t))?;
    }
    Ok(Vector3::new(v[0], v[1], v[2]))
}

/// Keeps the first of every bitwise-equal vertex (-0 counted as +0).
fn dedup(points: Vec<Vector3<f64>>) -> Vec<Vector3<f64>> {
    let mut seen = HashSet::with_capacity(points.len());
    points
        .into_iter()
        .filter(|p| seen.insert([p.x, p.y, p.z].map(|c| (c + 0.0).to_bits())))
        .collect()
}
