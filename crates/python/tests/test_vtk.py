"""`pfric cycle --vtk` read back with an independent reader (meshio): the
frames hold the snapshot CSVs' values on both sides of the bore, the field
data the crank angle, the piston position and the eccentricities of
cycle.csv, and skirt.pvd lists the frames by crank angle."""

import csv
import math
import xml.etree.ElementTree as ET

import meshio
import numpy as np

import pfric
from conftest import CASE, COARSE

FIELDS = ["gap_um", "pressure_mpa", "film_fraction", "contact_pressure_mpa", "shear_stress_kpa"]
# The shipped case's geometry (cases/waukesha-f18gl.toml).
BORE_MM, STROKE_MM, ROD_MM = 152.0, 165.0, 330.0


def piston_position_mm(ca_deg: float) -> float:
    """Slider crank without pin offset, down from TDC (0 and 360 deg are TDC)."""
    r, l, th = STROKE_MM / 2, ROD_MM, math.radians(ca_deg)
    return r * (1 - math.cos(th)) + l - math.sqrt(l * l - (r * math.sin(th)) ** 2)


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def collection(path):
    root = ET.parse(path).getroot()
    assert root.get("type") == "Collection"
    return [(float(d.get("timestep")), d.get("file")) for d in root.iter("DataSet")]


def field_data(mesh, name):
    return float(np.ravel(mesh.field_data[name])[0])


def test_frames_hold_the_snapshots_and_the_cycle_row(cli_run):
    d, _ = cli_run
    frames = collection(d / "skirt.pvd")
    assert [t for t, _ in frames] == [380.0, 410.0]
    rows = {float(r["ca_deg"]): r for r in read_csv(d / "cycle.csv")}
    nodes = COARSE["film.axial_nodes"] * COARSE["film.circumferential_nodes"]
    for ca, file in frames:
        mesh = meshio.read(d / file)
        assert len(mesh.points) == 2 * nodes
        quads = mesh.cells_dict["quad"]
        assert quads.shape == (2 * 11 * 5, 4)
        # Thrust nodes first, then anti-thrust, each in the snapshot CSV's order.
        for side, part in (("thrust", slice(0, nodes)), ("antithrust", slice(nodes, 2 * nodes))):
            snap = read_csv(d / f"snapshot_{side}_{ca:g}deg.csv")
            for name in FIELDS + ["z_mm", "s_mm"]:
                # Written as the CSV writes numbers: the same f64 exactly.
                np.testing.assert_array_equal(
                    mesh.point_data[name][part], [float(r[name]) for r in snap], err_msg=f"{file} {side} {name}"
                )
        # On the bore: x^2 + y^2 = (D/2)^2; the thrust side about +x, the anti-thrust about -x.
        p = mesh.points
        np.testing.assert_allclose(np.hypot(p[:, 0], p[:, 1]), BORE_MM / 2, rtol=1e-12)
        assert np.all(p[:nodes, 0] > 0) and np.all(p[nodes:, 0] < 0)
        side = mesh.cell_data_dict["side"]["quad"]
        assert list(side) == [0] * 55 + [1] * 55
        # Field data: the crank angle, the eccentricities of cycle.csv's row,
        # the piston position of the slider crank, which places the skirt:
        # z = -(position + depth below the skirt top).
        row = rows[ca]
        assert field_data(mesh, "crank_angle_deg") == ca == field_data(mesh, "TimeValue")
        assert field_data(mesh, "e_t_um") == float(row["e_t_um"])
        assert field_data(mesh, "e_b_um") == float(row["e_b_um"])
        position = field_data(mesh, "piston_position_mm")
        assert math.isclose(position, piston_position_mm(ca), rel_tol=1e-9)
        np.testing.assert_allclose(-p[:, 2] - mesh.point_data["z_mm"], position, rtol=1e-12)
        # The liner temperature falls down the bore (App. B profile), and the
        # mid-skirt value lies within the nodes' range.
        t = mesh.point_data["liner_temperature_c"]
        mid = field_data(mesh, "liner_temperature_mid_c")
        assert t.min() <= mid <= t.max() and 20.0 < mid < 300.0


def test_every_output_row_is_a_frame_without_snapshots(tmp_path):
    """pfric.cycle(vtk=...) with no snapshots: a frame per output row of
    cycle.csv (0..720 deg), each side's smallest gap and largest contact
    pressure those of the row, and no snapshots kept."""
    result = pfric.cycle(CASE, set=COARSE, vtk=tmp_path)
    assert result.vtk == str(tmp_path / "skirt.pvd")
    assert result.snapshots == [] and result.summary["snapshots"] == 0
    frames = collection(tmp_path / "skirt.pvd")
    table = result.columns
    np.testing.assert_array_equal([t for t, _ in frames], table["ca_deg"])
    nodes = COARSE["film.axial_nodes"] * COARSE["film.circumferential_nodes"]
    for k in range(0, len(frames), 7):
        ca, file = frames[k]
        mesh = meshio.read(tmp_path / file)
        for side, part in (("thrust", slice(0, nodes)), ("antithrust", slice(nodes, 2 * nodes))):
            assert mesh.point_data["gap_um"][part].min() == table[f"{side}_min_gap_um"][k], (ca, side)
            assert mesh.point_data["contact_pressure_mpa"][part].max() == table[f"{side}_peak_contact_pressure_mpa"][k]
