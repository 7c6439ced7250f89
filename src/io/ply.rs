//! PLY reader (ascii, binary_little_endian, binary_big_endian): the `vertex` element's x, y, z.
//!
//! Hand-written rather than `ply-rs-bw` 4, after testing it (2026-12) on the hostile inputs of
//! our test suite: it did not panic or over-allocate, but it builds a generic property map
//! per vertex, 20× slower than this reader (50 000 float vertices: 31–41 ms against 1.6–1.8
//! ms, release build), and its errors in binary data name a header line and no byte offset
//! ("Line 11: Unexpected end of file while reading binary element 'vertex'"). Here every count
//! from the header is checked against the bytes actually left before anything is allocated,
//! so a 40-byte file claiming four billion vertices fails at once with [`IoError::Truncated`]
//! naming the offset, the expected and the available bytes.
//!
//! Rules:
//! * all scalar types (`char uchar short ushort int uint float double` and the
//!   `int8 … float64` aliases); `x y z` found by name in `vertex`, in any order and of any
//!   scalar type; every other property and element (faces with lists, …) is skipped;
//! * ASCII: one element per line, blank lines ignored; a line with too few or too many
//!   values is a [`IoError::CountMismatch`];
//! * binary: the data after the last element may only be whitespace, else
//!   [`IoError::CountMismatch`]; an element without properties takes no bytes;
//! * a file without a `vertex` element is a valid, empty cloud;
//! * a UTF-8 byte-order mark before the opening `ply` is skipped (byte offsets still count
//!   from the start of the file).

use nalgebra::Vector3;

use super::error::{token_text, IoError, Location};
use super::scalar::{Cursor, Scalar};
use super::text::{self, Lines};

#[derive(Debug, Clone, Copy)]
enum Kind {
    Scalar(Scalar),
    List { count: Scalar, item: Scalar },
}

#[derive(Debug)]
struct Property {
    name: String,
    kind: Kind,
}

#[derive(Debug)]
struct Element {
    name: String,
    count: u64,
    props: Vec<Property>,
    /// The names of `props` (duplicates are refused in O(1) each: a header may list 10⁵ of them).
    names: std::collections::HashSet<String>,
}

