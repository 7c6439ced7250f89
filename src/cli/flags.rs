//! The flags that choose how a scan is fitted, shared by `fit` and `batch`, and the library's
//! options they stand for.

use super::parse_res;
use anyhow::{Context, Result};
use blendfit::fit::{Correspondence, FitOptions, ModelKind, Robust, Solver};
use blendfit::io::{normalise_units, CloudFormat, MeshFormat, MAX_UNIT_CHARS};
use blendfit::mesh::NodeGrid;
use blendfit::model::Genus;
use clap::Args;

/// The `--grid` default, [`FitOptions::DEFAULT_GRID`] as `NUxNV`.
fn default_grid() -> String {
    let (nu, nv) = FitOptions::DEFAULT_GRID;
    format!("{nu}x{nv}")
}

/// `--model`: the model families (help lists them with these lines).
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ModelArg {
    /// One superellipsoid.
    Se,
    /// Two blended superellipsoids (light bulb, sphere/cylinder).
    #[value(name = "se+se")]
    SeSe,
    /// A supertoroid blended with a superellipsoid (genus may change).
    #[value(name = "se+st")]
    SeSt,
    /// One superellipsoid with bending (the same as `se --deform bend`).
    #[value(name = "se+bend")]
    SeBend,
    /// se, se+se, se+st and, without --deform, se+bend; the lowest BIC kept.
    Auto,
}

/// `--solver`.
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum SolverArg {
    /// Levenberg–Marquardt.
    Lm,
    /// The paper's zero-mass dynamics, adaptive Euler.
    Dynamics,
}

/// `--correspondence`.
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum CorrespondenceArg {
    /// The closest point of the surface.
    Surface,
    /// The paper's nearest node.
    Node,
}

/// `--robust`.
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum RobustArg {
    /// Cauchy weights (scale 2.5 robust sigmas).
    Cauchy,
    /// Plain least squares.
    None,
}

/// `--blend`.
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum BlendArg {
    /// The clamped quadratic B-spline (2L − 1 parameters).
    Spline,
    /// One transition: location, width, character (3 parameters).
    Transition,
    /// With --model auto: se+se fitted with each, the better kept by auto's criterion.
    Both,
    /// The spline; with --model auto, se+se also with the transition on a scan seen all round.
    Auto,
}

/// `--deform`.
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum DeformArg {
    /// Tapering along the axis.
    Taper,
    /// Bending.
    Bend,
}

/// `fit --format`: the format of the input (of standard input above all).
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum CloudFormatArg {
    /// Stanford PLY.
    Ply,
    /// Point Cloud Library PCD.
    Pcd,
    /// Delimited text: x y z per line (also .csv, .txt).
    #[value(alias = "csv", alias = "txt")]
    Xyz,
    /// Wavefront OBJ, `v` lines.
    Obj,
    /// STL, ASCII or binary.
    Stl,
    /// ASPRS LAS or LAZ.
    #[value(alias = "laz")]
    Las,
}

impl CloudFormatArg {
    /// The library's format.
    pub fn format(self) -> CloudFormat {
        match self {
            CloudFormatArg::Ply => CloudFormat::Ply,
            CloudFormatArg::Pcd => CloudFormat::Pcd,
            CloudFormatArg::Xyz => CloudFormat::Xyz,
            CloudFormatArg::Obj => CloudFormat::Obj,
            CloudFormatArg::Stl => CloudFormat::Stl,
            CloudFormatArg::Las => CloudFormat::Las,
        }
    }
}

/// The format of a mesh written to standard output (`fit --mesh -`, `mesh -o -`).
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum MeshFormatArg {
    /// Wavefront OBJ (text).
    Obj,
    /// PLY, binary little endian.
    Ply,
    /// STL, binary.
    Stl,
    /// glTF 2.0 binary.
    Glb,
}

impl MeshFormatArg {
    /// The library's format.
    pub fn format(self) -> MeshFormat {
        match self {
            MeshFormatArg::Obj => MeshFormat::Obj,
            MeshFormatArg::Ply => MeshFormat::Ply,
            MeshFormatArg::Stl => MeshFormat::Stl,
            MeshFormatArg::Glb => MeshFormat::Glb,
        }
    }
}

/// `--units NAME`: a unit name, normalised (`metres` → `m`, README "Units").
pub fn parse_units(s: &str) -> std::result::Result<String, String> {
    normalise_units(s).ok_or_else(|| {
        format!(
            "'{s}' is not a unit name: expected 1 to {MAX_UNIT_CHARS} letters, digits, spaces \
             or -_.µ, e.g. m, mm, metres"
        )
    })
}

