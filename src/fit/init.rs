//! Normalisation and the robust start (spec §6.7, plus what the paper leaves open).
//!
//! The data are translated to their centroid and scaled so that the RMS radius S is 1; the model
//! is fitted there and mapped back ([`Normalization::to_user`]). Because real scans come in any
//! pose and the paper's initial rotation is unspecified, every principal axis of the data
//! covariance (and, for blends, both of its directions) is tried as the model's z (blending) axis,
//! with semi-axes `√3·σ` along the principal directions (exact for uniform samples of an
//! ellipsoid's surface seen as a sphere); the fitter keeps the best after a subset fit.

use super::options::{FitOptions, ModelKind};
use crate::blend::{BlendFunction, BlendKind, Shape, Transition};
use crate::deform::Deformation;
use crate::math::{Mat3, Vec3};
use crate::model::{Genus, Model};
use crate::pose::Pose;
use crate::primitive::{Primitive, Superellipsoid, Supertoroid};
use nalgebra::{Rotation3, UnitQuaternion};

/// The similarity that maps user coordinates to the unit-RMS-radius fitting frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Normalization {
    /// Data centroid (user units).
    pub centroid: Vec3,
    /// RMS distance of the data from the centroid (user units), S > 0.
    pub scale: f64,
}

impl Normalization {
    /// From the data; `None` when all points coincide (S = 0) or S is not finite.
    pub fn of(points: &[Vec3]) -> Option<Self> {
        let n = points.len() as f64;
        let centroid = points.iter().fold(Vec3::zeros(), |a, p| a + p) / n;
        let s2 = points
            .iter()
            .map(|p| (p - centroid).norm_squared())
            .sum::<f64>()
            / n;
        let scale = s2.sqrt();
        (scale.is_finite() && scale > 0.0 && scale > 1e-12 * centroid.norm())
            .then_some(Self { centroid, scale })
    }

    /// A user point in the fitting frame.
    pub fn forward(&self, p: &Vec3) -> Vec3 {
        (p - self.centroid) / self.scale
    }

    /// Maps a model in user units into the fitting frame (the inverse of [`Self::to_user`]).
    pub fn to_fitting(self, m: &Model) -> Model {
        scale_model(m, 1.0 / self.scale, -self.centroid / self.scale)
    }

    /// Maps a model fitted in the normalised frame back to user units.
    pub fn to_user(self, m: &Model) -> Model {
        scale_model(m, self.scale, self.centroid)
    }
}

/// Scales lengths by `s` and translates by `t`: center ← t + s·center, sizes and b1 ← s·…
pub fn scale_model(m: &Model, s: f64, t: Vec3) -> Model {
    let mut out = m.clone();
    out.pose.center = (t + m.pose.c() * s).into();
    let names = m.param_names();
    let mut q = out.params();
    for (x, n) in q.iter_mut().zip(&names) {
        if is_length(n) && !n.starts_with("center") {
            *x *= s;
        }
    }
    let c = out.pose.center;
    out.set_params(&q);
    out.pose.center = c;
    out
}

/// Whether a parameter (layout name) is a length (scales with the data).
pub fn is_length(name: &str) -> bool {
    name.starts_with("center")
        || name.ends_with(".a1")
        || name.ends_with(".a2")
        || name.ends_with(".a3")
        || name == "deform.bend_amount"
        || name.starts_with("d.")
}

/// Covariance `Σ (p − c)(p − c)ᵀ / n` of the points about their centroid c.
pub fn covariance(points: &[Vec3]) -> Mat3 {
    let n = points.len() as f64;
    let c = points.iter().fold(Vec3::zeros(), |a, p| a + p) / n;
    points.iter().fold(Mat3::zeros(), |a, p| {
        let d = p - c;
        a + d * d.transpose()
    }) / n
}

/// Principal axes (unit columns, descending variance) and standard deviations of the data.
pub fn principal_axes(points: &[Vec3]) -> (Mat3, Vec3) {
    let eig = covariance(points).symmetric_eigen();
    let mut idx = [0usize, 1, 2];
    idx.sort_by(|&a, &b| eig.eigenvalues[b].total_cmp(&eig.eigenvalues[a]));
    let axes = Mat3::from_columns(&idx.map(|i| eig.eigenvectors.column(i).into_owned()));
    let sd = Vec3::from_iterator(idx.iter().map(|&i| eig.eigenvalues[i].max(0.0).sqrt()));
    (axes, sd)
}

/// Candidate starts: (rotation, semi-axes a1, a2, a3) with model z along principal axis k.
///
/// With `both_x`, each blending axis is also tried with the model x axis along either remaining
/// principal axis: bending acts in the model's x–z plane only, so the bend's direction must be
/// one of the starts (measured: with one choice, 3 of 6 random poses of a bent rod missed it).
pub fn candidate_frames(
    points: &[Vec3],
    both_directions: bool,
    both_x: bool,
) -> Vec<(UnitQuaternion<f64>, [f64; 3])> {
    let (axes, sd) = principal_axes(points);
    let mut out = Vec::new();
    for k in 0..3 {
        for sign in [1.0, -1.0] {
            if sign < 0.0 && !both_directions {
                continue;
            }
            for (xi, yi) in [((k + 1) % 3, (k + 2) % 3), ((k + 2) % 3, (k + 1) % 3)] {
                if xi == (k + 2) % 3 && !both_x {
                    continue;
                }
                let z: Vec3 = axes.column(k) * sign;
                let x: Vec3 = axes.column(xi).into();
                let y = z.cross(&x);
                let r = Rotation3::from_matrix_unchecked(Mat3::from_columns(&[x, y, z]));
                let a = |i: usize| (3f64.sqrt() * sd[i]).max(0.05);
                out.push((
                    UnitQuaternion::from_rotation_matrix(&r),
                    [a(xi), a(yi), a(k)],
                ));
            }
        }
    }
    out
}

