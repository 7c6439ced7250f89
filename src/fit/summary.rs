//! The report's `summary`: a fitted model in words a person reads without the paper — each
//! part's kind, its dimensions, the model's axis and rotation, and where one part of a blend
//! turns into the other. Pure functions of a [`Model`] (input units in, input units out).
//!
//! # The kinds and their thresholds
//!
//! A superellipsoid's exponent ε shapes a curve `|x/a|^(2/ε) + |y/a|^(2/ε) = 1`: ε1 the profile
//! along the part's z-axis, ε2 the cross-section. The curve is compared with the ideal square
//! (ε → 0), circle (ε = 1) and diamond (ε = 2) where they differ most, on the diagonal: the
//! curve's radius there is `r(ε) = √2 · 2^(−ε/2)` (semi-axis 1), the square's is √2, the
//! circle's 1, the diamond's 1/√2. An exponent counts as square, round or diamond when that
//! radius is within [`KIND_TOL`] of the ideal's, as a fraction of the semi-axis:
//! * square: `√2 − r(ε) ≤ TOL·√2`, i.e. `ε ≤ −2 log₂(1 − TOL)` (0.304 for TOL = 0.1);
//! * round: `|r(ε) − 1| ≤ TOL`, i.e. `1 − 2 log₂(1 + TOL) ≤ ε ≤ 1 − 2 log₂(1 − TOL)`
//!   (0.725 ..= 1.304);
//! * diamond: `r(ε) − 1/√2 ≤ TOL`, i.e. `ε ≥ −2 log₂(1/2 + TOL/√2)` (1.619).
//!
//! Then (profile ε1, cross-section ε2): square and square is box-like, square and round
//! cylinder-like, round and round ellipsoid-like (sphere-like when the sizes differ by at most
//! TOL of the largest), either diamond diamond-like, anything else "rounded". A diamond
//! cross-section of equal semi-axes is a square turned 45° ([`turned_square`]) and counts as a
//! square. A supertoroid is a
//! ring (genus 1, with its hole's diameters) or a ring with its hole closed (genus 0). A part is
//! tapered when a taper factor changes its width at an end by more than TOL, bent when the
//! bend moves its axis sideways by more than TOL of its half-width a1.

use crate::blend::Shape;
use crate::deform::Deformation;
use crate::math::{Mat3, Vec3};
use crate::model::{Genus, Model};
use crate::primitive::{Primitive, Uv};
use serde::{Deserialize, Serialize};
use std::f64::consts::{FRAC_PI_2, PI};

/// How close (a fraction of the size) a part must be to an ideal shape to be called after it:
/// a tenth, the rule of thumb that a box whose corners are cut back by less still reads as a
/// box (docs/decisions.md, "Summary").
pub const KIND_TOL: f64 = 0.1;

/// Samples along u of the α(u) scan for its ½-crossings; a crossing pair closer than
/// π/`ALPHA_SCAN` apart can be missed (a bump of α narrower than a 512th of its domain).
pub const ALPHA_SCAN: usize = 512;

/// The kind of one part, in words.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PartKind {
    /// Flat ends and a square cross-section (ε1 and ε2 square).
    BoxLike,
    /// Flat ends and a round cross-section.
    CylinderLike,
    /// Round profile and cross-section.
    #[default]
    EllipsoidLike,
    /// Ellipsoid-like with all three sizes within [`KIND_TOL`] of the largest.
    SphereLike,
    /// A pointed profile (a double cone) or a diamond cross-section.
    DiamondLike,
    /// Between these (the exponents say which way it leans).
    Rounded,
    /// A supertoroid with an open hole (genus 1).
    Ring,
    /// A supertoroid with its hole closed (genus 0): an apple-like shape pinched at its poles.
    ClosedRing,
}

