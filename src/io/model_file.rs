//! The model file: a versioned JSON document holding a [`Model`] and its mesh resolution.
//!
//! ```json
//! {
//!   "format": "blendfit-model",
//!   "version": 1,
//!   "model": {
//!     "pose": { "center": [0, 0, 0], "rotation": [1, 0, 0, 0] },
//!     "shape": { "kind": "single", "s1": { "type": "superellipsoid",
//!                "a1": 1, "a2": 1, "a3": 1, "eps1": 1, "eps2": 1 } },
//!     "genus": 0
//!   },
//!   "mesh": { "nu": 17, "nv": 17 }
//! }
//! ```
//!
//! An optional `"displacements": { "nu": 17, "nv": 17, "d": [[x, y, z], …] }` in `model` holds
//! the local displacements (one body-frame vector per node id of the folded nu × nv grid of the
//! model's genus, see [`crate::displacement`]).
//!
//! An object of several parts (`fit --parts`, [`crate::object`]) is written as version 2, with a
//! `"parts"` list of models in place of `"model"` (the first part explains the most data);
//! a single part is always written as version 1, so version 1 files stay what they were.
//!
//! Unknown fields are rejected, and so is every invalid value (ε ≤ 0, a ≤ 0, hole sizes < 1,
//! control values outside [0, 1], unordered knots, wrong counts); the message names the field.

use crate::mesh::{NodeGrid, TriMesh};
use crate::model::Model;
use serde::{Deserialize, Serialize};

/// The value of the `format` field.
pub const FORMAT: &str = "blendfit-model";
/// The format version of a model of one part.
pub const VERSION: u32 = 1;
/// The format version of an object of several parts (a `parts` list).
pub const VERSION_PARTS: u32 = 2;

/// Mesh resolution stored with a model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeshResolution {
    /// Nodes along u (pole to pole).
    pub nu: usize,
    /// Nodes along v (around, seam column included).
    pub nv: usize,
}

impl Default for MeshResolution {
    fn default() -> Self {
        Self { nu: 17, nv: 17 }
    }
}

/// The whole model file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "Layout", into = "Layout")]
pub struct ModelFile {
    /// Always [`FORMAT`].
    pub format: String,
    /// [`VERSION`], or [`VERSION_PARTS`] when it holds several parts.
    pub version: u32,
    /// The model; of an object of several parts, the first part (the one that explains the
    /// most data).
    pub model: Model,
    /// The other parts of an object of several parts (empty for one model).
    pub other_parts: Vec<Model>,
    /// Mesh resolution for `blendfit mesh` (default 17×17).
    #[serde(default)]
    pub mesh: MeshResolution,
    /// For a fitted model: what it was fitted to and how well (absent in a made model).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fit: Option<FitRecord>,
}

/// The file's JSON layout: `model` in version 1, `parts` in version 2.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Layout {
    format: String,
    version: u32,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    model: Option<Model>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    parts: Option<Vec<Model>>,
    #[serde(default)]
    mesh: MeshResolution,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    fit: Option<FitRecord>,
}

impl TryFrom<Layout> for ModelFile {
    type Error = String;
    fn try_from(l: Layout) -> Result<Self, String> {
        let (model, other_parts) = match (l.model, l.parts) {
            (Some(_), None) if l.version == VERSION_PARTS => {
                return Err("version 2 holds a `parts` list, not one `model`".into())
            }
            (None, Some(_)) if l.version == VERSION => {
                return Err("a `parts` list needs version 2 (version 1 holds one `model`)".into())
            }
            (Some(m), None) => (m, Vec::new()),
            (None, Some(mut parts)) if !parts.is_empty() => {
                let first = parts.remove(0);
                (first, parts)
            }
            (None, Some(_)) => return Err("parts: the list is empty".into()),
            (Some(_), Some(_)) => {
                return Err("both `model` and `parts`: a file holds one or the other".into())
            }
            (None, None) => return Err("missing field `model` (or `parts`)".into()),
        };
        Ok(Self {
            format: l.format,
            version: l.version,
            model,
            other_parts,
            mesh: l.mesh,
            fit: l.fit,
        })
    }
}

