"""Shared fixtures: the repository, the pfric CLI built by `cargo test
--workspace --release` (or PFRIC_BIN), and the coarse rigid variant of the
shipped case that most tests run (a 12 x 6 film grid and a rigid skirt: a
few seconds a run, where the shipped case takes about 45 s)."""

import json
import os
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[3]
CASE = REPO / "cases" / "waukesha-f18gl.toml"
# The variant's overrides, as `--set` text and as pfric.cycle's set= dict.
COARSE = {"film.axial_nodes": 12, "film.circumferential_nodes": 6, "compliance.model": "rigid"}
COARSE_SETS = ["film.axial_nodes=12", "film.circumferential_nodes=6", 'compliance.model="rigid"']


def pfric_bin() -> Path:
    """The CLI to compare against; its absence fails the tests (CI builds it first)."""
    path = Path(os.environ.get("PFRIC_BIN") or REPO / "target" / "release" / "pfric")
    if not path.exists():
        raise RuntimeError(f"no pfric CLI at {path}: build it (cargo build --release -p pfric-cli) or set PFRIC_BIN")
    return path


def run_cli(*args: str) -> subprocess.CompletedProcess:
    out = subprocess.run([str(pfric_bin()), *args], capture_output=True, text=True)
    return out


def cli_cycle(out_dir: Path, sets=COARSE_SETS, extra=()) -> dict:
    """`pfric cycle` on the shipped case with `sets` into `out_dir`; its summary.json."""
    args = ["cycle", str(CASE), "--out", str(out_dir), "--quiet", "--formats", ""]
    for s in sets:
        args += ["--set", s]
    out = run_cli(*args, *extra)
    assert out.returncode == 0, out.stderr
    return json.loads((out_dir / "summary.json").read_text())


@pytest.fixture(scope="session")
def cli_run(tmp_path_factory):
    """The CLI's run of the coarse variant with snapshots at 380 and 410 deg
    and its ParaView files: (folder, summary)."""
    d = tmp_path_factory.mktemp("cli")
    return d, cli_cycle(d, extra=["--snapshots", "380,410", "--vtk"])


@pytest.fixture(scope="session")
def py_run():
    """pfric.cycle on the same case and overrides."""
    import pfric

    return pfric.cycle(CASE, set=COARSE, snapshots=[380, 410])
