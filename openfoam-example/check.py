#!/usr/bin/env python3
"""Runs the bend case serial and with mpirun -np 2 (and, when the repo has
tables/table1-elastic.json, again in table mode), recomputes every total from
the impact log, and checks conservation and serial == parallel.

Python 3 standard library only (CI has no matplotlib). Exit status 0 = pass.
usage: check.py [--no-build] [--runs DIR]
"""
import argparse
import json
import os
import shutil
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
CASE = os.path.join(HERE, "case")
# relative round-off bounds: one run's books against themselves, and two
# runs (different rank splits, different summation order) against each other
TOL_SELF = 1e-12
TOL_PAR = 1e-9

failures = []


def check(ok, what):
    print(("  ok    " if ok else "  FAIL  ") + what)
    if not ok:
        failures.append(what)


def run_case(runs, name, np, table):
    d = os.path.join(runs, name)
    shutil.rmtree(d, ignore_errors=True)
    shutil.copytree(CASE, d, symlinks=True)
    if table:
        p = os.path.join(d, "constant", "kinematicCloudProperties")
        s = open(p).read()
        assert "model           closedForm;" in s, "model line not found in " + p
        s = s.replace("model           closedForm;", "model           table;")
        if not os.path.exists(os.path.join(REPO, "tables", "table1-sticky.json")):
            print("  note  tables/table1-sticky.json missing: bendOuter runs as elastic")
            s = s.replace("bendOuter   { wall sticky; }", "bendOuter   { wall elastic; }")
        open(p, "w").write(s)
    env = dict(os.environ, WALLIMPACT_SKIP_BUILD="1", WALLIMPACT_EXAMPLE=HERE,
               WALLIMPACT_ROOT=REPO)
    cmd = [os.path.join(d, "Allrun")] + (["-np", str(np)] if np > 1 else [])
    t0 = time.monotonic()
    r = subprocess.run(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                       universal_newlines=True)
    dt = time.monotonic() - t0
    if r.returncode != 0:
        print(r.stdout)
        raise SystemExit("FAIL: %s (%s) exited %d; logs in %s" % (name, " ".join(cmd), r.returncode, d))
    print("%s: Allrun%s took %.1f s wall (mesh, potentialFoam, solver)"
          % (name, " -np %d" % np if np > 1 else "", dt))
    return d, dt


def read_run(d):
    pp = os.path.join(d, "postProcessing", "wallImpactDetachment")
    summary = json.load(open(os.path.join(pp, "summary.json")))
    rows = []
    for line in open(os.path.join(pp, "impacts.dat")):
        if line.startswith("#") or not line.strip():
            continue
        f = line.split()
        rows.append(dict(t=float(f[0]), key=(int(f[1]), int(f[2])), patch=f[3], kind=f[4],
                         n=float(f[5]), speed=float(f[6]), angle=float(f[7]), spin=float(f[8]),
                         frac=float(f[9]), dep=float(f[10]), clamped=int(f[11]),
                         before=float(f[12]), rel=float(f[13]), depkg=float(f[14])))
    return summary, rows


def recompute(summary, rows):
    """Books the logged fractions again, parcel by parcel in time order."""
    api = summary["apiLoad_kg_per_carrier"]
    load = {}
    per = {}
    worst_before = 0.0
    for r in sorted(rows, key=lambda r: (r["t"], r["key"])):
        before = load.get(r["key"], api * r["n"])
        worst_before = max(worst_before, abs(before - r["before"]) / (api * r["n"]))
        dep = before * r["dep"]
        rel = before * r["frac"] - dep
        load[r["key"]] = before - rel - dep
        p = per.setdefault(r["patch"], dict(released=0.0, deposited=0.0, impacts=0))
        p["released"] += rel
        p["deposited"] += dep
        p["impacts"] += 1
    return per, worst_before


