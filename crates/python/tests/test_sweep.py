"""pfric.sweep: a two-run grid on two jobs; each run's figures are those
of pfric.cycle on the same overrides."""

import numpy as np

import pfric
from conftest import CASE, COARSE


def test_a_small_sweep_returns_its_table(tmp_path):
    grid = tmp_path / "clearance.toml"
    sets = "\n".join(f"{k} = {v!r}" if not isinstance(v, str) else f'{k} = "{v}"' for k, v in COARSE.items())
    grid.write_text(
        f'[grid]\nname = "clearance"\nbase = "{CASE}"\ndesign = "full-factorial"\n\n[set]\n{sets}\n\n'
        '[[axis]]\nkey = "skirt.clearance_um"\nvalues = [40.0, 60.0]\n'
    )
    table = pfric.sweep(grid, jobs=2, out=tmp_path / "out")
    assert (tmp_path / "out" / "sweep.csv").exists()
    status = list(table["status"])
    assert status == ["ok", "ok"]
    np.testing.assert_array_equal(np.asarray(table["skirt.clearance_um"], dtype=float), [40.0, 60.0])
    one = pfric.cycle(CASE, set={**COARSE, "skirt.clearance_um": 60.0}).summary
    assert float(np.asarray(table["friction_work_j"])[1]) == one["friction_work_j"]
