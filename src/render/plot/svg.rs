//! Writes a [`Plot`] as SVG text.

use std::fmt::Write;

use super::{Anchor, Element, Plot, Shape, Stroke};

/// Escapes `&`, `<`, `>`, `"` and `'` for XML text and attribute values.
pub(crate) fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            _ => out.push(c),
        }
    }
    out
}

fn hex(c: [u8; 3]) -> String {
    format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])
}

fn stroke_attrs(s: Option<&Stroke>) -> String {
    match s {
        None => " stroke=\"none\"".into(),
        Some(s) => {
            let mut a = format!(" stroke=\"{}\" stroke-width=\"{}\"", hex(s.color), s.width);
            if let Some((d, g)) = s.dash {
                let _ = write!(a, " stroke-dasharray=\"{d} {g}\"");
            }
            a
        }
    }
}

fn points(pts: &[(f64, f64)]) -> String {
    pts.iter()
        .map(|(x, y)| format!("{x:.3},{y:.3}"))
        .collect::<Vec<_>>()
        .join(" ")
}

fn element(out: &mut String, e: &Element) {
    let mut attrs = format!(" class=\"{}\"", e.class);
    for (k, v) in &e.data {
        let _ = write!(attrs, " data-{k}=\"{}\"", escape(v));
    }
    let _ = match &e.shape {
        Shape::Line { pts, stroke } => writeln!(
            out,
            "<polyline{attrs} points=\"{}\" fill=\"none\"{} stroke-linejoin=\"round\"/>",
            points(pts),
            stroke_attrs(Some(stroke))
        ),
        Shape::Polygon { pts, fill, stroke } => writeln!(
            out,
            "<polygon{attrs} points=\"{}\" fill=\"{}\"{}/>",
            points(pts),
            hex(*fill),
            stroke_attrs(stroke.as_ref())
        ),
        Shape::Rect { r, fill, stroke } => writeln!(
            out,
            "<rect{attrs} x=\"{:.3}\" y=\"{:.3}\" width=\"{:.3}\" height=\"{:.3}\" fill=\"{}\"{}/>",
            r.0,
            r.1,
            r.2,
            r.3,
            fill.map(hex).unwrap_or_else(|| "none".into()),
            stroke_attrs(stroke.as_ref())
        ),
        Shape::Circle { c, fill, stroke } => writeln!(
            out,
            "<circle{attrs} cx=\"{:.3}\" cy=\"{:.3}\" r=\"{}\" fill=\"{}\"{}/>",
            c.0,
            c.1,
            c.2,
            hex(*fill),
            stroke_attrs(stroke.as_ref())
        ),
        Shape::Text {
            at,
            text,
            size,
            anchor,
            vertical,
            color,
        } => {
            let anchor = match anchor {
                Anchor::Start => "start",
                Anchor::Middle => "middle",
                Anchor::End => "end",
            };
            let rot = if *vertical {
                format!(" transform=\"rotate(-90 {:.3} {:.3})\"", at.0, at.1)
            } else {
                String::new()
            };
            writeln!(
                out,
                "<text{attrs} x=\"{:.3}\" y=\"{:.3}\" font-size=\"{size}\" text-anchor=\"{anchor}\" fill=\"{}\"{rot}>{}</text>",
                at.0,
                at.1,
                hex(*color),
                escape(text)
            )
        }
    };
}

/// The SVG document for `plot`.
pub(crate) fn write(plot: &Plot) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\" font-family=\"DejaVu Sans, Helvetica, Arial, sans-serif\">",
        w = plot.width,
        h = plot.height
    );
    let _ = writeln!(
        out,
        "<rect class=\"background\" x=\"0\" y=\"0\" width=\"{}\" height=\"{}\" fill=\"#ffffff\"/>",
        plot.width, plot.height
    );
    for e in &plot.elements {
        element(&mut out, e);
    }
    out.push_str("</svg>\n");
    out
}
