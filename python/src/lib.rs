//! Python bindings of blendfit (the `blendfit` module): a thin layer over the library.
//!
//! Everything a fit does is the library's: the options are checked by `FitOptions`'
//! builders, the points are the finite rows of the array (as the CLI drops non-finite points
//! and counts them in the report's `dropped`), the report is `FitReport` serialised with
//! serde_json (the fields of `blendfit fit --json`), the model file is `ModelFile`'s JSON. The
//! GIL is released while a fit runs.

use blendfit::cloud::PointCloud;
use blendfit::fit::{
    self as lib_fit, Correspondence, FitOptions, ModelKind, OptionError, Robust, Solver,
    BLEND_NAMES,
};
use blendfit::io::model_file::{FitRecord, MeshResolution, ModelFile};
use blendfit::mesh::NodeGrid;
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2, PyReadonlyArrayDyn};
use pyo3::conversion::FromPyObjectOwned;
use pyo3::exceptions::{
    PyFileExistsError, PyFileNotFoundError, PyImportError, PyTypeError, PyValueError,
};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString, PyTuple};
use std::path::{Path, PathBuf};

/// Mesh resolution of `FitResult.mesh()` and of a fitted model's file, as `blendfit fit`'s
/// default `--mesh-resolution` (65×65 nodes).
const OUTPUT_MESH: (usize, usize) = (65, 65);

/// The keyword options of `fit` and `fit_file` besides `model` (the CLI's fit flags).
const OPTION_NAMES: &[&str] = &[
    "solver",
    "correspondence",
    "deform",
    "knots",
    "blend",
    "grid",
    "robust",
    "genus_change",
    "support_plane_removal",
    "sparse_point_removal",
    "visibility",
    "restarts",
    "nested_start",
    "seed",
    "max_seconds",
    "max_iterations",
];

fn value_error(msg: impl Into<String>) -> PyErr {
    PyValueError::new_err(msg.into())
}

/// An option the library refused, named as the Python keyword.
fn option_error(name: &str, e: OptionError) -> PyErr {
    value_error(format!("{name} = {}: {}", e.value, e.why))
}

/// The library's error text with its causes, as the CLI prints it (`a: b: c`).
fn message(e: &dyn std::error::Error) -> String {
    let mut s = e.to_string();
    let mut src = e.source();
    while let Some(c) = src {
        let t = c.to_string();
        if !s.contains(&t) {
            s += ": ";
            s += &t;
        }
        src = c.source();
    }
    s
}

/// `v` as a `T`, or a TypeError naming the option and the expected type.
fn get<'py, T: FromPyObjectOwned<'py>>(
    v: &Bound<'py, PyAny>,
    name: &str,
    what: &str,
) -> PyResult<T> {
    v.extract::<T>().map_err(|_| {
        let got = v
            .get_type()
            .name()
            .map(|n| n.to_string())
            .unwrap_or_else(|_| "?".into());
        PyTypeError::new_err(format!("{name}: expected {what}, got {got}"))
    })
}

