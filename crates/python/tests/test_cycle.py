"""pfric.cycle against the CLI on the same case and overrides, the fields'
shapes and units, case dicts, and bad input."""

import csv
import math
import os
import signal
import threading
import time

import numpy as np
import pytest

import pfric
from conftest import CASE, COARSE

# Keys of summary.json that describe the run, not the cycle.
RUN_KEYS = {"wall_s"}


def test_summary_equals_the_cli_summary_json(cli_run, py_run):
    """Same engine, same input: every figure of summary.json is the CLI's,
    bit for bit (the run is deterministic; only the wall time differs)."""
    _, cli = cli_run
    py = py_run.summary
    assert set(py) == set(cli)
    for key in set(cli) - RUN_KEYS - {"snapshots"}:
        assert py[key] == cli[key], key
    # The CLI with --vtk and --snapshots keeps the asked snapshots too.
    assert py["snapshots"] == cli["snapshots"] == 4
    assert py["status"] == "ok" and py["case_file"] == str(CASE)


def test_cycle_table_equals_cycle_csv(cli_run, py_run):
    d, _ = cli_run
    with open(d / "cycle.csv", newline="") as f:
        rows = list(csv.reader(f))
    header, values = rows[0], np.array(rows[1:], dtype=float)
    assert list(py_run.columns) == header
    # CI installs pandas (optional for users): the table is then a DataFrame.
    import pandas

    assert isinstance(py_run.cycle, pandas.DataFrame) and list(py_run.cycle.columns) == header
    assert len(py_run.cycle["ca_deg"]) == 721
    for i, name in enumerate(header):
        # cycle.csv writes the shortest text that reads back to the same f64.
        np.testing.assert_array_equal(np.asarray(py_run.cycle[name], dtype=float), values[:, i], err_msg=name)


def test_snapshot_fields_have_the_grid_shape_and_the_csv_units(cli_run, py_run):
    d, _ = cli_run
    assert len(py_run.snapshots) == 4
    for snap in py_run.snapshots:
        # ny rows across the side (circumferential nodes), nx columns down it.
        assert snap.shape == (COARSE["film.circumferential_nodes"], COARSE["film.axial_nodes"])
        assert snap.z_mm.shape == (12,) and snap.s_mm.shape == (6,)
        for field in pfric.SNAPSHOT_FIELDS:
            assert getattr(snap, field).shape == snap.shape, field
        name = f"snapshot_{snap.side}_{snap.ca_deg:g}deg.csv"
        with open(d / name, newline="") as f:
            rows = list(csv.DictReader(f))
        assert len(rows) == snap.gap_um.size
        for column in ["z_mm", "s_mm", *pfric.SNAPSHOT_FIELDS]:
            csv_values = np.array([float(r[column]) for r in rows])
            if column == "z_mm":
                mine = np.tile(snap.z_mm, snap.shape[0])
            elif column == "s_mm":
                mine = np.repeat(snap.s_mm, snap.shape[1])
            else:
                # Row j * nx + i of the CSV is field[j, i].
                mine = getattr(snap, column).ravel()
            np.testing.assert_array_equal(mine, csv_values, err_msg=f"{name} {column}")
    # Units: the smallest gap of a side's field is that side's min_gap_um of
    # cycle.csv at the same crank angle (both um), and the skirt is 90 mm long
    # and 60 deg of a 152 mm bore wide (z and s in mm).
    table = py_run.cycle
    for snap in py_run.snapshots:
        row = int(np.flatnonzero(np.asarray(table["ca_deg"]) == snap.ca_deg)[0])
        assert snap.gap_um.min() == np.asarray(table[f"{snap.side}_min_gap_um"])[row]
        assert 0.0 < snap.gap_um.min() < 200.0
        assert snap.z_mm[-1] - snap.z_mm[0] <= 90.0 + 1e-9
        assert abs(snap.s_mm[-1] - snap.s_mm[0]) <= 76.0 * math.radians(60.0) + 1e-9
        assert np.all((snap.film_fraction >= 0.0) & (snap.film_fraction <= 1.0 + 1e-12))
        # The shear stress (kPa) over the side's trapezoidal node areas (mm^2)
        # is the row's hydro_friction_n: the cycle integrates the same
        # nodes with the same weights, so only round-off parts them.
        force = np.sum(snap.shear_stress_kpa * 1e3 * np.outer(trapezoid(snap.s_mm), trapezoid(snap.z_mm)) * 1e-6)
        expected = np.asarray(table[f"{snap.side}_hydro_friction_n"])[row]
        assert abs(expected) > 1.0
        assert force == pytest.approx(expected, rel=1e-9)


