//! PCD reader (Point Cloud Library format v0.7): `DATA ascii`, `binary` and `binary_compressed`.
//!
//! Hand-written rather than `pcd-rs` 0.13, after testing it (2026-12) on our hostile inputs:
//! for `binary_compressed` it allocates the header's compressed size before reading, so a
//! 12-byte body claiming 0xFFFFFFF0 compressed bytes asks for 4 GiB (under a 1 GB address
//! space limit the process aborts: "memory allocation of 4294967280 bytes failed"); a
//! truncated binary body gives only "I/O error: failed to fill whole buffer" (no offset, no
//! expected size), and LZF errors say "line 0". Cross-check: a 50 000-point
//! `binary_compressed` file written by `pcd-rs` decodes here to the same points, in 1.4–1.6
//! ms against 1.8 ms for `pcd-rs` (release build). `binary_compressed` uses our own small, bounds-checked
//! LZF decompressor ([`super::lzf`]); the decompressed size must equal POINTS × point size, so
//! the output is bounded by the header *and* by 88 × the compressed bytes actually present.
//!
//! Rules: FIELDS, SIZE, TYPE (and COUNT, default 1) must agree in length; `x y z` may be
//! anywhere among the fields, each with COUNT 1, of any TYPE/SIZE (I/U 1, 2, 4, 8; F 4, 8);
//! other fields are skipped. POINTS, when given, must equal WIDTH × HEIGHT. VIEWPOINT is
//! ignored: coordinates are returned as stored. A UTF-8 byte-order mark opening the header is
//! skipped (byte offsets still count from the start of the file).

use nalgebra::Vector3;

use super::error::{token_text, IoError, Location};
use super::lzf::{self, LzfError};
use super::scalar::{Cursor, Scalar};
use super::text::{self, Lines};

#[derive(Debug, Clone, Copy, PartialEq)]
enum Data {
    Ascii,
    Binary,
    Compressed,
}

#[derive(Debug, Clone)]
struct Field {
    name: String,
    size: usize,
    ty: u8,
    count: usize,
}

struct Header {
    fields: Vec<Field>,
    points: u64,
    data: Data,
    data_start: usize,
    body_line: usize,
}

impl Header {
    fn point_size(&self) -> usize {
        self.fields.iter().map(|f| f.size * f.count).sum()
    }
}

#[derive(Default)]
struct Raw<'a> {
    fields: Option<Vec<&'a str>>,
    sizes: Option<Vec<&'a str>>,
    types: Option<Vec<&'a str>>,
    counts: Option<Vec<&'a str>>,
    width: Option<u64>,
    height: Option<u64>,
    points: Option<u64>,
}

fn bad_header(name: &str, line: usize, why: impl Into<String>) -> IoError {
    IoError::BadHeader {
        name: name.to_string(),
        at: Location::Line(line),
        why: why.into(),
    }
}

/// Parses a PCD file held in memory; returns every point (finite or not).
pub(crate) fn parse(bytes: &[u8], name: &str) -> Result<Vec<Vector3<f64>>, IoError> {
    let h = parse_header(bytes, name)?;
    let xyz = xyz_fields(&h, name)?;
    match h.data {
        Data::Ascii => read_ascii(bytes, &h, xyz, name),
        Data::Binary => read_binary(bytes, &h, xyz, name),
        Data::Compressed => read_compressed(bytes, &h, xyz, name),
    }
}

fn parse_u64(name: &str, line: usize, key: &str, tok: &str) -> Result<u64, IoError> {
    tok.parse().map_err(|_| {
        let t = token_text(tok.as_bytes());
        bad_header(
            name,
            line,
            format!("{key} '{t}' is not a non-negative integer"),
        )
    })
}

fn parse_header(bytes: &[u8], name: &str) -> Result<Header, IoError> {
    let mut raw = Raw::default();
    let mut offset = 0usize;
    let mut last = 0usize;
    for (line, l) in Lines::new(bytes, 1) {
        last = line;
        offset += l.len() + 1;
        if bytes.get(offset - 1) == Some(&b'\r') {
            offset += 1;
        }
        let l = if line == 1 { text::strip_bom(l) } else { l };
        let l = l.split(|&b| b == b'#').next().unwrap_or(&[]);
        text::require_utf8(name, line, l)
            .map_err(|_| bad_header(name, line, "header line is not ASCII/UTF-8 text"))?;
        let words: Vec<&str> = std::str::from_utf8(l)
            .unwrap_or("")
            .split_ascii_whitespace()
            .collect();
        let Some((key, vals)) = words.split_first() else {
            continue;
        };
        if let Some(data) = keyword(&mut raw, key, vals, name, line)? {
            return finish_header(raw, data, offset.min(bytes.len()), line, name);
        }
    }
    Err(IoError::Truncated {
        name: name.to_string(),
        at: Location::Line(last + 1),
        expected: "a 'DATA' line ending the header".to_string(),
        found: "end of file".to_string(),
    })
}