/// One of `allowed` (a string option).
fn choice<'a>(v: &Bound<'_, PyAny>, name: &str, allowed: &[&'a str]) -> PyResult<&'a str> {
    let s: String = get(v, name, "a str")?;
    allowed.iter().find(|a| **a == s).copied().ok_or_else(|| {
        value_error(format!(
            "{name} = {s:?}: expected one of {}",
            allowed.join(", ")
        ))
    })
}

/// A non-negative integer option (a negative one is a ValueError, not an overflow).
fn count(v: &Bound<'_, PyAny>, name: &str) -> PyResult<u64> {
    let n: i128 = get(v, name, "an int")?;
    u64::try_from(n)
        .map_err(|_| value_error(format!("{name} = {n}: must be a non-negative integer")))
}

/// `"NUxNV"` or `(nu, nv)`.
fn grid_option(v: &Bound<'_, PyAny>, name: &str) -> PyResult<(usize, usize)> {
    if let Ok(s) = v.cast::<PyString>() {
        let s = s.to_string();
        let parsed = s
            .split_once(['x', 'X'])
            .and_then(|(a, b)| Some((a.trim().parse().ok()?, b.trim().parse().ok()?)));
        return parsed
            .ok_or_else(|| value_error(format!("{name} = {s:?}: expected NUxNV, e.g. \"17x17\"")));
    }
    let (a, b): (Bound<PyAny>, Bound<PyAny>) = get(v, name, "\"NUxNV\" or a pair of ints")?;
    Ok((count(&a, name)? as usize, count(&b, name)? as usize))
}

/// The library's options for `model` and the keyword options (validated by the library).
fn options(model: &str, kw: Option<&Bound<'_, PyDict>>) -> PyResult<FitOptions> {
    let (kind, mut bend) = match model {
        "auto" => (ModelKind::Auto, false),
        "se" => (ModelKind::Se, false),
        "se+bend" => (ModelKind::Se, true),
        "se+se" => (ModelKind::SeSe, false),
        "se+st" => (ModelKind::SeSt, false),
        _ => {
            return Err(value_error(format!(
                "model = {model:?}: expected one of auto, se, se+bend, se+se, se+st"
            )))
        }
    };
    let mut taper = false;
    let mut o = FitOptions::DEFAULT.with_model(kind);
    let Some(kw) = kw else {
        return Ok(o.with_deform(taper, bend));
    };
    for (k, v) in kw.iter() {
        let key: String = k.extract()?;
        let v = &v;
        let name = key.as_str();
        let flag = |v: &Bound<PyAny>| get::<bool>(v, name, "a bool");
        o = match name {
            "solver" => o.with_solver(match choice(v, name, &["lm", "dynamics"])? {
                "lm" => Solver::Lm,
                _ => Solver::Dynamics,
            }),
            "correspondence" => {
                o.with_correspondence(match choice(v, name, &["surface", "node"])? {
                    "surface" => Correspondence::Surface,
                    _ => Correspondence::Node,
                })
            }
            "robust" => o.with_robust(match choice(v, name, &["cauchy", "none"])? {
                "cauchy" => Robust::Cauchy { k: 2.5 },
                _ => Robust::None,
            }),
            "deform" => {
                let items: Vec<String> = if v.is_none() {
                    Vec::new()
                } else if let Ok(s) = v.cast::<PyString>() {
                    s.to_string()
                        .split(',')
                        .map(|s| s.trim().to_string())
                        .filter(|s| !s.is_empty())
                        .collect()
                } else if v.cast::<PyList>().is_ok() || v.cast::<PyTuple>().is_ok() {
                    get(v, name, "a list of str")?
                } else {
                    return Err(PyTypeError::new_err(format!(
                        "deform: expected \"taper\", \"bend\", \"taper,bend\", a list of those or None, got {}",
                        v.get_type().name()?
                    )));
                };
                for it in items {
                    match it.as_str() {
                        "taper" => taper = true,
                        "bend" => bend = true,
                        _ => {
                            return Err(value_error(format!(
                                "deform = {it:?}: expected taper or bend"
                            )))
                        }
                    }
                }
                o
            }
            "knots" => o
                .with_knots(count(v, name)? as usize)
                .map_err(|e| option_error(name, e))?,
            "blend" => o
                .with_blend_name(choice(v, name, &BLEND_NAMES)?)
                .map_err(|e| option_error(name, e))?,
            "grid" => {
                let (nu, nv) = grid_option(v, name)?;
                o.with_grid(nu, nv).map_err(|e| option_error(name, e))?
            }
            "genus_change" => o.with_genus_change(flag(v)?),
            "support_plane_removal" => o.with_support_plane_removal(flag(v)?),
            "sparse_point_removal" => o.with_sparse_point_removal(flag(v)?),
            "visibility" => o.with_visibility(flag(v)?),
            "restarts" => o.with_restarts(flag(v)?),
            "nested_start" => o.with_nested_start(flag(v)?),
            "seed" => o.with_seed(count(v, name)?),
            "max_seconds" if v.is_none() => o,
            "max_seconds" => o
                .with_max_seconds(get(v, name, "a number of seconds or None")?)
                .map_err(|e| option_error(name, e))?,
            "max_iterations" if v.is_none() => o,
            "max_iterations" => o
                .with_max_iterations(count(v, name)? as usize)
                .map_err(|e| option_error(name, e))?,
            _ => {
                return Err(PyTypeError::new_err(format!(
                    "unknown option {name:?}; the options are model, {}",
                    OPTION_NAMES.join(", ")
                )))
            }
        };
    }
    Ok(o.with_deform(taper, bend))
}

/// The rows of an n×3 float array (any array-like NumPy converts), non-finite rows kept.
fn points_of(py: Python<'_>, points: &Bound<'_, PyAny>) -> PyResult<Vec<[f64; 3]>> {
    let np = py.import("numpy")?;
    let kw = PyDict::new(py);
    kw.set_item("dtype", np.getattr("float64")?)?;
    let arr = np
        .call_method("asarray", (points,), Some(&kw))
        .map_err(|e| value_error(format!("points: not an array of numbers ({e})")))?;
    let arr: PyReadonlyArrayDyn<f64> = arr.extract()?;
    let view = arr.as_array();
    let shape = view.shape().to_vec();
    if shape.len() != 2 || shape[1] != 3 {
        return Err(value_error(format!(
            "points: expected an array of shape (n, 3), got shape ({})",
            shape
                .iter()
                .map(|s| s.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        )));
    }
    Ok(view.outer_iter().map(|r| [r[0], r[1], r[2]]).collect())
}

/// Fits `cloud` with the GIL released; `dropped` is what the reader left out.
fn run_fit(
    py: Python<'_>,
    cloud: &PointCloud,
    dropped: usize,
    opts: &FitOptions,
) -> PyResult<lib_fit::FitResult> {
    let mut r = py
        .detach(|| lib_fit::fit(cloud, opts))
        .map_err(|e| value_error(message(&e)))?;
    r.report.dropped = dropped;
    Ok(r)
}

/// A mesh as NumPy arrays: vertices (m×3 float64), faces (k×3 int64, vertex indices).
type MeshArrays<'py> = (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<i64>>);

/// Vertices (m×3 float64) and faces (k×3 int64) of `model` on an nu×nv node mesh.
fn mesh_arrays<'py>(
    py: Python<'py>,
    model: &blendfit::model::Model,
    nu: usize,
    nv: usize,
) -> PyResult<MeshArrays<'py>> {
    let grid = NodeGrid::new(nu, nv, model.genus).map_err(|e| value_error(message(&e)))?;
    let mesh = py.detach(|| grid.to_trimesh(model));
    let v: Vec<f64> = mesh.vertices.iter().flat_map(|p| [p.x, p.y, p.z]).collect();
    let f: Vec<i64> = mesh.faces.iter().flat_map(|t| t.map(i64::from)).collect();
    let v = Array2::from_shape_vec((mesh.vertices.len(), 3), v).expect("3 coordinates a vertex");
    let f = Array2::from_shape_vec((mesh.faces.len(), 3), f).expect("3 indices a face");
    Ok((v.into_pyarray(py), f.into_pyarray(py)))
}