def check_run(name, summary, rows):
    print("%s: checks" % name)
    tot = summary["total"]
    api = summary["apiLoad_kg_per_carrier"]
    inj = tot["injected_kg"]
    check(len(rows) == tot["impacts"] and len(rows) > 0,
          "impact log has %d rows = %d impacts booked" % (len(rows), tot["impacts"]))
    check(tot["nRegistered"] == tot["nInjectedOpenFOAM"],
          "carriers booked %d = parcels OpenFOAM injected %d" % (tot["nRegistered"], tot["nInjectedOpenFOAM"]))
    check(tot["nInDomainModel"] == tot["nInDomainOpenFOAM"],
          "carriers in domain: model %d = OpenFOAM %d" % (tot["nInDomainModel"], tot["nInDomainOpenFOAM"]))
    check(tot["nInDomainModel"] + tot["escapedCarriers"] == tot["nInjectedOpenFOAM"],
          "in domain %d + escaped %d = injected" % (tot["nInDomainModel"], tot["escapedCarriers"]))
    byrank = summary.get("impactsByRank", [])
    check(sum(byrank) == tot["impacts"] and all(n > 0 for n in byrank),
          "impacts booked on every rank: %s" % byrank)
    hits = {}
    for r in rows:
        hits[r["key"]] = hits.get(r["key"], 0) + 1
    check(max(hits.values()) > 1,
          "carriers hit repeatedly: up to %d impacts per carrier, %d carriers hit" % (max(hits.values()), len(hits)))
    ones = all(r["n"] == 1 for r in rows)
    check(ones, "one carrier per parcel (nParticle 1) in the log")
    indep = api * tot["nInjectedOpenFOAM"]
    check(abs(inj - indep) <= TOL_SELF * indep,
          "injected %.12g kg = apiLoad x OpenFOAM's injected count %.12g kg" % (inj, indep))
    per, worst_before = recompute(summary, rows)
    check(worst_before <= TOL_SELF, "load before each impact matches the recomputation (max rel %.1e)" % worst_before)
    rel_sum = dep_sum = 0.0
    for patch, p in sorted(per.items()):
        s = summary["patches"][patch]
        dr = abs(p["released"] - s["released_kg"]) / inj
        dd = abs(p["deposited"] - s["deposited_kg"]) / inj
        check(p["impacts"] == s["impacts"] and dr <= TOL_SELF and dd <= TOL_SELF,
              "patch %s: %d impacts, released %.6e kg, deposited %.6e kg recomputed (rel %.1e, %.1e)"
              % (patch, p["impacts"], p["released"], p["deposited"], dr, dd))
        rel_sum += p["released"]
        dep_sum += p["deposited"]
    on = tot["onCarriers_kg"]
    resid = rel_sum + dep_sum + on - inj
    check(abs(resid) <= TOL_SELF * inj,
          "conservation: released %.6e + deposited %.6e + on carriers %.6e = injected %.6e kg (residual %.1e kg)"
          % (rel_sum, dep_sum, on, inj, resid))
    return dict(per=per, tot=tot)


def compare(a_name, a, b_name, b):
    print("%s vs %s:" % (a_name, b_name))
    ta, tb = a["tot"], b["tot"]
    inj = ta["injected_kg"]
    for k in ("impacts", "nInjectedOpenFOAM", "escapedCarriers", "nInDomainModel"):
        check(ta[k] == tb[k], "%s: %d = %d" % (k, ta[k], tb[k]))
    worst = 0.0
    for k in ("injected_kg", "released_kg", "deposited_kg", "onCarriers_kg"):
        d = abs(ta[k] - tb[k]) / inj
        worst = max(worst, d)
        check(d <= TOL_PAR, "%s: %.15g = %.15g (rel %.1e)" % (k, ta[k], tb[k], d))
    for patch in sorted(set(a["per"]) | set(b["per"])):
        pa = a["per"].get(patch, dict(released=0, deposited=0, impacts=0))
        pb = b["per"].get(patch, dict(released=0, deposited=0, impacts=0))
        d = max(abs(pa["released"] - pb["released"]), abs(pa["deposited"] - pb["deposited"])) / inj
        worst = max(worst, d)
        check(pa["impacts"] == pb["impacts"] and d <= TOL_PAR,
              "patch %s: impacts %d = %d, released/deposited rel diff %.1e" % (patch, pa["impacts"], pb["impacts"], d))
    print("  max relative difference: %.2e" % worst)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--no-build", action="store_true", help="do not run Allwmake first")
    ap.add_argument("--runs", default=os.path.join(HERE, "build", "runs"), help="where the case copies run")
    args = ap.parse_args()
    if not args.no_build:
        subprocess.run([os.path.join(HERE, "Allwmake")], check=True)
    os.makedirs(args.runs, exist_ok=True)
    modes = [("closedForm", False)]
    if os.path.exists(os.path.join(REPO, "tables", "table1-elastic.json")):
        modes.append(("table", True))
    else:
        print("note: tables/table1-elastic.json not in the repo yet: table mode not run")
    for label, table in modes:
        res = {}
        for np in (1, 2):
            name = "%s-np%d" % (label, np)
            d, _ = run_case(args.runs, name, np, table)
            summary, rows = read_run(d)
            res[np] = check_run(name, summary, rows)
            t = summary["total"]
            print("  totals: injected %.6e kg, released %.6e, deposited %.6e, on carriers %.6e "
                  "(escaped carriers %d), %d impacts"
                  % (t["injected_kg"], t["released_kg"], t["deposited_kg"], t["onCarriers_kg"],
                     t["escapedCarriers"], t["impacts"]))
        compare(label + "-np1", res[1], label + "-np2", res[2])
    if failures:
        print("openfoam check: FAIL (%d)" % len(failures))
        for f in failures:
            print("  - " + f)
        return 1
    print("openfoam check: PASS")
    return 0


if __name__ == "__main__":
    sys.exit(main())
