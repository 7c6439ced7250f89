//! The report's reading of a transition blending function (issue 22): where along the model's
//! axis the blend changes from one component to the other, and over what length.
//!
//! The axis is the body frame's z (u = −π/2 at the bottom, π/2 at the top). `location` is the
//! signed axial coordinate `z(u0) = s(u0, 0)·e_z` of the reference surface (deformation
//! included) from the model's centre, in input units; `width` is `|z(u_90) − z(u_10)|`, the axial
//! length over which α goes from 10 % to 90 % (levels beyond an end clamped to it).

use crate::blend::{BlendFunction, Direction, Shape};
use crate::model::Model;
use crate::primitive::Uv;
use serde::{Deserialize, Serialize};
use std::f64::consts::FRAC_PI_2;

/// The transition of a fitted `--blend transition` model, in the report.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TransitionReport {
    /// Axial coordinate of the half-way point α = 1/2 from the centre (input units, + towards
    /// u = π/2).
    pub location: f64,
    /// Axial length of the 10–90 % part of the transition (input units).
    pub width: f64,
    /// Location u0 on the parameter (rad).
    pub u0: f64,
    /// Width w on the parameter (rad).
    pub w: f64,
    /// Character ρ = ln(p − 1), the slope p / w at u0 (0: p = 2).
    pub character: f64,
    /// `rising` (s1 towards u = π/2) or `falling`.
    pub direction: Direction,
}

/// The body-frame axial coordinate of `m`'s reference surface at u (v = 0).
fn axial(m: &Model, u: f64) -> f64 {
    m.shape
        .position(
            &Uv::new(u.clamp(-FRAC_PI_2, FRAC_PI_2), 0.0),
            m.deformation.as_ref(),
        )
        .z
}

/// The transition's reading of model `m` (user units), or `None` when its blend is a spline
/// or it is a single primitive.
pub fn transition_report(m: &Model) -> Option<TransitionReport> {
    let Shape::Blend {
        alpha: BlendFunction::Transition(t),
        ..
    } = &m.shape
    else {
        return None;
    };
    let (lo, hi) = t.span_10_90();
    Some(TransitionReport {
        location: axial(m, t.u0),
        width: (axial(m, hi) - axial(m, lo)).abs(),
        u0: t.u0,
        w: t.w,
        character: t.character,
        direction: t.direction,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::blend::Transition;
    use crate::primitive::{Primitive, Superellipsoid};

    /// Closed form: two superellipsoids with the same a3 and ε1 = 1 have z(u) = a3 sin u, so the
    /// location is a3 sin u0 and the width a3 (sin u_90 − sin u_10); a spline gives `None`.
    #[test]
    fn location_and_width_in_length_units() {
        let se = |a3| {
            Primitive::Superellipsoid(Superellipsoid {
                a1: 1.0,
                a2: 1.0,
                a3,
                eps1: 1.0,
                eps2: 0.5,
            })
        };
        let t = Transition::new(Direction::Rising, 0.3, 0.1, 0.5).unwrap();
        let mut m = Model {
            shape: Shape::Blend {
                s1: se(2.0),
                s2: se(2.0),
                alpha: t.into(),
            },
            ..Model::single(se(1.0))
        };
        let r = transition_report(&m).unwrap();
        let (lo, hi) = t.span_10_90();
        assert!((r.location - 2.0 * 0.3f64.sin()).abs() < 1e-12);
        assert!((r.width - 2.0 * (hi.sin() - lo.sin())).abs() < 1e-12);
        assert!(r.width > 0.0 && r.width < 2.0);
        if let Shape::Blend { alpha, .. } = &mut m.shape {
            *alpha = BlendFunction::constant(9, 0.5).unwrap();
        }
        assert!(transition_report(&m).is_none());
    }
}
