//! Line and token helpers for the text formats (XYZ/CSV, OBJ, ASCII PLY/PCD/STL).

use super::error::{token_text, IoError, Location};

/// `data` without a leading UTF-8 byte-order mark (`EF BB BF`), which some editors and
/// spreadsheets write at the start of a text file. The mark holds no newline, so line numbers
/// counted in what is left are the file's own.
pub(crate) fn strip_bom(data: &[u8]) -> &[u8] {
    data.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(data)
}

/// Lines of a byte buffer with their 1-based numbers; `\n` and `\r\n` endings are removed.
pub(crate) struct Lines<'a> {
    rest: &'a [u8],
    next_line: usize,
}

impl<'a> Lines<'a> {
    /// Lines of `data`, the first one numbered `first_line`.
    pub(crate) fn new(data: &'a [u8], first_line: usize) -> Self {
        Self {
            rest: data,
            next_line: first_line,
        }
    }
}

impl<'a> Iterator for Lines<'a> {
    type Item = (usize, &'a [u8]);

    fn next(&mut self) -> Option<Self::Item> {
        if self.rest.is_empty() {
            return None;
        }
        let (line, rest) = match self.rest.iter().position(|&b| b == b'\n') {
            Some(i) => (&self.rest[..i], &self.rest[i + 1..]),
            None => (self.rest, &self.rest[self.rest.len()..]),
        };
        self.rest = rest;
        let line = line.strip_suffix(b"\r").unwrap_or(line);
        let n = self.next_line;
        self.next_line += 1;
        Some((n, line))
    }
}

/// Splits on ASCII whitespace, dropping empty pieces.
pub(crate) fn words(line: &[u8]) -> impl Iterator<Item = &[u8]> {
    line.split(|b| b.is_ascii_whitespace())
        .filter(|w| !w.is_empty())
}

/// Splits on ASCII whitespace, commas and semicolons, dropping empty pieces.
pub(crate) fn fields(line: &[u8]) -> impl Iterator<Item = &[u8]> {
    line.split(|b| b.is_ascii_whitespace() || *b == b',' || *b == b';')
        .filter(|w| !w.is_empty())
}

/// Parses a decimal floating-point number (also `nan`, `inf`); `None` if it is not one.
pub(crate) fn parse_f64(token: &[u8]) -> Option<f64> {
    std::str::from_utf8(token).ok()?.parse::<f64>().ok()
}

/// True when the line is blank (only whitespace).
pub(crate) fn is_blank(line: &[u8]) -> bool {
    line.iter().all(|b| b.is_ascii_whitespace())
}

/// The error for a token that is not a number.
pub(crate) fn not_a_number(name: &str, line: usize, column: usize, token: &[u8]) -> IoError {
    IoError::BadValue {
        name: name.to_string(),
        at: Location::LineColumn { line, column },
        token: token_text(token),
        why: "not a number".to_string(),
    }
}

/// Rejects a line that is not valid UTF-8 text.
pub(crate) fn require_utf8(name: &str, line_no: usize, line: &[u8]) -> Result<(), IoError> {
    match std::str::from_utf8(line) {
        Ok(_) => Ok(()),
        Err(e) => {
            let at = e.valid_up_to();
            let end = (at + 8).min(line.len());
            Err(IoError::BadValue {
                name: name.to_string(),
                at: Location::Line(line_no),
                token: token_text(&line[at..end]),
                why: format!("not UTF-8 text (byte {} of the line)", at + 1),
            })
        }
    }
}
