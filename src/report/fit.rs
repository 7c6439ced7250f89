//! The report of one fit, built from a [`FitResult`] and its data: the sequence of the paper's
//! Figs. 7–9 (the initial model, at each stage's end, at a genus change's
//! pinch and once the hole has opened, the final fit from three views), α(u) beside each
//! stage's model and on its own for the final fit, the convergence plot with the stages
//! marked, the residual histogram, and the summary, parameter and stage tables with units.

use nalgebra::Vector3;

use super::{Figure, FigureKind, ParamRow, Report, Table, TableRow};
use crate::blend::{BlendFunction, Shape};
use crate::fit::{FitResult, TraceRecord};
use crate::mesh::NodeGrid;
use crate::model::{Genus, Model};
use crate::render::plot::{alpha_plot, convergence_plot, histogram_plot, Plot, PlotOptions};
use crate::render::raster::{render_camera, scene_camera};
use crate::render::{render_views, Image, RenderOptions, Scene};

/// Width and height of one frame of the sequence (pixels).
const FRAME: (u32, u32) = (360, 300);
/// Height of the α(u) panel under a frame (pixels).
const ALPHA_H: u32 = 220;
/// Mesh resolution of the rendered models.
const MESH: usize = crate::mesh::PICTURE_RESOLUTION;
/// Quantile of the distances at which the colour scale saturates.
pub(super) const COLOR_QUANTILE: f64 = 0.95;

/// The name of the report's length unit: the input's (`units`) when known, else "input units".
fn length_unit(result: &FitResult) -> &str {
    result.report.units.as_deref().unwrap_or("input units")
}

/// The unit text shown for a layout unit (`length` is the input's own length unit).
fn unit_text(unit: &str) -> String {
    match unit {
        "length" => "input length unit".into(),
        "1" => "1 (dimensionless)".into(),
        u => u.into(),
    }
}

/// Indices into `trace` of the last record of each stage, in order.
pub fn stage_ends(trace: &[TraceRecord]) -> Vec<usize> {
    (0..trace.len())
        .filter(|&i| trace.get(i + 1).is_none_or(|n| n.stage != trace[i].stage))
        .collect()
}

/// Indices into `trace` of the frames that show a genus change: for each record whose genus
/// differs from the one before, `(switch, opened)`: the switch itself (the pinched state, which
/// the refold leaves unchanged) and the first later record of the same genus run whose hole
/// has opened (a hole half-width above 5 % of the outer size, i.e. `max(a4, a5) > 1.105`;
/// for a switch to genus 0, or when the hole never opens that far, the run's last record).
pub fn genus_frames(trace: &[TraceRecord]) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    for k in 1..trace.len() {
        if trace[k].genus == trace[k - 1].genus {
            continue;
        }
        let g = trace[k].genus;
        let run_end = (k..trace.len())
            .take_while(|&j| trace[j].genus == g)
            .last()
            .unwrap_or(k);
        let opened = (k + 1..=run_end)
            .find(|&j| g == 1 && trace[j].holes.is_some_and(|h| h[0].max(h[1]) > 1.105))
            .unwrap_or(run_end);
        out.push((k, opened));
    }
    out
}

/// Closest-point distance of every point to the surface of `model` (input units).
pub fn point_distances(model: &Model, points: &[Vector3<f64>]) -> Vec<f64> {
    crate::fit::surface_distances(model, points)
}

/// Distance of every point to the nearest of `parts` (input units; NaN where no part gives a
/// finite one): [`crate::object::nearest_parts`]; for one part, its [`point_distances`].
pub fn point_distances_to_parts(parts: &[Model], points: &[Vector3<f64>]) -> Vec<f64> {
    crate::object::nearest_parts(parts, points)
        .into_iter()
        .map(|n| n.map_or(f64::NAN, |(_, d)| d))
        .collect()
}

