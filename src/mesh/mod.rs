//! Meshes: the node grid over (u, v), its sphere/torus folding, and plain triangle meshes.

pub mod grid;
mod trimesh;
pub mod walk;

pub use grid::{vertex_normals, GridError, NodeGrid};
pub use trimesh::{MeshDefect, TriMesh, F64_STEPS};
pub use walk::{NodeGraph, WalkEnd};
