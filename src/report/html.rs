//! The report's HTML text.

use std::fmt::Write;

use super::{base64, FigureKind, Report};

const STYLE: &str = "
body { font-family: system-ui, -apple-system, 'Segoe UI', Roboto, 'DejaVu Sans', sans-serif;
       margin: 2rem auto; max-width: 78rem; padding: 0 1rem; color: #222; background: #fff; }
h1 { font-size: 1.6rem; border-bottom: 2px solid #3b6ea8; padding-bottom: .3rem; }
h2 { font-size: 1.2rem; margin-top: 2rem; color: #2b4f7a; }
table { border-collapse: collapse; margin: .5rem 0; }
th, td { border: 1px solid #ccd; padding: .25rem .7rem; text-align: left; }
th { background: #eef2f8; }
td.num { text-align: right; font-variant-numeric: tabular-nums; font-family: monospace; }
figure { display: inline-table; vertical-align: top; margin: .8rem 1.2rem .8rem 0; }
figure img { display: block; max-width: 100%; height: auto; border: 1px solid #dde; }
figcaption { display: table-caption; caption-side: bottom; color: #444; font-size: .92rem;
             margin-top: .3rem; }
td a { color: #2b4f7a; }
";

const SCRIPT: &str = "
window.addEventListener('load', function () {
  var imgs = Array.prototype.slice.call(document.images);
  var ok = imgs.every(function (i) { return i.complete && i.naturalWidth > 0; });
  document.body.dataset.imagesOk = ok ? 'true' : 'false';
});
";

/// Escapes text for HTML content and attribute values (the same five characters as XML).
fn esc(s: &str) -> String {
    crate::render::plot::escape(s)
}

/// `x` with 6 significant digits: fixed notation for 1e-4 ≤ |x| < 1e6, else scientific.
fn sig6(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let a = x.abs();
    if (1e-4..1e6).contains(&a) {
        let d = (5 - a.log10().floor() as i32).clamp(0, 10) as usize;
        format!("{x:.d$}")
    } else {
        format!("{x:.5e}")
    }
}

/// The complete HTML page for `report` (UTF-8, no external references).
pub fn render_html(report: &Report) -> String {
    let mut h = String::new();
    head(&mut h, &esc(&report.title));
    summary(&mut h, report);
    parameters(&mut h, report);
    for t in &report.tables {
        table(&mut h, t);
    }
    figures(&mut h, report);
    if !report.notes.is_empty() {
        h.push_str("<h2>Notes</h2>\n<ul class=\"notes\">\n");
        for n in &report.notes {
            let _ = writeln!(h, "<li>{}</li>", esc(n));
        }
        h.push_str("</ul>\n");
    }
    let _ = write!(h, "<script>{SCRIPT}</script>\n</body>\n</html>\n");
    h
}

fn head(h: &mut String, title: &str) {
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; \
         img-src data:; style-src 'unsafe-inline'; script-src 'unsafe-inline'\">\n\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
         <title>{title}</title>\n<style>{STYLE}</style>\n</head>\n\
         <body data-images-ok=\"pending\">\n<h1>{title}</h1>\n"
    );
}

fn summary(h: &mut String, report: &Report) {
    if report.summary.is_empty() {
        return;
    }
    h.push_str("<h2>Summary</h2>\n<table class=\"summary\">\n");
    for (k, v) in &report.summary {
        let _ = writeln!(h, "<tr><th>{}</th><td>{}</td></tr>", esc(k), esc(v));
    }
    h.push_str("</table>\n");
}

fn parameters(h: &mut String, report: &Report) {
    if report.parameters.is_empty() {
        return;
    }
    h.push_str(
        "<h2>Parameters</h2>\n<table class=\"parameters\">\n\
         <tr><th>name</th><th>value</th><th>std. error</th><th>unit</th></tr>\n",
    );
    for p in &report.parameters {
        let se = match p.std_error {
            _ if p.undetermined => "undetermined".into(),
            Some(s) => format!("± {}", sig6(s)),
            None => "—".into(),
        };
        let _ = writeln!(
            h,
            "<tr><td>{}</td><td class=\"num\">{}</td><td class=\"num\">{}</td><td>{}</td></tr>",
            esc(&p.name),
            sig6(p.value),
            esc(&se),
            esc(&p.unit)
        );
    }
    h.push_str("</table>\n");
}

fn table(h: &mut String, t: &super::Table) {
    let _ = writeln!(h, "<h2>{}</h2>\n<table class=\"table\">", esc(&t.title));
    h.push_str("<tr>");
    for c in &t.header {
        let _ = write!(h, "<th>{}</th>", esc(c));
    }
    h.push_str("</tr>\n");
    for r in &t.rows {
        h.push_str("<tr>");
        for (k, c) in r.cells.iter().enumerate() {
            match (&r.link, k) {
                (Some(href), 0) => {
                    let _ = write!(h, "<td><a href=\"{}\">{}</a></td>", esc(href), esc(c));
                }
                _ => {
                    let _ = write!(h, "<td>{}</td>", esc(c));
                }
            }
        }
        h.push_str("</tr>\n");
    }
    h.push_str("</table>\n");
}

fn figures(h: &mut String, report: &Report) {
    if report.figures.is_empty() {
        return;
    }
    h.push_str("<h2>Figures</h2>\n");
    for (k, f) in report.figures.iter().enumerate() {
        let (mime, b64) = match &f.kind {
            FigureKind::Png(b) => ("image/png", base64::encode(b)),
            FigureKind::Svg(s) => ("image/svg+xml", base64::encode(s.as_bytes())),
        };
        let cap = esc(&f.caption);
        let _ = writeln!(
            h,
            "<figure id=\"figure-{n}\">\n<img src=\"data:{mime};base64,{b64}\" alt=\"{cap}\">\n\
             <figcaption>Figure {n}. {cap}</figcaption>\n</figure>",
            n = k + 1
        );
    }
}