/// Records one header line in `raw`; returns the data kind at the closing `DATA` line.
fn keyword<'a>(
    raw: &mut Raw<'a>,
    key: &str,
    vals: &[&'a str],
    name: &str,
    line: usize,
) -> Result<Option<Data>, IoError> {
    let one = |what: &str| match vals {
        [v] => parse_u64(name, line, what, v),
        _ => Err(bad_header(
            name,
            line,
            format!("{what} needs exactly one value"),
        )),
    };
    match key.to_ascii_uppercase().as_str() {
        "VERSION" | "VIEWPOINT" => {}
        "FIELDS" => raw.fields = Some(vals.to_vec()),
        "SIZE" => raw.sizes = Some(vals.to_vec()),
        "TYPE" => raw.types = Some(vals.to_vec()),
        "COUNT" => raw.counts = Some(vals.to_vec()),
        "WIDTH" => raw.width = Some(one("WIDTH")?),
        "HEIGHT" => raw.height = Some(one("HEIGHT")?),
        "POINTS" => raw.points = Some(one("POINTS")?),
        "DATA" => {
            return match vals {
                ["ascii"] => Ok(Some(Data::Ascii)),
                ["binary"] => Ok(Some(Data::Binary)),
                ["binary_compressed"] => Ok(Some(Data::Compressed)),
                _ => {
                    let v = token_text(vals.join(" ").as_bytes());
                    Err(bad_header(name, line, format!("unknown DATA kind '{v}'")))
                }
            }
        }
        _ => {
            let k = token_text(key.as_bytes());
            return Err(bad_header(
                name,
                line,
                format!("unknown header keyword '{k}'"),
            ));
        }
    }
    Ok(None)
}

fn finish_header(
    raw: Raw<'_>,
    data: Data,
    data_start: usize,
    line: usize,
    name: &str,
) -> Result<Header, IoError> {
    let missing = |key: &str| bad_header(name, line, format!("no {key} line before DATA"));
    let names = raw.fields.ok_or_else(|| missing("FIELDS"))?;
    let sizes = raw.sizes.ok_or_else(|| missing("SIZE"))?;
    let types = raw.types.ok_or_else(|| missing("TYPE"))?;
    let counts = raw.counts.unwrap_or_else(|| vec!["1"; names.len()]);
    let fields = parse_fields(name, line, [&names, &sizes, &types, &counts])?;
    let (Some(w), Some(h)) = (raw.width, raw.height) else {
        return Err(bad_header(name, line, "WIDTH and HEIGHT are required"));
    };
    let wh = w
        .checked_mul(h)
        .ok_or_else(|| bad_header(name, line, "WIDTH × HEIGHT overflows"))?;
    let points = raw.points.unwrap_or(wh);
    if points != wh {
        return Err(IoError::CountMismatch {
            name: name.to_string(),
            at: Location::Line(line),
            what: "POINTS against WIDTH × HEIGHT".to_string(),
            expected: wh,
            found: points,
        });
    }
    Ok(Header {
        fields,
        points,
        data,
        data_start,
        body_line: line + 1,
    })
}

/// The fields from the FIELDS, SIZE, TYPE and COUNT lines, which must agree in length.
fn parse_fields(name: &str, line: usize, cols: [&[&str]; 4]) -> Result<Vec<Field>, IoError> {
    let [names, sizes, types, counts] = cols;
    for (key, len) in [
        ("SIZE", sizes.len()),
        ("TYPE", types.len()),
        ("COUNT", counts.len()),
    ] {
        if len != names.len() {
            return Err(IoError::CountMismatch {
                name: name.to_string(),
                at: Location::Line(line),
                what: format!("{key} values (one per field)"),
                expected: names.len() as u64,
                found: len as u64,
            });
        }
    }
    (0..names.len())
        .map(|i| parse_field(name, line, names[i], sizes[i], types[i], counts[i]))
        .collect()
}

fn parse_field(
    name: &str,
    line: usize,
    field: &str,
    size: &str,
    ty: &str,
    count: &str,
) -> Result<Field, IoError> {
    let size = parse_u64(name, line, "SIZE", size)? as usize;
    let count = parse_u64(name, line, "COUNT", count)?;
    let count = usize::try_from(count)
        .ok()
        .filter(|&c| c.checked_mul(size.max(1)).is_some_and(|b| b < 1 << 32))
        .ok_or_else(|| bad_header(name, line, format!("COUNT of '{field}' is absurd")))?;
    let ty = match ty {
        "I" | "U" | "F" => ty.as_bytes()[0],
        _ => {
            let t = token_text(ty.as_bytes());
            return Err(bad_header(
                name,
                line,
                format!("TYPE '{t}' is not I, U or F"),
            ));
        }
    };
    if scalar(ty, size).is_none() {
        return Err(IoError::Unsupported {
            name: name.to_string(),
            what: format!("field '{field}' of TYPE {} with SIZE {size}", ty as char),
        });
    }
    Ok(Field {
        name: field.to_string(),
        size,
        ty,
        count,
    })
}

