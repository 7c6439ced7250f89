//! Meshes: the node grid over (u, v), its sphere/torus folding, and plain triangle meshes.

pub mod grid;
mod trimesh;
pub mod walk;

pub use grid::{vertex_normals, Genus, GridError, NodeGrid};

/// Node-mesh resolution (nu = nv) that seeds closest-point searches on a model alone
/// ([`crate::query::surface::surface_distances`]) and measures a fit's coverage: 33 × 33 nodes,
/// fine enough that the nearest node lies in the closest point's basin on the gallery shapes.
pub const SEARCH_RESOLUTION: usize = 33;
/// Node-mesh resolution (nu = nv) of rendered pictures of a model (report frames, thumbnails,
/// `blendfit render`).
pub const PICTURE_RESOLUTION: usize = 41;
/// Node-mesh resolution (nu = nv) of the gallery's mesh and model files (`blendfit gallery`).
pub const GALLERY_RESOLUTION: usize = 33;
pub use trimesh::{ray_distance, MeshDefect, TriMesh, F64_STEPS};
pub use walk::{NodeGraph, WalkEnd};
