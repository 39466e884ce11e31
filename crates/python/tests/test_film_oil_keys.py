"""pfric.film, pfric.oil and pfric.case_keys against the CLI."""

import json

import numpy as np
import pytest

import pfric
from conftest import REPO, run_cli

SLIDER = REPO / "cases" / "film" / "slider.toml"
POCKET = REPO / "cases" / "film" / "pocket.toml"


@pytest.mark.parametrize("file", [SLIDER, POCKET], ids=["slider", "pocket"])
def test_film_report_is_the_clis_and_fields_have_the_grid_shape(file):
    out = run_cli("film", str(file), "--json")
    assert out.returncode == 0, out.stderr
    cli = json.loads(out.stdout)
    r = pfric.film(file)
    for key in set(cli) - {"solve_ms"}:
        assert r.report[key] == cli[key], key
    shape = (cli["ny"], cli["nx"])
    assert r.x_m.shape == (cli["nx"],) and r.y_m.shape == (cli["ny"],)
    for field in (r.gap_m, r.pressure_pa, r.film_fraction):
        assert field.shape == shape
    # SI units: the gap in m (microns), the peak pressure in Pa as the report's.
    assert 1e-7 < r.gap_m.min() < 1e-3
    assert r.pressure_pa.max() == pytest.approx(cli["p_max_pa"], rel=1e-12)
    assert r.gap_m.min() == pytest.approx(cli["min_gap_m"], rel=1e-12)


def test_a_bad_film_file_raises_the_clis_message(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(SLIDER.read_text().replace("[grid]", "[grid]\nnodes_typo = 3", 1))
    out = run_cli("film", str(bad))
    assert out.returncode != 0
    with pytest.raises(pfric.PfricError) as e:
        pfric.film(bad)
    assert out.stderr.strip() == f"error: {e.value}"
    assert str(bad) in str(e.value) and "nodes_typo" in str(e.value)


def test_oil_is_the_clis():
    out = run_cli("oil", "SAE-40", "--temp-c", "100", "--json")
    assert pfric.oil("SAE-40", 100) == json.loads(out.stdout)
    thin = pfric.oil("10W30", 100, shear_rate=1e6)
    assert thin["mu_pa_s"] < thin["mu0_pa_s"]
    assert {o["name"] for o in pfric.oils()} >= {"SAE-20", "SAE-40"}


def test_an_unknown_oil_raises_the_clis_message():
    out = run_cli("oil", "SAE-45", "--temp-c", "100")
    with pytest.raises(pfric.PfricError) as e:
        pfric.oil("SAE-45", 100)
    assert out.stderr.strip() == f"error: {e.value}"


def test_case_keys_are_the_registry():
    keys = {k["key"]: k for k in pfric.case_keys()}
    reference = (REPO / "docs" / "case-reference.md").read_text()
    assert len(keys) > 50
    c = keys["skirt.clearance_um"]
    assert c["kind"] == "real" and c["unit"] == "um" and c["range"] == (-200.0, 1000.0)
    assert keys["compliance.model"]["kind"] == "choice" and "rigid" in keys["compliance.model"]["choices"]
    # Every key's leaf name appears in the generated reference.
    for key in keys:
        assert f"`{key.rsplit('.', 1)[1]}`" in reference, key