/// The α(u) plot of a blended model (201 samples, knots and control values marked), or `None`
/// for a single primitive.
pub fn alpha_plot_of(model: &Model, opts: &PlotOptions) -> Option<Plot> {
    let Shape::Blend { alpha, .. } = &model.shape else {
        return None;
    };
    let curve: Vec<(f64, f64)> = (0..=200)
        .map(|k| {
            let u = -std::f64::consts::FRAC_PI_2 + std::f64::consts::PI * k as f64 / 200.0;
            (u, alpha.value(u))
        })
        .collect();
    match alpha {
        BlendFunction::Spline(alpha) => {
            let controls: Vec<(f64, f64)> = alpha
                .greville()
                .into_iter()
                .zip(alpha.controls().iter().copied())
                .collect();
            Some(alpha_plot(&curve, alpha.knots(), &controls, opts))
        }
        // The location u0 and the 10–90 % width marked where a spline's knots are.
        BlendFunction::Transition(t) => {
            let (lo, hi) = t.span_10_90();
            let marks: Vec<f64> = [lo, t.u0, hi]
                .into_iter()
                .filter(|u| u.abs() <= std::f64::consts::FRAC_PI_2)
                .collect();
            Some(alpha_plot(&curve, &marks, &[], opts))
        }
    }
}

/// The `q`-quantile of the finite values (0 when there are none).
fn quantile(v: &[f64], q: f64) -> f64 {
    let mut s: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
    if s.is_empty() {
        return 0.0;
    }
    s.sort_by(f64::total_cmp);
    s[((s.len() - 1) as f64 * q).round() as usize]
}

/// A splat radius that keeps `n` points on a `w × h` image from covering the model: about a
/// fifth of the mean spacing of `n` points spread over the image, within 0.8 ..= 3 px.
pub fn point_radius_for(n: usize, w: u32, h: u32) -> f64 {
    (0.22 * w.min(h) as f64 / (n.max(1) as f64).sqrt()).clamp(0.8, 3.0)
}

/// The scene of `model` (mesh at [`MESH`]²) with `points` coloured by their distance, the
/// colour scale from 0 to the distances' 95th percentile.
fn with_scene<T>(model: &Model, points: &[Vector3<f64>], f: impl FnOnce(&Scene) -> T) -> T {
    let d = if points.is_empty() {
        Vec::new()
    } else {
        point_distances(model, points)
    };
    with_parts_scene(std::slice::from_ref(model), points, d, f)
}

/// The scene of an object's parts (meshes at [`MESH`]², drawn together) with `points`
/// coloured by their distances `d` (input units; to the nearest part), as [`with_scene`].
pub(super) fn with_parts_scene<T>(
    parts: &[Model],
    points: &[Vector3<f64>],
    d: Vec<f64>,
    f: impl FnOnce(&Scene) -> T,
) -> T {
    let meshes = crate::object::part_meshes(parts, MESH, MESH).expect("valid grid");
    let (mesh, _) = crate::object::joined(&meshes);
    let mut scene = Scene::with_mesh(&mesh);
    if !points.is_empty() {
        let hi = quantile(&d, COLOR_QUANTILE);
        scene.points = points.to_vec();
        scene.value_range = Some((0.0, if hi > 0.0 { hi } else { 1.0 }));
        scene.point_values = Some(d);
        scene.value_label = Some("distance (input units)".into());
    }
    f(&scene)
}

/// Everything the pictures of one sequence share: the options and the bounding sphere of the
/// data and the final model (grown by 10 %), so that every frame has the same scale and framing
/// and the final model is never cut off (a model fitted to a partial scan can reach far past
/// the data).
struct Painter<'a> {
    points: &'a [Vector3<f64>],
    opts: RenderOptions,
    sphere: (Vector3<f64>, f64),
    alpha_h: u32,
}

