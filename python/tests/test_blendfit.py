"""Tests of the blendfit Python package against the library's behaviour and the CLI."""

import json
import math
import pickle
import threading
import time

import numpy as np
import pytest

import blendfit

from conftest import ROOT, write_xyz


def without_seconds(report):
    """A report without its wall-clock time (the only field two identical fits differ in)."""
    return {k: v for k, v in report.items() if k != "seconds"}


# --- shapes -------------------------------------------------------------------------------


def test_sample_shapes_and_determinism():
    p = blendfit.sample("sphere", 300, seed=4)
    assert p.shape == (300, 3) and p.dtype == np.float64
    # The gallery sphere has radius 1: every noise-free sample lies on it.
    np.testing.assert_allclose(np.linalg.norm(p, axis=1), 1.0, atol=1e-9)
    np.testing.assert_array_equal(p, blendfit.sample("sphere", 300, seed=4))
    assert not np.array_equal(p, blendfit.sample("sphere", 300, seed=5))
    # One view: the points face the scanner (+z), so none is on the far side.
    v = blendfit.sample("sphere", 200, view=(0, 0, 1), seed=1)
    assert v.shape == (200, 3) and v[:, 2].min() > -1e-9


def test_mesh_shapes():
    r = blendfit.fit(blendfit.sample("sphere", 300, seed=1), model="se")
    v, f = r.mesh()
    assert v.dtype == np.float64 and f.dtype == np.int64
    assert v.shape[1] == 3 and f.shape[1] == 3
    # A genus-0 65×65 node mesh: the two pole rows fold into one vertex each and the seam
    # column into the first, 63 rows × 64 columns + 2 poles; Euler characteristic V − E + F = 2
    # with E = 3F/2 on a closed triangle mesh.
    assert v.shape[0] == 63 * 64 + 2
    assert v.shape[0] - 3 * f.shape[0] // 2 + f.shape[0] == 2
    assert f.min() == 0 and f.max() == v.shape[0] - 1
    v17, f17 = r.mesh(nu=17, nv=17)
    assert v17.shape == (15 * 16 + 2, 3)
    mv, mf = r.model.mesh(nu=17, nv=17)
    np.testing.assert_array_equal(mv, v17)
    np.testing.assert_array_equal(mf, f17)


# --- fits ---------------------------------------------------------------------------------


def test_sphere_radius_and_center_recovered():
    radius, center = 2.5, np.array([1.0, -2.0, 0.5])
    p = blendfit.sample("sphere", 800, noise=0.002, seed=7) * radius + center
    r = blendfit.fit(p, model="se")
    for a in ("s1.a1", "s1.a2", "s1.a3"):
        assert abs(r.params[a] - radius) < 0.01 * radius, (a, r.params[a])
    c = np.array([r.params["center.x"], r.params["center.y"], r.params["center.z"]])
    assert np.linalg.norm(c - center) < 0.01
    # The noise, 0.002 per coordinate on the unit sphere, is 0.005 after scaling; the distance
    # to the surface is its normal component, whose RMS is that sigma.
    assert 0.5 * 0.005 < r.report["rms"] < 1.5 * 0.005
    assert set(r.std_errors) == set(r.params)
    assert all(s is None or (s >= 0 and math.isfinite(s)) for s in r.std_errors.values())


def test_report_equals_cli_json(cli, bullet_scan, tmp_path):
    path, points = bullet_scan
    flags = ["--model", "se+se", "--seed", "3", "--knots", "7", "--grid", "13x13", "--keep-sparse"]
    saved = tmp_path / "cli.json"
    out = cli("fit", path, "--json", "--save", saved, *flags)
    want = json.loads(out.stdout)
    opts = dict(model="se+se", seed=3, knots=7, grid="13x13", sparse_point_removal=False)
    got = blendfit.fit_file(str(path), **opts)
    assert without_seconds(got.report) == without_seconds(want)
    assert want["dropped"] == 1
    # The model file equals `fit --save`'s (the fit record names the same input and digest).
    assert got.model.to_json() == saved.read_text()
    assert got.model.fit["input"] == str(path)
    # The same points as an array: the same fit (the NaN row dropped and counted).
    arr = blendfit.fit(points, **opts)
    assert without_seconds(arr.report) == without_seconds(want)
    assert arr.params == {p["name"]: p["value"] for p in want["parameters"]}
    assert arr.std_errors == {p["name"]: p["std_error"] for p in want["parameters"]}