/// A blended deformable model with the mesh resolution of its file and, for a fitted file,
/// its fit record: what `blendfit fit --save` writes and `blendfit mesh`/`sample` read.
#[pyclass(module = "blendfit", name = "Model")]
#[derive(Clone)]
struct PyModel {
    file: ModelFile,
}

#[pymethods]
impl PyModel {
    /// Parses a model file's JSON text (validated as `blendfit` reads a model file).
    #[staticmethod]
    fn from_json(text: &str) -> PyResult<Self> {
        let file = ModelFile::parse(text, "<json>").map_err(|e| value_error(message(&e)))?;
        one_part(&file, "<json>")?;
        Ok(Self { file })
    }

    /// The model file's JSON text (as `blendfit fit --save` writes it).
    fn to_json(&self) -> String {
        self.file.to_json()
    }

    /// Writes the model file to `path`; an existing file is kept (FileExistsError) unless
    /// `overwrite`.
    #[pyo3(signature = (path, overwrite = false))]
    fn save(&self, path: PathBuf, overwrite: bool) -> PyResult<()> {
        save_file(&self.file, &path, overwrite)
    }

    /// Genus of the model's surface (0 or 1).
    #[getter]
    fn genus(&self) -> u8 {
        self.file.model.genus.into()
    }

    /// Parameter name -> value (the names of the report, e.g. `s1.a1`).
    #[getter]
    fn params(&self) -> Vec<(String, f64)> {
        self.file
            .model
            .param_names()
            .into_iter()
            .zip(self.file.model.params())
            .collect()
    }