impl<'a> Painter<'a> {
    fn new(
        points: &'a [Vector3<f64>],
        last: &Model,
        size: (u32, u32),
        alpha_h: u32,
    ) -> Painter<'a> {
        let radius = point_radius_for(points.len(), size.0, size.1);
        let opts = RenderOptions::DEFAULT
            .with_size(size.0, size.1)
            .and_then(|o| o.with_point_radius_px(radius))
            .expect("valid render options");
        let mesh = NodeGrid::new(MESH, MESH, last.genus)
            .expect("valid grid")
            .to_trimesh(last);
        let (c, r) = crate::render::camera::bounding_sphere(points.iter().chain(&mesh.vertices));
        Painter {
            points,
            opts,
            sphere: (c, r * 1.1),
            alpha_h,
        }
    }

    /// One frame: `model` with the points, from the default oblique view, captioned `label`
    /// (if any) in its top-left corner, with α(u) beneath (blended models).
    fn frame(&self, model: &Model, label: Option<&str>) -> Image {
        let mut img = with_scene(model, self.points, |scene| {
            let (c, r) = self.sphere;
            let cam = scene_camera(scene, &self.opts, c, r, self.opts.view_dir);
            render_camera(scene, &self.opts, &cam)
        });
        if let Some(l) = label {
            crate::render::overlay::caption(&mut img, l, self.opts.background);
        }
        let popts = PlotOptions::DEFAULT
            .with_size(self.opts.width.max(200), self.alpha_h.max(150))
            .expect("valid plot size");
        match alpha_plot_of(model, &popts) {
            Some(p) => Image::stack(&[img, p.to_image()], 2, [255; 3]),
            None => img,
        }
    }
}

/// The paper's Figs. 7–9 as one image: the initial model, at each stage's
/// end and at a genus change's pinch and opened hole (see [`genus_frames`]), side by side,
/// each `size` pixels with the data coloured by distance, its stage name written in the corner
/// and, for blends, α(u) beneath. `template` gives the model family (e.g. the saved fit);
/// the records give the parameters. Empty trace: a 1×1 image.
pub fn sequence_image(
    template: &Model,
    trace: &[TraceRecord],
    points: &[Vector3<f64>],
    size: (u32, u32),
) -> Image {
    let painter = Painter::new(points, template, size, size.1 * 3 / 4);
    let frames: Vec<Image> = sequence(trace)
        .into_iter()
        .map(|(i, short, _)| painter.frame(&model_from_record(template, &trace[i]), Some(&short)))
        .collect();
    Image::tile(&frames, frames.len().max(1), 4, [255; 3])
}

/// The frames of the sequence: `(trace index, short label, caption)` in trace order, captions
/// of frames that show the same record merged.
fn sequence(trace: &[TraceRecord]) -> Vec<(usize, String, String)> {
    let mut frames: Vec<(usize, String, String)> = Vec::new();
    if let Some(t) = trace.first() {
        let (label, caption) = if t.stage == "initial" {
            (
                "initial".to_string(),
                format!("the initial model (before any step), RMS {:.4}", t.rms),
            )
        } else {
            (
                "iteration 1".to_string(),
                format!(
                    "after the first iteration (stage '{}'), RMS {:.4}",
                    t.stage, t.rms
                ),
            )
        };
        frames.push((0, label, caption));
    }
    for i in stage_ends(trace)
        .into_iter()
        .filter(|&i| trace[i].stage != "initial")
    {
        let t = &trace[i];
        frames.push((
            i,
            t.stage.clone(),
            format!(
                "end of stage '{}' (iteration {}, genus {}, RMS {:.4})",
                t.stage, t.iteration, t.genus, t.rms
            ),
        ));
    }
    for (switch, opened) in genus_frames(trace) {
        let (a, b) = (&trace[switch - 1], &trace[switch]);
        frames.push((
            switch,
            "pinch".into(),
            format!(
                "genus change {} → {} at iteration {} (stage '{}'): the pinch, where the \
                 surface is the same in both genera",
                a.genus, b.genus, b.iteration, b.stage
            ),
        ));
        let o = &trace[opened];
        let holes = o.holes.map_or(String::new(), |h| {
            format!(", hole sizes a4 = {:.3}, a5 = {:.3}", h[0], h[1])
        });
        let (short, what) = if b.genus == 1 {
            ("hole open", "the hole opens")
        } else {
            ("closed", "after the hole closed")
        };
        frames.push((
            opened,
            short.into(),
            format!("{what} (iteration {}{holes})", o.iteration),
        ));
    }
    frames.sort_by_key(|f| f.0);
    let mut merged: Vec<(usize, String, String)> = Vec::new();
    for (i, short, cap) in frames {
        match merged.last_mut() {
            Some((j, s, c)) if *j == i => {
                s.push_str(", ");
                s.push_str(&short);
                c.push_str("; ");
                c.push_str(&cap);
            }
            _ => merged.push((i, short, cap)),
        }
    }
    merged
}