def trapezoid(x):
    """Trapezoidal weights of the nodes `x`."""
    w = np.zeros_like(x)
    d = np.diff(x)
    w[:-1] += d / 2
    w[1:] += d / 2
    return np.abs(w)


def test_a_case_dict_runs_as_its_file(monkeypatch):
    import tomllib

    with open(CASE, "rb") as f:
        case = tomllib.load(f)
    # A dict's relative file paths are taken from the current folder; the
    # case file's are from its own folder: the two agree from there.
    monkeypatch.chdir(CASE.parent)
    from_dict = pfric.cycle(case, set=COARSE).summary
    from_file = pfric.cycle(CASE, set=COARSE).summary
    assert from_dict["case_file"] == "<case dict>"
    for key in set(from_file) - RUN_KEYS - {"case_file"}:
        assert from_dict[key] == from_file[key], key


def test_a_bad_key_raises_naming_it_and_the_file():
    with pytest.raises(pfric.PfricError) as e:
        pfric.cycle(CASE, set={"skirt.clearnce_um": 60})
    text = str(e.value)
    assert str(CASE) in text and "`skirt.clearnce_um`" in text and "skirt.clearance_um" in text


def test_a_value_out_of_range_names_the_accepted_range():
    # A value from set= is a --set: the message blames it, not the case file,
    # and says which value of the file it replaced.
    with pytest.raises(pfric.PfricError) as e:
        pfric.cycle(CASE, set={"skirt.clearance_um": 5000})
    text = str(e.value)
    assert text.startswith("--set skirt.clearance_um=5000: out of range") and "accepted range -200 to 1000 um" in text
    assert f"given instead of the 50.0 of {CASE}" in text


def test_a_bad_key_in_a_dict_names_the_dict():
    with pytest.raises(pfric.PfricError) as e:
        pfric.cycle({"case": {"name": "x"}, "skirt": {"clearnce_um": 60}})
    assert "<case dict>" in str(e.value) and "`skirt.clearnce_um`" in str(e.value)


def test_the_error_is_the_clis(tmp_path):
    from conftest import run_cli

    out = run_cli("cycle", str(CASE), "--out", str(tmp_path), "--quiet", "--set", "oil.grade=SAE-45")
    assert out.returncode != 0
    with pytest.raises(pfric.PfricError) as e:
        pfric.cycle(CASE, set={"oil.grade": "SAE-45"})
    assert out.stderr.strip() == f"error: {e.value}"


def test_ctrl_c_stops_a_run_and_raises_keyboard_interrupt():
    """A SIGINT half a second into a run (of at least 7 s) interrupts it at
    the next output row: the call raises KeyboardInterrupt within a second.
    Python's own handler is installed for the test: a process started in the
    background by a non-interactive shell inherits SIGINT ignored, and Python
    then installs none, so Ctrl-C could not reach it at all."""
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    timer = threading.Timer(0.5, os.kill, (os.getpid(), signal.SIGINT))
    t0 = time.monotonic()
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            pfric.cycle(CASE, set=COARSE)
    finally:
        timer.join()
        signal.signal(signal.SIGINT, previous)
    elapsed = time.monotonic() - t0
    assert elapsed < 1.5, elapsed
    # The interpreter is fine afterwards: the next run completes.
    assert pfric.cycle(CASE, set=COARSE).summary["status"] == "ok"


def test_without_pandas_the_cycle_is_a_dict_of_numpy_arrays(monkeypatch):
    import sys

    # `import pandas` raises ImportError while the entry is None.
    monkeypatch.setitem(sys.modules, "pandas", None)
    r = pfric.cycle(CASE, set={**COARSE, "solver.max_cycles": 1})
    assert isinstance(r.cycle, dict) and set(r.cycle) == set(r.columns)
    assert all(isinstance(v, np.ndarray) and v.shape == (721,) for v in r.cycle.values())
    assert r.summary["status"] == "not-periodic"


def test_a_dict_takes_its_files_from_the_current_folder(monkeypatch, tmp_path):
    """A case dict's relative file paths are taken from the current folder
    (a file's from its own folder): a missing gas table is named there."""
    import tomllib

    with open(CASE, "rb") as f:
        case = tomllib.load(f)
    case["gas"] = {"source": "table", "table": "cylinder.csv"}
    monkeypatch.chdir(tmp_path)
    with pytest.raises(pfric.PfricError) as e:
        pfric.cycle(case, set=COARSE)
    assert str(tmp_path / "cylinder.csv") in str(e.value)
