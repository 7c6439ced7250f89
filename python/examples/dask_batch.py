#!/usr/bin/env python3
"""Fit many scans as Dask tasks, on one machine or a cluster, with `blendfit batch`'s summary.

    python dask_batch.py SCANS... -o OUT [--workers N | --scheduler ADDRESS] [fit options]

SCANS are files, folders (the point-cloud files directly inside) and quoted glob patterns, as
for `blendfit batch`, or object-store URLs (``s3://bucket/scans/*.ply``, any fsspec protocol;
needs fsspec and the protocol's package, e.g. s3fs). Each scan is one task that calls
``blendfit.fit_file``; the client writes, as `blendfit batch` does:

- ``OUT/NAME.json``: the model file with its fit record (equal to `blendfit fit --save`'s);
- ``OUT/summary.jsonl`` (a line per scan as it finishes, rewritten in scan order at the end)
  and ``OUT/summary.csv``: one row per scan with the columns file, name, model, genus, rms,
  rms_pct, points, units, seconds, error (rms in the scan's units, which `units` names when its
  header does, rms_pct in % of its bounding-box diagonal, seconds of wall time of the task).

A failed scan is its row's error and does not stop the others. A rerun skips the scans whose
row says they were fitted and whose model file is there; ``--force`` fits them again. Meshes
are not written: ``blendfit mesh OUT/NAME.json -o NAME.obj`` makes one from a model file.

Dask does the scheduling (no scheduler of ours): without ``--scheduler`` a LocalCluster of
``--workers`` processes on the loopback interface; with it, an existing cluster, whose workers
need the blendfit package installed and the scans readable (a shared folder or an object store).
"""

import argparse
import csv
import glob
import json
import os
import pathlib
import sys
import tempfile
import time

FIELDS = ["file", "name", "model", "genus", "rms", "rms_pct", "points", "units", "seconds", "error"]
SUMMARY_JSONL = "summary.jsonl"
SUMMARY_CSV = "summary.csv"


def _extensions():
    import blendfit

    return {"." + e for e in blendfit.CLOUD_EXTENSIONS}


def scans(inputs):
    """The scans named by `inputs`, in `blendfit batch`'s order: each input in turn (a folder's
    files sorted, a glob's matches sorted), repeats removed. ValueError for a glob or prefix
    that matches nothing."""
    exts = _extensions()
    out = []
    for arg in inputs:
        if "://" in arg:
            import fsspec

            fs, _, paths = fsspec.get_fs_token_paths(arg)  # a glob is expanded here
            if not any(c in arg for c in "*?[") and paths and fs.isdir(paths[0]):
                paths = fs.find(paths[0])  # a prefix: every scan under it
            found = sorted(
                fs.unstrip_protocol(p)
                for p in paths
                if pathlib.PurePosixPath(p).suffix.lower() in exts
            )
            if not found:
                raise ValueError(f"{arg}: no scan at this address")
            out.extend(found)
        elif os.path.isdir(arg):
            found = sorted(
                os.path.join(arg, e)
                for e in os.listdir(arg)
                if os.path.isfile(os.path.join(arg, e)) and pathlib.Path(e).suffix.lower() in exts
            )
            out.extend(found)
        elif os.path.exists(arg) or not any(c in arg for c in "*?["):
            out.append(arg)
        else:
            found = sorted(glob.glob(arg))
            if not found:
                raise ValueError(f"{arg}: no file matches this pattern")
            out.extend(found)
    seen = set()
    return [s for s in out if not (s in seen or seen.add(s))]


def names(files):
    """An output name per scan: its file stem, made unique by -2, -3, ... in scan order."""
    used, out = set(), []
    for f in files:
        stem = pathlib.PurePosixPath(f.split("://", 1)[-1]).stem or "scan"
        name, k = stem, 1
        while name in used:
            k += 1
            name = f"{stem}-{k}"
        used.add(name)
        out.append(name)
    return out


def fit_one(file, name, options):
    """One task: fits `file` with blendfit.fit_file(**options) and returns (row, model file
    JSON or None). Runs on a worker; an object-store scan is copied to a temporary file first."""
    import blendfit

    start = time.perf_counter()
    row = dict(file=file, name=name, model="", genus=None, rms=None, rms_pct=None, points=None,
               units=None, seconds=0.0, error=None)
    model_json = None
    try:
        if "://" in file:
            import fsspec

            with tempfile.TemporaryDirectory() as tmp:
                local = os.path.join(tmp, pathlib.PurePosixPath(file.split("://", 1)[1]).name)
                with fsspec.open(file, "rb") as src, open(local, "wb") as dst:
                    dst.write(src.read())
                r = blendfit.fit_file(local, **options)
        else:
            r = blendfit.fit_file(file, **options)
        rep = r.report
        row.update(model=rep["model"], genus=rep["genus"], rms=rep["rms"], rms_pct=rep["rms_pct"],
                   points=rep["points"], units=rep.get("units"))
        model_json = r.model.to_json()
    except Exception as e:  # a failed scan is its row's error, as in `blendfit batch`
        row["error"] = str(e) or type(e).__name__
    row["seconds"] = time.perf_counter() - start
    return row, model_json


