//! An 8-bit RGB raster image, its PNG encoding, and tiling several images into one.

use std::io::Cursor;

/// An RGB image, 8 bits per channel, rows top to bottom, pixels left to right.
///
/// Pixel `(x, y)` covers the square `[x, x+1) × [y, y+1)` in pixel units with `y` growing
/// downwards; renderers sample it at its centre `(x + 0.5, y + 0.5)`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Image {
    width: u32,
    height: u32,
    data: Vec<u8>,
}

/// Why [`Image::from_png`] could not decode a PNG.
#[derive(Debug, thiserror::Error)]
#[error("cannot decode PNG: {0}")]
pub struct PngDecodeError(#[from] png::DecodingError);

impl Image {
    /// A `width × height` image filled with `fill` (RGB, 0–255 per channel); a zero side is
    /// taken as 1 pixel (PNG has no empty images).
    pub fn new(width: u32, height: u32, fill: [u8; 3]) -> Self {
        let (width, height) = (width.max(1), height.max(1));
        let n = width as usize * height as usize;
        let mut data = Vec::with_capacity(n * 3);
        for _ in 0..n {
            data.extend_from_slice(&fill);
        }
        Image {
            width,
            height,
            data,
        }
    }

    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// The raw RGB bytes, `3 × width × height` of them, row-major from the top-left pixel.
    pub fn data(&self) -> &[u8] {
        &self.data
    }

    /// The colour of pixel `(x, y)`; panics if it lies outside the image.
    pub fn pixel(&self, x: u32, y: u32) -> [u8; 3] {
        assert!(
            x < self.width && y < self.height,
            "pixel ({x}, {y}) outside image"
        );
        let i = 3 * (y as usize * self.width as usize + x as usize);
        [self.data[i], self.data[i + 1], self.data[i + 2]]
    }

    /// Sets pixel `(x, y)` to `c`; coordinates outside the image are ignored (clipping).
    pub fn set_pixel(&mut self, x: i64, y: i64, c: [u8; 3]) {
        if x < 0 || y < 0 || x >= self.width as i64 || y >= self.height as i64 {
            return;
        }
        let i = 3 * (y as usize * self.width as usize + x as usize);
        self.data[i..i + 3].copy_from_slice(&c);
    }

    /// Fills the axis-aligned rectangle `[x, x+w) × [y, y+h)` (pixels, clipped) with `c`.
    pub fn fill_rect(&mut self, x: i64, y: i64, w: i64, h: i64, c: [u8; 3]) {
        for yy in y..y + h {
            for xx in x..x + w {
                self.set_pixel(xx, yy, c);
            }
        }
    }

    /// Encodes the image as an 8-bit RGB PNG (deterministic: same pixels, same bytes).
    pub fn to_png(&self) -> Vec<u8> {
        let mut out = Vec::new();
        {
            let mut enc = png::Encoder::new(&mut out, self.width, self.height);
            enc.set_color(png::ColorType::Rgb);
            enc.set_depth(png::BitDepth::Eight);
            enc.set_compression(png::Compression::Balanced);
            // Writing into a Vec cannot fail for a well-formed header and exact-size data.
            let mut w = enc.write_header().expect("PNG header for a valid image");
            w.write_image_data(&self.data)
                .expect("PNG data of exactly width*height*3 bytes");
        }
        out
    }

    /// Decodes a PNG of any colour type and depth into RGB (alpha is composited over white).
    pub fn from_png(bytes: &[u8]) -> Result<Image, PngDecodeError> {
        let mut dec = png::Decoder::new(Cursor::new(bytes));
        dec.set_transformations(png::Transformations::normalize_to_color8());
        let mut reader = dec.read_info()?;
        let size = reader.output_buffer_size().unwrap_or(0);
        let mut buf = vec![0u8; size];
        let info = reader.next_frame(&mut buf)?;
        let (w, h) = (info.width, info.height);
        let mut img = Image::new(w, h, [255, 255, 255]);
        let channels = info.color_type.samples();
        for y in 0..h as usize {
            let row = &buf[y * info.line_size..];
            for x in 0..w as usize {
                let p = &row[x * channels..(x + 1) * channels];
                let c = match channels {
                    1 => [p[0]; 3],
                    2 => over_white([p[0], p[0], p[0]], p[1]),
                    3 => [p[0], p[1], p[2]],
                    _ => over_white([p[0], p[1], p[2]], p[3]),
                };
                img.set_pixel(x as i64, y as i64, c);
            }
        }
        Ok(img)
    }

    /// Places `images` left to right in rows of `columns` (≥ 1), `gap` pixels apart, on
    /// `background`; each cell is as large as the largest image. An empty slice gives a 1×1 image.
    pub fn tile(images: &[Image], columns: usize, gap: u32, background: [u8; 3]) -> Image {
        if images.is_empty() {
            return Image::new(1, 1, background);
        }
        let columns = columns.clamp(1, images.len());
        let rows = images.len().div_ceil(columns);
        let cw = images.iter().map(|i| i.width).max().unwrap_or(1);
        let ch = images.iter().map(|i| i.height).max().unwrap_or(1);
        let w = columns as u32 * cw + (columns as u32 - 1) * gap;
        let h = rows as u32 * ch + (rows as u32 - 1) * gap;
        let mut out = Image::new(w, h, background);
        for (k, img) in images.iter().enumerate() {
            let x0 = (k % columns) as u32 * (cw + gap);
            let y0 = (k / columns) as u32 * (ch + gap);
            for y in 0..img.height {
                for x in 0..img.width {
                    out.set_pixel((x0 + x) as i64, (y0 + y) as i64, img.pixel(x, y));
                }
            }
        }
        out
    }

    /// Stacks `images` top to bottom, `gap` pixels apart, left-aligned on `background`; each
    /// keeps its own height, the width is the largest. An empty slice gives a 1×1 image.
    pub fn stack(images: &[Image], gap: u32, background: [u8; 3]) -> Image {
        if images.is_empty() {
            return Image::new(1, 1, background);
        }
        let w = images.iter().map(|i| i.width).max().unwrap_or(1);
        let h = images.iter().map(|i| i.height).sum::<u32>() + gap * (images.len() as u32 - 1);
        let mut out = Image::new(w, h, background);
        let mut y0 = 0;
        for img in images {
            for y in 0..img.height {
                for x in 0..img.width {
                    out.set_pixel(x as i64, (y0 + y) as i64, img.pixel(x, y));
                }
            }
            y0 += img.height + gap;
        }
        out
    }

    /// This image shrunk by an integer factor `k` (≥ 1) with a box filter: each output pixel is
    /// the rounded mean of a `k × k` block (partial blocks at the right/bottom are dropped).
    pub fn downsample(self, k: u32) -> Image {
        if k <= 1 {
            return self;
        }
        let (w, h) = (self.width / k, self.height / k);
        let mut out = Image::new(w, h, [0; 3]);
        let n = k * k;
        for y in 0..out.height {
            for x in 0..out.width {
                let mut sum = [0u32; 3];
                for dy in 0..k {
                    for dx in 0..k {
                        let p = self.pixel(x * k + dx, y * k + dy);
                        for c in 0..3 {
                            sum[c] += p[c] as u32;
                        }
                    }
                }
                out.set_pixel(x as i64, y as i64, sum.map(|s| ((s + n / 2) / n) as u8));
            }
        }
        out
    }

    /// Number of pixels whose colour differs from `c`.
    pub fn count_not(&self, c: [u8; 3]) -> usize {
        self.data.chunks_exact(3).filter(|p| *p != c).count()
    }
}

fn over_white(c: [u8; 3], a: u8) -> [u8; 3] {
    let a = a as u32;
    c.map(|v| ((v as u32 * a + 255 * (255 - a) + 127) / 255) as u8)
}
