#!/usr/bin/env python3
"""Figures the docs quote about the settled tables, from the files themselves.

  scripts/table-stats.py band DEFAULT LOW HIGH
      the band's width η(LOW) − η(HIGH) over every impact node (speed > 0, angle > 0) of three
      tables on one grid, by speed band and spin (docs/guide.md, "How wide the band is");
  scripts/table-stats.py capped JOURNAL
      how many impacts of a settled sweep reached the time cap, by spin node (the sweep's
      journal, e.g. the one the commands of tables/README.md write);
  scripts/table-stats.py closed-form TABLE [LIBRARY]
      mean and largest |closed form − table| over the w_y = 0 impact nodes of a table1 table,
      below and from 7 m/s (the closed form through the C ABI, LIBRARY default
      target/release/libwallimpact.so after `cargo build --release`).
  scripts/table-stats.py spread TABLE...
      the largest `detached_spread` (the orientation spread: max − min of η over the seeds) of
      each table file and the node it is at (a table of one seed has 0 everywhere).
"""
import json, math, sys

import wi_closed_form  # beside this script
from collections import Counter


def band(default, low, high):
    d, lo, hi = (json.load(open(p)) for p in (default, low, high))
    v, a, w = d["speed_m_s"], d["angle_rad"], d["spin_y_rad_s"]
    for t in (lo, hi):
        assert (t["speed_m_s"], t["angle_rad"], t["spin_y_rad_s"]) == (v, a, w), "not one grid"
    rows = []
    for i in range(1, len(v)):
        for j in range(1, len(a)):
            for k in range(len(w)):
                p = (i * len(a) + j) * len(w) + k
                rows.append((v[i], a[j], w[k], lo["detached_fraction"][p], d["detached_fraction"][p],
                             hi["detached_fraction"][p]))
    print("| nodes | n | mean width | largest (v, θ, w_y: low / default / high) | mean default η |")
    print("|---|---|---|---|---|")
    for name, sel in [("all", lambda r: True), ("below 7 m/s", lambda r: r[0] < 7),
                      ("from 7 m/s", lambda r: r[0] >= 7), ("w_y = 0, below 7 m/s", lambda r: r[2] == 0 and r[0] < 7),
                      ("w_y = 0, from 7 m/s", lambda r: r[2] == 0 and r[0] >= 7)]:
        s = [r for r in rows if sel(r)]
        m = max(s, key=lambda r: r[3] - r[5])
        print("| %s | %d | %.3f | %.3f (%g m/s, %.0f°, %g: %.2f / %.2f / %.2f) | %.2f |" % (
            name, len(s), sum(r[3] - r[5] for r in s) / len(s), m[3] - m[5], m[0], math.degrees(m[1]), m[2],
            m[3], m[4], m[5], sum(r[4] for r in s) / len(s)))


def capped(journal):
    lines = [json.loads(l) for l in open(journal)]
    spec = lines[0]["spec"]
    nw, nk = len(spec["spins_y_rad_s"]), len(spec["seeds"])
    n, c = Counter(), Counter()
    for l in lines[1:]:
        w = spec["spins_y_rad_s"][(l["job"] // nk) % nw]
        n[w] += 1
        c[w] += bool(l["result"]["outcome"]["hit_time_cap"])
    print("%d of %d impacts reached the cap; by w_y [rad/s]: %s" % (
        sum(c.values()), sum(n.values()), ", ".join("%g: %d of %d" % (w, c[w], n[w]) for w in sorted(n))))


def closed_form_gap(table, lib_path="target/release/libwallimpact.so"):
    d = json.load(open(table))
    assert json.dumps(d["params"]).find('"table1"') >= 0, "the C ABI's closed form is table1's"

    cf = wi_closed_form.closed_form(lib_path)
    v, a, w = d["speed_m_s"], d["angle_rad"], d["spin_y_rad_s"]
    k0 = w.index(0.0)
    rows = []
    for i in range(1, len(v)):
        for j in range(1, len(a)):
            out = cf(v[i], a[j])
            eta = d["detached_fraction"][(i * len(a) + j) * len(w) + k0]
            rows.append((v[i], a[j], out.fraction - eta))
    print("| nodes (w_y = 0) | n | mean abs(closed form − table) | mean (closed form − table) | largest abs |")
    print("|---|---|---|---|---|")
    for name, sel in [("below 7 m/s", lambda r: r[0] < 7), ("from 7 m/s", lambda r: r[0] >= 7), ("all", lambda r: True)]:
        s = [r for r in rows if sel(r)]
        m_ = max(s, key=lambda r: abs(r[2]))
        print("| %s | %d | %.3f | %+.3f | %.3f (%g m/s, %.0f°) |" % (
            name, len(s), sum(abs(r[2]) for r in s) / len(s), sum(r[2] for r in s) / len(s), abs(m_[2]), m_[0],
            math.degrees(m_[1])))


def spread(tables):
    print("| table | seeds | nodes | largest `detached_spread` | at (v, θ, w_y[, coverage][, diameter]) |")
    print("|---|---|---|---|---|")
    for path in tables:
        d = json.load(open(path))
        s = d["detached_spread"]
        v, a, w = d["speed_m_s"], d["angle_rad"], d["spin_y_rad_s"]
        c, dm = d.get("coverage", [1.0]), d.get("carrier_diameter_m", [None])
        assert len(s) == len(dm) * len(c) * len(v) * len(a) * len(w), "not a one-carrier or sized table"
        p = max(range(len(s)), key=lambda i: s[i])
        # row-major [diameter][coverage][speed][angle][spin] (docs/table-format.md)
        i_w, r = p % len(w), p // len(w)
        i_a, r = r % len(a), r // len(a)
        i_v, r = r % len(v), r // len(v)
        i_c, i_d = r % len(c), r // len(c)
        at = "%g m/s, %.0f°, %g rad/s" % (v[i_v], math.degrees(a[i_a]), w[i_w])
        if len(c) > 1:
            at += ", coverage %g" % c[i_c]
        if len(dm) > 1:
            at += ", %g µm" % (dm[i_d] * 1e6)
        print("| %s | %s | %d | %.3f | %s |" % (path.split("/")[-1], ",".join(map(str, d["orientation_seeds"])),
                                                len(s), s[p], at))


if __name__ == "__main__":
    if len(sys.argv) == 5 and sys.argv[1] == "band":
        band(*sys.argv[2:])
    elif len(sys.argv) == 3 and sys.argv[1] == "capped":
        capped(sys.argv[2])
    elif len(sys.argv) in (3, 4) and sys.argv[1] == "closed-form":
        closed_form_gap(*sys.argv[2:])
    elif len(sys.argv) >= 3 and sys.argv[1] == "spread":
        spread(sys.argv[2:])
    else:
        sys.exit(__doc__)
