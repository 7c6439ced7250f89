"""Shared fixtures: the repository's CLI binary (to compare the package against) and scans."""

import os
import pathlib
import subprocess

import numpy as np
import pytest

import blendfit

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def cli():
    """Runs the blendfit CLI built from this repository (`cargo build --release`), or
    $BLENDFIT_BIN. Missing: a failure under CI (where .ci/run builds it first), else a skip."""
    path = pathlib.Path(os.environ.get("BLENDFIT_BIN", ROOT / "target" / "release" / "blendfit"))
    if not path.is_file():
        msg = f"{path}: no blendfit binary (run cargo build --release)"
        if os.environ.get("CI"):
            pytest.fail(msg)
        pytest.skip(msg)

    def run(*args, check=True):
        p = subprocess.run([str(path), *map(str, args)], capture_output=True, text=True)
        if check and p.returncode != 0:
            raise AssertionError(f"blendfit {' '.join(map(str, args))}: {p.stderr}")
        return p

    return run


def write_xyz(path, points):
    """Writes points as an .xyz scan with 17 significant digits, so that the file reads back
    to exactly the same doubles (what the CLI fits is what the package fits)."""
    np.savetxt(path, points, fmt="%.17g")
    return path


@pytest.fixture
def bullet_scan(tmp_path):
    """A 400-point bullet (gallery) scan with one NaN row, written as .xyz."""
    p = blendfit.sample("bullet", 400, noise=0.005, seed=2)
    p[5] = np.nan
    return write_xyz(tmp_path / "bullet.xyz", p), p