/// `template` with the record's parameters and genus (unchanged when the parameter count
/// differs, which a trace of a fit of the template's family never has).
pub fn model_from_record(template: &Model, t: &TraceRecord) -> Model {
    let mut m = template.clone();
    if m.params().len() == t.params.len() {
        m.set_params(&t.params);
        m.genus = Genus::try_from(t.genus).unwrap_or(m.genus);
    }
    m
}

/// Rebuilds the model of a trace record: `result.model` with the record's parameters and genus
/// (unchanged when the parameter count differs, which a well-formed trace never has).
pub fn model_at(result: &FitResult, t: &TraceRecord) -> Model {
    model_from_record(&result.model, t)
}

pub(super) fn png(caption: String, img: &Image) -> Figure {
    Figure {
        caption,
        kind: FigureKind::Png(img.to_png()),
    }
}

/// The report of `result` fitted to `points` (the cloud, in input units), titled `title`.
///
/// Figures, in order: the frames of the sequence (the initial model; the end of each
/// stage, captioned `end of stage '…'`; for each genus change the pinch and the opened hole),
/// each the model with the data coloured by distance and, for a blend, its α(u) beneath; the
/// final fit from three views; α(u) of the final model; RMS against iteration with the stage
/// starts and genus changes marked; the histogram of point-to-surface distances.
pub fn fit_report(result: &FitResult, points: &[Vector3<f64>], title: &str) -> Report {
    let trace = &result.trace;
    let rep = &result.report;
    let painter = Painter::new(points, &result.model, FRAME, ALPHA_H);
    let opts = painter.opts.clone();
    let mut figures = Vec::new();
    for (i, _, mut cap) in sequence(trace) {
        let t = &trace[i];
        if cap.starts_with("end of stage") {
            if let Some(s) = rep
                .stages
                .iter()
                .find(|s| s.name == t.stage && s.candidate == rep.model)
            {
                cap = cap.replace(
                    &format!("RMS {:.4})", t.rms),
                    &format!("RMS {:.4} over {} data)", t.rms, s.points),
                );
            }
        }
        figures.push(png(cap, &painter.frame(&model_at(result, t), None)));
    }
    let views = with_scene(&result.model, points, |scene| {
        Image::tile(&render_views(scene, &opts, 3), 3, 4, [255; 3])
    });
    figures.push(png(
        format!(
            "final fit from three views; data coloured by distance to the surface (input units; \
             the colour scale ends at the {:.0}th percentile)",
            COLOR_QUANTILE * 100.0
        ),
        &views,
    ));
    if let Some(p) = alpha_plot_of(&result.model, &PlotOptions::DEFAULT) {
        figures.push(Figure {
            caption: "blending function α(u) of the final model: curve, knots (triangles) and \
                      control values at their Greville abscissae (dots)"
                .into(),
            kind: FigureKind::Svg(p.to_svg()),
        });
    }
    figures.push(Figure {
        caption: "RMS distance (input units) of the data in use against iteration; dashed lines \
                  mark where each stage (and any genus change) starts; the coarse stages use a \
                  subset, 'final' all data"
            .into(),
        kind: FigureKind::Svg(convergence(trace).to_svg()),
    });
    let d = point_distances(&result.model, points);
    figures.push(Figure {
        caption: "histogram of point-to-surface distances of the final fit (input units)".into(),
        kind: FigureKind::Svg(
            histogram_plot(&d, 40, "distance (input units)", &PlotOptions::DEFAULT).to_svg(),
        ),
    });
    Report {
        title: title.into(),
        summary: summary(result),
        parameters: param_rows(result, ""),
        tables: tables(result),
        figures,
        notes: vec![
            units_note(result.report.units.as_deref()),
            "MSE is 100 · mean(r²) / S², S² the mean squared distance of the data from their \
             centroid."
                .into(),
            UNDETERMINED_NOTE.into(),
            STAGE_RMS_NOTE.into(),
            "Euler angles are intrinsic Z-Y-X (yaw about z, then pitch about the new y, then \
             roll about the newest x), in degrees: R = Rz · Ry · Rx, x = centre + R p."
                .into(),
        ],
    }
}

