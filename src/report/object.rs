//! The report of an object of several parts (`fit --parts … --report DIR`): one page for the
//! object (`DIR/index.html`) and, linked from its table of parts, one page per part
//! (`DIR/part_K/index.html`, the report of [`super::fit_report`] of that part against the
//! data it claims).

use nalgebra::Vector3;

use super::fit::{param_rows, png, units_note, with_parts_scene, COLOR_QUANTILE};
use super::{fit_report, write_report, Figure, FigureKind, Report, ReportError, Table, TableRow};
use crate::fit::FitResult;
use crate::model::Model;
use crate::object::fit::ObjectFit;
use crate::render::plot::PlotOptions;
use crate::render::{render_views, Image, RenderOptions};
use std::path::{Path, PathBuf};

/// Size of one of the object's three views (pixels).
const VIEW: (u32, u32) = (480, 400);

/// The folder of part `k`'s page inside an object report's folder.
pub fn part_dir(k: usize) -> String {
    format!("part_{k}")
}

/// The object page of `fit` fitted to `points` (the cloud, input units), titled `title`:
/// the object's figures and the criterion per part count tried; a table of the parts, each
/// linked to its own page; every part's parameters, named `parts[K].…`; the object from three
/// views with each datum coloured by its distance to the nearest part; each blended part's
/// α(u).
pub fn object_report(fit: &ObjectFit, points: &[Vector3<f64>], title: &str) -> Report {
    let claims = crate::object::nearest_parts(&fit.object().parts, points);
    object_page(fit, points, &claims, title)
}

