"""Type stubs of the pfric package (see __init__.py for the docs)."""

import os
from typing import Any, Dict, Iterable, List, Mapping, Optional, Tuple, Union

import numpy as np

__version__: str

PathLike = Union[str, os.PathLike[str]]
SNAPSHOT_FIELDS: Tuple[str, ...]

class PfricError(ValueError):
    """A bad case, film file, key or value, or a failed run; the CLI's message."""

class Snapshot:
    side: str
    ca_deg: float
    z_mm: np.ndarray  # (nx,)
    s_mm: np.ndarray  # (ny,)
    gap_um: np.ndarray  # (ny, nx)
    pressure_mpa: np.ndarray
    film_fraction: np.ndarray
    contact_pressure_mpa: np.ndarray
    shear_stress_kpa: np.ndarray
    @property
    def shape(self) -> Tuple[int, int]: ...

class CycleResult:
    summary: Dict[str, Any]
    columns: Dict[str, np.ndarray]
    # pandas.DataFrame when pandas is installed, else the dict of arrays
    cycle: Any
    snapshots: List[Snapshot]
    warnings: List[str]
    vtk: Optional[str]
    def snapshot(self, side: str, ca_deg: float) -> Snapshot: ...

class FilmResult:
    report: Dict[str, Any]
    x_m: np.ndarray  # (nx,)
    y_m: np.ndarray  # (ny,)
    gap_m: np.ndarray  # (ny, nx)
    pressure_pa: np.ndarray
    film_fraction: np.ndarray

def cycle(
    case: Union[PathLike, Mapping[str, Any]],
    set: Optional[Mapping[str, Any]] = ...,
    snapshots: Iterable[float] = ...,
    vtk: Optional[PathLike] = ...,
) -> CycleResult: ...
def film(file: PathLike) -> FilmResult: ...
def sweep(
    grid: PathLike,
    jobs: Optional[int] = ...,
    out: Optional[PathLike] = ...,
    resume: bool = ...,
    keep_runs: bool = ...,
) -> Any: ...
def oil(name: str, temp_c: float, shear_rate: Optional[float] = ...) -> Dict[str, Any]: ...
def oils() -> List[Dict[str, Any]]: ...
def case_keys() -> List[Dict[str, Any]]: ...
