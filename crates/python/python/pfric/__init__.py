"""pfric from Python: piston-skirt friction over an engine cycle.

The functions run the pfric engine in this process (no CLI, no files to
parse) and read their input exactly as the ``pfric`` command line does: a
case file or dict against the case-key registry, ``set=`` as ``--set``, a
film file, the oil library. A bad key raises :class:`PfricError` with the
CLI's message, naming the file (or ``<case dict>``), the key and the
accepted range. Runs release the GIL; Ctrl-C stops a cycle after its
current output row and raises ``KeyboardInterrupt``.

Units are those of the CLI's files, in every name's suffix: ``_um``
micrometres, ``_mm`` millimetres, ``_mpa``/``_kpa`` mega/kilopascals, ``_j``
joules, ``_deg`` crank degrees (docs/case-reference.md, docs/python.md).
"""

from __future__ import annotations

import csv
import json
import os
import warnings
from typing import Any, Dict, Iterable, List, Mapping, Optional, Union

import numpy as np

from . import _pfric
from ._pfric import PfricError, __version__

__all__ = [
    "PfricError",
    "CycleResult",
    "Snapshot",
    "FilmResult",
    "cycle",
    "film",
    "sweep",
    "oil",
    "oils",
    "case_keys",
    "__version__",
]

PathLike = Union[str, "os.PathLike[str]"]

# The node fields of a snapshot, named and in the units of the snapshot CSV's columns.
SNAPSHOT_FIELDS = tuple(c for c in _pfric.snapshot_columns() if c not in ("z_mm", "s_mm"))


