//! Overlays drawn on top of a render: axis triad, scale bar, colour legend.

use nalgebra::Vector3;

use super::camera::Camera;
use super::colormap;
use super::font::{draw_text, text_width, GLYPH_H};
use super::image::Image;
use crate::math::format::format_number;

const TEXT_SCALE: u32 = 2;

/// Dark text on a light background, light text on a dark one.
fn ink(background: [u8; 3]) -> [u8; 3] {
    let l =
        0.299 * background[0] as f64 + 0.587 * background[1] as f64 + 0.114 * background[2] as f64;
    if l > 128.0 {
        [30, 30, 30]
    } else {
        [235, 235, 235]
    }
}

/// The largest "round" length `m · 10^k` (m ∈ {1, 2, 5}) not above `x` (> 0).
pub fn round_down_125(x: f64) -> f64 {
    let e = x.log10().floor();
    let p = 10f64.powf(e);
    let m = x / p;
    let m = if m >= 5.0 {
        5.0
    } else if m >= 2.0 {
        2.0
    } else {
        1.0
    };
    m * p
}

/// Draws a thick line from `(x0, y0)` to `(x1, y1)` (pixels) as a row of squares.
pub(crate) fn line(img: &mut Image, a: (f64, f64), b: (f64, f64), width: i64, c: [u8; 3]) {
    let n = ((b.0 - a.0).abs().max((b.1 - a.1).abs()).ceil() as i64).max(1);
    for k in 0..=n {
        let t = k as f64 / n as f64;
        let x = (a.0 + t * (b.0 - a.0)).floor() as i64 - width / 2;
        let y = (a.1 + t * (b.1 - a.1)).floor() as i64 - width / 2;
        img.fill_rect(x, y, width, width, c);
    }
}

/// The axis triad in the bottom-left corner: world x red, y green, z blue, each labelled at its
/// tip; an axis pointing at the viewer is short and drawn last.
pub fn axis_triad(img: &mut Image, cam: &Camera, background: [u8; 3]) {
    // 30 px, less on small images so the triad stays in its corner
    let len = (img.width().min(img.height()) as f64 / 10.0).clamp(14.0, 30.0);
    let o = (len + 14.0, img.height() as f64 - len - 14.0);
    let axes = [
        (Vector3::x(), [220, 40, 40], "x"),
        (Vector3::y(), [30, 160, 50], "y"),
        (Vector3::z(), [40, 80, 230], "z"),
    ];
    let mut order: Vec<usize> = vec![0, 1, 2];
    // Farthest first (stable sort: deterministic for ties).
    order.sort_by(|&i, &j| {
        let (di, dj) = (axes[i].0.dot(&cam.back), axes[j].0.dot(&cam.back));
        di.total_cmp(&dj)
    });
    for i in order {
        let (v, c, name) = axes[i];
        let (dx, dy) = cam.screen_dir(&v);
        let tip = (o.0 + len * dx, o.1 + len * dy);
        line(img, o, tip, 3, c);
        if dx.hypot(dy) < 0.3 {
            continue; // pointing at or away from the viewer: a label would sit on the origin
        }
        let lx = o.0 + (len + 10.0) * dx - 5.0;
        let ly = o.1 + (len + 10.0) * dy - 7.0;
        draw_text(img, lx as i64, ly as i64, name, TEXT_SCALE, c, false);
    }
    img.fill_rect(o.0 as i64 - 2, o.1 as i64 - 2, 4, 4, ink(background));
}

/// The scale bar in the bottom-right corner: a round length (1, 2 or 5 × 10^k scene units)
/// near a fifth of the image width, with end ticks and its length printed above.
pub fn scale_bar(img: &mut Image, cam: &Camera, background: [u8; 3]) {
    let target_px = img.width() as f64 / 5.0;
    let len = round_down_125(target_px / cam.scale);
    let px = len * cam.scale;
    let c = ink(background);
    let x1 = img.width() as f64 - 20.0;
    let x0 = x1 - px;
    let y = img.height() as f64 - 22.0;
    line(img, (x0, y), (x1, y), 3, c);
    line(img, (x0, y - 6.0), (x0, y + 6.0), 2, c);
    line(img, (x1, y - 6.0), (x1, y + 6.0), 2, c);
    let label = format_number(len);
    let tw = text_width(&label, TEXT_SCALE) as f64;
    let ty = y - 10.0 - (GLYPH_H * TEXT_SCALE) as f64;
    draw_text(
        img,
        ((x0 + x1 - tw) / 2.0) as i64,
        ty as i64,
        &label,
        TEXT_SCALE,
        c,
        false,
    );
}

/// The colour legend on the right: a viridis bar from `range.0` (bottom) to `range.1` (top),
/// the two ends labelled (the top one `hi+` when `over`: some values exceed it), and `label`
/// (if any) written upwards beside the bar (without a trailing ` (…)` if it is too long).
pub fn legend(
    img: &mut Image,
    range: (f64, f64),
    over: bool,
    label: Option<&str>,
    background: [u8; 3],
) {
    // 55 % of the height, but ending above the scale bar's label in the corner below
    let h = (img.height() as i64 * 11 / 20)
        .min(img.height() as i64 - 106)
        .max(20);
    let w = 12;
    let x = img.width() as i64 - 24 - w;
    let y0 = 36;
    for k in 0..h {
        let t = 1.0 - k as f64 / (h - 1) as f64;
        img.fill_rect(x, y0 + k, w, 1, colormap::viridis(t));
    }
    let c = ink(background);
    for (v, yy, plus) in [(range.1, y0 - 20, over), (range.0, y0 + h + 6, false)] {
        let mut label = format_number(v);
        if plus {
            label.push('+');
        }
        let tw = text_width(&label, TEXT_SCALE) as i64;
        let lx = (x + w / 2 - tw / 2).min(img.width() as i64 - tw - 4);
        draw_text(img, lx, yy, &label, TEXT_SCALE, c, false);
    }
    if let Some(text) = label {
        // too long for the bar even in the small font: drop a parenthesised tail ("(m)")
        let text = if text_width(text, 1) as i64 > h {
            text.split(" (").next().unwrap_or(text)
        } else {
            text
        };
        let s = if text_width(text, TEXT_SCALE) as i64 <= h {
            TEXT_SCALE
        } else {
            1
        };
        let tw = text_width(text, s) as i64;
        let gx = x - 8 - (GLYPH_H * s) as i64;
        draw_text(img, gx, y0 + (h + tw) / 2, text, s, c, true);
    }
}

/// A caption in the top-left corner (e.g. the view's name).
pub fn caption(img: &mut Image, text: &str, background: [u8; 3]) {
    draw_text(img, 10, 10, text, TEXT_SCALE, ink(background), false);
}