impl PartKind {
    /// The kind in words (`box-like`, …).
    pub fn words(self) -> &'static str {
        match self {
            PartKind::BoxLike => "box-like",
            PartKind::CylinderLike => "cylinder-like",
            PartKind::EllipsoidLike => "ellipsoid-like",
            PartKind::SphereLike => "sphere-like",
            PartKind::DiamondLike => "diamond-like",
            PartKind::Rounded => "rounded",
            PartKind::Ring => "ring",
            PartKind::ClosedRing => "ring with its hole closed",
        }
    }
}

/// What a squareness exponent makes of a curve (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Curve {
    /// Within [`KIND_TOL`] of a square.
    Square,
    /// Within [`KIND_TOL`] of a circle.
    Round,
    /// Within [`KIND_TOL`] of a diamond.
    Diamond,
    /// None of these.
    Between,
}

/// The curve of exponent `eps` (> 0) by the rule of the module docs.
pub fn curve(eps: f64) -> Curve {
    let t = KIND_TOL;
    if eps <= -2.0 * (1.0 - t).log2() {
        Curve::Square
    } else if (1.0 - 2.0 * (1.0 + t).log2()..=1.0 - 2.0 * (1.0 - t).log2()).contains(&eps) {
        Curve::Round
    } else if eps >= -2.0 * (0.5 + t / 2f64.sqrt()).log2() {
        Curve::Diamond
    } else {
        Curve::Between
    }
}

/// One part (component) of the model.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct PartSummary {
    /// `s1` or `s2` (the parameter names' prefix).
    pub part: String,
    /// Its kind.
    pub kind: PartKind,
    /// Full extents along the model's own x, y, z axes (input units), with its tapering and
    /// bending, as if the part were alone.
    pub dimensions: [f64; 3],
    /// A ring's hole diameters along x and y, `2 a1 (a4−1)/(a4+1)`, `2 a2 (a5−1)/(a5+1)`
    /// (input units); absent for other kinds.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hole_diameters: Option<[f64; 2]>,
    /// A superellipsoid whose cross-section is a diamond of equal semi-axes (ε2 diamond,
    /// a1 and a2 within [`KIND_TOL`] of the larger): a square turned 45° about the axis, of
    /// side `√2 · a1`; its kind reads it as the square. The fitter lands there as readily as
    /// on ε2 → 0: both describe a box.
    #[serde(default)]
    pub section_turned: bool,
    /// A taper factor above [`KIND_TOL`] in size.
    pub tapered: bool,
    /// The bend moves the axis sideways by more than [`KIND_TOL`] of the half-width a1.
    pub bent: bool,
}

/// Where a blend turns from one part into the other: α(u) = ½.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Transition {
    /// The material coordinate u (rad) where α crosses ½.
    pub u: f64,
    /// Signed distance along the axis from the model's centre to the surface there (input
    /// units): the body z of the surface at (u, v = 0).
    pub at: f64,
    /// The part that holds above `at` (towards +axis): `s1` or `s2`.
    pub above: String,
    /// The part that holds below.
    pub below: String,
    /// Axial length over which α goes from 10 % to 90 % around this crossing (input units):
    /// `|z(u_90) − z(u_10)|`, with `u_10` and `u_90` the nearest u on either side where α
    /// reaches those levels ([`level_span`]; an end of the axis where it never does).
    #[serde(default)]
    pub width: f64,
}

/// The report's summary of a model.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Summary {
    /// The parts: `s1`, and `s2` in a blend.
    pub parts: Vec<PartSummary>,
    /// Full extents of the whole surface along the model's own x, y, z axes (input units).
    pub dimensions: [f64; 3],
    /// The model's z-axis (its blending axis, u from pole to pole) in the input frame, a unit
    /// vector: the third column of `rotation_matrix`.
    pub axis: [f64; 3],
    /// The rotation R from the model's frame to the input's, `x = c + R p`, by rows.
    pub rotation_matrix: [[f64; 3]; 3],
    /// The rotation as intrinsic Z-Y′-X″ Euler angles in degrees, `[z, y, x]` (yaw, pitch,
    /// roll): `R = Rz(z) · Ry(y) · Rx(x)`; y in [−90, 90], z and x in (−180, 180].
    pub euler_zyx_deg: [f64; 3],
    /// Where one part turns into the other, in order of u (blends; empty when α stays on
    /// one side of ½).
    pub transitions: Vec<Transition>,
}