def test_options_map_to_the_cli_flags(cli, bullet_scan):
    path, _ = bullet_scan
    flags = ["--model", "se", "--solver", "dynamics", "--correspondence", "node", "--robust", "none",
             "--deform", "taper,bend", "--no-visibility", "--no-restarts", "--keep-planes",
             "--max-iterations", "60"]
    want = json.loads(cli("fit", path, "--json", *flags).stdout)
    got = blendfit.fit_file(path, model="se", solver="dynamics", correspondence="node", robust="none",
                            deform=["taper", "bend"], visibility=False, restarts=False,
                            support_plane_removal=False, max_iterations=60)
    assert without_seconds(got.report) == without_seconds(want)
    assert got.report["iterations"] <= 60 and got.report["solver"] == "dynamics"
    # se+bend is se with bending, as on the command line.
    a = blendfit.fit_file(path, model="se+bend", max_iterations=40)
    b = blendfit.fit_file(path, model="se", deform="bend", max_iterations=40)
    assert a.model == b.model


def test_nan_rows_dropped_and_counted():
    p = blendfit.sample("box", 300, seed=3)
    q = np.insert(p, [0, 100, 300], [[np.nan, 0, 0], [0, np.inf, 0], [0, 0, -np.inf]], axis=0)
    a, b = blendfit.fit(p, model="se"), blendfit.fit(q, model="se")
    assert b.report["dropped"] == 3 and a.report["dropped"] == 0
    assert b.report["points"] == a.report["points"] == 300
    assert a.params == b.params


def test_gil_released_during_fit():
    p = blendfit.sample("bullet", 2000, seed=1)
    done = []
    t = threading.Thread(target=lambda: done.append(blendfit.fit(p, model="se+se")))
    start = time.perf_counter()
    t.start()
    ticks, gap, last = 0, 0.0, time.perf_counter()
    while t.is_alive():
        now = time.perf_counter()
        gap, last = max(gap, now - last), now
        ticks += 1
        time.sleep(0.001)
    took = time.perf_counter() - start
    assert done and took > 0.3, took
    # With the GIL held for the fit, this loop would stall for the whole fit.
    assert gap < took / 3, (gap, took)


# --- errors -------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "points, text",
    [
        (np.zeros((10, 2)), "shape (n, 3), got shape (10, 2)"),
        (np.zeros(30), "got shape (30)"),
        (np.zeros((2, 5, 3)), "got shape (2, 5, 3)"),
        ([["a", "b", "c"]], "points: not an array of numbers"),
        (np.zeros((5, 3)), "5 valid points; a fit needs at least 10"),
        (np.full((50, 3), np.nan), "0 valid points; a fit needs at least 10"),
        (np.ones((50, 3)), "no extent"),
    ],
)
def test_bad_points_raise_value_error(points, text):
    with pytest.raises(ValueError) as e:
        blendfit.fit(points, model="se")
    assert text in str(e.value)


@pytest.mark.parametrize(
    "kwargs, error, text",
    [
        (dict(knotz=9), TypeError, "unknown option \"knotz\""),
        (dict(model="cube"), ValueError, "model = \"cube\": expected one of auto, se, se+bend"),
        (dict(knots=2), ValueError, "knots = 2: must be in 3..=64"),
        (dict(knots=-1), ValueError, "knots = -1: must be a non-negative integer"),
        (dict(knots="9"), TypeError, "knots: expected an int, got str"),
        (dict(grid="17"), ValueError, "grid = \"17\": expected NUxNV"),
        (dict(grid=(3, 17)), ValueError, "grid = 3x17: each side must be in 4..=257"),
        (dict(solver="newton"), ValueError, "solver = \"newton\": expected one of lm, dynamics"),
        (dict(deform="twist"), ValueError, "deform = \"twist\": expected taper or bend"),
        (dict(visibility=1), TypeError, "visibility: expected a bool, got int"),
        (dict(max_seconds=0.0), ValueError, "max_seconds = 0: must be a positive number of seconds"),
        (dict(max_iterations=0), ValueError, "max_iterations = 0: must be >= 1"),
        (dict(blend="bspline"), ValueError, "blend = \"bspline\": expected one of spline, transition, both, auto"),
        (dict(model="se+se", blend="both"), ValueError, "is for --model auto"),
        (dict(model="se+st", blend="transition"), ValueError, "se+st needs the spline"),
    ],
)
def test_bad_options(kwargs, error, text):
    p = blendfit.sample("sphere", 50)
    with pytest.raises(error) as e:
        blendfit.fit(p, **kwargs)
    assert text in str(e.value)