/// The parameter rows of `result`, each name after `prefix` (e.g. `parts[1].`).
pub(super) fn param_rows(result: &FitResult, prefix: &str) -> Vec<ParamRow> {
    result
        .report
        .parameters
        .iter()
        .map(|p| ParamRow {
            name: format!("{prefix}{}", p.name),
            value: p.value,
            std_error: p.std_error,
            unit: unit_text(&p.unit),
            undetermined: p.determination.is_undetermined(),
        })
        .collect()
}

/// The note on units: lengths in `units` (the input's, when known), angles in radians.
pub(super) fn units_note(units: Option<&str>) -> String {
    match units {
        Some(u) => format!(
            "Lengths are in {u} (the unit the input's header or --units names), written \
             \"input units\" in the figures; angles in radians; shape exponents, blend values \
             and rotation quaternion components are dimensionless."
        ),
        None => "Lengths are in the input's own unit (the point cloud's coordinates); angles in \
                 radians; shape exponents, blend values and rotation quaternion components are \
                 dimensionless."
            .into(),
    }
}

fn convergence(trace: &[TraceRecord]) -> Plot {
    let series: Vec<(usize, f64)> = trace
        .iter()
        .map(|t| (t.iteration, t.rms.max(1e-300)))
        .collect();
    let mut marks: Vec<(usize, String)> = Vec::new();
    for (k, t) in trace.iter().enumerate() {
        if k == 0 || trace[k - 1].stage != t.stage {
            marks.push((t.iteration.saturating_sub(1), t.stage.clone()));
        }
        if k > 0 && trace[k - 1].genus != t.genus {
            marks.push((t.iteration, format!("genus {}", t.genus)));
        }
    }
    let opts = PlotOptions::DEFAULT.with_axis_labels(None, Some("RMS (input units)"));
    convergence_plot(&series, &marks, &opts)
}

/// Why a parameter reads "undetermined" (the rule of [`crate::fit::determined`]).
pub const UNDETERMINED_NOTE: &str = "A parameter reads \"undetermined\" when the data do not \
    fix it: it sits on a bound of its allowed range (the constraint holds it there), or value ± \
    standard error is wider than that range (for a size: reaches 0).";

/// Why the stage table's last RMS can differ from the summary's (README, "Reading the results").
pub const STAGE_RMS_NOTE: &str = "A stage's RMS is over the data that stage used (a subset in \
    the coarse stages) at the matches of its last step; the summary RMS is over all points, at \
    their exact closest points on the final model. With --model auto the stages of every \
    candidate are listed (their iterations add up to the total) and the last row may be \
    another candidate's than the one kept.";

/// The summary's rows of the model in words ([`crate::fit::summary::describe`]).
fn model_rows(result: &FitResult) -> Vec<(String, String)> {
    let lines = crate::fit::summary::describe(&result.report.summary, length_unit(result));
    let n = result.report.summary.parts.len();
    lines
        .into_iter()
        .enumerate()
        .map(|(i, l)| {
            let key = if i < n {
                "part"
            } else if l.starts_with("axis") {
                "axis, rotation"
            } else {
                "transition"
            };
            (key.to_string(), l)
        })
        .collect()
}

