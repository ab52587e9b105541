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
pp = os.path.join(case, "postProcessing", "wallImpactDetachment")

rows = [l.split() for l in open(os.path.join(pp, "impacts.dat")) if not l.startswith("#")]
speed = [float(r[6]) for r in rows]
angle = [math.degrees(float(r[7])) for r in rows]
frac = [float(r[9]) for r in rows]
tot = [l.split() for l in open(os.path.join(pp, "totals.dat")) if not l.startswith("#")]
t = [1e3 * float(r[0]) for r in tot]
inj = [float(r[6]) for r in tot]
scale = 1.0 / inj[-1]

fig, ax = plt.subplots(1, 3, figsize=(13, 3.8))
ax[0].hist(speed, bins=30, color="tab:blue")
ax[0].set_xlabel("impact speed [m/s]")
ax[0].set_ylabel("impacts")
ax[1].hist(angle, bins=30, color="tab:orange")
ax[1].set_xlabel("impact angle from the wall [deg]")
ax[1].set_title("%d impacts of %d carriers" % (len(rows), len({(r[1], r[2]) for r in rows})))
for col, name in ((6, "injected"), (7, "released to air"), (8, "deposited"), (9, "on carriers in domain"), (10, "on escaped carriers")):
    ax[2].plot(t, [float(r[col]) * scale for r in tot], label=name)
ax[2].set_xlabel("time [ms]")
ax[2].set_ylabel("API / total injected")
ax[2].legend(fontsize=8)
fig.tight_layout()
fig.savefig(out, dpi=110)
print("wrote", out, "- mean detached fraction per impact %.3f" % (sum(frac) / len(frac)))
