//! Plots: SVG structure and data recoverable through the documented transform; PNG output.

use blendfit::render::Image;

use blendfit::render::plot::{
    alpha_plot, convergence_plot, histogram_plot, nice_ticks, PlotOptions,
};
use std::f64::consts::FRAC_PI_2;

/// The opening tags `<name class="class" …/>` in `svg`, in document order.
fn tags<'s>(svg: &'s str, name: &str, class: &str) -> Vec<&'s str> {
    let open = format!("<{name} class=\"{class}\"");
    svg.match_indices(&open)
        .map(|(i, _)| &svg[i..i + svg[i..].find('>').unwrap()])
        .collect()
}

fn attr<'s>(tag: &'s str, name: &str) -> &'s str {
    let key = format!(" {name}=\"");
    let i = tag
        .find(&key)
        .unwrap_or_else(|| panic!("no {name} in {tag}"))
        + key.len();
    &tag[i..i + tag[i..].find('"').unwrap()]
}

fn num(tag: &str, name: &str) -> f64 {
    attr(tag, name).parse().unwrap()
}

fn nums(s: &str) -> Vec<f64> {
    s.split_whitespace().map(|x| x.parse().unwrap()).collect()
}

/// α samples, knots, (Greville abscissa, control value) pairs.
type AlphaFixture = (Vec<(f64, f64)>, Vec<f64>, Vec<(f64, f64)>);

/// Clamped quadratic knots on [−π/2, π/2] with a double interior knot, and its Greville
/// abscissae (t_{i+1} + t_{i+2}) / 2 paired with made-up control values.
fn alpha_fixture() -> AlphaFixture {
    let h = FRAC_PI_2;
    let knots = vec![-h, -h, -h, -0.6, 0.3, 0.3, h, h, h];
    let values = [0.0, 0.1, 0.7, 0.9, 1.0, 1.0];
    let controls: Vec<_> = (0..values.len())
        .map(|i| ((knots[i + 1] + knots[i + 2]) / 2.0, values[i]))
        .collect();
    let curve: Vec<_> = (0..=120)
        .map(|k| {
            let u = -h + std::f64::consts::PI * k as f64 / 120.0;
            (u, 0.5 + 0.5 * (1.3 * u).sin().clamp(-1.0, 1.0))
        })
        .collect();
    (curve, knots, controls)
}

#[test]
fn alpha_plot_svg_has_curve_knots_controls_and_recoverable_points() {
    let (curve, knots, controls) = alpha_fixture();
    let svg = alpha_plot(&curve, &knots, &controls, &PlotOptions::DEFAULT).to_svg();
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    let knot_tags = tags(&svg, "polygon", "knot");
    assert_eq!(knot_tags.len(), knots.len());
    assert_eq!(tags(&svg, "circle", "control").len(), controls.len());
    assert!(svg.contains(">u (rad)</text>") && svg.contains(">α(u)</text>"));
    // coincident knots are stacked: the three at +π/2 have three different heights
    let mut ys: Vec<f64> = knot_tags
        .iter()
        .filter(|t| (num(t, "data-u") - FRAC_PI_2).abs() < 1e-12)
        .map(|t| nums(&attr(t, "points").replace(',', " "))[1])
        .collect();
    ys.sort_by(f64::total_cmp);
    ys.dedup();
    assert_eq!(ys.len(), 3);
    // the documented transform maps the polyline's pixel points back onto the samples
    let area = tags(&svg, "rect", "plot-area")[0];
    let (x, y, w, h) = (
        num(area, "x"),
        num(area, "y"),
        num(area, "width"),
        num(area, "height"),
    );
    let (x0, x1) = (num(area, "data-x-min"), num(area, "data-x-max"));
    let (y0, y1) = (num(area, "data-y-min"), num(area, "data-y-max"));
    let line = tags(&svg, "polyline", "alpha-curve");
    assert_eq!(line.len(), 1);
    let pts = nums(&attr(line[0], "points").replace(',', " "));
    assert_eq!(pts.len(), 2 * curve.len());
    for (k, &(u, a)) in curve.iter().enumerate() {
        let du = x0 + (pts[2 * k] - x) / w * (x1 - x0);
        let da = y0 + (y + h - pts[2 * k + 1]) / h * (y1 - y0);
        // 3 decimals of a pixel on a ~540 px wide, ~340 px tall area: < 1e-5 in data units
        assert!(
            (du - u).abs() < 1e-4 && (da - a).abs() < 1e-4,
            "sample {k}: {du} {da}"
        );
    }
    assert_eq!(
        nums(attr(line[0], "data-u")),
        curve.iter().map(|p| p.0).collect::<Vec<_>>()
    );
    assert_eq!(
        nums(attr(line[0], "data-alpha")),
        curve.iter().map(|p| p.1).collect::<Vec<_>>()
    );
    for (t, &(u, a)) in tags(&svg, "circle", "control").iter().zip(&controls) {
        assert_eq!((num(t, "data-u"), num(t, "data-alpha")), (u, a));
    }
}