/// [`object_report`] with each point's nearest part and distance (`claims`,
/// [`crate::object::nearest_parts`]) already known.
fn object_page(
    fit: &ObjectFit,
    points: &[Vector3<f64>],
    claims: &[Option<(usize, f64)>],
    title: &str,
) -> Report {
    let o = &fit.report;
    let parts = fit.object().parts;
    let units = fit.parts[0].report.units.as_deref();
    let unit = units.unwrap_or("input units");
    let mut summary: Vec<(String, String)> = fit
        .parts
        .iter()
        .enumerate()
        .flat_map(|(k, p)| {
            p.report
                .warnings
                .iter()
                .map(move |w| ("warning".to_string(), format!("part {k}: {w}")))
        })
        .collect();
    summary.extend([
        (
            "object".to_string(),
            format!(
                "{} part{}; genus {} of the union's surface",
                o.parts,
                if o.parts == 1 { "" } else { "s" },
                o.genus
            ),
        ),
        (
            "points".into(),
            format!(
                "{} explained (clutter set aside), claimed {}",
                o.points,
                o.part_points
                    .iter()
                    .enumerate()
                    .map(|(k, n)| format!("{n} by part {k}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        ),
        (
            "RMS".into(),
            format!(
                "{:.6} {unit} from a datum to its nearest part ({:.3} % of the bounding-box \
                 diagonal)",
                o.rms, o.rms_pct
            ),
        ),
        (
            "two-sided".into(),
            format!(
                "{:.6} {unit} (the mean of the data-to-union and the union-to-data distances)",
                o.two_sided
            ),
        ),
        (
            "part count".into(),
            format!(
                "the lowest {} of the counts tried (table below)",
                o.selected_by
            ),
        ),
        ("time".into(), format!("{:.3} s", o.seconds)),
    ]);
    for (k, p) in fit.parts.iter().enumerate() {
        summary.push((
            format!("part {k}"),
            format!(
                "{}, genus {}, RMS {:.6} {unit} over the {} data it claims ({}/index.html)",
                p.report.model,
                p.report.genus,
                p.report.rms,
                o.part_points.get(k).copied().unwrap_or(p.report.points),
                part_dir(k)
            ),
        ));
    }
    let mut figures = vec![views_figure(&parts, points, claims)];
    for (k, p) in fit.parts.iter().enumerate() {
        let opts = PlotOptions::DEFAULT.with_title(format!("part {k} ({})", p.report.model));
        if let Some(plot) = super::alpha_plot_of(&p.model, &opts) {
            figures.push(Figure {
                caption: format!("blending function α(u) of part {k}"),
                kind: FigureKind::Svg(plot.to_svg()),
            });
        }
    }
    Report {
        title: title.into(),
        summary,
        parameters: fit
            .parts
            .iter()
            .enumerate()
            .flat_map(|(k, p)| param_rows(p, &format!("parts[{k}].")))
            .collect(),
        tables: vec![parts_table(fit, unit), counts_table(fit, unit)],
        figures,
        notes: vec![
            units_note(units),
            "Each datum is claimed by its nearest part; a part's page shows the part against \
             the data it claims."
                .into(),
            "The part count is chosen as --model auto chooses a family: BIC = m ln(e²/D²) + \
             p ln m, with e the two-sided distance on a scan seen all round (two_sided_bic) \
             and the RMS on one view (bic), m the data, D their bounding-box diagonal, p the \
             parameters of every part plus 6 for the pose of each part after the first."
                .into(),
            "The genus is that of the union's surface: c − P + Σ g_p + Σ k_ij, with c the \
             connected pieces of the union, P the parts, g_p each part's genus and k_ij the \
             pieces of each two parts' overlap (README, \"Objects of several parts\")."
                .into(),
        ],
    }
}

/// The object from three views, the data coloured by their distance to the nearest part.
fn views_figure(
    parts: &[Model],
    points: &[Vector3<f64>],
    claims: &[Option<(usize, f64)>],
) -> Figure {
    let radius = super::point_radius_for(points.len(), VIEW.0, VIEW.1);
    let opts = RenderOptions::DEFAULT
        .with_size(VIEW.0, VIEW.1)
        .and_then(|o| o.with_point_radius_px(radius))
        .expect("valid render options");
    let d = claims
        .iter()
        .map(|c| c.map_or(f64::NAN, |(_, d)| d))
        .collect();
    let views = with_parts_scene(parts, points, d, |scene| {
        Image::tile(&render_views(scene, &opts, 3), 3, 4, [255; 3])
    });
    png(
        format!(
            "the object's parts from three views; data coloured by distance to the nearest \
             part (input units; the colour scale ends at the {:.0}th percentile)",
            COLOR_QUANTILE * 100.0
        ),
        &views,
    )
}

/// The parts: kind, genus, data claimed, RMS and centre, each row linked to the part's page.
fn parts_table(fit: &ObjectFit, unit: &str) -> Table {
    Table {
        title: "Parts (each links to its own report)".into(),
        header: vec![
            "part".into(),
            "model".into(),
            "genus".into(),
            "data claimed".into(),
            format!("RMS ({unit})"),
            format!("centre ({unit})"),
        ],
        rows: fit
            .parts
            .iter()
            .enumerate()
            .map(|(k, p)| TableRow {
                cells: vec![
                    format!("part {k}"),
                    p.report.model.clone(),
                    p.report.genus.to_string(),
                    fit.report
                        .part_points
                        .get(k)
                        .copied()
                        .unwrap_or(p.report.points)
                        .to_string(),
                    format!("{:.6}", p.report.rms),
                    centre_text(p),
                ],
                link: Some(format!("{}/index.html", part_dir(k))),
            })
            .collect(),
    }
}

/// A part's centre, `(x, y, z)` in input units.
fn centre_text(p: &FitResult) -> String {
    let t = p.model.pose.center;
    format!("({:.4}, {:.4}, {:.4})", t[0], t[1], t[2])
}

/// The criterion of each part count tried, the kept one marked.
fn counts_table(fit: &ObjectFit, unit: &str) -> Table {
    let o = &fit.report;
    Table {
        title: format!("Part counts tried (lowest {} kept)", o.selected_by),
        header: vec![
            "parts".into(),
            "parameters (p)".into(),
            format!("RMS ({unit})"),
            format!("two-sided ({unit})"),
            "bic".into(),
            "two_sided_bic".into(),
        ],
        rows: o
            .tried
            .iter()
            .enumerate()
            .map(|(k, t)| TableRow {
                cells: vec![
                    format!("{}{}", t.label(), if k == o.kept { " (kept)" } else { "" }),
                    t.parameters.to_string(),
                    format!("{:.6}", t.rms),
                    format!("{:.6}", t.two_sided),
                    format!("{:.1}", t.bic),
                    format!("{:.1}", t.two_sided_bic),
                ],
                link: None,
            })
            .collect(),
    }
}

/// Writes the object's report: `dir/index.html` ([`object_report`]) and each part's
/// `dir/part_K/index.html` ([`fit_report`] against the data it claims), refusing, before
/// writing any, to replace an existing page unless `overwrite`. Returns the object page's path.
///
/// Errors: those of [`write_report`].
pub fn write_object_report(
    dir: &Path,
    fit: &ObjectFit,
    points: &[Vector3<f64>],
    title: &str,
    overwrite: bool,
) -> Result<PathBuf, ReportError> {
    let check = |d: &Path| super::check_report_dir(d, overwrite).map_err(ReportError::Write);
    check(dir)?;
    for k in 0..fit.parts.len() {
        check(&dir.join(part_dir(k)))?;
    }
    let parts = fit.object().parts;
    let claimed = crate::object::nearest_parts(&parts, points);
    for (k, p) in fit.parts.iter().enumerate() {
        let own: Vec<Vector3<f64>> = points
            .iter()
            .zip(&claimed)
            .filter(|(_, c)| c.is_some_and(|(o, _)| o == k))
            .map(|(z, _)| *z)
            .collect();
        let page = fit_report(p, &own, &format!("{title}: part {k} ({})", p.report.model));
        write_report(&dir.join(part_dir(k)), &page, overwrite)?;
    }
    write_report(dir, &object_page(fit, points, &claimed, title), overwrite)
}
