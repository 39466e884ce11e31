"""Draws a frame of `pfric cycle --vtk` as it lies on the bore, read back from
the .vtu file by meshio (an independent VTK reader) and drawn with
matplotlib: docs/python/vtk-skirt.png.

    pfric cycle cases/waukesha-f18gl.toml --vtk --snapshots 380 --out out/vtk-doc
    python docs/python/vtk_picture.py out/vtk-doc 380 docs/python/vtk-skirt.png

Needs `pip install meshio matplotlib`.
"""

import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import meshio  # noqa: E402
import numpy as np  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Poly3DCollection  # noqa: E402

folder, ca, out = Path(sys.argv[1]), float(sys.argv[2]), sys.argv[3]
# The frame of the collection at crank angle `ca`.
frames = {float(d.get("timestep")): d.get("file") for d in ET.parse(folder / "skirt.pvd").getroot().iter("DataSet")}
mesh = meshio.read(folder / frames[ca])
points, quads = mesh.points, mesh.cells_dict["quad"]
fields = [("pressure_mpa", "film pressure, MPa", "viridis"), ("gap_um", "gap, um", "magma_r")]
t = {k: float(np.ravel(v)[0]) for k, v in mesh.field_data.items()}

fig = plt.figure(figsize=(12, 5.6))
for n, (name, label, cmap) in enumerate(fields):
    ax = fig.add_subplot(1, 2, n + 1, projection="3d")
    # A quad's colour is the mean of its four nodes.
    values = mesh.point_data[name][quads].mean(axis=1)
    norm = plt.Normalize(values.min(), values.max())
    ax.add_collection3d(
        Poly3DCollection(points[quads], facecolors=plt.get_cmap(cmap)(norm(values)), edgecolor="k", linewidth=0.15)
    )
    r = np.abs(points[:, :2]).max()
    ax.set(xlim=(-r, r), ylim=(-r, r), zlim=(points[:, 2].min(), points[:, 2].max()))
    ax.set_box_aspect((2 * r, 2 * r, np.ptp(points[:, 2])))
    ax.set_xlabel("x (thrust), mm")
    ax.set_ylabel("y, mm")
    ax.set_zlabel("z, mm")
    ax.view_init(elev=18, azim=-60)
    fig.colorbar(plt.cm.ScalarMappable(norm=norm, cmap=cmap), ax=ax, shrink=0.6, label=label)
fig.suptitle(
    f"{folder.name}: {frames[ca]} at {t['crank_angle_deg']:g} deg CA, piston {t['piston_position_mm']:.1f} mm "
    f"below TDC, liner {t.get('liner_temperature_mid_c', float('nan')):.0f} C at mid-skirt "
    "(read by meshio, drawn by matplotlib)"
)
fig.tight_layout()
fig.savefig(out, dpi=90)
print(f"wrote {out}")