def earlier_rows(out):
    """The rows of an earlier run's summary.jsonl, by file (the last row of a file wins)."""
    path = os.path.join(out, SUMMARY_JSONL)
    rows = {}
    if os.path.exists(path):
        with open(path) as f:
            for k, line in enumerate(f, 1):
                if line.strip():
                    try:
                        row = json.loads(line)
                    except ValueError as e:
                        raise ValueError(f"{path}: line {k}: not a summary row ({e})") from None
                    rows[row["file"]] = row
    return rows


def write_summaries(out, rows):
    """Writes summary.jsonl and summary.csv anew, one row per scan (None as an empty cell)."""
    with open(os.path.join(out, SUMMARY_JSONL), "w") as f:
        for r in rows:
            f.write(json.dumps({k: r[k] for k in FIELDS}) + "\n")
    with open(os.path.join(out, SUMMARY_CSV), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(FIELDS)
        for r in rows:
            w.writerow(["" if r[k] is None else r[k] for k in FIELDS])


def run(inputs, out, client, options=None, force=False):
    """Fits the scans named by `inputs` as tasks on the Dask `client` and writes `out`'s model
    files and summaries. Returns the summary rows in scan order."""
    from dask.distributed import as_completed

    options = dict(options or {})
    files = scans(inputs)
    file_names = names(files)
    os.makedirs(out, exist_ok=True)
    earlier = earlier_rows(out)
    todo = [
        (f, n)
        for f, n in zip(files, file_names)
        if force
        or not (
            f in earlier
            and earlier[f].get("error") is None
            and earlier[f].get("name") == n
            and os.path.isfile(os.path.join(out, n + ".json"))
        )
    ]
    rows = dict(earlier)
    if todo:
        futures = client.map(fit_one, [f for f, _ in todo], [n for _, n in todo],
                             [options] * len(todo), pure=False)
        with open(os.path.join(out, SUMMARY_JSONL), "a") as log:
            for _, (row, model_json) in as_completed(futures, with_results=True):
                if model_json is not None:
                    with open(os.path.join(out, row["name"] + ".json"), "w") as f:
                        f.write(model_json)
                log.write(json.dumps(row) + "\n")
                log.flush()
                rows[row["file"]] = row
    listed = [rows[f] for f in files if f in rows]
    write_summaries(out, listed)
    return listed


def _option_value(text):
    """A fit option's value from the command line: a bool, int, float or string."""
    low = text.lower()
    if low in ("true", "false"):
        return low == "true"
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("inputs", nargs="+", help="files, folders, globs or object-store URLs")
    p.add_argument("-o", "--output", required=True, help="output folder")
    p.add_argument("--scheduler", help="address of an existing Dask scheduler (tcp://host:8786)")
    p.add_argument("--workers", type=int, default=2, help="LocalCluster worker processes")
    p.add_argument("--force", action="store_true", help="fit again the scans already fitted")
    p.add_argument("--option", action="append", default=[], metavar="NAME=VALUE",
                   help="a blendfit.fit_file option, e.g. model=se+se or seed=3 (repeatable)")
    a = p.parse_args(argv)
    options = {}
    for o in a.option:
        k, sep, v = o.partition("=")
        if not sep:
            p.error(f"--option {o}: expected NAME=VALUE")
        options[k] = _option_value(v)

    from dask.distributed import Client, LocalCluster

    if a.scheduler:
        client, cluster = Client(a.scheduler), None
    else:
        cluster = LocalCluster(n_workers=a.workers, threads_per_worker=1, processes=True,
                               host="127.0.0.1", dashboard_address=None)
        client = Client(cluster)
    try:
        t = time.perf_counter()
        rows = run(a.inputs, a.output, client, options, a.force)
        failed = sum(r["error"] is not None for r in rows)
        print(f"{len(rows)} scans, {failed} failed, {time.perf_counter() - t:.1f} s; "
              f"summary in {os.path.join(a.output, SUMMARY_CSV)}", file=sys.stderr)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
