//! The paper's example shapes (Figs. 2–4): ready-made models for `blendfit gallery`, `sample`,
//! the experiments and the tests.

use crate::blend::{BlendFunction, Shape};
use crate::deform::Deformation;
use crate::model::{Genus, Model};
use crate::pose::Pose;
use crate::primitive::{Primitive, Superellipsoid, Supertoroid};
use std::f64::consts::FRAC_PI_2;

/// α that is 0 on the lower half (u < 0) and 1 on the upper half, with a smooth transition:
/// L = 9 uniform knots, controls (0,0,0,0,0.5,1,1,1,1,1).
pub fn half_blend() -> BlendFunction {
    let l = 9;
    let knots = (0..l)
        .map(|j| -FRAC_PI_2 + j as f64 * std::f64::consts::PI / (l - 1) as f64)
        .collect();
    let controls = vec![0.0, 0.0, 0.0, 0.0, 0.5, 1.0, 1.0, 1.0, 1.0, 1.0];
    BlendFunction::new(controls, knots).expect("valid")
}

/// A superellipsoid of sizes a1..a3 and squareness ε1, ε2.
pub(crate) fn se(a1: f64, a2: f64, a3: f64, eps1: f64, eps2: f64) -> Primitive {
    Primitive::Superellipsoid(Superellipsoid {
        a1,
        a2,
        a3,
        eps1,
        eps2,
    })
}

fn blend(s1: Primitive, s2: Primitive, alpha: BlendFunction, genus: Genus) -> Model {
    Model {
        pose: Pose::IDENTITY,
        shape: Shape::Blend { s1, s2, alpha },
        deformation: None,
        genus,
        displacements: None,
    }
}

/// The gallery: (name, model).
pub fn gallery() -> Vec<(&'static str, Model)> {
    let torus = Supertoroid {
        a1: 1.0,
        a2: 1.0,
        a3: 0.3,
        a4: 2.3,
        a5: 2.3,
        eps1: 1.0,
        eps2: 1.0,
    };
    let ones = BlendFunction::constant(3, 1.0).expect("valid");
    vec![
        ("sphere", Model::single(se(1.0, 1.0, 1.0, 1.0, 1.0))),
        ("cylinder", Model::single(se(0.6, 0.6, 1.2, 0.1, 1.0))),
        ("box", Model::single(se(0.5, 0.8, 0.3, 0.1, 0.1))),
        (
            "bullet",
            blend(
                se(1.0, 1.0, 1.0, 1.0, 1.0),
                se(1.0, 1.0, 2.0, 0.1, 1.0),
                half_blend(),
                Genus::Zero,
            ),
        ),
        (
            "light_bulb",
            blend(
                se(1.0, 1.0, 1.0, 1.0, 1.0),
                se(0.45, 0.45, 1.6, 0.4, 1.0),
                half_blend(),
                Genus::Zero,
            ),
        ),
        (
            "pinched_sphere",
            blend(
                Primitive::Supertoroid(Supertoroid::closed(1.0, 0.6)),
                se(1.0, 1.0, 1.0, 1.0, 1.0),
                BlendFunction::constant(9, 1.0).expect("valid"),
                Genus::Zero,
            ),
        ),
        (
            "torus",
            blend(
                Primitive::Supertoroid(torus),
                se(1.0, 1.0, 1.0, 1.0, 1.0),
                ones.clone(),
                Genus::One,
            ),
        ),
        (
            "asymmetric_torus",
            Model::single(Primitive::Supertoroid(Supertoroid {
                a1: 1.2,
                a2: 0.9,
                a3: 0.25,
                a4: 3.0,
                a5: 1.6,
                eps1: 0.6,
                eps2: 0.8,
            })),
        ),
        (
            "tapered",
            Model {
                deformation: Some(Deformation {
                    taper_x: 0.6,
                    taper_y: 0.6,
                    ..Deformation::IDENTITY
                }),
                ..Model::single(se(0.6, 0.6, 1.3, 0.5, 1.0))
            },
        ),
        (
            "bent",
            Model {
                deformation: Some(Deformation {
                    bend_amount: 0.4,
                    bend_offset: 0.0,
                    bend_extent: 0.5,
                    ..Deformation::IDENTITY
                }),
                ..Model::single(se(0.3, 0.3, 1.5, 1.0, 1.0))
            },
        ),
    ]
}

/// A gallery model by name.
pub fn by_name(name: &str) -> Option<Model> {
    gallery()
        .into_iter()
        .find(|(n, _)| *n == name)
        .map(|(_, m)| m)
}
