//! Typed parameter identities: what each entry of a model's parameter vector q is
//! ([`ParamId`]), the groups that stages free ([`ParamGroup`]), the stages of the schedule
//! ([`Stage`]) and the sets a stage frees ([`StageSet`]).

use crate::blend::{BlendFunction, Shape, Transition};
#[cfg(test)]
use crate::deform::Deformation;
use crate::model::Model;
use crate::primitive::Primitive;

/// A component of the shape: `s1` (the first, the supertoroid of `se+st`) or `s2`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Part {
    /// The first primitive (`s1.*`).
    S1,
    /// The second primitive of a blend (`s2.*`).
    S2,
}

/// One entry of the parameter vector q, in [`Model::param_names`] order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum ParamId {
    /// `center.x|y|z` (0, 1, 2).
    Center(usize),
    /// `rotation.w|x|y|z` (0..4).
    Rotation(usize),
    /// A primitive's size `a1`, `a2`, `a3` (axis 0, 1, 2).
    Size(Part, usize),
    /// A supertoroid's hole sizes `a4`, `a5` (0, 1).
    Hole(Part, usize),
    /// A primitive's exponents `eps1`, `eps2` (0, 1).
    Exponent(Part, usize),
    /// The blending function's control value `blend.c{i}`.
    Control(usize),
    /// The blending function's movable knot `blend.knot{j}` (1-based as in the paper).
    Knot(usize),
    /// The transition's `blend.u0`, `blend.log_w`, `blend.character` (0, 1, 2).
    Transition(usize),
    /// `deform.taper_x|y` (0, 1).
    Taper(usize),
    /// `deform.bend_amount|offset|extent` (0, 1, 2).
    Bend(usize),
    /// The k-th coordinate of the local displacements (`d.{k/3}.{x|y|z}`).
    Displacement(usize),
}

/// What a stage can free, by group ([`StageSet::frees`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum ParamGroup {
    /// Translation and rotation.
    Pose,
    /// The sizes a1–a3 of one component.
    Size(Part),
    /// The blending function's controls and knots and a supertoroid's hole sizes.
    Blend,
    /// The exponents ε1, ε2.
    Exponent,
    /// The tapers (switched on by `--deform taper`).
    Taper,
    /// The bend's parameters (switched on by `--deform bend`).
    Bend,
    /// Local displacements.
    Displacement,
}

impl ParamId {
    /// The group the parameter belongs to.
    pub(crate) fn group(self) -> ParamGroup {
        match self {
            ParamId::Center(_) | ParamId::Rotation(_) => ParamGroup::Pose,
            ParamId::Size(p, _) => ParamGroup::Size(p),
            ParamId::Hole(..) | ParamId::Control(_) | ParamId::Knot(_) | ParamId::Transition(_) => {
                ParamGroup::Blend
            }
            ParamId::Exponent(..) => ParamGroup::Exponent,
            ParamId::Taper(_) => ParamGroup::Taper,
            ParamId::Bend(_) => ParamGroup::Bend,
            ParamId::Displacement(_) => ParamGroup::Displacement,
        }
    }

    /// Whether the options leave the parameter free to move: a taper only with `taper`, a bend
    /// parameter only with `bend`, everything else always.
    pub(crate) fn switched_on(self, taper: bool, bend: bool) -> bool {
        match self {
            ParamId::Taper(_) => taper,
            ParamId::Bend(_) => bend,
            _ => true,
        }
    }

    /// The layout name ([`Model::param_names`]).
    #[cfg(test)]
    pub(crate) fn name(self) -> String {
        let part = |p: Part| match p {
            Part::S1 => "s1",
            Part::S2 => "s2",
        };
        match self {
            ParamId::Center(i) => format!("center.{}", ["x", "y", "z"][i]),
            ParamId::Rotation(i) => format!("rotation.{}", ["w", "x", "y", "z"][i]),
            ParamId::Size(p, i) => format!("{}.a{}", part(p), i + 1),
            ParamId::Hole(p, i) => format!("{}.a{}", part(p), i + 4),
            ParamId::Exponent(p, i) => format!("{}.eps{}", part(p), i + 1),
            ParamId::Control(i) => format!("blend.c{i}"),
            ParamId::Knot(j) => format!("blend.knot{j}"),
            ParamId::Transition(k) => format!("blend.{}", Transition::param_names()[k]),
            ParamId::Taper(i) => format!("deform.{}", Deformation::PARAM_NAMES[i]),
            ParamId::Bend(i) => format!("deform.{}", Deformation::PARAM_NAMES[2 + i]),
            ParamId::Displacement(k) => format!("d.{}.{}", k / 3, ["x", "y", "z"][k % 3]),
        }
    }
}

/// The parameters of one primitive, in its layout order.
fn primitive_ids(part: Part, p: &Primitive) -> Vec<ParamId> {
    let sizes = (0..3).map(|i| ParamId::Size(part, i));
    let exps = (0..2).map(|i| ParamId::Exponent(part, i));
    match p {
        Primitive::Superellipsoid(_) => sizes.chain(exps).collect(),
        Primitive::Supertoroid(_) => sizes
            .chain((0..2).map(|i| ParamId::Hole(part, i)))
            .chain(exps)
            .collect(),
    }
}