impl From<ModelFile> for Layout {
    fn from(f: ModelFile) -> Self {
        let (model, parts) = if f.other_parts.is_empty() {
            (Some(f.model), None)
        } else {
            (
                None,
                Some(std::iter::once(f.model).chain(f.other_parts).collect()),
            )
        };
        Self {
            format: f.format,
            version: f.version,
            model,
            parts,
            mesh: f.mesh,
            fit: f.fit,
        }
    }
}

/// What a fitted model file records of its fit (`fit --save`, `batch`), so that a model file
/// found later says where it came from and how well it explains that scan.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FitRecord {
    /// The scan's path as it was given to `fit` (or found by `batch`).
    pub input: String,
    /// SHA-256 of the scan file's bytes, 64 lower-case hex digits (what `sha256sum` prints).
    pub input_sha256: String,
    /// The data the fit explains: points read, less those set aside (plane, sparse).
    pub points: usize,
    /// RMS distance of those points to the model, in the scan's units.
    pub rms: f64,
    /// The same RMS as a percentage of the data's bounding-box diagonal.
    pub rms_pct: f64,
    /// The model kind kept (`se`, `se+se`, `se+st`, `se+bend`); for several parts, each
    /// part's, comma-separated in part order.
    pub model: String,
    /// The blendfit version that fitted it.
    pub blendfit: String,
    /// The length unit of the scan's coordinates and so of the model's lengths (`m`, `mm`, …,
    /// [`crate::io::normalise_units`]); absent when unknown, and in files written before it
    /// was recorded.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub units: Option<String>,
}

/// SHA-256 of a file's bytes as 64 lower-case hex digits, read in blocks (any size).
pub fn file_sha256(path: &std::path::Path) -> Result<String, crate::io::IoError> {
    use sha2::{Digest, Sha256};
    use std::io::Read;
    let unreadable = |source| crate::io::IoError::Unreadable {
        path: path.to_path_buf(),
        source,
    };
    let mut file = std::fs::File::open(path).map_err(unreadable)?;
    let mut hash = Sha256::new();
    let mut block = vec![0u8; 1 << 16];
    loop {
        let n = file.read(&mut block).map_err(unreadable)?;
        if n == 0 {
            break;
        }
        hash.update(&block[..n]);
    }
    Ok(hash.finalize().iter().map(|b| format!("{b:02x}")).collect())
}

/// SHA-256 of bytes held in memory (a scan read from standard input), as [`file_sha256`]
/// prints a file's.
pub fn bytes_sha256(bytes: &[u8]) -> String {
    use sha2::{Digest, Sha256};
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// Why a model file could not be read.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ModelFileError {
    /// The file could not be read: missing, not a regular file (a FIFO, a device), larger
    /// than [`MAX_MODEL_FILE_BYTES`](crate::io::limits::MAX_MODEL_FILE_BYTES), or refused by
    /// the operating system. The error names the file.
    #[error(transparent)]
    Read(crate::io::IoError),
    /// Not valid JSON, or a field of the wrong type / unknown field.
    #[error("{path}: line {line}, column {column}: {message}")]
    Syntax {
        /// File name.
        path: String,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What serde said.
        message: String,
    },
    /// Wrong `format` or `version`.
    #[error("{path}: {message}")]
    Header {
        /// File name.
        path: String,
        /// What is wrong.
        message: String,
    },
    /// A value outside its domain.
    #[error("{path}: model.{source}")]
    Invalid {
        /// File name.
        path: String,
        /// The validation error (names the field).
        source: crate::model::ModelError,
    },
    /// A value outside its domain in part `part` of a `parts` list.
    #[error("{path}: parts[{part}].{source}")]
    InvalidPart {
        /// File name.
        path: String,
        /// The part's index in the list.
        part: usize,
        /// The validation error (names the field).
        source: crate::model::ModelError,
    },
    /// The model's surface cannot be represented in f64: its pose or size puts it beyond the
    /// f64 range, or rounding collapses it ([`crate::mesh::TriMesh::check_f64`]).
    #[error("{path}: the model's mesh cannot stand for its surface in f64: {source}")]
    Degenerate {
        /// File name.
        path: String,
        /// What is wrong with the mesh.
        source: crate::mesh::MeshDefect,
    },
    /// Mesh resolution out of range.
    #[error("{path}: mesh: {source}")]
    Mesh {
        /// File name.
        path: String,
        /// The grid error.
        source: crate::mesh::GridError,
    },
}