def _set_text(value: Any) -> str:
    """A Python value as the ``--set`` text TOML reads back to it."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float, np.integer, np.floating)):
        return repr(value.item() if isinstance(value, np.generic) else value)
    if isinstance(value, (str, os.PathLike)):
        # A TOML basic string: JSON's escapes are TOML's.
        return json.dumps(os.fspath(value))
    raise PfricError(f"--set value {value!r}: must be a number, a bool or a string")


def _sets(set: Optional[Mapping[str, Any]]) -> List[tuple]:
    return [(str(k), _set_text(v)) for k, v in (set or {}).items()]


def _table(columns: Mapping[str, Any]):
    """A DataFrame when pandas is installed, else the dict of arrays."""
    try:
        import pandas
    except ImportError:
        return dict(columns)
    return pandas.DataFrame(dict(columns))


class Snapshot:
    """The fields of one skirt side at one crank angle.

    ``z_mm`` (length nx, from the skirt top, down) and ``s_mm`` (length ny,
    arc from the side's centre) are the node coordinates; every field is an
    array of shape ``(ny, nx)``: ``field[j, i]`` is the node at ``s_mm[j]``,
    ``z_mm[i]`` (the snapshot CSV's row ``j * nx + i``).
    """

    side: str
    ca_deg: float
    z_mm: np.ndarray
    s_mm: np.ndarray
    gap_um: np.ndarray
    pressure_mpa: np.ndarray
    film_fraction: np.ndarray
    contact_pressure_mpa: np.ndarray
    shear_stress_kpa: np.ndarray

    def __init__(self, data: Mapping[str, Any]):
        for key, value in data.items():
            setattr(self, key, value)

    @property
    def shape(self) -> tuple:
        """(ny, nx): rows across the side, columns down the skirt."""
        return self.gap_um.shape

    def __repr__(self) -> str:
        return f"Snapshot({self.side}, {self.ca_deg:g} deg, {self.shape[0]} x {self.shape[1]} nodes)"


class CycleResult:
    """The last cycle of a run.

    ``summary`` is summary.json's dict, ``cycle`` cycle.csv's table (a
    pandas DataFrame, or a dict of numpy arrays without pandas),
    ``snapshots`` the :class:`Snapshot` list, ``warnings`` the balance
    warnings the CLI prints, ``vtk`` the ParaView collection written (or
    None).
    """

    def __init__(self, raw: Mapping[str, Any]):
        self.summary: Dict[str, Any] = json.loads(raw["summary"])
        self.columns: Dict[str, np.ndarray] = dict(raw["columns"])
        self.cycle = _table(self.columns)
        self.snapshots: List[Snapshot] = [Snapshot(s) for s in raw["snapshots"]]
        self.warnings: List[str] = list(raw["warnings"])
        self.vtk: Optional[str] = str(raw["vtk"][0]) if "vtk" in raw else None

    def snapshot(self, side: str, ca_deg: float) -> Snapshot:
        """The snapshot of ``side`` (``thrust`` or ``antithrust``) at ``ca_deg``."""
        for s in self.snapshots:
            if s.side == side and abs(s.ca_deg - ca_deg) < 1e-9:
                return s
        have = ", ".join(f"{s.side} {s.ca_deg:g}" for s in self.snapshots) or "none"
        raise KeyError(f"no {side} snapshot at {ca_deg:g} deg (have: {have})")

    def __repr__(self) -> str:
        s = self.summary
        return (
            f"CycleResult({s.get('case')}: friction work {s.get('friction_work_j'):.4g} J, "
            f"{s.get('status')}, {len(self.snapshots)} snapshots)"
        )


def cycle(
    case: Union[PathLike, Mapping[str, Any]],
    set: Optional[Mapping[str, Any]] = None,
    snapshots: Iterable[float] = (),
    vtk: Optional[PathLike] = None,
) -> CycleResult:
    """Runs the engine cycle until periodic, as ``pfric cycle``.

    ``case``: a case file (TOML) or a dict of its tables
    (``{"engine": {...}, "skirt": {...}}``; relative file paths in a dict
    are taken from the current folder). ``set``: overrides by dotted key,
    ``{"skirt.clearance_um": 80, "oil.grade": "SAE-20"}``, as ``--set``.
    ``snapshots``: crank angles (deg) whose fields to keep. ``vtk``: a
    folder to write the ParaView files into (skirt.pvd and vtk/*.vtu, at
    ``snapshots`` or at every output crank angle), as ``pfric cycle --vtk``.
    """
    kwargs: Dict[str, Any] = {"sets": _sets(set), "snapshots": [float(s) for s in snapshots]}
    if vtk is not None:
        kwargs["vtk"] = os.fspath(vtk)
    if isinstance(case, Mapping):
        raw = _pfric.cycle(case_json=json.dumps(case), **kwargs)
    else:
        raw = _pfric.cycle(case=os.fspath(case), **kwargs)
    result = CycleResult(raw)
    for w in result.warnings:
        warnings.warn(w, RuntimeWarning, stacklevel=2)
    return result


class FilmResult:
    """One film solve: ``report`` is ``pfric film --json``'s dict; ``x_m``
    (nx) and ``y_m`` (ny) the node coordinates; ``gap_m``, ``pressure_pa``
    and ``film_fraction`` arrays of shape ``(ny, nx)`` in SI units."""

    def __init__(self, raw: Mapping[str, Any]):
        self.report: Dict[str, Any] = json.loads(raw["report"])
        self.x_m: np.ndarray = raw["x_m"]
        self.y_m: np.ndarray = raw["y_m"]
        self.gap_m: np.ndarray = raw["gap_m"]
        self.pressure_pa: np.ndarray = raw["pressure_pa"]
        self.film_fraction: np.ndarray = raw["film_fraction"]

    def __repr__(self) -> str:
        r = self.report
        return f"FilmResult({r['ny']} x {r['nx']} nodes, load {r['load_n']:.4g} N)"


def film(file: PathLike) -> FilmResult:
    """Solves one lubricating film from a film file, as ``pfric film``."""
    return FilmResult(_pfric.film(os.fspath(file)))


def _read_table(path: str):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    names = list(rows[0].keys()) if rows else []
    columns: Dict[str, Any] = {}
    for name in names:
        cells = [r[name] for r in rows]
        try:
            columns[name] = np.array([float(c) if c != "" else np.nan for c in cells])
        except ValueError:
            columns[name] = cells
    return _table(columns)


def sweep(
    grid: PathLike,
    jobs: Optional[int] = None,
    out: Optional[PathLike] = None,
    resume: bool = False,
    keep_runs: bool = False,
):
    """Runs a sweep grid across ``jobs`` cores, as ``pfric sweep``.

    Writes its folder (``out``, default ``out/<grid name>/``) as the CLI
    does and returns sweep.csv's table: one row per run, its axes' values,
    ``status``, ``error`` and summary.json's figures (DataFrame, or dict of
    columns without pandas). Ctrl-C is seen when the sweep returns; the
    sweep keeps every finished run, and ``resume=True`` continues it.
    """
    kwargs: Dict[str, Any] = {"jobs": jobs, "resume": resume, "keep_runs": keep_runs}
    if out is not None:
        kwargs["out"] = os.fspath(out)
    _text, folder = _pfric.sweep(os.fspath(grid), **kwargs)
    return _read_table(os.path.join(folder, "sweep.csv"))


def oil(name: str, temp_c: float, shear_rate: Optional[float] = None) -> Dict[str, Any]:
    """An oil of the library at ``temp_c`` (deg C), as ``pfric oil NAME --json``:
    density ``rho_kg_m3``, viscosities ``mu_pa_s``/``nu_cst`` (at ``shear_rate``
    1/s if given, Cross-thinned for multigrades) and the low-shear ``mu0_pa_s``."""
    return json.loads(_pfric.oil(name, float(temp_c), None if shear_rate is None else float(shear_rate)))


def oils() -> List[Dict[str, Any]]:
    """Every oil of the library, as ``pfric oil list --json``."""
    return json.loads(_pfric.oils())


def case_keys() -> List[Dict[str, Any]]:
    """Every case key: ``key`` (dotted path), ``kind``, ``unit``, ``default``
    (or ``required``), ``range`` (min, max) or ``choices``, and ``doc``."""
    return _pfric.case_keys()