impl Element {
    /// Byte size of one element when it has no list property.
    fn fixed_size(&self) -> Option<usize> {
        self.props.iter().try_fold(0usize, |acc, p| match p.kind {
            Kind::Scalar(s) => Some(acc + s.size()),
            Kind::List { .. } => None,
        })
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Encoding {
    Ascii,
    Binary { big_endian: bool },
}

struct Header {
    encoding: Encoding,
    elements: Vec<Element>,
    /// Index of `vertex` in `elements` and of x, y, z in its properties.
    vertex: Option<(usize, [usize; 3])>,
    data_start: usize,
    body_line: usize,
}

/// Parses a PLY file held in memory; returns every vertex position (finite or not).
pub(crate) fn parse(bytes: &[u8], name: &str) -> Result<Vec<Vector3<f64>>, IoError> {
    let header = parse_header(bytes, name)?;
    match header.encoding {
        Encoding::Ascii => read_ascii(bytes, &header, name),
        Encoding::Binary { big_endian } => read_binary(bytes, &header, big_endian, name),
    }
}

fn bad_header(name: &str, line: usize, why: impl Into<String>) -> IoError {
    IoError::BadHeader {
        name: name.to_string(),
        at: Location::Line(line),
        why: why.into(),
    }
}

fn ply_type(name: &str, line: usize, tok: &str) -> Result<Scalar, IoError> {
    Ok(match tok {
        "char" | "int8" => Scalar::I8,
        "uchar" | "uint8" => Scalar::U8,
        "short" | "int16" => Scalar::I16,
        "ushort" | "uint16" => Scalar::U16,
        "int" | "int32" => Scalar::I32,
        "uint" | "uint32" => Scalar::U32,
        "float" | "float32" => Scalar::F32,
        "double" | "float64" => Scalar::F64,
        _ => {
            let t = token_text(tok.as_bytes());
            return Err(bad_header(
                name,
                line,
                format!("property type '{t}' is not a PLY type"),
            ));
        }
    })
}

/// The header line by line, each with its number and the offset just past its `\n`.
fn header_lines(bytes: &[u8]) -> impl Iterator<Item = (usize, &[u8], Option<usize>)> {
    let mut pos = 0usize;
    let mut line = 0usize;
    std::iter::from_fn(move || {
        if pos >= bytes.len() {
            return None;
        }
        line += 1;
        let rest = &bytes[pos..];
        let (text, next) = match rest.iter().position(|&b| b == b'\n') {
            Some(i) => (&rest[..i], Some(pos + i + 1)),
            None => (rest, None),
        };
        pos = next.unwrap_or(bytes.len());
        let text = text.strip_suffix(b"\r").unwrap_or(text);
        Some((line, text, next))
    })
}

fn parse_header(bytes: &[u8], name: &str) -> Result<Header, IoError> {
    let mut lines = header_lines(bytes);
    match lines.next() {
        Some((_, first, Some(_))) if text::strip_bom(first) == b"ply" => {}
        _ => {
            return Err(bad_header(
                name,
                1,
                "not a PLY file (first line must be 'ply')",
            ))
        }
    }
    let mut builder = HeaderBuilder::default();
    let mut last_line = 1;
    for (line, raw, next) in lines {
        last_line = line;
        if raw.starts_with(b"comment") || raw.starts_with(b"obj_info") {
            continue;
        }
        text::require_utf8(name, line, raw)
            .map_err(|_| bad_header(name, line, "header line is not ASCII/UTF-8 text"))?;
        let words: Vec<&str> = std::str::from_utf8(raw)
            .unwrap_or("")
            .split_ascii_whitespace()
            .collect();
        if builder.line(name, line, &words)? {
            return builder.finish(name, line, next.unwrap_or(bytes.len()));
        }
    }
    Err(IoError::Truncated {
        name: name.to_string(),
        at: Location::Line(last_line + 1),
        expected: "'end_header'".to_string(),
        found: "end of file".to_string(),
    })
}

/// The header as read so far.
#[derive(Default)]
struct HeaderBuilder {
    encoding: Option<Encoding>,
    elements: Vec<Element>,
}

impl HeaderBuilder {
    /// Takes one header line (comments excluded); true at `end_header`.
    fn line(&mut self, name: &str, line: usize, words: &[&str]) -> Result<bool, IoError> {
        match words {
            [] => {}
            ["format", enc, version] => {
                if self.encoding.is_some() {
                    return Err(bad_header(name, line, "a second 'format' line"));
                }
                self.encoding = Some(parse_format(name, line, enc, version)?);
            }
            ["format", ..] => {
                return Err(bad_header(name, line, "expected 'format <encoding> 1.0'"))
            }
            ["element", ..] => self.elements.push(parse_element(name, line, words)?),
            ["property", ..] => self.add_property(name, line, words)?,
            ["end_header"] => return Ok(true),
            [word, ..] => {
                let w = token_text(word.as_bytes());
                return Err(bad_header(
                    name,
                    line,
                    format!("unknown header keyword '{w}'"),
                ));
            }
        }
        Ok(false)
    }

    fn add_property(&mut self, name: &str, line: usize, words: &[&str]) -> Result<(), IoError> {
        let prop = parse_property(name, line, words)?;
        let Some(elem) = self.elements.last_mut() else {
            return Err(bad_header(name, line, "property before any element"));
        };
        if !elem.names.insert(prop.name.clone()) {
            let why = format!("element '{}' has two properties '{}'", elem.name, prop.name);
            return Err(bad_header(name, line, why));
        }
        elem.props.push(prop);
        Ok(())
    }

    fn finish(self, name: &str, line: usize, data_start: usize) -> Result<Header, IoError> {
        let Some(encoding) = self.encoding else {
            return Err(bad_header(name, line, "no 'format' line before end_header"));
        };
        let vertex = find_vertex(name, line, &self.elements)?;
        Ok(Header {
            encoding,
            elements: self.elements,
            vertex,
            data_start,
            body_line: line + 1,
        })
    }
}

fn parse_format(name: &str, line: usize, enc: &str, version: &str) -> Result<Encoding, IoError> {
    let encoding = match enc {
        "ascii" => Encoding::Ascii,
        "binary_little_endian" => Encoding::Binary { big_endian: false },
        "binary_big_endian" => Encoding::Binary { big_endian: true },
        other => {
            let o = token_text(other.as_bytes());
            return Err(bad_header(name, line, format!("unknown PLY format '{o}'")));
        }
    };
    if version != "1.0" && version != "1" {
        return Err(IoError::Unsupported {
            name: name.to_string(),
            what: format!("PLY version '{}'", token_text(version.as_bytes())),
        });
    }
    Ok(encoding)
}

fn parse_element(name: &str, line: usize, words: &[&str]) -> Result<Element, IoError> {
    let [_, elem, count] = words else {
        return Err(bad_header(name, line, "expected 'element <name> <count>'"));
    };
    let count: u64 = count.parse().map_err(|_| {
        let c = token_text(count.as_bytes());
        bad_header(
            name,
            line,
            format!("element count '{c}' is not a non-negative integer"),
        )
    })?;
    Ok(Element {
        name: elem.to_string(),
        count,
        props: Vec::new(),
        names: Default::default(),
    })
}

fn parse_property(name: &str, line: usize, words: &[&str]) -> Result<Property, IoError> {
    match words {
        [_, "list", count, item, prop] => {
            let count = ply_type(name, line, count)?;
            if !count.is_integer() {
                let why = format!("list count type of '{prop}' must be an integer type");
                return Err(bad_header(name, line, why));
            }
            let item = ply_type(name, line, item)?;
            Ok(Property {
                name: prop.to_string(),
                kind: Kind::List { count, item },
            })
        }
        [_, "list", ..] => Err(bad_header(
            name,
            line,
            "expected 'property list <count type> <item type> <name>'",
        )),
        [_, ty, prop] => Ok(Property {
            name: prop.to_string(),
            kind: Kind::Scalar(ply_type(name, line, ty)?),
        }),
        _ => Err(bad_header(name, line, "expected 'property <type> <name>'")),
    }
}

fn find_vertex(
    name: &str,
    line: usize,
    elements: &[Element],
) -> Result<Option<(usize, [usize; 3])>, IoError> {
    let mut found = elements
        .iter()
        .enumerate()
        .filter(|(_, e)| e.name == "vertex");
    let Some((index, elem)) = found.next() else {
        return Ok(None);
    };
    if found.next().is_some() {
        return Err(bad_header(name, line, "two 'vertex' elements"));
    }
    let mut xyz = [0usize; 3];
    for (slot, axis) in xyz.iter_mut().zip(["x", "y", "z"]) {
        let Some(p) = elem.props.iter().position(|p| p.name == axis) else {
            let why = format!("element 'vertex' has no property '{axis}'");
            return Err(bad_header(name, line, why));
        };
        if matches!(elem.props[p].kind, Kind::List { .. }) {
            let why = format!("property '{axis}' of element 'vertex' is a list");
            return Err(bad_header(name, line, why));
        }
        *slot = p;
    }
    Ok(Some((index, xyz)))
}

fn truncated_at(name: &str, pos: usize, expected: String, left: usize) -> IoError {
    IoError::Truncated {
        name: name.to_string(),
        at: Location::Byte(pos as u64),
        expected,
        found: format!("{left} bytes"),
    }
}

fn read_binary(
    bytes: &[u8],
    h: &Header,
    big_endian: bool,
    name: &str,
) -> Result<Vec<Vector3<f64>>, IoError> {
    let mut cur = Cursor::new(bytes, h.data_start);
    let mut points = Vec::new();
    for (i, elem) in h.elements.iter().enumerate() {
        let xyz = h.vertex.filter(|(v, _)| *v == i).map(|(_, xyz)| xyz);
        match elem.fixed_size() {
            Some(size) => read_fixed(&mut cur, elem, size, xyz, big_endian, name, &mut points)?,
            None => read_listed(&mut cur, elem, xyz, big_endian, name, &mut points)?,
        }
    }
    let rest = cur.rest();
    if !rest.iter().all(|b| b.is_ascii_whitespace()) {
        return Err(IoError::CountMismatch {
            name: name.to_string(),
            at: Location::Byte(cur.pos() as u64),
            what: "bytes after the last element".to_string(),
            expected: 0,
            found: rest.len() as u64,
        });
    }
    Ok(points)
}

/// Offsets of x, y, z inside a fixed-size record.
fn offsets(elem: &Element, xyz: [usize; 3]) -> [(usize, Scalar); 3] {
    xyz.map(|p| {
        let off = elem.props[..p]
            .iter()
            .map(|q| match q.kind {
                Kind::Scalar(s) => s.size(),
                Kind::List { .. } => 0,
            })
            .sum();
        match elem.props[p].kind {
            Kind::Scalar(s) => (off, s),
            Kind::List { .. } => (off, Scalar::U8),
        }
    })
}

fn read_fixed(
    cur: &mut Cursor<'_>,
    elem: &Element,
    size: usize,
    xyz: Option<[usize; 3]>,
    big_endian: bool,
    name: &str,
    points: &mut Vec<Vector3<f64>>,
) -> Result<(), IoError> {
    if size == 0 {
        return Ok(());
    }
    let need = usize::try_from(elem.count)
        .ok()
        .and_then(|c| c.checked_mul(size))
        .filter(|&n| n <= cur.remaining());
    let Some(need) = need else {
        let total = (elem.count as u128) * size as u128;
        let expected = format!("{} '{}' elements ({total} bytes)", elem.count, elem.name);
        return Err(truncated_at(name, cur.pos(), expected, cur.remaining()));
    };
    let data = cur.take(need).unwrap_or_default();
    if let Some(xyz) = xyz {
        let offs = offsets(elem, xyz);
        points.reserve_exact(data.len() / size);
        for rec in data.chunks_exact(size) {
            let [x, y, z] = offs.map(|(o, s)| s.decode(&rec[o..], big_endian));
            points.push(Vector3::new(x, y, z));
        }
    }
    Ok(())
}

fn read_listed(
    cur: &mut Cursor<'_>,
    elem: &Element,
    xyz: Option<[usize; 3]>,
    big_endian: bool,
    name: &str,
    points: &mut Vec<Vector3<f64>>,
) -> Result<(), IoError> {
    for k in 0..elem.count {
        let mut v = [0.0f64; 3];
        for (pi, prop) in elem.props.iter().enumerate() {
            let start = cur.pos();
            let what = || format!("'{}' of '{}' element {k}", prop.name, elem.name);
            match prop.kind {
                Kind::Scalar(s) => {
                    let b = cur
                        .take(s.size())
                        .ok_or_else(|| truncated_at(name, start, what(), cur.remaining()))?;
                    if let Some(slot) = xyz.and_then(|a| a.iter().position(|&q| q == pi)) {
                        v[slot] = s.decode(b, big_endian);
                    }
                }
                Kind::List { count, item } => {
                    skip_list(cur, count, item, big_endian, name, &what)?;
                }
            }
        }
        if xyz.is_some() {
            points.push(Vector3::new(v[0], v[1], v[2]));
        }
    }
    Ok(())
}

fn skip_list(
    cur: &mut Cursor<'_>,
    count: Scalar,
    item: Scalar,
    big_endian: bool,
    name: &str,
    what: &dyn Fn() -> String,
) -> Result<(), IoError> {
    let start = cur.pos();
    let b = cur.take(count.size()).ok_or_else(|| {
        truncated_at(
            name,
            start,
            format!("list length of {}", what()),
            cur.remaining(),
        )
    })?;
    let Some(n) = count.decode_count(b, big_endian) else {
        return Err(IoError::BadValue {
            name: name.to_string(),
            at: Location::Byte(start as u64),
            token: format!("{}", count.decode(b, big_endian)),
            why: format!("list length of {} must not be negative", what()),
        });
    };
    let need = usize::try_from(n)
        .ok()
        .and_then(|n| n.checked_mul(item.size()))
        .filter(|&need| need <= cur.remaining());
    match need {
        Some(need) => {
            cur.take(need);
            Ok(())
        }
        None => {
            let expected = format!("{n} list items of {}", what());
            Err(truncated_at(name, cur.pos(), expected, cur.remaining()))
        }
    }
}

fn read_ascii(bytes: &[u8], h: &Header, name: &str) -> Result<Vec<Vector3<f64>>, IoError> {
    let body = &bytes[h.data_start..];
    let mut lines = Lines::new(body, h.body_line).filter(|(_, l)| !text::is_blank(l));
    let mut points = Vec::new();
    let mut last_line = h.body_line.saturating_sub(1);
    for (i, elem) in h.elements.iter().enumerate() {
        if elem.props.is_empty() {
            continue;
        }
        let xyz = h.vertex.filter(|(v, _)| *v == i).map(|(_, xyz)| xyz);
        if xyz.is_some() {
            let cap = (body.len() / (2 * elem.props.len())).min(elem.count as usize);
            points.reserve_exact(cap);
        }
        for k in 0..elem.count {
            let Some((line_no, line)) = lines.next() else {
                return Err(IoError::Truncated {
                    name: name.to_string(),
                    at: Location::Line(last_line + 1),
                    expected: format!("{} '{}' elements", elem.count, elem.name),
                    found: format!("{k}"),
                });
            };
            last_line = line_no;
            let v = ascii_element(name, line_no, line, elem, xyz)?;
            if let Some(v) = v {
                points.push(v);
            }
        }
    }
    let extra = lines.count();
    if extra > 0 {
        return Err(IoError::CountMismatch {
            name: name.to_string(),
            at: Location::Line(last_line + 1),
            what: "non-blank lines after the last element".to_string(),
            expected: 0,
            found: extra as u64,
        });
    }
    Ok(points)
}

fn ascii_element(
    name: &str,
    line_no: usize,
    line: &[u8],
    elem: &Element,
    xyz: Option<[usize; 3]>,
) -> Result<Option<Vector3<f64>>, IoError> {
    let toks: Vec<&[u8]> = text::words(line).collect();
    let mut col = 0usize;
    let mut v = [0.0f64; 3];
    let short = |needed: u64| IoError::CountMismatch {
        name: name.to_string(),
        at: Location::Line(line_no),
        what: format!("values in a '{}' element", elem.name),
        expected: needed,
        found: toks.len() as u64,
    };
    for (pi, prop) in elem.props.iter().enumerate() {
        match prop.kind {
            Kind::Scalar(_) => {
                let tok = toks.get(col).ok_or_else(|| short(col as u64 + 1))?;
                let x = text::parse_f64(tok)
                    .ok_or_else(|| text::not_a_number(name, line_no, col + 1, tok))?;
                if let Some(slot) = xyz.and_then(|a| a.iter().position(|&q| q == pi)) {
                    v[slot] = x;
                }
                col += 1;
            }
            Kind::List { .. } => col = ascii_list(name, line_no, &toks, col, &short)?,
        }
    }
    if col != toks.len() {
        return Err(short(col as u64));
    }
    Ok(xyz.map(|_| Vector3::new(v[0], v[1], v[2])))
}

/// Checks the list starting at value `col` of an ASCII line; returns the column after it.
fn ascii_list(
    name: &str,
    line_no: usize,
    toks: &[&[u8]],
    col: usize,
    short: &dyn Fn(u64) -> IoError,
) -> Result<usize, IoError> {
    let tok = toks.get(col).ok_or_else(|| short(col as u64 + 1))?;
    let n = list_len(name, line_no, col + 1, tok)?;
    let items = &toks[col + 1..];
    if (items.len() as u64) < n {
        return Err(short((col as u64 + 1).saturating_add(n)));
    }
    for (j, t) in items[..n as usize].iter().enumerate() {
        text::parse_f64(t).ok_or_else(|| text::not_a_number(name, line_no, col + 2 + j, t))?;
    }
    Ok(col + 1 + n as usize)
}

fn list_len(name: &str, line: usize, column: usize, tok: &[u8]) -> Result<u64, IoError> {
    std::str::from_utf8(tok)
        .ok()
        .and_then(|s| s.parse::<u64>().ok())
        .ok_or_else(|| IoError::BadValue {
            name: name.to_string(),
            at: Location::LineColumn { line, column },
            token: token_text(tok),
            why: "a list length must be a non-negative integer".to_string(),
        })
}