fn scalar(ty: u8, size: usize) -> Option<Scalar> {
    Some(match (ty, size) {
        (b'I', 1) => Scalar::I8,
        (b'I', 2) => Scalar::I16,
        (b'I', 4) => Scalar::I32,
        (b'I', 8) => Scalar::I64,
        (b'U', 1) => Scalar::U8,
        (b'U', 2) => Scalar::U16,
        (b'U', 4) => Scalar::U32,
        (b'U', 8) => Scalar::U64,
        (b'F', 4) => Scalar::F32,
        (b'F', 8) => Scalar::F64,
        _ => return None,
    })
}

/// For x, y, z: (index of the field, byte offset in a record, value index on an ASCII line).
type Axis = (usize, usize, usize, Scalar);

fn xyz_fields(h: &Header, name: &str) -> Result<[Axis; 3], IoError> {
    let mut out = [(0, 0, 0, Scalar::F32); 3];
    for (slot, axis) in out.iter_mut().zip(["x", "y", "z"]) {
        let Some(i) = h.fields.iter().position(|f| f.name == axis) else {
            let why = format!("no field '{axis}' in FIELDS");
            return Err(bad_header(name, h.body_line - 1, why));
        };
        let f = &h.fields[i];
        if f.count != 1 {
            return Err(IoError::Unsupported {
                name: name.to_string(),
                what: format!("field '{axis}' with COUNT {}", f.count),
            });
        }
        let byte: usize = h.fields[..i].iter().map(|f| f.size * f.count).sum();
        let value: usize = h.fields[..i].iter().map(|f| f.count).sum();
        *slot = (i, byte, value, scalar(f.ty, f.size).unwrap_or(Scalar::F32));
    }
    Ok(out)
}

fn read_ascii(
    bytes: &[u8],
    h: &Header,
    xyz: [Axis; 3],
    name: &str,
) -> Result<Vec<Vector3<f64>>, IoError> {
    let body = &bytes[h.data_start..];
    let per_line: usize = h.fields.iter().map(|f| f.count).sum();
    let mut points = Vec::with_capacity((h.points as usize).min(body.len() / 6));
    let mut last = h.body_line - 1;
    for (line_no, line) in Lines::new(body, h.body_line) {
        let line = line.split(|&b| b == b'#').next().unwrap_or(&[]);
        if text::is_blank(line) {
            continue;
        }
        last = line_no;
        if points.len() as u64 == h.points {
            return Err(IoError::CountMismatch {
                name: name.to_string(),
                at: Location::Line(line_no),
                what: "points (data lines)".to_string(),
                expected: h.points,
                found: points.len() as u64 + 1,
            });
        }
        points.push(ascii_point(name, line_no, line, per_line, &xyz)?);
    }
    if (points.len() as u64) < h.points {
        return Err(IoError::Truncated {
            name: name.to_string(),
            at: Location::Line(last + 1),
            expected: format!("{} points", h.points),
            found: format!("{}", points.len()),
        });
    }
    Ok(points)
}

/// One data line of an ASCII PCD: exactly `per_line` values, numbers in the x, y, z columns.
fn ascii_point(
    name: &str,
    line_no: usize,
    line: &[u8],
    per_line: usize,
    xyz: &[Axis; 3],
) -> Result<Vector3<f64>, IoError> {
    let toks: Vec<&[u8]> = text::words(line).collect();
    if toks.len() != per_line {
        return Err(IoError::CountMismatch {
            name: name.to_string(),
            at: Location::Line(line_no),
            what: "values on a data line".to_string(),
            expected: per_line as u64,
            found: toks.len() as u64,
        });
    }
    let mut v = [0.0; 3];
    for (k, (_, _, col, _)) in xyz.iter().enumerate() {
        v[k] = text::parse_f64(toks[*col])
            .ok_or_else(|| text::not_a_number(name, line_no, col + 1, toks[*col]))?;
    }
    Ok(Vector3::new(v[0], v[1], v[2]))
}

