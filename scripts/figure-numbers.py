#!/usr/bin/env python3
"""The numbers docs/figures.md quotes for its table figures, read from the default tables.

usage: scripts/figure-numbers.py [LIB]   (run from the repository root; LIB, default
target/release/libwallimpact.so, gives the closed form of Fig. 13 and 14 through the C ABI;
without it those lines are left out). Every value is a grid node of a table (mean over its
orientation seeds), w_y = 0 unless a spin is named; `spread` is the table's detached_spread.
"""
import json, math, os, sys

import wi_closed_form  # beside this script

ANGLES = [5, 10, 20, 30, 45, 60, 75, 90]


class Table:
    def __init__(self, name):
        self.name = name
        self.d = json.load(open(f"tables/{name}.json"))
        self.S = self.d["speed_m_s"]
        self.A = [round(math.degrees(a)) for a in self.d["angle_rad"]]
        self.W = self.d["spin_y_rad_s"]
        self.speeds = [s for s in self.S if s > 0]

    def get(self, key, v, a, w=0.0):
        i, j, k = self.S.index(v), self.A.index(a), self.W.index(w)
        return self.d[key][(i * len(self.A) + j) * len(self.W) + k]

    def eta(self, v, a, w=0.0):
        return self.get("detached_fraction", v, a, w)

    def row(self, key, v, w=0.0, angles=ANGLES):
        return " ".join(fmt(self.get(key, v, a, w)) for a in angles)


def fmt(x):
    return "  —  " if x is None else f"{x:.3f}"


def header(t):
    print(f"\n## {t}")


def angles_line():
    return "θ [°]: " + " ".join(f"{a:>5}" for a in ANGLES)


def closed_form(lib_path):
    if not os.path.exists(lib_path):
        print(f"(no {lib_path}: closed-form lines left out)", file=sys.stderr)
        return None
    cf = wi_closed_form.closed_form(lib_path)
    return lambda v, a_deg: cf(v, math.radians(a_deg))


e = Table("table1-elastic")
s = Table("table1-sticky")
t = Table("tong2015-elastic")
cf = closed_form(sys.argv[1] if len(sys.argv) > 1 else "target/release/libwallimpact.so")

header("Fig. 3: table1-elastic, η at w_y = 0")
print(angles_line())
for v in [1.0, 2.0, 3.0, 5.0, 7.0, 10.0, 15.0, 20.0]:
    print(f"{v:>4.0f} m/s: {e.row('detached_fraction', v)}   spread {e.row('detached_spread', v)}")
falls = []
for a in ANGLES:
    for v0, v1 in zip(e.speeds, e.speeds[1:]):
        d = e.eta(v1, a) - e.eta(v0, a)
        if d < 0:
            sp = max(e.get("detached_spread", v0, a), e.get("detached_spread", v1, a))
            falls.append((d, v0, v1, a, sp))
n_steps = len(ANGLES) * (len(e.speeds) - 1)
print(f"η falls from one speed to the next in {len(falls)} of {n_steps} steps; largest fall "
      f"{-min(falls)[0]:.3f}; falls larger than the orientation spread of their nodes: "
      f"{sum(1 for f in falls if -f[0] > f[4])}")
below9 = [v for v in e.speeds if v < 9]
argmax = {v: ANGLES[max(range(len(ANGLES)), key=lambda j: e.eta(v, ANGLES[j]))] for v in e.speeds}
print("angle of the largest η, speeds below 9 m/s:", sorted(set(argmax[v] for v in below9)),
      "; all speeds:", sorted(set(argmax.values())))
print("largest η − η(90°) over all speeds: %.3f" % max(max(e.eta(v, a) for a in ANGLES) - e.eta(v, 90) for v in e.speeds))
print("nodes with η < 0.02:", [(v, a) for v in e.speeds for a in ANGLES if e.eta(v, a) < 0.02])
print("largest orientation spread at w_y = 0: %.3f at %s; from 20° up: %.3f at %s" % (max(
    (e.get("detached_spread", v, a), (v, a)) for v in e.speeds for a in ANGLES) + max(
    (e.get("detached_spread", v, a), (v, a)) for v in e.speeds for a in ANGLES if a >= 20)))
for band in ["table1-elastic-mur0.005", "table1-elastic-mur0.02"]:
    b = Table(band)
    print(f"1 m/s in {band}: {b.row('detached_fraction', 1.0)}")