    /// The file's fit record (input, input_sha256, points, rms, rms_pct, model, blendfit) as a
    /// dict, or None for a model that was not fitted.
    #[getter]
    fn fit<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        match &self.file.fit {
            None => Ok(None),
            Some(r) => Ok(Some(json_loads(
                py,
                &serde_json::to_string(r).expect("a record serializes"),
            )?)),
        }
    }

    /// `(vertices (m×3 float64), faces (k×3 int64))` of the surface on an nu×nv node mesh
    /// (default: the file's resolution).
    #[pyo3(signature = (nu = None, nv = None))]
    fn mesh<'py>(
        &self,
        py: Python<'py>,
        nu: Option<usize>,
        nv: Option<usize>,
    ) -> PyResult<MeshArrays<'py>> {
        let nu = nu.unwrap_or(self.file.mesh.nu);
        let nv = nv.unwrap_or(self.file.mesh.nv);
        mesh_arrays(py, &self.file.model, nu, nv)
    }

    fn __eq__(&self, other: &Self) -> bool {
        self.file == other.file
    }

    /// Pickles as its JSON text (so models travel to Dask or multiprocessing workers).
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, (String,))> {
        let ctor = slf.get_type().getattr("from_json")?;
        Ok((ctor, (slf.borrow().file.to_json(),)))
    }

    fn __repr__(&self) -> String {
        let m = &self.file.model;
        format!(
            "Model(genus={}, parameters={})",
            u8::from(m.genus),
            m.param_names().len()
        )
    }
}

/// Writes `file` to `path`; an existing file is kept (FileExistsError) unless `overwrite`.
fn save_file(file: &ModelFile, path: &Path, overwrite: bool) -> PyResult<()> {
    blendfit::io::write_text(path, &file.to_json(), overwrite).map_err(|e| {
        let m = message(&e);
        if matches!(e, blendfit::io::IoError::AlreadyExists { .. }) {
            PyFileExistsError::new_err(m)
        } else {
            value_error(m)
        }
    })
}

fn json_loads<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyAny>> {
    py.import("json")?.call_method1("loads", (text,))
}

/// The result of a fit: the model, its parameters and standard errors, the report.
#[pyclass(module = "blendfit", name = "FitResult", frozen)]
struct PyFitResult {
    result: lib_fit::FitResult,
    model: PyModel,
}

#[pymethods]
impl PyFitResult {
    /// The fitted model (save it with `.model.save(path)`).
    #[getter]
    fn model(&self) -> PyModel {
        self.model.clone()
    }

    /// Parameter name -> value, in the report's order and units.
    #[getter]
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for p in &self.result.report.parameters {
            d.set_item(&p.name, p.value)?;
        }
        Ok(d)
    }

    /// Parameter name -> standard error (None for a parameter held fixed).
    #[getter]
    fn std_errors<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for p in &self.result.report.parameters {
            d.set_item(&p.name, p.std_error)?;
        }
        Ok(d)
    }

    /// The report as a dict: the fields of `blendfit fit --json`.
    #[getter]
    fn report<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let text =
            serde_json::to_string(&self.result.report).map_err(|e| value_error(e.to_string()))?;
        json_loads(py, &text)
    }

    /// `(vertices (m×3 float64), faces (k×3 int64))` of the fitted surface on an nu×nv node
    /// mesh (65×65 as `blendfit fit --mesh` writes).
    #[pyo3(signature = (nu = OUTPUT_MESH.0, nv = OUTPUT_MESH.1))]
    fn mesh<'py>(&self, py: Python<'py>, nu: usize, nv: usize) -> PyResult<MeshArrays<'py>> {
        mesh_arrays(py, &self.result.model, nu, nv)
    }

    /// The mesh as a `trimesh.Trimesh` (vertices and faces as `mesh()` gives them, not merged
    /// or reordered). ImportError without the trimesh package.
    #[pyo3(signature = (nu = OUTPUT_MESH.0, nv = OUTPUT_MESH.1))]
    fn to_trimesh<'py>(
        &self,
        py: Python<'py>,
        nu: usize,
        nv: usize,
    ) -> PyResult<Bound<'py, PyAny>> {
        let tm = py.import("trimesh").map_err(|e| {
            PyImportError::new_err(format!(
                "FitResult.to_trimesh needs the trimesh package (pip install trimesh): {e}"
            ))
        })?;
        let (v, f) = self.mesh(py, nu, nv)?;
        let kw = PyDict::new(py);
        kw.set_item("vertices", v)?;
        kw.set_item("faces", f)?;
        kw.set_item("process", false)?;
        tm.getattr("Trimesh")?.call((), Some(&kw))
    }

    /// The mesh as an `open3d.geometry.TriangleMesh`. ImportError without the open3d package.
    #[pyo3(signature = (nu = OUTPUT_MESH.0, nv = OUTPUT_MESH.1))]
    fn to_open3d<'py>(&self, py: Python<'py>, nu: usize, nv: usize) -> PyResult<Bound<'py, PyAny>> {
        let o3d = py.import("open3d").map_err(|e| {
            PyImportError::new_err(format!(
                "FitResult.to_open3d needs the open3d package (pip install open3d): {e}"
            ))
        })?;
        let (v, f) = self.mesh(py, nu, nv)?;
        let f = f.call_method1("astype", ("int32",))?;
        let util = o3d.getattr("utility")?;
        let v = util.getattr("Vector3dVector")?.call1((v,))?;
        let f = util.getattr("Vector3iVector")?.call1((f,))?;
        let m = o3d
            .getattr("geometry")?
            .getattr("TriangleMesh")?
            .call1((v, f))?;
        m.call_method0("compute_vertex_normals")?;
        Ok(m)
    }

    fn __repr__(&self) -> String {
        let r = &self.result.report;
        format!(
            "FitResult(model={:?}, genus={}, points={}, rms={:.6e}, rms_pct={:.4})",
            r.model, r.genus, r.points, r.rms, r.rms_pct
        )
    }
}