/// What every entry of `m`'s parameter vector is, in layout order.
pub(crate) fn param_ids(m: &Model) -> Vec<ParamId> {
    let mut ids: Vec<ParamId> = (0..3)
        .map(ParamId::Center)
        .chain((0..4).map(ParamId::Rotation))
        .collect();
    match &m.shape {
        Shape::Single { s1 } => ids.extend(primitive_ids(Part::S1, s1)),
        Shape::Blend { s1, s2, alpha } => {
            ids.extend(primitive_ids(Part::S1, s1));
            ids.extend(primitive_ids(Part::S2, s2));
            match alpha {
                BlendFunction::Spline(alpha) => {
                    let l = alpha.n_knots();
                    ids.extend((0..=l).map(ParamId::Control));
                    ids.extend((2..l).map(ParamId::Knot));
                }
                BlendFunction::Transition(_) => {
                    ids.extend((0..Transition::N_PARAMS).map(ParamId::Transition));
                }
            }
        }
    }
    if m.deformation.is_some() {
        ids.extend(deformation_ids());
    }
    if let Some(d) = &m.displacements {
        ids.extend((0..d.n_params()).map(ParamId::Displacement));
    }
    ids
}

/// The global deformation's parameters, in layout order (taper x, y; bend amount, offset,
/// extent).
pub(crate) fn deformation_ids() -> impl Iterator<Item = ParamId> {
    (0..2).map(ParamId::Taper).chain((0..3).map(ParamId::Bend))
}

/// A stage of the schedule (its name is what the report and the trace show).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub(crate) enum Stage {
    /// The starting model (a trace record only, no iterations).
    Initial,
    /// Pose and the rough component's sizes on the subset.
    Rough,
    /// Rough + the deformations switched on.
    Deform,
    /// Rough + the blending function.
    Blend,
    /// Everything on the subset.
    Shape,
    /// The nested start: the `se` fit split into a blend, everything free.
    Split,
    /// The genus trial's torus, fitted with its hole free.
    Hole,
    /// [`crate::fit::refit`]'s stage from a given model.
    Refit,
    /// Everything on all the data, robust weights.
    Final,
    /// `final`'s last [`POLISH_ITERATIONS`](crate::fit::POLISH_ITERATIONS) on all the data
    /// of a dense scan, after `final` ran on its comparison set.
    Polish,
}

impl Stage {
    /// The name in the report and the trace.
    pub(crate) fn name(self) -> &'static str {
        match self {
            Stage::Initial => "initial",
            Stage::Rough => "rough",
            Stage::Deform => "deform",
            Stage::Blend => "blend",
            Stage::Shape => "shape",
            Stage::Split => "split",
            Stage::Hole => "hole",
            Stage::Refit => "refit",
            Stage::Final => "final",
            Stage::Polish => "polish",
        }
    }

    /// Whether the stage weighs the data robustly whatever the schedule: `final`, `polish` and
    /// `refit` (the others use plain springs under the dynamics or
    /// [`Coarse::Plain`](super::fitter::Coarse::Plain)).
    pub(crate) fn always_robust(self) -> bool {
        matches!(self, Stage::Final | Stage::Polish | Stage::Refit)
    }

    /// Whether a genus-0 model may try opening a hole in this stage (not on all the data).
    pub(crate) fn may_open_hole(self) -> bool {
        !matches!(self, Stage::Final | Stage::Polish | Stage::Refit)
    }
}

/// Which parameters a stage moves (before the genus constraints and the deformation switches).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum StageSet {
    /// Pose and the sizes of the rough component.
    Rough,
    /// Rough + the global deformations (tapering, bending) that the options switch on.
    Deform,
    /// Rough + blending function (+ hole sizes in genus 1).
    Blend,
    /// Everything not fixed.
    All,
}

impl StageSet {
    /// Whether the set frees parameters of group `g`, where `rough` is the rough component
    /// (`s2` of a blend, `s1` of a single primitive).
    pub(crate) fn frees(self, g: ParamGroup, rough: Part) -> bool {
        let base = g == ParamGroup::Pose || g == ParamGroup::Size(rough);
        match self {
            StageSet::Rough => base,
            StageSet::Deform => base || matches!(g, ParamGroup::Taper | ParamGroup::Bend),
            StageSet::Blend => base || g == ParamGroup::Blend,
            StageSet::All => true,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The typed layout names every parameter as [`Model::param_names`] does, for every shape
    /// kind, with a deformation and with displacements.
    #[test]
    fn param_ids_follow_the_model_layout() {
        for name in [
            "sphere",
            "bullet",
            "torus",
            "light_bulb",
            "bent",
            "asymmetric_torus",
        ] {
            let mut m = crate::gallery::by_name(name).expect("gallery model");
            let check = |m: &Model| {
                let ids: Vec<String> = param_ids(m).into_iter().map(ParamId::name).collect();
                assert_eq!(ids, m.param_names(), "{name}");
            };
            check(&m);
            m.deformation = Some(Deformation::IDENTITY);
            check(&m);
            let grid = crate::mesh::NodeGrid::new(5, 4, m.genus).expect("grid");
            m.displacements = Some(crate::displacement::Displacements::zeros(grid));
            check(&m);
        }
    }
}
