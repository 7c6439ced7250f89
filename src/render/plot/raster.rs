//! Rasterizes a [`Plot`] with tiny-skia (antialiased shapes), then draws its text with the
//! built-in bitmap font.

use tiny_skia::{Color, FillRule, Paint, PathBuilder, Pixmap, Rect, StrokeDash, Transform};

use super::{Anchor, Plot, Shape, Stroke};
use crate::render::font::{draw_text, text_width, GLYPH_H};
use crate::render::image::Image;

fn paint(c: [u8; 3]) -> Paint<'static> {
    let mut p = Paint::default();
    p.set_color(Color::from_rgba8(c[0], c[1], c[2], 255));
    p.anti_alias = true;
    p
}

fn sk_stroke(s: &Stroke) -> tiny_skia::Stroke {
    tiny_skia::Stroke {
        width: s.width as f32,
        dash: s
            .dash
            .and_then(|(d, g)| StrokeDash::new(vec![d as f32, g as f32], 0.0)),
        line_join: tiny_skia::LineJoin::Round,
        ..Default::default()
    }
}

fn path(pts: &[(f64, f64)], close: bool) -> Option<tiny_skia::Path> {
    let mut pb = PathBuilder::new();
    let (first, rest) = pts.split_first()?;
    pb.move_to(first.0 as f32, first.1 as f32);
    for p in rest {
        pb.line_to(p.0 as f32, p.1 as f32);
    }
    if close {
        pb.close();
    }
    pb.finish()
}

fn fill_and_stroke(
    pm: &mut Pixmap,
    p: Option<tiny_skia::Path>,
    fill: Option<[u8; 3]>,
    s: Option<&Stroke>,
) {
    let Some(p) = p else { return };
    if let Some(f) = fill {
        pm.fill_path(
            &p,
            &paint(f),
            FillRule::Winding,
            Transform::identity(),
            None,
        );
    }
    if let Some(s) = s {
        pm.stroke_path(
            &p,
            &paint(s.color),
            &sk_stroke(s),
            Transform::identity(),
            None,
        );
    }
}

/// Bitmap-font scale for an SVG font size in pixels (glyphs are 7 font pixels tall plus
/// ascender room, so 7 px of glyph per ~6.5 px of font size reads about the same).
fn font_scale(size: f64) -> u32 {
    ((size / 6.5).round() as u32).max(1)
}

pub(crate) fn draw(plot: &Plot) -> Image {
    let mut pm = Pixmap::new(plot.width, plot.height).expect("plot size checked non-zero");
    pm.fill(Color::WHITE);
    for e in &plot.elements {
        match &e.shape {
            Shape::Line { pts, stroke } => {
                fill_and_stroke(&mut pm, path(pts, false), None, Some(stroke))
            }
            Shape::Polygon { pts, fill, stroke } => {
                fill_and_stroke(&mut pm, path(pts, true), Some(*fill), stroke.as_ref())
            }
            Shape::Rect { r, fill, stroke } => {
                let p = Rect::from_xywh(r.0 as f32, r.1 as f32, r.2 as f32, r.3 as f32)
                    .map(PathBuilder::from_rect);
                fill_and_stroke(&mut pm, p, *fill, stroke.as_ref())
            }
            Shape::Circle { c, fill, stroke } => {
                let p = PathBuilder::from_circle(c.0 as f32, c.1 as f32, c.2 as f32);
                fill_and_stroke(&mut pm, p, Some(*fill), stroke.as_ref())
            }
            Shape::Text { .. } => {}
        }
    }
    // Opaque white background: premultiplied and straight RGB agree.
    let mut img = Image::new(plot.width, plot.height, [255, 255, 255]);
    for (k, px) in pm.pixels().iter().enumerate() {
        let (x, y) = (k as u32 % plot.width, k as u32 / plot.width);
        img.set_pixel(x as i64, y as i64, [px.red(), px.green(), px.blue()]);
    }
    for e in &plot.elements {
        if let Shape::Text {
            at,
            text,
            size,
            anchor,
            vertical,
            color,
        } = &e.shape
        {
            let s = font_scale(*size);
            let w = text_width(text, s) as f64;
            let shift = match anchor {
                Anchor::Start => 0.0,
                Anchor::Middle => w / 2.0,
                Anchor::End => w,
            };
            let gh = (GLYPH_H * s) as f64;
            if *vertical {
                // baseline on x (glyph tops to the left), text running up from y + shift
                draw_text(
                    &mut img,
                    (at.0 - gh) as i64,
                    (at.1 + shift) as i64,
                    text,
                    s,
                    *color,
                    true,
                );
            } else {
                draw_text(
                    &mut img,
                    (at.0 - shift) as i64,
                    (at.1 - gh) as i64,
                    text,
                    s,
                    *color,
                    false,
                );
            }
        }
    }
    img
}