/// The summary of `model` (input units).
pub fn summarize(model: &Model) -> Summary {
    let r = model.pose.rotation_matrix();
    let mut parts = Vec::new();
    let mut transitions = Vec::new();
    let t = model.deformation.as_ref();
    match &model.shape {
        Shape::Single { s1 } => parts.push(part("s1", s1, t, model.genus)),
        Shape::Blend { s1, s2, alpha } => {
            parts.push(part("s1", s1, t, model.genus));
            parts.push(part("s2", s2, t, model.genus));
            let a = |u: f64| alpha.value(u);
            transitions = half_crossings(&a)
                .into_iter()
                .map(|u| transition(model, &a, u))
                .collect();
        }
    }
    Summary {
        parts,
        dimensions: extents(|uv| model.body_position(uv)),
        axis: r.column(2).into_owned().into(),
        rotation_matrix: [0, 1, 2].map(|i| [0, 1, 2].map(|j| r[(i, j)])),
        euler_zyx_deg: euler_zyx(&r).map(f64::to_degrees),
        transitions,
    }
}

/// The summary of one part `name` of a model of genus `genus` under the deformation `t`.
fn part(name: &str, p: &Primitive, t: Option<&Deformation>, genus: Genus) -> PartSummary {
    let mut section_turned = false;
    let (kind, hole_diameters) = match p {
        Primitive::Superellipsoid(s) => {
            section_turned = turned_square(s.eps2, s.a1, s.a2);
            (se_kind(s.eps1, s.eps2, [s.a1, s.a2, s.a3]), None)
        }
        Primitive::Supertoroid(s) if genus == Genus::One => {
            let (hx, hy) = s.hole_half_widths();
            (PartKind::Ring, Some([2.0 * hx, 2.0 * hy]))
        }
        Primitive::Supertoroid(_) => (PartKind::ClosedRing, None),
    };
    let a1 = p.params()[0];
    let d = t.copied().unwrap_or(Deformation::IDENTITY);
    PartSummary {
        part: name.into(),
        kind,
        dimensions: extents(|uv| {
            let e = p.position(uv);
            t.map_or(e, |t| t.apply(&e, p.a3()))
        }),
        hole_diameters,
        section_turned,
        tapered: d.taper_x.abs().max(d.taper_y.abs()) > KIND_TOL,
        bent: bend_sweep(&d) > KIND_TOL * a1,
    }
}

/// Whether a cross-section of exponent `eps2` and semi-axes `a1`, `a2` is a square turned 45°:
/// a diamond of semi-axes within [`KIND_TOL`] of the larger.
pub fn turned_square(eps2: f64, a1: f64, a2: f64) -> bool {
    curve(eps2) == Curve::Diamond && (a1 - a2).abs() <= KIND_TOL * a1.max(a2)
}

/// The kind of a superellipsoid of exponents ε1 (profile), ε2 (cross-section) and semi-axes `a`
/// (a cross-section that is a turned square, [`turned_square`], counts as square).
pub fn se_kind(eps1: f64, eps2: f64, a: [f64; 3]) -> PartKind {
    let section = if turned_square(eps2, a[0], a[1]) {
        Curve::Square
    } else {
        curve(eps2)
    };
    match (curve(eps1), section) {
        (Curve::Diamond, _) | (_, Curve::Diamond) => PartKind::DiamondLike,
        (Curve::Square, Curve::Square) => PartKind::BoxLike,
        (Curve::Square, Curve::Round) => PartKind::CylinderLike,
        (Curve::Round, Curve::Round) => {
            let hi = a.iter().copied().fold(0.0, f64::max);
            let lo = a.iter().copied().fold(f64::INFINITY, f64::min);
            if hi - lo <= KIND_TOL * hi {
                PartKind::SphereLike
            } else {
                PartKind::EllipsoidLike
            }
        }
        _ => PartKind::Rounded,
    }
}