header("Fig. 4: table1-elastic at 5 m/s, η for each w_y (± spread)")
print(angles_line())
for w in e.W:
    print(f"w_y {w:+.0e}: {e.row('detached_fraction', 5.0, w)}   spread {e.row('detached_spread', 5.0, w)}")
for lo, hi in [(5, 10), (20, 30), (45, 90)]:
    d = [e.eta(5.0, a, w) - e.eta(5.0, a) for a in ANGLES if lo <= a <= hi for w in e.W if w != 0]
    print(f"η(w_y) − η(0) at {lo}–{hi}°: {min(d):+.3f} … {max(d):+.3f}")
d = [e.eta(5.0, a, w) - e.eta(5.0, a, -w) for a in ANGLES for w in e.W if w > 0]
print("η(+w) − η(−w) over all angles: %+.3f … %+.3f" % (min(d), max(d)))
print("largest spread at 5 m/s, any spin: %.3f" % max(e.get("detached_spread", 5.0, a, w) for a in ANGLES for w in e.W))
print("reading_outcome:", e.d["reading_outcome"])

header("Fig. 7: table1-sticky against table1-elastic, w_y = 0")
print(angles_line())
for v in [1.0, 5.0, 10.0, 19.0]:
    print(f"{v:>4.0f} m/s elastic   {e.row('detached_fraction', v)}")
    print(f"{v:>4.0f} m/s sticky    {s.row('detached_fraction', v)}")
    print(f"{v:>4.0f} m/s deposited {s.row('deposited_fraction', v)}")
diffs = [(s.eta(v, a) - e.eta(v, a), v, a) for v in e.speeds for a in ANGLES]
print("sticky − elastic: mean |Δ| %.3f, largest %+.3f at %s, smallest %+.3f at %s, |Δ| > 0.1 at %d nodes" % (
    sum(abs(x[0]) for x in diffs) / len(diffs), max(diffs)[0], max(diffs)[1:], min(diffs)[0], min(diffs)[1:],
    sum(1 for x in diffs if abs(x[0]) > 0.1)))
print("  |Δ| > 0.1 at:", [x[1:] for x in diffs if abs(x[0]) > 0.1])
lower = [x for x in diffs if x[0] < -max(s.get("detached_spread", x[1], x[2]), e.get("detached_spread", x[1], x[2]))]
print("  sticky lower than elastic by more than the spread at %d nodes, largest %.3f" % (
    len(lower), -min(lower)[0] if lower else 0.0))
for lo, hi in [(5, 10), (45, 90)]:
    d = [x[0] for x in diffs if lo <= x[2] <= hi]
    print(f"  {lo}–{hi}°: mean |Δ| {sum(map(abs, d)) / len(d):.3f}")
print("largest deposited: %.3f at %s" % max((s.get("deposited_fraction", v, a), (v, a)) for v in s.speeds for a in ANGLES))
for v in [15.0, 19.0, 20.0]:
    print(f"deposited at {v:.0f} m/s: {s.row('deposited_fraction', v)}")

header("Fig. 13: closed form against table1-elastic, w_y = 0")
if cf:
    print(angles_line())
    for v in [1.0, 3.0, 5.0, 7.0, 10.0, 20.0]:
        print(f"{v:>4.0f} m/s DEM    {e.row('detached_fraction', v)}")
        print(f"{v:>4.0f} m/s closed {' '.join(fmt(cf(v, a).fraction) for a in ANGLES)}")
    for name, sel in [("below 7 m/s", lambda v: v < 7), ("from 7 m/s", lambda v: v >= 7)]:
        d = [(e.eta(v, a) - cf(v, a).fraction, v, a) for v in e.speeds if sel(v) for a in ANGLES]
        print(f"DEM − closed form {name}: mean |Δ| {sum(abs(x[0]) for x in d) / len(d):.3f}, "
              f"{min(d)[0]:+.3f} ({min(d)[1]:.0f} m/s, {min(d)[2]}°) … {max(d)[0]:+.3f} ({max(d)[1]:.0f} m/s, {max(d)[2]}°)")
        d10 = [x[0] for x in d if x[2] >= 10]
        print(f"   from 10°: {min(d10):+.3f} … {max(d10):+.3f}")

