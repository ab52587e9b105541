#!/usr/bin/env python3
"""Markdown table of a liggghts-compare.sh run folder: per code and speed, the simulated time,
steps, dt, wall time per impact (whole process and the time-stepping loop; median, min-max
over repetitions, with the 1-min load average seen at each start), particle-steps/s, and
the LIGGGHTS/ours ratios.  Usage: liggghts_compare_table.py DIR
"""
import glob
import json
import os
import re
import statistics
import sys

N_SPHERES = 883


def med(xs):
    return statistics.median(xs) if xs else float("nan")


def span(xs):
    return "%.3g (%.3g-%.3g, n=%d)" % (med(xs), min(xs), max(xs), len(xs)) if xs else "n/a"


def main():
    d = sys.argv[1]
    rows = {}
    for f in sorted(glob.glob(os.path.join(d, "ours.v*_r*.json"))):
        tag = os.path.basename(f)[len("ours."):-len(".json")]
        v = float(re.match(r"v([0-9.]+)_r\d+", tag).group(1))
        o = json.load(open(f))
        t = json.load(open(os.path.join(d, "ours.%s.time" % tag)))
        r = rows.setdefault(v, {"ours": [], "lig": []})
        r["ours"].append(dict(tsim=o["simulated_time_s"], steps=o["steps"], dt=o["dt_s"], loop=o["wall_time_s"],
                              proc=t["process_s"], load=t["load1"], eta=o["detached_fraction"],
                              en=o.get("restitution_normal"), toff=o.get("t_off_s")))
        log = os.path.join(d, "log.lig.%s" % tag)
        if not os.path.exists(log):
            continue
        txt = open(log).read()
        m = re.search(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms", txt)
        if not m:
            print("<!-- %s: LIGGGHTS printed no Loop time -->" % tag)
            continue
        mdt = re.search(r"^timestep\s+([0-9.eE+-]+)\s*$", txt, re.M)
        dt = float(mdt.group(1)) if mdt else float("nan")
        t = json.load(open(os.path.join(d, "lig.%s.time" % tag)))
        steps = int(m.group(3))
        r["lig"].append(dict(tsim=steps * dt, steps=steps, dt=dt, loop=float(m.group(1)), proc=t["process_s"],
                             load=t["load1"], atoms=int(m.group(4))))
    print("| v [m/s] | code | simulated [µs] | steps | dt [ns] | wall per impact, process [s] median (min-max, n) | "
          "time-step loop [s] median (ours: engine incl. scene build; LIGGGHTS: Loop time) | particle-steps/s (loop, median) | load1 at starts | LIGGGHTS / ours (process) | LIGGGHTS / ours (loop) | LIGGGHTS / ours (per particle-step) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for v in sorted(rows):
        r = rows[v]
        for code, name in (("ours", "wallimpact"), ("lig", "LIGGGHTS 3.8")):
            runs = r[code]
            if not runs:
                continue
            x = runs[0]
            pss = [N_SPHERES * q["steps"] / q["loop"] for q in runs]
            ratio_p = ratio_l = ratio_s = ""
            if code == "lig" and r["ours"]:
                ratio_p = "%.2f" % (med([q["proc"] for q in runs]) / med([q["proc"] for q in r["ours"]]))
                ratio_l = "%.2f" % (med([q["loop"] for q in runs]) / med([q["loop"] for q in r["ours"]]))
                ours_pss = med([N_SPHERES * q["steps"] / q["loop"] for q in r["ours"]])
                ratio_s = "%.2f" % (ours_pss / med(pss))
            print("| %g | %s | %.3f | %d | %.4f | %s | %.3g | %.3g | %s | %s | %s | %s |" % (
                v, name, x["tsim"] * 1e6, x["steps"], x["dt"] * 1e9, span([q["proc"] for q in runs]),
                med([q["loop"] for q in runs]), med(pss), " ".join("%.2f" % q["load"] for q in runs), ratio_p, ratio_l, ratio_s))
    print()
    for v in sorted(rows):
        o = rows[v]["ours"][0]
        print("- %g m/s, ours: t_off %.3f µs, η %.4f, e_n %s" % (v, (o["toff"] or float("nan")) * 1e6, o["eta"],
                                                              "n/a" if o["en"] is None else "%.4f" % o["en"]))


if __name__ == "__main__":
    main()