/// How far the bend moves the axis sideways over the part's length: the range of
/// `bend_amount · cos(π · bend_extent · (ζ + bend_offset))` over ζ ∈ [−1, 1] (input units),
/// sampled at 201 points.
fn bend_sweep(d: &Deformation) -> f64 {
    let x: Vec<f64> = (0..=200)
        .map(|k| {
            let zeta = -1.0 + k as f64 / 100.0;
            d.bend_amount * (PI * d.bend_extent * (zeta + d.bend_offset)).cos()
        })
        .collect();
    let hi = x.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let lo = x.iter().copied().fold(f64::INFINITY, f64::min);
    hi - lo
}

/// Full extents along x, y, z of a surface `p(u, v)` sampled on a 129 × 128 grid of (u, v) —
/// exact for an undeformed primitive, whose extreme points (u ∈ {0, ±π/4, ±π/2},
/// v ∈ {0, ±π/2, π}) lie on it.
fn extents(p: impl Fn(&Uv) -> Vec3) -> [f64; 3] {
    let (nu, nv) = (128, 128);
    let mut lo = Vec3::repeat(f64::INFINITY);
    let mut hi = Vec3::repeat(f64::NEG_INFINITY);
    for i in 0..=nu {
        let u = -FRAC_PI_2 + PI * i as f64 / nu as f64;
        for j in 0..nv {
            let v = -PI + 2.0 * PI * (j + 1) as f64 / nv as f64;
            let x = p(&Uv::new(u, v));
            lo = lo.inf(&x);
            hi = hi.sup(&x);
        }
    }
    (hi - lo).into()
}

/// The values of u in [−π/2, π/2] where `alpha(u)` crosses ½, in order: each sign change of
/// `alpha − ½` between [`ALPHA_SCAN`] + 1 equally spaced samples, refined by bisection to the
/// last bit. Works for any α (a value of exactly ½ counts as above).
pub fn half_crossings(alpha: &dyn Fn(f64) -> f64) -> Vec<f64> {
    let above = |u: f64| alpha(u) >= 0.5;
    let at = |k: usize| -FRAC_PI_2 + PI * k as f64 / ALPHA_SCAN as f64;
    (0..ALPHA_SCAN)
        .filter(|&k| above(at(k)) != above(at(k + 1)))
        .map(|k| {
            let side = above(at(k));
            bisect(at(k), at(k + 1), |x| above(x) != side)
        })
        .collect()
}

/// The point between `near` (where `past` is false) and `far` (where it is true) at which
/// `past` turns true, by bisection to the last bit (the two in either order).
fn bisect(mut near: f64, mut far: f64, past: impl Fn(f64) -> bool) -> f64 {
    for _ in 0..100 {
        let mid = 0.5 * (near + far);
        if mid == near || mid == far {
            break;
        }
        if past(mid) {
            far = mid;
        } else {
            near = mid;
        }
    }
    0.5 * (near + far)
}

/// The transition at the crossing `u` of `alpha`: the body z of the surface there and which
/// part lies on which side (s1 where α > ½).
fn transition(model: &Model, alpha: &dyn Fn(f64) -> f64, u: f64) -> Transition {
    let z = |u: f64| model.body_position(&Uv::new(u, 0.0)).z;
    let h = 1e-4;
    let (u0, u1) = ((u - h).max(-FRAC_PI_2), (u + h).min(FRAC_PI_2));
    let s1_up = (alpha(u1) > alpha(u0)) == (z(u1) > z(u0));
    let (above, below) = if s1_up { ("s1", "s2") } else { ("s2", "s1") };
    let (lo, hi) = level_span(alpha, u);
    Transition {
        u,
        at: z(u),
        above: above.into(),
        below: below.into(),
        width: (z(hi) - z(lo)).abs(),
    }
}