def test_blend_transition_fits_three_blending_parameters():
    """`blend="transition"` is `--blend transition`: se+se with 5 + 5 + 3 shape parameters and
    the report's `transition`; the default spline has 5 + 5 + 17 and none."""
    p = blendfit.sample("light_bulb", 400, noise=0.01, seed=2)
    t = blendfit.fit(p, model="se+se", blend="transition", max_iterations=60)
    assert t.report["shape_parameters"] == 13
    assert t.report["transition"]["width"] > 0
    s = blendfit.fit(p, model="se+se", max_iterations=60)
    assert s.report["shape_parameters"] == 27
    assert s.report.get("transition") is None


def test_units_name_the_lengths(tmp_path):
    """`units` is `--units`: normalised, in the report's `units` and the length parameters'
    `unit`; `fit_file`'s overrides the header's; a non-name is a ValueError."""
    p = blendfit.sample("sphere", 300, noise=0.005, seed=1)
    r = blendfit.fit(p, model="se", units="Millimetres")
    assert r.report["units"] == "mm"
    assert {q["unit"] for q in r.report["parameters"] if q["name"] in ("s1.a1", "s1.a2", "s1.a3")} == {"mm"}
    assert blendfit.fit(p, model="se").report["units"] is None
    path = tmp_path / "s.xyz"
    write_xyz(path, p)
    assert blendfit.fit_file(path, model="se", units="m").report["units"] == "m"
    with pytest.raises(ValueError) as e:
        blendfit.fit(p, model="se", units="m; rm")
    assert "not a unit name" in str(e.value)


def test_file_errors_name_the_file(tmp_path):
    with pytest.raises(FileNotFoundError) as e:
        blendfit.fit_file(tmp_path / "none.ply")
    assert "none.ply" in str(e.value)
    bad = tmp_path / "short.xyz"
    bad.write_text("0 0 0\n1 1 1\n")
    with pytest.raises(ValueError) as e:
        blendfit.fit_file(bad)
    assert str(e.value) == f"{bad}: 2 valid points; a fit needs at least 10"
    junk = tmp_path / "junk.ply"
    junk.write_bytes(b"not a ply\n")
    with pytest.raises(ValueError) as e:
        blendfit.fit_file(junk)
    assert "junk.ply" in str(e.value)
    with pytest.raises(ValueError) as e:
        blendfit.sample("sphere", 10, noise=-1.0)
    assert "noise sigma -1 must be finite and >= 0" in str(e.value)
    with pytest.raises(ValueError) as e:
        blendfit.sample("cube", 10)
    assert "not a gallery model" in str(e.value) and "sphere" in str(e.value)


# --- meshes -------------------------------------------------------------------------------


def test_trimesh_round_trip():
    trimesh = pytest.importorskip("trimesh")
    r = blendfit.fit(blendfit.sample("sphere", 500, seed=2) * 2.0, model="se")
    v, f = r.mesh()
    m = r.to_trimesh()
    assert isinstance(m, trimesh.Trimesh)
    assert m.is_watertight and m.is_winding_consistent
    assert len(m.vertices) == len(v) and len(m.faces) == len(f)
    np.testing.assert_array_equal(m.faces, f)
    # Outward faces: a positive volume, within the 65×65 mesh's chord error of 4/3 π 2³.
    assert m.volume == pytest.approx(4 / 3 * math.pi * 8, rel=0.01)
    # Through trimesh's own file format and back: the same mesh.
    back = trimesh.load(trimesh.util.wrap_as_stream(m.export(file_type="ply")), file_type="ply",
                        process=False)
    assert back.is_watertight and len(back.vertices) == len(v) and len(back.faces) == len(f)


def test_open3d_import_error_or_mesh():
    r = blendfit.fit(blendfit.sample("sphere", 200, seed=2), model="se")
    try:
        import open3d  # noqa: F401
    except ImportError:
        with pytest.raises(ImportError) as e:
            r.to_open3d()
        assert "pip install open3d" in str(e.value)
    else:
        m = r.to_open3d()
        assert len(m.vertices) == len(r.mesh()[0]) and m.is_watertight()


# --- model files --------------------------------------------------------------------------