impl ModelFile {
    /// Wraps a model with the default resolution.
    pub fn new(model: Model, mesh: MeshResolution) -> Self {
        Self {
            format: FORMAT.into(),
            version: VERSION,
            model,
            other_parts: Vec::new(),
            mesh,
            fit: None,
        }
    }

    /// Wraps an object's parts (at least one; one part is [`ModelFile::new`]'s version 1).
    pub fn of_parts(mut parts: Vec<Model>, mesh: MeshResolution) -> Self {
        assert!(!parts.is_empty(), "an object has a part");
        let first = parts.remove(0);
        Self {
            version: if parts.is_empty() {
                VERSION
            } else {
                VERSION_PARTS
            },
            other_parts: parts,
            ..Self::new(first, mesh)
        }
    }

    /// Every part: the model, then the other parts.
    pub fn parts(&self) -> Vec<Model> {
        std::iter::once(&self.model)
            .chain(&self.other_parts)
            .cloned()
            .collect()
    }

    /// Parses and validates a model file's text; `path` names it in errors. A leading UTF-8
    /// byte-order mark (U+FEFF, which some editors write) is skipped.
    pub fn parse(text: &str, path: &str) -> Result<Self, ModelFileError> {
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let f: ModelFile = serde_json::from_str(text).map_err(|e| ModelFileError::Syntax {
            path: path.into(),
            line: e.line(),
            column: e.column(),
            message: e
                .to_string()
                .split(" at line")
                .next()
                .unwrap_or("")
                .to_string(),
        })?;
        let header = |message: String| ModelFileError::Header {
            path: path.into(),
            message,
        };
        if f.format != FORMAT {
            return Err(header(format!(
                "format: expected \"{FORMAT}\", got \"{}\"",
                f.format
            )));
        }
        if f.version != VERSION && f.version != VERSION_PARTS {
            return Err(header(format!(
                "version: this blendfit reads versions {VERSION} and {VERSION_PARTS}, got {}",
                f.version
            )));
        }
        let several = f.version == VERSION_PARTS;
        for (k, m) in f.parts().iter().enumerate() {
            m.check().map_err(|source| {
                if several {
                    ModelFileError::InvalidPart {
                        path: path.into(),
                        part: k,
                        source,
                    }
                } else {
                    ModelFileError::Invalid {
                        path: path.into(),
                        source,
                    }
                }
            })?;
        }
        f.grid().map_err(|source| ModelFileError::Mesh {
            path: path.into(),
            source,
        })?;
        Ok(f)
    }

    /// Reads and validates a model file (a regular file of at most
    /// [`MAX_MODEL_FILE_BYTES`](crate::io::limits::MAX_MODEL_FILE_BYTES)).
    pub fn read(path: &std::path::Path) -> Result<Self, ModelFileError> {
        let name = path.display().to_string();
        let bytes = crate::io::read_regular_file(
            path,
            crate::io::limits::MAX_MODEL_FILE_BYTES,
            "model file",
        )
        .map_err(ModelFileError::Read)?;
        let text = String::from_utf8_lossy(&bytes);
        Self::parse(&text, &name)
    }

    /// The model's closed triangle mesh on `grid` ([`NodeGrid::to_trimesh`]), refused as
    /// [`ModelFileError::Degenerate`] (naming `path`) when it cannot stand for the surface in
    /// f64 ([`crate::mesh::TriMesh::check_f64`]: a vertex not finite, or the shape collapsed by
    /// rounding, as a unit sphere centred at 1e308 is, to one point). A model file may hold
    /// such a model (every value is valid on its own); what is made of it is checked here.
    pub fn checked_mesh(&self, grid: &NodeGrid, path: &str) -> Result<TriMesh, ModelFileError> {
        checked(grid.to_trimesh(&self.model), path)
    }

