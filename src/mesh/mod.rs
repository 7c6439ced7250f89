//! Meshes: the node grid over (u, v), its sphere/torus folding, and plain triangle meshes.

pub mod grid;
mod trimesh;
pub mod walk;

pub use grid::{vertex_normals, GridError, NodeGrid};
pub use trimesh::TriMesh;
pub use walk::{NodeGraph, WalkEnd};
