//! Meshes: the node grid over (u, v), its sphere/torus folding, and plain triangle meshes.

pub mod grid;
mod trimesh;

pub use grid::{vertex_normals, GridError, NodeGrid};
pub use trimesh::TriMesh;