fn wrap(result: lib_fit::FitResult, record: Option<FitRecord>) -> PyFitResult {
    let mut file = ModelFile::new(
        result.model.clone(),
        MeshResolution {
            nu: OUTPUT_MESH.0,
            nv: OUTPUT_MESH.1,
        },
    );
    file.fit = record;
    PyFitResult {
        result,
        model: PyModel { file },
    }
}

/// The unit name `units` as `--units` takes it (`metres` → `m`), or a `ValueError`.
fn units_arg(units: Option<&str>) -> PyResult<Option<String>> {
    units
        .map(|u| {
            blendfit::io::normalise_units(u).ok_or_else(|| {
                value_error(format!(
                    "units: '{u}' is not a unit name: expected 1 to {} letters, digits, spaces \
                     or -_.µ, e.g. m, mm, metres",
                    blendfit::io::MAX_UNIT_CHARS
                ))
            })
        })
        .transpose()
}

/// Fits a model to `points` (an n×3 array; rows with a NaN or infinite coordinate are
/// dropped and counted in the report's `dropped`, as `blendfit fit` does with a file).
/// `units` names the points' length unit (as `--units`: the report's `units` and its lengths).
#[pyfunction]
#[pyo3(signature = (points, model = "auto", units = None, **options))]
fn fit(
    py: Python<'_>,
    points: &Bound<'_, PyAny>,
    model: &str,
    units: Option<&str>,
    options: Option<&Bound<'_, PyDict>>,
) -> PyResult<PyFitResult> {
    let opts = self::options(model, options)?;
    let units = units_arg(units)?;
    let rows = points_of(py, points)?;
    let (cloud, dropped) =
        PointCloud::from_points_dropping_nonfinite(rows.into_iter().map(Into::into).collect());
    let mut r = run_fit(py, &cloud, dropped, &opts)?;
    r.report.set_units(units);
    Ok(wrap(r, None))
}

/// Reads a scan (.ply, .pcd, .xyz, .csv, .txt, .obj, .stl, .las, .laz) and fits it as `blendfit fit FILE`
/// with the same options does; the model's file records the fit (input, SHA-256, quality) as
/// `blendfit fit --save` does.
/// `units` overrides the unit the header states, as `--units` does.
#[pyfunction]
#[pyo3(signature = (path, model = "auto", units = None, **options))]
fn fit_file(
    py: Python<'_>,
    path: PathBuf,
    model: &str,
    units: Option<&str>,
    options: Option<&Bound<'_, PyDict>>,
) -> PyResult<PyFitResult> {
    let opts = self::options(model, options)?;
    let units = units_arg(units)?;
    let loaded = py
        .detach(|| blendfit::io::read_cloud(&path))
        .map_err(|e| io_error(&e))?;
    // As `blendfit fit`: a fit error is prefixed by the file's name.
    let mut r = py
        .detach(|| lib_fit::fit(&loaded.cloud, &opts))
        .map_err(|e| value_error(format!("{}: {}", path.display(), message(&e))))?;
    r.report.dropped = loaded.dropped_nonfinite;
    // As `blendfit fit`: the unit the file's header states names the report's lengths.
    r.report.set_units(units.or_else(|| loaded.units.clone()));
    let sha = blendfit::io::model_file::file_sha256(&path).map_err(|e| io_error(&e))?;
    let record = FitRecord {
        input: path.display().to_string(),
        input_sha256: sha,
        points: r.report.points,
        rms: r.report.rms,
        rms_pct: r.report.rms_pct,
        model: r.report.model.clone(),
        blendfit: blendfit_version(),
        units: r.report.units.clone(),
    };
    Ok(wrap(r, Some(record)))
}

