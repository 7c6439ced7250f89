//! XYZ / CSV / TXT reader: one point per line.
//!
//! Rules:
//! * values are separated by whitespace, commas or semicolons (empty fields are skipped);
//! * `#` starts a comment to the end of the line; blank lines are ignored;
//! * before the first data line, any line with a non-numeric value is a header line and is
//!   skipped (`x,y,z`, `name;x;y;z`, …);
//! * the first data line is the first line with at least three numeric values; its first
//!   three numeric columns become x, y, z for the whole file, and other columns are ignored
//!   (so `id,x,y,z,label` works);
//! * after that, every line must hold numbers in those three columns, else
//!   [`IoError::BadValue`] (line and column) or [`IoError::CountMismatch`] (too few values);
//! * a value may be wrapped in double quotes (`"1.5"`), as spreadsheets export it;
//! * a line without a decimal point whose commas all stand between two digits and whose values
//!   are separated by whitespace or semicolons (`0,39 -0,56 -0,73`, `0,39;-0,56;-0,73`) has
//!   decimal commas, which would be read as separators: [`IoError::BadValue`] (line and
//!   column), not a silent misreading;
//! * every line must be UTF-8 text; a UTF-8 byte-order mark opening the file is skipped.

use nalgebra::Vector3;

use super::error::{IoError, Location};
use super::text::{self, Lines};

/// Parses a delimited text file held in memory; returns every point (finite or not).
pub(crate) fn parse(bytes: &[u8], name: &str) -> Result<Vec<Vector3<f64>>, IoError> {
    let mut columns: Option<[usize; 3]> = None;
    let mut points = Vec::new();
    for (line_no, raw) in Lines::new(text::strip_bom(bytes), 1) {
        text::require_utf8(name, line_no, raw)?;
        let line = raw.split(|&b| b == b'#').next().unwrap_or(&[]);
        if let Some((column, value)) = decimal_comma(line) {
            return Err(IoError::BadValue {
                name: name.to_string(),
                at: Location::LineColumn {
                    line: line_no,
                    column,
                },
                token: super::error::token_text(value),
                why: "a decimal comma (the line also separates values by spaces or ';'); \
                      write decimals with '.'"
                    .to_string(),
            });
        }
        let toks: Vec<&[u8]> = text::fields(line).map(unquote).collect();
        if toks.is_empty() {
            continue;
        }
        let cols = match columns {
            Some(c) => c,
            None => match first_numeric(&toks) {
                Some(c) => *columns.insert(c),
                None => continue,
            },
        };
        points.push(point(name, line_no, &toks, cols)?);
    }
    Ok(points)
}

/// The 1-based column and the value (whitespace- or semicolon-separated) holding a decimal
/// comma, when the line has them: it has no decimal point, every comma on it stands between two
/// digits (none separates values, as in `p3, 7e0 ,8,9`; `1.5,2.5` separates two values), and
/// its values are separated by whitespace or semicolons.
fn decimal_comma(line: &[u8]) -> Option<(usize, &[u8])> {
    if line.contains(&b'.') {
        return None;
    }
    let digit = |i: usize| line.get(i).is_some_and(|b| b.is_ascii_digit());
    let mut commas = line
        .iter()
        .enumerate()
        .filter(|(_, &b)| b == b',')
        .peekable();
    commas.peek()?;
    if !commas.all(|(i, _)| i > 0 && digit(i - 1) && digit(i + 1)) {
        return None;
    }
    let values: Vec<&[u8]> = line
        .split(|b| b.is_ascii_whitespace() || *b == b';')
        .filter(|w| !w.is_empty())
        .collect();
    if values.len() < 2 {
        return None;
    }
    let k = values.iter().position(|v| v.contains(&b','))?;
    Some((k + 1, values[k]))
}

/// A field without its surrounding double quotes, if it has both.
fn unquote(tok: &[u8]) -> &[u8] {
    match tok {
        [b'"', inner @ .., b'"'] => inner,
        _ => tok,
    }
}

/// The first three columns holding numbers, when there are three.
fn first_numeric(toks: &[&[u8]]) -> Option<[usize; 3]> {
    let mut found = toks
        .iter()
        .enumerate()
        .filter(|(_, t)| text::parse_f64(t).is_some())
        .map(|(i, _)| i);
    Some([found.next()?, found.next()?, found.next()?])
}

fn point(
    name: &str,
    line: usize,
    toks: &[&[u8]],
    cols: [usize; 3],
) -> Result<Vector3<f64>, IoError> {
    let mut v = [0.0; 3];
    for (k, &c) in cols.iter().enumerate() {
        let Some(tok) = toks.get(c) else {
            return Err(IoError::CountMismatch {
                name: name.to_string(),
                at: Location::Line(line),
                what: "values on the line (x, y, z columns)".to_string(),
                expected: c as u64 + 1,
                found: toks.len() as u64,
            });
        };
        v[k] = text::parse_f64(tok).ok_or_else(|| text::not_a_number(name, line, c + 1, tok))?;
    }
    Ok(Vector3::new(v[0], v[1], v[2]))
}