/// The nested start of `se+se`: the blend that is exactly the fitted single superellipsoid
/// `single`, with s1 = s2 = its primitive and α the linear ramp ([`BlendFunction::linear`], L =
/// `knots`). `α s + (1 − α) s = s` at every (u, v) whatever α, so the blend starts on the single
/// fit's surface (pose and deformation kept); the ramp gives the two components different
/// weights along u (s1 towards u = π/2, s2 towards −π/2), so the data's pulls separate them where
/// one primitive does not fit. `None` when `single` is already a blend or `knots` is not a valid
/// knot count.
pub fn nested_blend(single: &Model, knots: usize) -> Option<Model> {
    nested_blend_with(single, BlendFunction::linear(knots).ok()?)
}

/// The nested start with the options' blending function: [`nested_blend`] for the spline, the
/// ramp-like [`Transition::NESTED`] for `--blend transition`.
pub fn nested_start_model(single: &Model, opts: &FitOptions) -> Option<Model> {
    match opts.blend {
        BlendKind::Spline => nested_blend(single, opts.knots),
        BlendKind::Transition => nested_blend_with(single, Transition::NESTED.into()),
    }
}

/// `single` split into s1 = s2 = its primitive with blending function `alpha`.
fn nested_blend_with(single: &Model, alpha: BlendFunction) -> Option<Model> {
    let Shape::Single { s1 } = &single.shape else {
        return None;
    };
    Some(Model {
        shape: Shape::Blend {
            s1: *s1,
            s2: *s1,
            alpha,
        },
        ..single.clone()
    })
}

/// The paper's initialisation (spec §6.7) at a candidate pose: unit-frame sizes, ε = 1, α ≡ 0,
/// closed hole, identity deformation.
pub(crate) fn initial_model(
    kind: ModelKind,
    opts: &FitOptions,
    rot: nalgebra::UnitQuaternion<f64>,
    a: [f64; 3],
) -> Model {
    let se = Superellipsoid {
        a1: a[0],
        a2: a[1],
        a3: a[2],
        eps1: 1.0,
        eps2: 1.0,
    };
    let spline =
        || BlendFunction::constant(opts.knots, 0.0).expect("knots validated by FitOptions");
    let alpha = || match opts.blend {
        BlendKind::Spline => spline(),
        BlendKind::Transition => Transition::OPENING.into(),
    };
    let shape = match kind {
        ModelKind::Se | ModelKind::Auto => Shape::Single {
            s1: Primitive::Superellipsoid(se),
        },
        ModelKind::SeSe => Shape::Blend {
            s1: Primitive::Superellipsoid(Superellipsoid::sphere(1.0)),
            s2: Primitive::Superellipsoid(se),
            alpha: alpha(),
        },
        ModelKind::SeSt => Shape::Blend {
            s1: Primitive::Supertoroid(Supertoroid::closed(1.0, 1.0)),
            s2: Primitive::Superellipsoid(se),
            alpha: spline(),
        },
    };
    Model {
        pose: Pose::new(Vec3::zeros(), rot),
        shape,
        deformation: (opts.taper || opts.bend).then_some(Deformation::IDENTITY),
        genus: Genus::Zero,
        displacements: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::primitive::Uv;
    use crate::tests::fd::{random_deform, random_pose, random_se, rng};
    use std::f64::consts::{FRAC_PI_2, PI};

    /// Closed form: s1 = s2 = s gives α s + (1 − α) s = s, so the nested blend is the single
    /// model's surface at every (u, v), with and without a global deformation, for any pose.
    #[test]
    fn the_nested_blend_is_the_single_model() {
        let mut r = rng(31);
        for trial in 0..20 {
            let mut single = Model::single(Primitive::Superellipsoid(random_se(&mut r)));
            single.pose = random_pose(&mut r);
            single.deformation = (trial % 2 == 0).then(|| random_deform(&mut r));
            let blend = nested_blend(&single, 9).unwrap();
            blend.check().unwrap();
            for i in 0..=12 {
                for j in 0..12 {
                    let uv = Uv::new(
                        -FRAC_PI_2 + PI * i as f64 / 12.0,
                        -PI + 2.0 * PI * j as f64 / 12.0,
                    );
                    let (a, b) = (blend.position(&uv), single.position(&uv));
                    assert!((a - b).norm() < 1e-12 * (1.0 + b.norm()), "{a} vs {b}");
                }
            }
            assert!(
                nested_blend(&blend, 9).is_none(),
                "a blend is not nested again"
            );
            assert!(
                nested_blend(&single, 1).is_none(),
                "L = 1 is no blending function"
            );
        }
    }
}
