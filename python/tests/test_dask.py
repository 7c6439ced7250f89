"""The Dask example on a LocalCluster of 2 worker processes equals `blendfit batch`."""

import csv
import importlib.util
import json
import pathlib

import numpy as np
import pytest

import blendfit

from conftest import ROOT, write_xyz

distributed = pytest.importorskip("dask.distributed")

spec = importlib.util.spec_from_file_location("dask_batch", ROOT / "python" / "examples" / "dask_batch.py")
dask_batch = importlib.util.module_from_spec(spec)
spec.loader.exec_module(dask_batch)


def rows(path):
    return [json.loads(l) for l in pathlib.Path(path).read_text().splitlines() if l.strip()]


@pytest.fixture(scope="module")
def client():
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                       host="127.0.0.1", dashboard_address=None)
    c = distributed.Client(cluster)
    yield c
    c.close()
    cluster.close()


def test_dask_batch_equals_blendfit_batch(cli, client, tmp_path):
    scans = tmp_path / "scans"
    scans.mkdir()
    for k, name in enumerate(["sphere", "box", "bullet"]):
        write_xyz(scans / f"{name}.xyz", blendfit.sample(name, 300, noise=0.003, seed=k) * (k + 1))
    (scans / "short.xyz").write_text("0 0 0\n1 1 1\n")  # fails in both, recorded as its error
    (scans / "notes.md").write_text("not a scan")  # not a point-cloud extension: not listed
    flags, opts = ["--model", "se+se", "--seed", "1"], dict(model="se+se", seed=1)

    cli("batch", scans, "-o", tmp_path / "cli", "--quiet", *flags)
    got = dask_batch.run([str(scans)], str(tmp_path / "dask"), client, opts)
    want = rows(tmp_path / "cli" / "summary.jsonl")

    assert [r["file"] for r in got] == [r["file"] for r in want] == [
        str(scans / f) for f in ["box.xyz", "bullet.xyz", "short.xyz", "sphere.xyz"]]
    assert rows(tmp_path / "dask" / "summary.jsonl") == got
    for g, w in zip(got, want):
        for k in ["file", "name", "model", "genus", "rms", "rms_pct", "points"]:
            assert g[k] == w[k], (w["file"], k)
        assert (g["error"] is None) == (w["error"] is None)
        assert g["seconds"] > 0
        if w["error"] is None:
            # The model files are byte for byte those of `blendfit batch` (and of fit --save).
            name = w["name"] + ".json"
            assert (tmp_path / "dask" / name).read_text() == (tmp_path / "cli" / name).read_text()
    short = next(g for g in got if g["name"] == "short")
    assert "2 valid points; a fit needs at least 10" in short["error"]
    assert short["model"] == "" and short["genus"] is None
    # The CSV has batch's columns, and the same cells where they are not times.
    with open(tmp_path / "dask" / "summary.csv") as f:
        dask_csv = list(csv.DictReader(f))
    with open(tmp_path / "cli" / "summary.csv") as f:
        cli_csv = list(csv.DictReader(f))
    assert list(dask_csv[0]) == list(cli_csv[0]) == dask_batch.FIELDS
    for d, c in zip(dask_csv, cli_csv):
        for k in ["file", "name", "model", "genus", "points"]:
            assert d[k] == c[k]
        for k in ["rms", "rms_pct"]:
            assert (d[k] == c[k] == "") or float(d[k]) == float(c[k])
    # Both ran on the 2 worker processes.
    assert len(client.scheduler_info()["workers"]) == 2


def test_dask_batch_resume_and_globs(client, tmp_path):
    scans = tmp_path / "scans"
    scans.mkdir()
    for k in range(2):
        write_xyz(scans / f"s{k}.xyz", blendfit.sample("sphere", 200, seed=k))
    out = str(tmp_path / "out")
    first = dask_batch.run([str(scans / "*.xyz")], out, client, dict(model="se"))
    assert [r["name"] for r in first] == ["s0", "s1"] and all(r["error"] is None for r in first)
    # A rerun fits nothing: the rows are the earlier ones, times included.
    again = dask_batch.run([str(scans / "*.xyz")], out, client, dict(model="se"))
    assert again == first
    forced = dask_batch.run([str(scans / "*.xyz")], out, client, dict(model="se"), force=True)
    assert [r["rms"] for r in forced] == [r["rms"] for r in first]
    assert [r["seconds"] for r in forced] != [r["seconds"] for r in first]
    with pytest.raises(ValueError, match="no file matches"):
        dask_batch.run([str(scans / "*.ply")], out, client)


def test_dask_batch_object_store_prefix(client, tmp_path):
    """An fsspec URL prefix (file:// here; s3:// with s3fs is the same code path)."""
    pytest.importorskip("fsspec")
    scans = tmp_path / "bucket" / "scans"
    scans.mkdir(parents=True)
    write_xyz(scans / "a.xyz", blendfit.sample("box", 200, seed=1))
    got = dask_batch.run([f"file://{scans}"], str(tmp_path / "out"), client, dict(model="se"))
    assert [r["file"] for r in got] == [f"file://{scans}/a.xyz"]
    local = blendfit.fit_file(scans / "a.xyz", model="se").report
    assert got[0]["rms"] == local["rms"] and got[0]["error"] is None