/// The version of the blendfit library (the `blendfit` field of a fit record).
fn blendfit_version() -> String {
    // The binding is versioned with the library (python/Cargo.toml follows ../Cargo.toml).
    env!("CARGO_PKG_VERSION").to_string()
}

fn io_error(e: &blendfit::io::IoError) -> PyErr {
    let m = message(e);
    match e {
        blendfit::io::IoError::NotFound { .. } => PyFileNotFoundError::new_err(m),
        _ => value_error(m),
    }
}

/// An object's mesh as NumPy arrays: vertices (m×3 float64), faces (k×3 int64), the part of
/// each face (k int64).
type ObjectMeshArrays<'py> = (
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray2<i64>>,
    Bound<'py, numpy::PyArray1<i64>>,
);

/// The result of `fit_object`: the object's parts, each a `FitResult`, and the report.
#[pyclass(module = "blendfit", name = "ObjectFit", frozen)]
struct PyObjectFit {
    result: blendfit::object::fit::ObjectFit,
    units: Option<String>,
}

#[pymethods]
impl PyObjectFit {
    /// Each part's fit, the part that claims the most data first.
    #[getter]
    fn parts(&self) -> Vec<PyFitResult> {
        self.result
            .parts
            .iter()
            .map(|p| wrap(p.clone(), None))
            .collect()
    }

    /// The report as a dict: the fields of `blendfit fit --parts … --json` (`object`, `parts`).
    #[getter]
    fn report<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let text = self.result.json(self.units.as_deref()).to_string();
        json_loads(py, &text)
    }

    /// `(vertices, faces, part)` of the parts' meshes written together on nu×nv node meshes:
    /// vertices m×3 float64, faces k×3 int64, the part index of each face (k int64).
    #[pyo3(signature = (nu = OUTPUT_MESH.0, nv = OUTPUT_MESH.1))]
    fn mesh<'py>(&self, py: Python<'py>, nu: usize, nv: usize) -> PyResult<ObjectMeshArrays<'py>> {
        object_mesh_arrays(py, &self.result.object(), nu, nv)
    }

    /// The fitted object (save it with `.object.save(path)`): what `fit --parts --save` writes.
    #[getter]
    fn object(&self) -> PyObjectModel {
        let mesh = MeshResolution {
            nu: OUTPUT_MESH.0,
            nv: OUTPUT_MESH.1,
        };
        PyObjectModel {
            file: ModelFile::of_parts(self.result.object().parts, mesh),
        }
    }

    fn __repr__(&self) -> String {
        let o = &self.result.report;
        format!(
            "ObjectFit(parts={}, genus={}, points={}, rms={:.6e}, rms_pct={:.4})",
            o.parts, o.genus, o.points, o.rms, o.rms_pct
        )
    }
}

/// The `(vertices, faces, part)` arrays of `object`'s parts on nu×nv node meshes.
fn object_mesh_arrays<'py>(
    py: Python<'py>,
    object: &blendfit::object::Object,
    nu: usize,
    nv: usize,
) -> PyResult<ObjectMeshArrays<'py>> {
    let (mesh, ids) = py
        .detach(|| object.to_trimesh(nu, nv))
        .map_err(|e| value_error(message(&e)))?;
    let v: Vec<f64> = mesh.vertices.iter().flat_map(|p| [p.x, p.y, p.z]).collect();
    let f: Vec<i64> = mesh.faces.iter().flat_map(|t| t.map(i64::from)).collect();
    let v = Array2::from_shape_vec((mesh.vertices.len(), 3), v).expect("3 coordinates");
    let f = Array2::from_shape_vec((mesh.faces.len(), 3), f).expect("3 indices");
    let ids: Vec<i64> = ids.into_iter().map(i64::from).collect();
    Ok((
        v.into_pyarray(py),
        f.into_pyarray(py),
        numpy::ndarray::Array1::from(ids).into_pyarray(py),
    ))
}

/// An object of one or more parts, each a `Model`: what `blendfit fit --parts --save` writes
/// (a model file of version 2) and `blendfit mesh`/`render` read. A one-part file is an
/// object of one part.
#[pyclass(module = "blendfit", name = "Object")]
#[derive(Clone)]
struct PyObjectModel {
    file: ModelFile,
}