#[test]
fn alpha_plot_png_matches_size_and_shows_the_curve() {
    let (curve, knots, controls) = alpha_fixture();
    let plot = alpha_plot(
        &curve,
        &knots,
        &controls,
        &PlotOptions::DEFAULT.with_title("blend"),
    );
    let png = plot.to_png();
    assert_eq!(png, plot.to_png(), "deterministic");
    let img = Image::from_png(&png).unwrap();
    assert_eq!((img.width(), img.height()), (640, 400));
    let blue = img
        .data()
        .chunks_exact(3)
        .filter(|p| p[2] > 150 && p[0] < 80)
        .count();
    assert!(blue > 500, "curve pixels: {blue}");
}

#[test]
fn convergence_plot_skips_non_positive_and_marks_stages() {
    let series: Vec<(usize, f64)> = (0..60)
        .map(|i| (i, 10f64.powf(-(i as f64) / 15.0)))
        .collect();
    let mut with_zero = series.clone();
    with_zero.push((60, 0.0));
    let stages = vec![
        (0, "pose".to_string()),
        (2, "shape".into()),
        (30, "blend".into()),
    ];
    let plot = convergence_plot(&with_zero, &stages, &PlotOptions::DEFAULT);
    let svg = plot.to_svg();
    assert_eq!(tags(&svg, "polyline", "stage").len(), 3);
    assert_eq!(tags(&svg, "text", "stage-label").len(), 3);
    let line = tags(&svg, "polyline", "series")[0];
    assert_eq!(nums(attr(line, "data-error")).len(), 60);
    let area = tags(&svg, "rect", "plot-area")[0];
    assert_eq!(attr(area, "data-log-y"), "true");
    // whole decades around 1e-3.93 ..= 1e0, plus the labels' 0.3-decade headroom at the top
    assert_eq!(
        (num(area, "data-y-min"), num(area, "data-y-max")),
        (-4.0, 1.0)
    );
    assert_eq!(Image::from_png(&plot.to_png()).unwrap().width(), 640);
}

#[test]
fn histogram_counts_every_finite_value_once() {
    let values: Vec<f64> = (0..1000)
        .map(|i| ((i * 37) % 101) as f64 / 100.0 - 0.5)
        .collect();
    let mut v = values.clone();
    v.push(f64::NAN);
    let svg = histogram_plot(&v, 20, "distance (m)", &PlotOptions::DEFAULT).to_svg();
    let bars = tags(&svg, "rect", "bar");
    assert_eq!(bars.len(), 20);
    let total: f64 = bars.iter().map(|b| num(b, "data-count")).sum();
    assert_eq!(total, 1000.0);
    assert!(svg.contains(">distance (m)</text>"));
    assert_eq!(nice_ticks(0.0, 1.0, 6), vec![0.0, 0.2, 0.4, 0.6, 0.8, 1.0]);
}

#[test]
fn example_plots() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("render");
    std::fs::create_dir_all(&dir).unwrap();
    let (curve, knots, controls) = alpha_fixture();
    let p = alpha_plot(
        &curve,
        &knots,
        &controls,
        &PlotOptions::DEFAULT.with_title("α(u) blend"),
    );
    std::fs::write(dir.join("alpha.png"), p.to_png()).unwrap();
    std::fs::write(dir.join("alpha.svg"), p.to_svg()).unwrap();
    let series: Vec<(usize, f64)> = (0..80)
        .map(|i| {
            (
                i,
                0.3 * 10f64.powf(-(i as f64) / 25.0) * (1.0 + 0.2 * (i as f64).sin()),
            )
        })
        .collect();
    let stages = vec![
        (0, "pose".to_string()),
        (12, "shape".into()),
        (40, "blend".into()),
    ];
    let p = convergence_plot(&series, &stages, &PlotOptions::DEFAULT);
    std::fs::write(dir.join("convergence.png"), p.to_png()).unwrap();
    let vals: Vec<f64> = (0..2000)
        .map(|i| ((i as f64 * 0.618).fract() - 0.5) * ((i as f64 * 0.382).fract()))
        .collect();
    let p = histogram_plot(&vals, 30, "residual (m)", &PlotOptions::DEFAULT);
    std::fs::write(dir.join("histogram.png"), p.to_png()).unwrap();
}
