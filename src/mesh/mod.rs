//! Meshes: the node grid over (u, v), its sphere/torus folding, and plain triangle meshes.

mod trimesh;
pub use trimesh::TriMesh;