header("Fig. 14: north and south parts, table1-elastic and closed form, w_y = 0")
print(angles_line())
for v in [5.0, 10.0, 20.0]:
    print(f"{v:>4.0f} m/s south DEM    {e.row('south_fraction', v)}")
    if cf:
        print(f"{v:>4.0f} m/s south closed {' '.join(fmt(cf(v, a).south) for a in ANGLES)}")
    print(f"{v:>4.0f} m/s north DEM    {e.row('north_fraction', v)}")
    if cf:
        print(f"{v:>4.0f} m/s north closed {' '.join(fmt(cf(v, a).north) for a in ANGLES)}")
        fine = [k * 0.25 for k in range(1, 361)]
        s45 = next(a for a in fine if cf(v, a).south >= 0.45)
        n0 = next(a for a in fine if cf(v, a).north > 0)
        print(f"      closed form: south ≥ 0.45 from {s45}°, north > 0 from {n0}°")
    dn = [e.get("north_fraction", v, a) - cf(v, a).north for a in ANGLES] if cf else []
    if dn:
        print(f"      north DEM − closed form: {min(dn):+.3f} … {max(dn):+.3f}")

header("tong2015: tong2015-elastic, η at w_y = 0")
print(angles_line())
for v in [1.0, 2.0, 3.0, 5.0, 10.0, 15.0, 19.0, 20.0]:
    print(f"{v:>4.0f} m/s: {t.row('detached_fraction', v)}   spread {t.row('detached_spread', v)}")
print("smallest η from 3 m/s on: %.3f at %s" % min((t.eta(v, a), (v, a)) for v in t.speeds if v >= 3 for a in ANGLES))
print("smallest η from 3 m/s on, from 10°: %.3f at %s" % min(
    (t.eta(v, a), (v, a)) for v in t.speeds if v >= 3 for a in ANGLES if a >= 10))
print("smallest η from 10 m/s on, 10–75°: %.3f at %s" % min(
    (t.eta(v, a), (v, a)) for v in t.speeds if v >= 10 for a in ANGLES if 10 <= a <= 75))
print("reading_outcome:", t.d["reading_outcome"])

header("Restitution: e_n, e_t of table1-elastic and table1-sticky, w_y = 0")
print(angles_line())
for tab in (e, s):
    for key in ("restitution_normal", "restitution_tangential"):
        for v in [1.0, 5.0, 10.0, 19.0]:
            print(f"{tab.name:15} {key[12:]:10} {v:>4.0f} m/s {tab.row(key, v)}")
for tab in (e, s, t, Table("table1-elastic-t2us"), Table("table1-elastic-mur0.005"), Table("table1-elastic-mur0.02")):
    for key in ("restitution_normal", "restitution_tangential"):
        for spin in ("w_y = 0", "every w_y"):
            ws = [0.0] if spin == "w_y = 0" else tab.W
            vals = [(tab.get(key, v, a, w), v, a, w) for v in tab.speeds for a in ANGLES for w in ws
                    if tab.get(key, v, a, w) is not None]
            lo, hi = min(vals), max(vals)
            print(f"{tab.name:23} {key[12:]:10} {spin:9}: {lo[0]:.3f} ({lo[1]:.0f} m/s, {lo[2]}°, {lo[3]:.0e}) … "
                  f"{hi[0]:.3f} ({hi[1]:.0f} m/s, {hi[2]}°, {hi[3]:.0e})")


def span(tab, key, angles, speeds=None):
    vals = [tab.get(key, v, a) for v in (speeds or tab.speeds) for a in angles]
    return f"{min(vals):.3f} … {max(vals):.3f}"


print("table1-elastic e_n from 20° up, all speeds:", span(e, "restitution_normal", [20, 30, 45, 60, 75, 90]))
print("table1-elastic e_t at 5°, all speeds:", span(e, "restitution_tangential", [5]))
print("table1-elastic e_t at 75°, all speeds:", span(e, "restitution_tangential", [75]))
print("table1-sticky e_t at 45°, all speeds:", span(s, "restitution_tangential", [45]))
print("table1-sticky e_t at 75°, all speeds:", span(s, "restitution_tangential", [75]))
for name in ["table1-elastic-t2us", "table1-elastic-mur0.005", "table1-elastic", "table1-elastic-mur0.02"]:
    b = Table(name)
    print(f"e_t at 75°, 5/10/20 m/s, {name} (μ_r {b.d['dem_settings']['rolling_resistance']}): "
          + " ".join(fmt(b.get("restitution_tangential", v, 75)) for v in (5.0, 10.0, 20.0)))