#[pymethods]
impl PyObjectModel {
    /// Parses a model file's JSON text, of one part or several.
    #[staticmethod]
    fn from_json(text: &str) -> PyResult<Self> {
        let file = ModelFile::parse(text, "<json>").map_err(|e| value_error(message(&e)))?;
        Ok(Self { file })
    }

    /// The model file's JSON text (version 1 for one part, 2 for several).
    fn to_json(&self) -> String {
        self.file.to_json()
    }

    /// Writes the model file to `path`; an existing file is kept (FileExistsError) unless
    /// `overwrite`.
    #[pyo3(signature = (path, overwrite = false))]
    fn save(&self, path: PathBuf, overwrite: bool) -> PyResult<()> {
        save_file(&self.file, &path, overwrite)
    }

    /// Each part as a `Model` (with the file's mesh resolution), the part that claims the most
    /// data first.
    #[getter]
    fn parts(&self) -> Vec<PyModel> {
        self.file
            .parts()
            .into_iter()
            .map(|m| PyModel {
                file: ModelFile::new(m, self.file.mesh),
            })
            .collect()
    }

    /// Genus of the union's surface (of one part, its own).
    #[getter]
    fn genus(&self) -> u8 {
        match self.file.other_parts.as_slice() {
            [] => self.file.model.genus.into(),
            _ => blendfit::object::Object::new(self.file.parts()).genus(),
        }
    }

    /// `(vertices, faces, part)` of the parts' meshes on nu×nv node meshes (default: the
    /// file's resolution), as `ObjectFit.mesh`.
    #[pyo3(signature = (nu = None, nv = None))]
    fn mesh<'py>(
        &self,
        py: Python<'py>,
        nu: Option<usize>,
        nv: Option<usize>,
    ) -> PyResult<ObjectMeshArrays<'py>> {
        let object = blendfit::object::Object::new(self.file.parts());
        object_mesh_arrays(
            py,
            &object,
            nu.unwrap_or(self.file.mesh.nu),
            nv.unwrap_or(self.file.mesh.nv),
        )
    }

    fn __len__(&self) -> usize {
        self.file.other_parts.len() + 1
    }

    fn __eq__(&self, other: &Self) -> bool {
        self.file == other.file
    }

    /// Pickles as its JSON text.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, (String,))> {
        let ctor = slf.get_type().getattr("from_json")?;
        Ok((ctor, (slf.borrow().file.to_json(),)))
    }

    fn __repr__(&self) -> String {
        format!("Object(parts={})", self.file.other_parts.len() + 1)
    }
}

/// Reads a model file of one part or several as an `Object` (validated as `blendfit mesh`
/// reads it).
#[pyfunction]
fn load_object(path: PathBuf) -> PyResult<PyObjectModel> {
    Ok(PyObjectModel {
        file: read_file(&path)?,
    })
}

/// Fits `points` (an n×3 array, as `fit` takes them) as an object of several parts, as
/// `blendfit fit --parts` does: `parts` is `"auto"` (the default) or a count 1–4 (a number or its text); `model` and the options
/// apply to every part.
#[pyfunction]
#[pyo3(signature = (points, parts = None, model = "auto", units = None, **options))]
fn fit_object(
    py: Python<'_>,
    points: &Bound<'_, PyAny>,
    parts: Option<&Bound<'_, PyAny>>,
    model: &str,
    units: Option<&str>,
    options: Option<&Bound<'_, PyDict>>,
) -> PyResult<PyObjectFit> {
    // `parts` is "auto" or a count, given as a number or its text.
    let text = match parts {
        None => "auto".to_string(),
        Some(p) => match p.extract::<i64>() {
            Ok(n) => n.to_string(),
            Err(_) => p
                .extract::<String>()
                .map_err(|_| PyTypeError::new_err("parts: expected \"auto\" or a count 1-4"))?,
        },
    };
    let count: blendfit::object::fit::PartCount = text
        .parse()
        .map_err(|e: String| value_error(format!("parts: {e}")))?;
    let opts = self::options(model, options)?;
    let units = units_arg(units)?;
    let rows = points_of(py, points)?;
    let (cloud, dropped) =
        PointCloud::from_points_dropping_nonfinite(rows.into_iter().map(Into::into).collect());
    let mut result = py
        .detach(|| blendfit::object::fit::fit_object(&cloud, &opts, count))
        .map_err(|e| value_error(message(&e)))?;
    for p in &mut result.parts {
        p.report.dropped = dropped;
        p.report.set_units(units.clone());
    }
    Ok(PyObjectFit { result, units })
}

