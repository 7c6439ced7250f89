//! Length units: the unit an input states for its coordinates, in one spelling.
//!
//! Inputs name their unit in a header comment (PLY `comment units metres`, PCD `# units mm`),
//! a LAS file in its coordinate reference system ([`las_units`](super::las)), and a user with
//! `--units`. [`normalise_units`] maps every spelling of a common unit to its symbol:
//!
//! | symbol | spellings (any case) |
//! |---|---|
//! | `m` | m, metre(s), meter(s) |
//! | `mm` | mm, millimetre(s), millimeter(s) |
//! | `cm` | cm, centimetre(s), centimeter(s) |
//! | `km` | km, kilometre(s), kilometer(s) |
//! | `µm` | µm, um, micron(s), micrometre(s), micrometer(s) |
//! | `in` | in, inch, inches |
//! | `ft` | ft, foot, feet |
//! | `ftUS` | ftus, us-ft, us survey foot, us survey feet |
//!
//! Any other name is kept as written (inner whitespace collapsed to one space) when it is
//! 1 to [`MAX_UNIT_CHARS`] letters, digits, spaces or `-_.µ`; anything else names no unit.

/// The longest unit name kept (characters): longer text in a header is not a unit name.
pub const MAX_UNIT_CHARS: usize = 32;

/// The symbol for a unit name (see the module docs), the name itself when it is an
/// uncommon but plausible unit, or `None` when it names no unit (empty, too long, or holding
/// other characters).
///
/// ```
/// use blendfit::io::normalise_units;
/// assert_eq!(normalise_units("metres").as_deref(), Some("m"));
/// assert_eq!(normalise_units(" Millimeters ").as_deref(), Some("mm"));
/// assert_eq!(normalise_units("US survey  feet").as_deref(), Some("ftUS"));
/// assert_eq!(normalise_units("furlong").as_deref(), Some("furlong"));
/// assert_eq!(normalise_units(""), None);
/// assert_eq!(normalise_units("m; rm -rf"), None);
/// ```
pub fn normalise_units(name: &str) -> Option<String> {
    let words: Vec<&str> = name.split_whitespace().collect();
    let text = words.join(" ");
    let n = text.chars().count();
    let plausible = text
        .chars()
        .all(|c| c.is_alphanumeric() || " -_.µ".contains(c));
    if n == 0 || n > MAX_UNIT_CHARS || !plausible {
        return None;
    }
    let symbol = match text.to_lowercase().as_str() {
        "m" | "metre" | "metres" | "meter" | "meters" => "m",
        "mm" | "millimetre" | "millimetres" | "millimeter" | "millimeters" => "mm",
        "cm" | "centimetre" | "centimetres" | "centimeter" | "centimeters" => "cm",
        "km" | "kilometre" | "kilometres" | "kilometer" | "kilometers" => "km",
        "µm" | "um" | "micron" | "microns" | "micrometre" | "micrometres" | "micrometer"
        | "micrometers" => "µm",
        "in" | "inch" | "inches" => "in",
        "ft" | "foot" | "feet" => "ft",
        "ftus" | "us-ft" | "us survey foot" | "us survey feet" => "ftUS",
        _ => return Some(text),
    };
    Some(symbol.to_string())
}

/// The unit a text header states in a comment line `PREFIX units NAME` (also `units: NAME`
/// and `units=NAME`), for the first such line among the header's lines before the line that
/// starts with `end` (PLY: `comment` / `end_header`; PCD: `#` / `DATA`). At most the first
/// 64 KiB are looked at; a header without such a line, or whose name is not a unit
/// ([`normalise_units`]), states none.
pub(crate) fn header_units(bytes: &[u8], prefix: &[u8], end: &[u8]) -> Option<String> {
    let head = &bytes[..bytes.len().min(64 << 10)];
    for line in head.split(|&b| b == b'\n') {
        if line.starts_with(end) {
            break;
        }
        let Some(rest) = line.strip_prefix(prefix) else {
            continue;
        };
        let Ok(rest) = std::str::from_utf8(rest) else {
            continue;
        };
        let rest = rest.trim_start();
        let Some(after) = rest
            .get(..5)
            .filter(|w| w.eq_ignore_ascii_case("units"))
            .map(|_| &rest[5..])
        else {
            continue;
        };
        // `unitsfoo` is another word: the keyword ends at a space, `:` or `=`.
        if !after.starts_with(|c: char| c.is_whitespace() || c == ':' || c == '=') {
            continue;
        }
        let after = after.trim_start();
        let name = after.strip_prefix([':', '=']).unwrap_or(after);
        if let Some(u) = normalise_units(name) {
            return Some(u);
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spellings_of_one_unit_agree() {
        for s in ["m", "M", "metre", "Metres", "meter", "METERS"] {
            assert_eq!(normalise_units(s).as_deref(), Some("m"), "{s}");
        }
        for s in ["mm", "millimetres", "Millimeter"] {
            assert_eq!(normalise_units(s).as_deref(), Some("mm"), "{s}");
        }
        assert_eq!(normalise_units("um").as_deref(), Some("µm"));
        assert_eq!(normalise_units("feet").as_deref(), Some("ft"));
    }

    #[test]
    fn text_that_is_no_unit_names_none() {
        assert_eq!(normalise_units("   "), None);
        assert_eq!(normalise_units(&"a".repeat(MAX_UNIT_CHARS + 1)), None);
        assert_eq!(normalise_units("m\u{1b}[31m"), None);
        assert_eq!(normalise_units("\"m\""), None);
    }

    #[test]
    fn header_comment_lines() {
        let ply = b"ply\nformat ascii 1.0\ncomment source x\ncomment units metres\r\nend_header\n";
        assert_eq!(
            header_units(ply, b"comment", b"end_header").as_deref(),
            Some("m")
        );
        let pcd = b"# .PCD v0.7\n# units: mm\nVERSION 0.7\nDATA ascii\n# units km\n";
        assert_eq!(header_units(pcd, b"#", b"DATA").as_deref(), Some("mm"));
        // After the header, in the data, a comment is no unit.
        let late = b"# .PCD v0.7\nDATA ascii\n# units km\n";
        assert_eq!(header_units(late, b"#", b"DATA"), None);
        // `unitsfoo` is another word.
        assert_eq!(
            header_units(
                b"comment unitsfoo m\nend_header\n",
                b"comment",
                b"end_header"
            ),
            None
        );
        assert_eq!(
            header_units(b"comment units\nend_header\n", b"comment", b"end_header"),
            None
        );
    }
}