def test_model_save_load(tmp_path, cli):
    r = blendfit.fit(blendfit.sample("bullet", 400, seed=2), model="se+se")
    path = tmp_path / "m.json"
    r.model.save(path)
    back = blendfit.load_model(path)
    assert back == r.model and back.to_json() == r.model.to_json()
    assert dict(back.params) == {k: v for k, v in r.params.items()}
    np.testing.assert_array_equal(back.mesh()[0], r.mesh()[0])
    assert pickle.loads(pickle.dumps(back)) == back
    # Nothing is overwritten unless asked.
    path.write_text("mine")
    with pytest.raises(FileExistsError):
        r.model.save(path)
    assert path.read_text() == "mine"
    r.model.save(path, overwrite=True)
    assert blendfit.load_model(path) == r.model
    # The CLI reads it, and its mesh of the file is the package's.
    obj = tmp_path / "m.obj"
    cli("mesh", path, "-o", obj)
    lines = obj.read_text().splitlines()
    assert sum(1 for l in lines if l.startswith("v ")) == len(r.mesh()[0])
    # Sampling a loaded model works as sampling the gallery.
    assert blendfit.sample(back, 50).shape == (50, 3)
    # A file the library refuses: the error names the field.
    path.write_text(r.model.to_json().replace('"genus": 0', '"genus": 3'))
    with pytest.raises(ValueError) as e:
        blendfit.load_model(path)
    assert "genus" in str(e.value)
    with pytest.raises(FileNotFoundError):
        blendfit.load_model(tmp_path / "none.json")


def test_real_scan_equals_cli(cli):
    """A real Kinect scan (../shared/data/real, beside the repository; not shipped in it),
    fitted with the defaults: the report is `blendfit fit --json`'s."""
    scan = ROOT.parent / "shared" / "data" / "real" / "pcl_milk_carton_kinect_2k.ply"
    if not scan.is_file():
        pytest.skip(f"{scan}: the real scans are not here")
    want = json.loads(cli("fit", scan, "--json").stdout)
    got = blendfit.fit_file(scan)
    assert without_seconds(got.report) == without_seconds(want)
    # The default is auto: the candidates and the choice are in the report, as in the CLI's.
    assert got.report["candidates"] and got.report["selected_by"] == want["selected_by"]
    # The PLY says `comment units metres`: the unit names the lengths, as in the CLI's.
    assert got.report["units"] == want["units"] == "m"
    assert got.model.fit["units"] == "m"
    v, f = got.mesh()
    assert len(v) > 0 and np.isfinite(v).all()


def test_fit_object_finds_two_balls():
    a = blendfit.sample("sphere", 800, noise=0.005, seed=1)
    b = blendfit.sample("sphere", 800, noise=0.005, seed=2) * 0.6 + np.array([3.0, 0.0, 0.0])
    o = blendfit.fit_object(np.vstack([a, b]), parts="auto", model="se")
    rep = o.report
    assert rep["object"]["parts"] == 2 and len(rep["parts"]) == 2
    assert sorted(rep["object"]["part_points"]) == [800, 800]
    centres = sorted(p.params["center.x"] for p in o.parts)
    assert abs(centres[0]) < 0.02 and abs(centres[1] - 3.0) < 0.02
    v, f, part = o.mesh(nu=17, nv=17)
    assert f.shape[0] == part.shape[0] and set(part.tolist()) == {0, 1}
    assert "parts=2" in repr(o)
    with pytest.raises(ValueError, match="parts"):
        blendfit.fit_object(a, parts="7")


def test_an_object_round_trips_through_its_file(tmp_path):
    rng = np.random.default_rng(5)
    a = rng.normal(size=(700, 3))
    a /= np.linalg.norm(a, axis=1, keepdims=True)
    b = a * 0.6 + [2.2, 0.0, 0.0]
    o = blendfit.fit_object(np.vstack([a, b]), parts=2, model="se")
    obj = o.object
    assert len(obj) == 2 and len(obj.parts) == 2
    assert obj.genus == 0
    path = tmp_path / "two.json"
    obj.save(path)
    back = blendfit.load_object(path)
    assert back == obj
    assert blendfit.Object.from_json(obj.to_json()) == obj
    v, f, part = back.mesh(17, 17)
    assert v.shape[1] == 3 and f.shape[0] == part.shape[0]
    assert set(part.tolist()) == {0, 1}
    # Each part is a Model of its own; a Model does not read a file of two parts.
    assert all(isinstance(m, blendfit.Model) for m in back.parts)
    with pytest.raises(ValueError, match="load_object"):
        blendfit.load_model(path)
    with pytest.raises(FileExistsError):
        obj.save(path)
    # A one-part file is an object of one part.
    one = tmp_path / "one.json"
    back.parts[0].save(one)
    assert len(blendfit.load_object(one)) == 1