/// Reads a model file (validated as `blendfit mesh` reads it).
#[pyfunction]
fn load_model(path: PathBuf) -> PyResult<PyModel> {
    let file = read_file(&path)?;
    one_part(&file, &path.display().to_string())?;
    Ok(PyModel { file })
}

/// Reads and validates a model file (I/O errors as OSError, the rest as ValueError).
fn read_file(path: &Path) -> PyResult<ModelFile> {
    ModelFile::read(path).map_err(|e| match &e {
        blendfit::io::model_file::ModelFileError::Read(io) => io_error(io),
        _ => value_error(message(&e)),
    })
}

/// Refuses a model file of several parts (`fit --parts`), which `Model` does not hold yet.
fn one_part(file: &ModelFile, name: &str) -> PyResult<()> {
    if file.other_parts.is_empty() {
        return Ok(());
    }
    Err(value_error(format!(
        "{name}: an object of {} parts; blendfit.Model holds one model: read it with \
         blendfit.load_object (or Object.from_json)",
        file.other_parts.len() + 1
    )))
}

/// `n` points sampled from `model` (a Model or a gallery name such as "sphere"): the whole
/// surface, or with `view` (a direction toward the scanner) what an orthographic scanner
/// sees; Gaussian noise of standard deviation `noise` (model units). As `blendfit sample`.
#[pyfunction]
#[pyo3(signature = (model, n, view = None, noise = 0.0, seed = 0))]
fn sample<'py>(
    py: Python<'py>,
    model: &Bound<'py, PyAny>,
    n: usize,
    view: Option<[f64; 3]>,
    noise: f64,
    seed: u64,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let m = if let Ok(name) = model.extract::<String>() {
        blendfit::gallery::by_name(&name).ok_or_else(|| {
            let names: Vec<&str> = blendfit::gallery::gallery()
                .iter()
                .map(|(n, _)| *n)
                .collect();
            value_error(format!(
                "model = {name:?}: not a gallery model; the gallery: {}",
                names.join(", ")
            ))
        })?
    } else {
        let m = model
            .cast::<PyModel>()
            .map_err(|_| PyTypeError::new_err("model: expected a Model or a gallery name (str)"))?;
        m.borrow().file.model.clone()
    };
    let samples = py
        .detach(|| match view {
            Some(v) => blendfit::synth::sample_view(&m, n, v, noise, seed),
            None => blendfit::synth::sample_surface(&m, n, noise, seed),
        })
        .map_err(|e| value_error(message(&e)))?;
    let (cloud, _) =
        PointCloud::from_points_dropping_nonfinite(samples.iter().map(|s| s.point).collect());
    let flat: Vec<f64> = cloud
        .points()
        .iter()
        .flat_map(|p| [p.x, p.y, p.z])
        .collect();
    Ok(Array2::from_shape_vec((cloud.len(), 3), flat)
        .expect("3 coordinates a point")
        .into_pyarray(py))
}

/// The names of the gallery models (for `sample`).
#[pyfunction]
fn gallery() -> Vec<&'static str> {
    blendfit::gallery::gallery()
        .iter()
        .map(|(n, _)| *n)
        .collect()
}

/// blendfit: fit blended deformable models (superellipsoid/supertoroid blends, DeCarlo &
/// Metaxas 1996) to 3-D point clouds.
#[pymodule]
#[pyo3(name = "blendfit")]
fn blendfit_module(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(fit, m)?)?;
    m.add_function(wrap_pyfunction!(fit_file, m)?)?;
    m.add_function(wrap_pyfunction!(fit_object, m)?)?;
    m.add_function(wrap_pyfunction!(load_model, m)?)?;
    m.add_function(wrap_pyfunction!(load_object, m)?)?;
    m.add_function(wrap_pyfunction!(sample, m)?)?;
    m.add_function(wrap_pyfunction!(gallery, m)?)?;
    m.add_class::<PyModel>()?;
    m.add_class::<PyFitResult>()?;
    m.add_class::<PyObjectFit>()?;
    m.add_class::<PyObjectModel>()?;
    m.add(
        "OPTIONS",
        ["model"]
            .iter()
            .chain(OPTION_NAMES)
            .copied()
            .collect::<Vec<_>>(),
    )?;
    // The scan extensions fit_file reads, from the library (so a new reader shows up here).
    let exts: Vec<&str> = blendfit::io::CLOUD_EXTENSIONS.split(", ").collect();
    m.add("CLOUD_EXTENSIONS", exts)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
