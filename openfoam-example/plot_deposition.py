#!/usr/bin/env python3
"""The deposition and release map on the bend, from the per-face fields apiDeposited and
apiReleased [kg per face, since t = 0] of a finished run (its latest time, ascii; the mesh from
constant/polyMesh). Three panels: the outer bend wall (bendOuter) unrolled, deposited and
released per area; the duct floor (the 'walls' faces at z = 0), released per area, seen from
above. Needs matplotlib (apt-get install python3-matplotlib); the CI check does not.
usage: plot_deposition.py [CASE_DIR] [OUT.png]"""
import math
import os
import re
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
from matplotlib.collections import PolyCollection

case = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(os.path.abspath(__file__)), "case")
out = sys.argv[2] if len(sys.argv) > 2 else os.path.join(case, "deposition-map.png")


def body(path):
    s = open(path).read()
    return s[s.index("}", s.index("FoamFile")) + 1:]


def foam_list(text, start=0):
    """The items of the first 'N ( ... )' list after start, as strings, and where it ends."""
    m = re.compile(r"(\d+)\s*\(").search(text, start)
    n, p = int(m.group(1)), m.end()
    if text.count("(", p, p + 200) == 0:            # flat list of numbers
        e = text.index(")", p)
        return text[p:e].split()[:n], e
    items = re.findall(r"\(([^()]*)\)", text[p:])[:n]
    return items, p


mesh = os.path.join(case, "constant", "polyMesh")
points = [tuple(map(float, v.split())) for v in foam_list(body(os.path.join(mesh, "points")))[0]]
faces = [tuple(map(int, v.split())) for v in foam_list(body(os.path.join(mesh, "faces")))[0]]
bnd = body(os.path.join(mesh, "boundary"))
patches = {}
for m in re.finditer(r"(\w+)\s*\{[^}]*?nFaces\s+(\d+);\s*startFace\s+(\d+);", bnd):
    patches[m.group(1)] = (int(m.group(3)), int(m.group(2)))

times = [d for d in os.listdir(case) if re.fullmatch(r"[0-9.eE+-]+", d) and float(d) > 0
         and os.path.exists(os.path.join(case, d, "apiDeposited"))]
latest = max(times, key=float)


def patch_field(name, patch):
    text = body(os.path.join(case, latest, name))
    i = re.compile(r"\n\s*" + patch + r"\s*\{").search(text, text.index("boundaryField")).end()
    v = re.compile(r"value\s+(uniform\s+([^;]+);|nonuniform\s+List<scalar>)").search(text, i)
    n = patches[patch][1]
    if v.group(2) is not None:
        return [float(v.group(2))] * n
    return [float(x) for x in foam_list(text, v.end())[0]]


def polygon(f):
    return [points[i] for i in f]


def area(poly):
    # |sum of cross products| / 2 over the fan from the first point
    ax = ay = az = 0.0
    p0 = poly[0]
    for a, b in zip(poly[1:-1], poly[2:]):
        u = [a[k] - p0[k] for k in range(3)]
        w = [b[k] - p0[k] for k in range(3)]
        ax += u[1] * w[2] - u[2] * w[1]
        ay += u[2] * w[0] - u[0] * w[2]
        az += u[0] * w[1] - u[1] * w[0]
    return 0.5 * math.sqrt(ax * ax + ay * ay + az * az)


def faces_of(patch):
    start, n = patches[patch]
    return [polygon(faces[start + i]) for i in range(n)]


# bendOuter: the arc about the bend's axis (x = 0, y = 0), unrolled to (angle along the bend, z)
bend = faces_of("bendOuter")
dep = patch_field("apiDeposited", "bendOuter")
rel = patch_field("apiReleased", "bendOuter")
unrolled = [[(math.degrees(math.atan2(p[0], -p[1])), 1e3 * p[2]) for p in f] for f in bend]
dep_a = [1e6 * v / area(f) for v, f in zip(dep, bend)]      # kg/m^2 -> mg/m^2
rel_a = [1e6 * v / area(f) for v, f in zip(rel, bend)]

# the floor (z = 0) faces of 'walls'
walls = faces_of("walls")
wrel = patch_field("apiReleased", "walls")
floor = [(f, v) for f, v in zip(walls, wrel) if max(abs(p[2]) for p in f) < 1e-9]
floor_xy = [[(1e3 * p[0], 1e3 * p[1]) for p in f] for f, _ in floor]
floor_a = [1e6 * v / area(f) for f, v in floor]

fig, ax = plt.subplots(1, 3, figsize=(15, 4.6), gridspec_kw=dict(width_ratios=[1, 1, 1.05]))
for a, vals, title in ((ax[0], dep_a, "deposited on bendOuter (sticky)"),
                       (ax[1], rel_a, "released to the air from bendOuter")):
    pc = PolyCollection(unrolled, array=vals, cmap="viridis", edgecolors="face")
    a.add_collection(pc)
    a.set_xlim(0, 90)
    a.set_ylim(0, 10)
    a.set_xlabel("angle along the bend [deg] (0 = inlet leg, 90 = outlet leg)")
    a.set_ylabel("z [mm]")
    a.set_title("%s\n%.3e kg in all" % (title, sum(dep if vals is dep_a else rel)), fontsize=10)
    fig.colorbar(pc, ax=a, label="mg/m$^2$")
# faces nothing was released from in light grey, the others coloured
zero = [f for f, v in zip(floor_xy, floor_a) if v == 0]
hit = [(f, v) for f, v in zip(floor_xy, floor_a) if v > 0]
ax[2].add_collection(PolyCollection(zero, facecolors="#e4e4e4", edgecolors="#cccccc", linewidths=0.3))
pc = PolyCollection([f for f, _ in hit], array=[v for _, v in hit], cmap="viridis", edgecolors="face")
ax[2].add_collection(pc)
ax[2].set_xlim(-20, 15)
ax[2].set_ylim(-15, 30)
ax[2].set_aspect("equal")
ax[2].set_xlabel("x [mm]")
ax[2].set_ylabel("y [mm]")
ax[2].set_title("released from the duct floor (walls, z = 0)\n%.3e kg of the walls' %.3e kg"
                % (sum(v for _, v in floor), sum(wrel)), fontsize=10)
fig.colorbar(pc, ax=ax[2], label="mg/m$^2$")
fig.suptitle("%s: API per wall face at t = %s s (fields apiDeposited, apiReleased)"
             % (os.path.basename(os.path.abspath(case)), latest), fontsize=11)
fig.tight_layout()
fig.savefig(out, dpi=110)
print("wrote", out)