fn summary(result: &FitResult) -> Vec<(String, String)> {
    let rep = &result.report;
    let mut genus = rep.genus.to_string();
    for e in &rep.genus_events {
        genus += &format!(
            "; changed to {} at iteration {} ({})",
            e.genus, e.iteration, e.stage
        );
    }
    let warnings = rep.warnings.iter().map(|w| ("warning".into(), w.clone()));
    warnings
        .chain([("model".into(), rep.model.clone()), ("genus".into(), genus)])
        .chain(model_rows(result))
        .chain([
            (
                "points".into(),
                format!(
                    "{} ({} dropped, {} outliers)",
                    rep.points, rep.dropped, rep.outliers
                ),
            ),
            (
                "RMS".into(),
                format!(
                    "{:.6} {} ({:.3} % of the bounding-box diagonal)",
                    rep.rms,
                    length_unit(result),
                    rep.rms_pct
                ),
            ),
            ("MSE".into(), format!("{:.4} %", rep.mse_pct)),
            (
                "surface".into(),
                format!(
                    "{:.1} % unsupported (no datum near it), {:.1} % folded, largest excursion \
                     {:.6} {} from the data",
                    rep.unsupported_area_pct,
                    rep.folded_area_pct,
                    rep.max_excursion,
                    length_unit(result)
                ),
            ),
            (
                "parameters (p)".into(),
                format!("{} (the paper's # Parm)", rep.shape_parameters),
            ),
            (
                "iterations".into(),
                format!("{} (the stage table's sum)", rep.iterations),
            ),
            ("time".into(), format!("{:.3} s", rep.seconds)),
            (
                "solver, stop".into(),
                format!("{}, {:?}", rep.solver, rep.stop_reason),
            ),
        ])
        .collect()
}

fn tables(result: &FitResult) -> Vec<Table> {
    let rep = &result.report;
    let row = |cells: Vec<String>| TableRow { cells, link: None };
    let mut out = vec![Table {
        title: if rep.candidates.is_empty() {
            "Stages".into()
        } else {
            format!(
                "Stages of every candidate, in the order they ran ({} iterations in all)",
                rep.iterations
            )
        },
        header: vec![
            "candidate".into(),
            "stage".into(),
            "iterations".into(),
            "data used".into(),
            "RMS at the end (input units)".into(),
        ],
        rows: rep
            .stages
            .iter()
            .map(|s| {
                let kept = if s.candidate == rep.model && !rep.candidates.is_empty() {
                    " (kept)"
                } else {
                    ""
                };
                row(vec![
                    format!("{}{kept}", s.candidate),
                    s.name.clone(),
                    s.iterations.to_string(),
                    s.points.to_string(),
                    format!("{:.6}", s.rms),
                ])
            })
            .collect(),
    }];
    if !rep.genus_events.is_empty() {
        out.push(Table {
            title: "Genus changes".into(),
            header: vec![
                "iteration".into(),
                "stage".into(),
                "new genus".into(),
                "trigger".into(),
                "refold jump (fraction of model size)".into(),
            ],
            rows: rep
                .genus_events
                .iter()
                .map(|e| {
                    row(vec![
                        e.iteration.to_string(),
                        e.stage.clone(),
                        e.genus.to_string(),
                        e.trigger.clone(),
                        format!("{:.2e}", e.refold_jump),
                    ])
                })
                .collect(),
        });
    }
    if !rep.candidates.is_empty() {
        out.push(Table {
            title: format!(
                "Candidates (--model auto, lowest {} kept)",
                rep.selected_by.as_deref().unwrap_or("bic")
            ),
            header: vec![
                "model".into(),
                "genus".into(),
                "RMS (input units)".into(),
                "two-sided (input units)".into(),
                "parameters (p)".into(),
                "bic".into(),
                "two_sided_bic".into(),
            ],
            rows: rep
                .candidates
                .iter()
                .map(|c| {
                    row(vec![
                        c.model.clone(),
                        c.genus.to_string(),
                        format!("{:.6}", c.rms),
                        format!("{:.6}", c.two_sided),
                        c.parameters.to_string(),
                        format!("{:.1}", c.bic),
                        format!("{:.1}", c.two_sided_bic),
                    ])
                })
                .collect(),
        });
    }
    out
}