    /// Pretty JSON text.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("a model always serializes") + "\n"
    }

    /// The node grid for this model's genus and resolution.
    pub fn grid(&self) -> Result<NodeGrid, crate::mesh::GridError> {
        NodeGrid::new(self.mesh.nu, self.mesh.nv, self.model.genus)
    }

    /// Every part's closed mesh at the file's resolution, each checked as [`Self::checked_mesh`]
    /// checks the model's, joined into one with the part index of each face
    /// ([`crate::object::joined`]).
    pub fn checked_object_mesh(&self, path: &str) -> Result<(TriMesh, Vec<u32>), ModelFileError> {
        let mut meshes = Vec::new();
        for m in self.parts() {
            let grid = NodeGrid::new(self.mesh.nu, self.mesh.nv, m.genus).map_err(|source| {
                ModelFileError::Mesh {
                    path: path.into(),
                    source,
                }
            })?;
            meshes.push(checked(grid.to_trimesh(&m), path)?);
        }
        Ok(crate::object::joined(&meshes))
    }
}

/// `mesh`, or [`ModelFileError::Degenerate`] (naming `path`) when it cannot stand for its
/// surface in f64 ([`TriMesh::check_f64`]).
fn checked(mesh: TriMesh, path: &str) -> Result<TriMesh, ModelFileError> {
    mesh.check_f64()
        .map_err(|source| ModelFileError::Degenerate {
            path: path.into(),
            source,
        })?;
    Ok(mesh)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::displacement::Displacements;
    use crate::primitive::{Primitive, Superellipsoid};

    fn sphere_file() -> String {
        ModelFile::new(
            Model::single(Primitive::Superellipsoid(Superellipsoid::sphere(1.0))),
            MeshResolution::default(),
        )
        .to_json()
    }

    #[test]
    fn round_trip() {
        let t = sphere_file();
        let f = ModelFile::parse(&t, "m.json").unwrap();
        assert_eq!(f.to_json(), t);
    }

    #[test]
    fn errors_name_the_field() {
        let t = sphere_file();
        let cases = [
            (
                t.replace("\"eps1\": 1.0", "\"eps1\": -1.0"),
                "shape.s1.eps1",
            ),
            (t.replace("\"a2\": 1.0", "\"a2\": 0.0"), "shape.s1.a2"),
            (
                t.replace("\"a2\": 1.0", "\"a2\": 1.0, \"bogus\": 3"),
                "unknown field `bogus`",
            ),
            (t.replace("\"version\": 1", "\"version\": 7"), "version"),
            (t.replace("\"nu\": 17", "\"nu\": 2"), "mesh"),
            (
                t.replace("\"genus\": 0", "\"genus\": 5"),
                "genus must be 0 or 1",
            ),
        ];
        for (text, want) in cases {
            let e = ModelFile::parse(&text, "m.json").unwrap_err().to_string();
            assert!(
                e.contains(want) && e.starts_with("m.json"),
                "{e} should mention {want}"
            );
        }
    }

    fn two_part_file() -> String {
        let sphere = Model::single(Primitive::Superellipsoid(Superellipsoid::sphere(1.0)));
        let mut small = sphere.clone();
        small.pose.center = [0.0, 0.0, 1.5];
        ModelFile::of_parts(vec![sphere, small], MeshResolution::default()).to_json()
    }

    #[test]
    fn several_parts_round_trip_as_version_2() {
        let t = two_part_file();
        let v: serde_json::Value = serde_json::from_str(&t).unwrap();
        assert_eq!(v["version"], 2);
        assert_eq!(v["parts"].as_array().unwrap().len(), 2);
        assert!(v.get("model").is_none());
        let f = ModelFile::parse(&t, "m.json").unwrap();
        assert_eq!(f.to_json(), t);
        assert_eq!(f.parts().len(), 2);
        assert_eq!(f.other_parts[0].pose.center, [0.0, 0.0, 1.5]);
        // One part is the old format, byte for byte.
        let one = ModelFile::of_parts(vec![f.model.clone()], MeshResolution::default());
        assert_eq!(one.to_json(), sphere_file());
        let (mesh, ids) = f.checked_object_mesh("m.json").unwrap();
        assert_eq!(mesh.faces.len(), ids.len());
        assert_eq!(mesh.euler_characteristic(), 4, "two closed spheres");
    }

    #[test]
    fn part_errors_name_the_part_and_the_layout() {
        let t = two_part_file();
        let second_a2 = t.rfind("\"a2\": 1.0").unwrap();
        let mut bad = t.clone();
        bad.replace_range(second_a2..second_a2 + "\"a2\": 1.0".len(), "\"a2\": -2.0");
        let cases = [
            (bad, "parts[1].shape.s1.a2"),
            (
                t.replace("\"version\": 2", "\"version\": 1"),
                "needs version 2",
            ),
            (
                sphere_file().replace("\"version\": 1", "\"version\": 2"),
                "not one `model`",
            ),
            (
                t.replace("\"version\": 2", "\"version\": 3"),
                "versions 1 and 2",
            ),
        ];
        for (text, want) in cases {
            let e = ModelFile::parse(&text, "m.json").unwrap_err().to_string();
            assert!(
                e.contains(want) && e.starts_with("m.json"),
                "{e} should mention {want}"
            );
        }
    }

    fn displaced_text() -> String {
        let mut m = Model::single(Primitive::Superellipsoid(Superellipsoid::sphere(1.0)));
        let g = NodeGrid::new(5, 6, m.genus).unwrap();
        let d = Displacements::from_fn(g, |uv| crate::math::Vec3::new(0.1 * uv.u.theta, 0.0, 0.25));
        m.displacements = Some(d);
        ModelFile::new(m, MeshResolution::default()).to_json()
    }

    fn displaced_file() -> serde_json::Value {
        serde_json::from_str(&displaced_text()).unwrap()
    }

    #[test]
    fn displacements_round_trip_and_are_validated() {
        let t = displaced_text();
        let f = ModelFile::parse(&t, "m.json").unwrap();
        assert_eq!(f.to_json(), t, "round trip");
        let v = displaced_file();
        let d = f.model.displacements.as_ref().unwrap();
        assert_eq!((d.grid().nu(), d.grid().nv(), d.values().len()), (5, 6, 17));
        assert_eq!(
            v["model"]["displacements"]["d"][0],
            serde_json::json!([-0.15707963267948966, 0.0, 0.25])
        );
        let edit = |f: &dyn Fn(&mut serde_json::Value)| {
            let mut v = displaced_file();
            f(&mut v["model"]);
            ModelFile::parse(&v.to_string(), "m.json")
                .unwrap_err()
                .to_string()
        };
        let cases = [
            (
                edit(&|m| drop(m["displacements"]["d"].as_array_mut().unwrap().pop())),
                "displacements.d: 16 vectors",
            ),
            (
                edit(&|m| m["displacements"]["nu"] = 2.into()),
                "displacements: resolution 2x6",
            ),
            (
                edit(&|m| m["displacements"]["bogus"] = 1.into()),
                "unknown field `bogus`",
            ),
            (
                edit(&|m| m["displacements"]["d"][3] = serde_json::json!([1.0, 2.0])),
                "invalid length 2",
            ),
            // 20 vectors fit the 5×6 grid of genus 1, but the sphere has genus 0.
            (
                edit(&|m| {
                    let d = m["displacements"]["d"].as_array_mut().unwrap();
                    d.extend(d.clone()[..3].iter().cloned());
                }),
                "displacements.d: 20 vectors fit a grid of genus 1, but the model has genus 0",
            ),
        ];
        for (e, want) in cases {
            assert!(
                e.contains(want) && e.starts_with("m.json"),
                "{e} should mention {want}"
            );
        }
        let mut m = f.model.clone();
        m.displacements.as_mut().unwrap().values_mut()[3].y = f64::NAN;
        let e = m.check().unwrap_err().to_string();
        assert!(e.contains("displacements.d[3][1]"), "{e}");
    }
}