/// The 10–90 % span `(u_lo, u_hi)` of `alpha` around its ½ crossing `u`: on each side, the
/// nearest u where α reaches the level of that side (0.1 where α is below ½, 0.9 where above),
/// found as [`half_crossings`] finds ½ (samples π/[`ALPHA_SCAN`] apart, then bisection), or the
/// end of [−π/2, π/2] where it never does. For a transition this is its `span_10_90` clamped
/// to the axis, so the summary's width is the report's `transition.width`.
pub fn level_span(alpha: &dyn Fn(f64) -> f64, u: f64) -> (f64, f64) {
    let step = PI / ALPHA_SCAN as f64;
    // From u towards `dir` (±1): the first u where α is on the far side of `level`.
    let reach = |dir: f64| {
        let low_side = alpha((u + dir * 1e-9).clamp(-FRAC_PI_2, FRAC_PI_2)) < 0.5;
        let level = if low_side { 0.1 } else { 0.9 };
        let past = |x: f64| {
            if low_side {
                alpha(x) <= level
            } else {
                alpha(x) >= level
            }
        };
        let mut near = u;
        loop {
            let far = (near + dir * step).clamp(-FRAC_PI_2, FRAC_PI_2);
            if past(far) {
                return bisect(near, far, past);
            }
            if far == near {
                return far;
            }
            near = far;
        }
    };
    let (a, b) = (reach(-1.0), reach(1.0));
    (a.min(b), a.max(b))
}

/// Intrinsic Z-Y′-X″ angles `[z, y, x]` (rad) of a rotation matrix, `R = Rz Ry Rx`; at the
/// gimbal lock (|y| = 90°) x is 0.
pub fn euler_zyx(r: &Mat3) -> [f64; 3] {
    let y = (-r[(2, 0)]).clamp(-1.0, 1.0).asin();
    if r[(2, 0)].abs() < 1.0 - 1e-12 {
        [r[(1, 0)].atan2(r[(0, 0)]), y, r[(2, 1)].atan2(r[(2, 2)])]
    } else {
        [(-r[(0, 1)]).atan2(r[(1, 1)]), y, 0.0]
    }
}

/// The summary as lines of text for a person (lengths in `unit`), e.g.
/// `s1: sphere-like, 2 × 2 × 2` and `sphere-like (s1) above 0.12, cylinder-like (s2) below`.
pub fn describe(s: &Summary, unit: &str) -> Vec<String> {
    let mut out: Vec<String> = s.parts.iter().map(|p| describe_part(p, unit)).collect();
    let kind = |name: &str| {
        s.parts
            .iter()
            .find(|p| p.part == name)
            .map_or("?", |p| p.kind.words())
    };
    for t in &s.transitions {
        out.push(format!(
            "{} ({}) above {}, {} ({}) below, transition {} wide (along the axis from the \
             centre, {unit})",
            kind(&t.above),
            t.above,
            num(t.at),
            kind(&t.below),
            t.below,
            num(t.width)
        ));
    }
    let [x, y, z] = s.axis;
    let [ez, ey, ex] = s.euler_zyx_deg;
    out.push(format!(
        "axis ({}, {}, {}); rotation z {ez:.1}°, y {ey:.1}°, x {ex:.1}° (intrinsic Z-Y-X)",
        num(x),
        num(y),
        num(z)
    ));
    out
}

fn describe_part(p: &PartSummary, unit: &str) -> String {
    let [dx, dy, dz] = p.dimensions;
    let mut s = format!(
        "{}: {}, {} × {} × {} {unit} (x × y × z)",
        p.part,
        p.kind.words(),
        num(dx),
        num(dy),
        num(dz)
    );
    if let Some([hx, hy]) = p.hole_diameters {
        s += &format!(", hole {} × {} {unit}", num(hx), num(hy));
    }
    if p.section_turned {
        s += &format!(
            ", its square cross-section turned 45° about z (sides {} {unit})",
            num(dx / 2f64.sqrt())
        );
    }
    if p.tapered {
        s += ", tapered";
    }
    if p.bent {
        s += ", bent";
    }
    s
}

/// A length for people: 4 significant digits.
fn num(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let digits = (3 - x.abs().log10().floor() as i32).max(0) as usize;
    format!("{x:.digits$}")
}
