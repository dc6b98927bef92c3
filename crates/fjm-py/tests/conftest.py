"""Shared fixtures: the repository root, the fjm CLI (for cross-checks) and shipped robots."""

import json
import os
import pathlib
import shutil
import subprocess

import pytest

REPO = pathlib.Path(__file__).resolve().parents[3]
ROBOTS = REPO / "robots"
SCENARIOS = REPO / "scenarios"
PLANAR2 = ROBOTS / "planar2" / "planar2.urdf"
PLANAR2_DRIVES = ROBOTS / "planar2" / "planar2.drives.toml"
PANDA = ROBOTS / "panda" / "panda.urdf"
PANDA_DRIVES = ROBOTS / "panda" / "panda.drives.toml"


def cli_path():
    """The fjm binary: $FJM_BIN, else target/{debug,release}/fjm; None when not built."""
    env = os.environ.get("FJM_BIN")
    if env:
        return pathlib.Path(env)
    for p in (REPO / "target" / "debug" / "fjm", REPO / "target" / "release" / "fjm"):
        if p.exists():
            return p
    found = shutil.which("fjm")
    return pathlib.Path(found) if found else None


@pytest.fixture(scope="session")
def cli():
    """Runs the CLI and returns its stdout; skips (fails in CI) when there is no binary."""
    path = cli_path()
    if path is None or not path.exists():
        if os.environ.get("CI"):
            pytest.fail("the fjm binary is not built (cargo build) and FJM_BIN is not set")
        pytest.skip("the fjm binary is not built")

    def run(*args, check=True):
        p = subprocess.run([str(path), *map(str, args)], capture_output=True, text=True, cwd=REPO)
        if check and p.returncode != 0:
            raise AssertionError(f"fjm {' '.join(map(str, args))} exited {p.returncode}: {p.stderr}")
        return p

    return run


@pytest.fixture(scope="session")
def cli_json(cli):
    def run(*args):
        return json.loads(cli(*args).stdout)

    return run


def csv_list(v):
    return ",".join(repr(float(x)) for x in v)
