#!/usr/bin/env python3
"""Figure of a finished run: impact speed and angle histograms, and API on the
carriers / released / deposited over time.  Needs matplotlib (pip install
matplotlib); the CI check does not.   usage: plot.py [CASE_DIR] [OUT.png]"""
import math
import os
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

case = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(os.path.abspath(__file__)), "case")
out = sys.argv[2] if len(sys.argv) > 2 else os.path.join(case, "wallimpact-bend.png")
pp = os.path.join(case, "postProcessing", "lagrangian", "kinematicCloud", "wallImpactDetachment")
legs = sorted(os.listdir(pp), key=float)     # one folder per run start (restarts)

rows = []
for leg in legs:
    for name in sorted(os.listdir(os.path.join(pp, leg))):
        if name.startswith("impacts"):
            rows += [l.split() for l in open(os.path.join(pp, leg, name)) if not l.startswith("#")]
speed = [float(r[6]) for r in rows]
angle = [math.degrees(float(r[7])) for r in rows]
frac = [float(r[9]) for r in rows]
tot = []
for leg in legs:
    names = None
    for l in open(os.path.join(pp, leg, "wallImpactDetachment.dat")):
        if l.startswith("# Time"):
            names = ["Time"] + [c.strip() for c in l[1:].split("\t")[1:]]
        elif not l.startswith("#") and l.strip():
            tot.append(dict(zip(names, map(float, l.split()))))
t = [1e3 * r["Time"] for r in tot]
scale = 1.0 / tot[-1]["injected_kg"]

fig, ax = plt.subplots(1, 3, figsize=(13, 3.8))
ax[0].hist(speed, bins=30, color="tab:blue")
ax[0].set_xlabel("impact speed [m/s]")
ax[0].set_ylabel("impacts")
ax[1].hist(angle, bins=30, color="tab:orange")
ax[1].set_xlabel("impact angle from the wall [deg]")
ax[1].set_title("%d impacts of %d carriers" % (len(rows), len({(r[1], r[2]) for r in rows})))
for col, name in (("injected_kg", "injected"), ("released_kg", "released to air"), ("deposited_kg", "deposited"),
                  ("onCarriersInDomain_kg", "on carriers in domain"), ("onEscapedCarriers_kg", "on escaped carriers")):
    ax[2].plot(t, [r[col] * scale for r in tot], label=name)
ax[2].set_xlabel("time [ms]")
ax[2].set_ylabel("API / total injected")
ax[2].legend(fontsize=8)
fig.tight_layout()
fig.savefig(out, dpi=110)
print("wrote", out, "- mean detached fraction per impact %.3f" % (sum(frac) / len(frac)))