/// Bytes for all points, or a Truncated error when the file cannot hold them.
fn data_len(h: &Header, have: usize, at: usize, name: &str) -> Result<usize, IoError> {
    let size = h.point_size();
    usize::try_from(h.points)
        .ok()
        .and_then(|p| p.checked_mul(size))
        .filter(|&n| n <= have)
        .ok_or_else(|| IoError::Truncated {
            name: name.to_string(),
            at: Location::Byte(at as u64),
            expected: format!(
                "{} points ({} bytes)",
                h.points,
                h.points as u128 * size as u128
            ),
            found: format!("{have} bytes"),
        })
}

fn read_binary(
    bytes: &[u8],
    h: &Header,
    xyz: [Axis; 3],
    name: &str,
) -> Result<Vec<Vector3<f64>>, IoError> {
    let mut cur = Cursor::new(bytes, h.data_start);
    let n = data_len(h, cur.remaining(), cur.pos(), name)?;
    let data = cur.take(n).unwrap_or_default();
    trailing(&cur, name)?;
    let size = h.point_size();
    if size == 0 {
        return Ok(Vec::new());
    }
    Ok(data
        .chunks_exact(size)
        .map(|rec| {
            let [x, y, z] = xyz.map(|(_, off, _, s)| s.decode(&rec[off..], false));
            Vector3::new(x, y, z)
        })
        .collect())
}

fn trailing(cur: &Cursor<'_>, name: &str) -> Result<(), IoError> {
    let rest = cur.rest();
    if rest.iter().all(|b| b.is_ascii_whitespace()) {
        return Ok(());
    }
    Err(IoError::CountMismatch {
        name: name.to_string(),
        at: Location::Byte(cur.pos() as u64),
        what: "bytes after the last point".to_string(),
        expected: 0,
        found: rest.len() as u64,
    })
}

fn read_compressed(
    bytes: &[u8],
    h: &Header,
    xyz: [Axis; 3],
    name: &str,
) -> Result<Vec<Vector3<f64>>, IoError> {
    let mut cur = Cursor::new(bytes, h.data_start);
    let start = cur.pos();
    if h.points == 0 && cur.remaining() < 8 {
        return Ok(Vec::new());
    }
    let sizes = cur.take(8).ok_or_else(|| IoError::Truncated {
        name: name.to_string(),
        at: Location::Byte(start as u64),
        expected: "8 bytes of compressed/uncompressed sizes".to_string(),
        found: format!("{} bytes", cur.remaining()),
    })?;
    let word = |k: usize| u32::from_le_bytes([sizes[k], sizes[k + 1], sizes[k + 2], sizes[k + 3]]);
    let (packed, unpacked) = (word(0) as usize, word(4) as usize);
    let expected = data_len(h, usize::MAX, start, name)?;
    if unpacked != expected {
        return Err(IoError::CountMismatch {
            name: name.to_string(),
            at: Location::Byte(start as u64 + 4),
            what: "uncompressed size against POINTS × point size".to_string(),
            expected: expected as u64,
            found: unpacked as u64,
        });
    }
    let at = cur.pos();
    let input = cur.take(packed).ok_or_else(|| IoError::Truncated {
        name: name.to_string(),
        at: Location::Byte(at as u64),
        expected: format!("{packed} compressed bytes"),
        found: format!("{} bytes", cur.remaining()),
    })?;
    trailing(&cur, name)?;
    let raw = lzf::decompress(input, unpacked).map_err(|e| lzf_error(e, at, name))?;
    Ok(columns(&raw, h, xyz))
}

fn lzf_error(e: LzfError, at: usize, name: &str) -> IoError {
    let (off, why) = match e {
        LzfError::InputEnds { at } => (at, "LZF data ends inside a run".to_string()),
        LzfError::TooLong { at } => (at, "LZF run goes past the uncompressed size".to_string()),
        LzfError::BadReference { at } => (at, "LZF back reference before the start".to_string()),
        LzfError::TooShort { got } => (0, format!("LZF data decompresses to only {got} bytes")),
    };
    IoError::BadValue {
        name: name.to_string(),
        at: Location::Byte((at + off) as u64),
        token: "LZF stream".to_string(),
        why,
    }
}

/// Decodes the field-major ("structure of arrays") layout of binary_compressed data.
fn columns(raw: &[u8], h: &Header, xyz: [Axis; 3]) -> Vec<Vector3<f64>> {
    let n = h.points as usize;
    let start = xyz.map(|(fi, _, _, _)| {
        let before: usize = h.fields[..fi].iter().map(|f| f.size * f.count).sum();
        before * n
    });
    (0..n)
        .map(|i| {
            let [x, y, z] = [0, 1, 2].map(|k| {
                let s = xyz[k].3;
                xyz[k].3.decode(&raw[start[k] + i * s.size()..], false)
            });
            Vector3::new(x, y, z)
        })
        .collect()
}