/// The options that choose how a scan is fitted, shared by `fit` and `batch`.
#[derive(Args, Clone)]
pub struct FitFlags {
    /// Model (see the README).
    #[arg(long, value_enum, default_value_t = ModelArg::Auto)]
    model: ModelArg,
    /// Solver.
    #[arg(long, value_enum, default_value_t = SolverArg::Lm)]
    solver: SolverArg,
    /// Correspondences.
    #[arg(long, value_enum, default_value_t = CorrespondenceArg::Surface)]
    correspondence: CorrespondenceArg,
    /// Global deformations to fit, comma separated: taper, bend or taper,bend.
    #[arg(long, value_enum, value_delimiter = ',')]
    deform: Vec<DeformArg>,
    /// Knot count L of the blending function.
    #[arg(long, default_value_t = FitOptions::DEFAULT_KNOTS)]
    knots: usize,
    /// Blending function of se+se: the B-spline (with --knots knots), one transition
    /// (location, width, character; not for se+st), both (with --model auto: its se+se
    /// candidate fitted with each, named se+se/transition for the transition), or auto (the
    /// spline, and with --model auto both on a scan seen all round: cleaner surfaces on full
    /// scans of blends for about a third more time).
    #[arg(long, value_enum, default_value_t = BlendArg::Spline)]
    blend: BlendArg,
    /// Node mesh NUxNV.
    #[arg(long, default_value_t = default_grid())]
    grid: String,
    /// Robust weights.
    #[arg(long, value_enum, default_value_t = RobustArg::Cauchy)]
    robust: RobustArg,
    /// Disable the automatic genus change.
    #[arg(long)]
    no_genus_change: bool,
    /// Keep a support plane (a table under the object) in the data instead of setting it aside.
    #[arg(long)]
    keep_planes: bool,
    /// Keep isolated points (stray returns far from every other point) instead of setting them aside.
    #[arg(long)]
    keep_sparse: bool,
    /// Do not pull unseen model surface back toward the data on one-view scans (free-space
    /// pulls and the data leash, see docs/decisions.md).
    #[arg(long)]
    no_visibility: bool,
    /// Do not restart a poor fit from turned frames, nor fit it again with plain springs (see
    /// docs/decisions.md).
    #[arg(long)]
    no_restarts: bool,
    /// For `se+se`, do not also fit from the `se` fit split into a blend (the nested start, see
    /// docs/decisions.md).
    #[arg(long)]
    no_nested_start: bool,
    /// Resolution NUxNV of the mesh that `--mesh` writes and `--save` records (the fitted
    /// surface evaluated on a finer node grid than the fit's `--grid`).
    #[arg(long, default_value = OUTPUT_MESH)]
    pub(super) mesh_resolution: String,
    /// Random seed (data subset).
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Stop after this many seconds.
    #[arg(long)]
    max_seconds: Option<f64>,
    /// Stop after this many iterations in all.
    #[arg(long)]
    max_iterations: Option<usize>,
    /// The length unit of the input's coordinates (m, mm, metres, ...), instead of the unit
    /// its header states (PLY `comment units`, PCD `# units`, LAS CRS); it names the report's
    /// lengths and is recorded in the model file.
    #[arg(long, value_name = "NAME", value_parser = parse_units)]
    pub(super) units: Option<String>,
}

/// The library's options for these flags (validated).
pub fn options(a: &FitFlags) -> Result<FitOptions> {
    let model = match a.model {
        ModelArg::Se | ModelArg::SeBend => ModelKind::Se,
        ModelArg::SeSe => ModelKind::SeSe,
        ModelArg::SeSt => ModelKind::SeSt,
        ModelArg::Auto => ModelKind::Auto,
    };
    let solver = match a.solver {
        SolverArg::Lm => Solver::Lm,
        SolverArg::Dynamics => Solver::Dynamics,
    };
    let corr = match a.correspondence {
        CorrespondenceArg::Surface => Correspondence::Surface,
        CorrespondenceArg::Node => Correspondence::Node,
    };
    let robust = match a.robust {
        RobustArg::Cauchy => Robust::Cauchy {
            k: FitOptions::DEFAULT_CAUCHY_K,
        },
        RobustArg::None => Robust::None,
    };
    let taper = a.deform.contains(&DeformArg::Taper);
    let bend = a.deform.contains(&DeformArg::Bend) || a.model == ModelArg::SeBend;
    let (nu, nv) = parse_res(&a.grid).context("--grid")?;
    let mut o = FitOptions::DEFAULT
        .with_model(model)
        .with_solver(solver)
        .with_correspondence(corr)
        .with_robust(robust)
        .with_deform(taper, bend)
        .with_seed(a.seed)
        .with_genus_change(!a.no_genus_change)
        .with_support_plane_removal(!a.keep_planes)
        .with_sparse_point_removal(!a.keep_sparse)
        .with_visibility(!a.no_visibility)
        .with_restarts(!a.no_restarts)
        .with_nested_start(!a.no_nested_start)
        .with_knots(a.knots)?
        .with_blend_name(match a.blend {
            BlendArg::Spline => "spline",
            BlendArg::Transition => "transition",
            BlendArg::Both => "both",
            BlendArg::Auto => "auto",
        })?
        .with_grid(nu, nv)?;
    if let Some(s) = a.max_seconds {
        o = o.with_max_seconds(s)?;
    }
    if let Some(n) = a.max_iterations {
        o = o.with_max_iterations(n)?;
    }
    Ok(o)
}

/// The default output mesh resolution of `fit` (and `demo`, `experiments`): 65×65 nodes. A
/// mesh's chord error falls as the square of its node spacing, 16× from the fitter's 17×17
/// node mesh to 65×65 (4 034 vertices on a sphere); the 17×17 mesh of a fit is visibly
/// faceted and adds its chord error to any mesh-to-surface distance (docs/decisions.md, "Output mesh at 65×65").
pub(super) const OUTPUT_MESH: &str = "65x65";

/// The output mesh resolution `NUxNV` of `--mesh-resolution`, checked.
pub(super) fn output_mesh(s: &str) -> Result<(usize, usize)> {
    let (nu, nv) = parse_res(s).context("--mesh-resolution")?;
    NodeGrid::new(nu, nv, Genus::Zero).context("--mesh-resolution")?;
    Ok((nu, nv))
}
