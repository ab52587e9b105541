#!/usr/bin/env python3
"""Runs the code_saturne bend case (run.py) and checks what the API load on the particles
gives, as openfoam-example/check.py does for OpenFOAM:

- every run: the injection (each carrier's velocity and diameter those of its pulse in
  openfoam-example/case, its load apiLoad (d/apiLoadDiameter)^2; code_saturne's own count of
  injected particles), conservation at every step (injected = released + deposited + escaped
  + the API on the particles, which the adapter sums over the particles' user attribute at
  every step; code_saturne loses no particle), the solver log's totals line = summary.json,
  each carrier's load chain from its injection through every impact to its escape, the
  per-zone totals recomputed from the logs, e_n = e on every impact with the constant rebound,
  and every logged impact recomputed through the C ABI (ctypes): speed, angle and spin_y by
  hand and by wi_impact_frame, the fraction, deposited part, history and flags by wi_evaluate
  (max difference 0);
- default: the committed settings (model table, the default DEM tables
  tables/table1-{elastic,sticky}.json, eta once the API layer has settled; of one carrier
  size, 100 um, so every carrier of the case is counted as outside the diameter range), to
  0.02 s (every carrier has left by 0.0171 s);
- restart: the committed settings to 200 steps (0.01 s), then continued from that checkpoint
  to 400 = the uninterrupted default run (injected exactly, released and deposited to 1e-6,
  the impact log impact by impact), and the first leg's results are kept;
- dem: model table, rebound dem, the history table on the elastic walls and the sized sticky
  table (as openfoam-example's Allrun -dem): the history chain and wi_result_to_world;
- ballistic: the closed form (model closedForm), no drag, no gravity: the impacts and totals
  of ballistic.py (a tracker of its own, the same library calls, the closed form) started
  from the same injection points, to 1e-6; and, when openfoam-example is built, those of the
  OpenFOAM adapter on the same carriers (its case with Allrun -closedForm).

Python 3 standard library only. Exit status 0 = pass.
usage: check.py [--runs DIR] [--only NAME ...] [--mpi]
"""
import argparse
import ctypes
import glob
import json
import math
import os
import re
import shutil
import subprocess
import sys
import time

import ballistic

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
OF_CLOUD = os.path.join(REPO, "openfoam-example", "case", "constant", "kinematicCloudProperties")
TOL_SELF = 1e-12     # one run's books against themselves (17 digits everywhere)
TOL_RUNS = 1e-6      # two runs against each other (restart), the tracers against each other
# the ballistic case: the closed form (ballistic.py's model, and OpenFOAM's Allrun -closedForm),
# no drag, no gravity, 400 steps
BALLISTIC = ["model=closedForm", "drag=off", "gravity=off", "ntMax=400"]

failures = []


def check(ok, what):
    print(("  ok    " if ok else "  FAIL  ") + what)
    if not ok:
        failures.append(what)


def run(runs, name, sets=(), cont=None, run_id=None, np=1):
    cmd = [sys.executable, os.path.join(HERE, "run.py"), "--runs", runs, "--name", name, "--np", str(np)]
    for s in sets:
        cmd += ["--set", s]
    if cont:
        cmd += ["--continue-from", cont]
    if run_id:
        cmd += ["--id", run_id]
    t0 = time.monotonic()
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, universal_newlines=True)
    if r.returncode != 0:
        print(r.stdout)
        raise SystemExit("FAIL: run.py %s exited %d" % (" ".join(cmd[2:]), r.returncode))
    print("%s: run.py %s took %.1f s" % (name, " ".join(cmd[8:]), time.monotonic() - t0))
    return os.path.join(runs, name, "RESU", run_id or ("continue" if cont else "run"))


# ---------------------------------------------------------------- reading

def pulses():
    """[(diameter, U0)] of the 15 pulses of the OpenFOAM case, in SOI order"""
    s = open(OF_CLOUD).read()
    out = []
    for m in re.finditer(r"pulse(\d+)\s*\{\s*\$pulse;\s*sizeDistribution\s*\{[^}]*\{\s*value\s+(\S+);\s*\}\s*\}"
                         r"\s*SOI\s+(\S+);\s*U0\s+\(([^)]*)\);", s):
        out.append((int(m.group(1)), float(m.group(2)), float(m.group(3)),
                    [float(x) for x in m.group(4).split()]))
    out.sort()
    return [(d, soi, u) for _, d, soi, u in out]


def rows(path, ncols=None):
    out = []
    for line in open(path):
        if line.startswith("#") or not line.strip():
            continue
        out.append(line.split())
    return out


def read_impacts(resu):
    imp = []
    for f in sorted(glob.glob(os.path.join(resu, "wallimpact", "impacts*.dat"))):
        for n, v in enumerate(rows(f)):
            imp.append(dict(t=float(v[0]), key=float(v[2]), zone=v[3], kind=v[4], w=float(v[5]),
                            speed=float(v[6]), angle=float(v[7]), spin=float(v[8]), frac=float(v[9]),
                            dep=float(v[10]), clamped=int(v[11]), before=float(v[12]), rem=float(v[13]),
                            rebound=v[14], vout=[float(x) for x in v[15:18]], reflected=int(v[19]),
                            d=float(v[20]), U=[float(x) for x in v[21:24]], omega=[float(x) for x in v[24:27]],
                            nw=[float(x) for x in v[27:30]], dout=int(v[30]), hist=float(v[31]),
                            hist_after=float(v[32]), nt=int(v[33]), order=n))
    return imp


def read_totals(resu):
    names, out = None, []
    for line in open(os.path.join(resu, "wallimpact", "totals.dat")):
        if line.startswith("# Time"):
            names = ["Time"] + line.rstrip("\n").split("\t")[1:]
        elif line.strip():
            out.append(dict(zip(names, [float(x) for x in line.split()])))
    return out


def summary(resu):
    return json.load(open(os.path.join(resu, "wallimpact", "summary.json")))


LINE = re.compile(r"wallImpactDetachment: impacts (\d+), injected (\S+) kg, released (\S+) kg, "
                  r"deposited (\S+) kg, on carriers (\S+) kg \(in domain (\S+), escaped (\S+)\), residual (\S+) kg, "
                  r"non-approaching hits (\d+), carriers outside the model's diameter range (\d+)")


def settings(resu):
    s = open(os.path.join(resu, "wallImpactDetachment")).read()
    s = re.sub(r"//.*", "", s)

    def get(k, dflt=None):
        m = re.search(r"(?:^|[\s{;])%s\s+([^;\s]+)\s*;" % re.escape(k), s)
        return m.group(1).strip('"') if m else dflt
    return get


# ---------------------------------------------------------------- the library

_models = {}


def model(name, path):
    L = ballistic.lib()
    key = (name, path)
    if key not in _models:
        m = {"closedForm": lambda: L.wi_model_closed_form(),
             "table": lambda: L.wi_model_from_table(path.encode()),
             "weibull": lambda: L.wi_model_weibull(path.encode())}[name]()
        assert m, "libwallimpact could not make the %s model from %r" % (name, path)
        _models[key] = m
    return _models[key]


def recompute(name, s, imp):
    L = ballistic.lib()
    worst_geo = worst_lib = 0.0
    bad = []
    for r in imp:
        U, w, nw = r["U"], r["omega"], r["nw"]
        speed = math.sqrt(ballistic.dot(U, U))
        un = ballistic.dot(U, nw)
        ut = [a - un * b for a, b in zip(U, nw)]
        utm = math.sqrt(ballistic.dot(ut, ut))
        angle = math.atan2(un, utm)
        dg = max(abs(speed - r["speed"]) / speed, abs(angle - r["angle"]))
        if utm > 1e-6 * speed:
            z = [-x for x in nw]
            x = [c / utm for c in ut]
            y = [z[1] * x[2] - z[2] * x[1], z[2] * x[0] - z[0] * x[2], z[0] * x[1] - z[1] * x[0]]
            dg = max(dg, abs(ballistic.dot(w, y) - r["spin"]) / max(1.0, math.sqrt(ballistic.dot(w, w))))
        worst_geo = max(worst_geo, dg)

        f = ballistic.WiImpact()
        st = L.wi_impact_frame(ballistic.vec(U), ballistic.vec(w), ballistic.vec([-x for x in nw]), ctypes.byref(f))
        m = model(s["model"], s["files"][r["kind"]] if s["model"] != "closedForm" else "")
        q = ballistic.WiQuery(f.speed_m_s, f.angle_rad, f.spin_y_rad_s, r["rem"], r["d"], r["hist"])
        res = ballistic.WiResult()
        se = L.wi_evaluate(m, ctypes.byref(q), ctypes.byref(res))
        probe = ballistic.WiQuery(1.0, 0.5, 0.0, 1.0, r["d"], 0.0)
        sp = L.wi_evaluate(m, ctypes.byref(probe), ctypes.byref(ballistic.WiResult()))
        dl = max(abs(f.speed_m_s - r["speed"]), abs(f.angle_rad - r["angle"]), abs(f.spin_y_rad_s - r["spin"]),
                 abs(res.fraction - r["frac"]), abs(res.deposited - r["dep"]),
                 abs(res.history_after - r["hist_after"]))
        if r["rebound"] == "dem":
            # the adapter's rebound: wi_result_to_world, then in the frame again
            vo, wo = (ctypes.c_double * 3)(), (ctypes.c_double * 3)()
            sw = L.wi_result_to_world(ctypes.byref(f), ctypes.byref(res), vo, wo)
            v = list(vo)
            if ballistic.dot(v, nw) > 0:
                v = [a - 2 * ballistic.dot(v, nw) * b for a, b in zip(v, nw)]
            fr = [ballistic.dot(v, list(f.x_axis)), ballistic.dot(v, list(f.y_axis)), ballistic.dot(v, list(f.z_axis))]
            dl = max(dl, max(abs(a - b) for a, b in zip(fr, r["vout"])) if sw == 0 else math.inf)
        worst_lib = max(worst_lib, dl)
        ok = (st in (0, 1) and se in (0, 1) and dl == 0
              and int(st == 1 or se == 1) == r["clamped"] and int(se == 1 and sp == 1) == r["dout"])
        if not ok:
            worst_lib = max(worst_lib, math.inf if dl == 0 else dl)
            if len(bad) < 3:
                bad.append("t %.9g carrier %.0f: logged %r %r %r %r %r; library %r %r %r %r %r (status %d %d %d)"
                           % (r["t"], r["key"], r["speed"], r["angle"], r["spin"], r["frac"], r["dep"],
                              f.speed_m_s, f.angle_rad, f.spin_y_rad_s, res.fraction, res.deposited, st, se, sp))
    for b in bad:
        print("  FAIL  " + b)
    check(worst_geo <= 1e-12, "%s: speed, angle, spin_y of all %d logged impacts recomputed by hand from the logged "
          "U, omega, nw (max rel %.1e)" % (name, len(imp), worst_geo))
    check(worst_lib == 0, "%s: wi_impact_frame + wi_evaluate%s (ctypes, %s) on the logged inputs give the logged speed, "
          "angle, spin, fraction, deposited, history after, clamped and diameter flag of every impact (max diff %.1e)"
          % (name, " + wi_result_to_world" if any(r["rebound"] == "dem" for r in imp) else "", s["model"], worst_lib))


# ---------------------------------------------------------------- checks of one run

def check_run(name, resus):
    """resus: the run folders of one history (a restart: both legs, in order)"""
    print("%s: checks" % name)
    last = resus[-1]
    s = summary(last)
    tot = s["total"]
    inj = tot["injected_kg"]
    kd2 = s["apiLoadPerD2_kg_m2"]
    get = settings(last)
    e = float(get("e", 0.9))

    # the injection: the OpenFOAM case's pulses, the load k d^2
    pl = pulses()
    injs = [x for r in resus for f in sorted(glob.glob(os.path.join(r, "wallimpact", "injections*.dat")))
            for x in ballistic.read_injections(f)]
    dt = 5e-5
    bad = 0
    for c in injs:
        k = (c["nt"] - 1) // 20
        d, soi, u = pl[k]
        bad += not ((c["nt"] - 1) % 20 == 0 and abs(soi - (c["nt"] - 1) * dt) < 1e-12 and c["d"] == d
                    and c["U"] == u and c["load"] == (kd2 * d) * d and c["w"] == 1.0
                    and abs(c["x"][0] + 0.02) < 1e-6 and -0.015 <= c["x"][1] <= -0.005 and 0 <= c["x"][2] <= 0.01)
    check(len(pl) == 15 and len(injs) == 540 and bad == 0,
          "540 carriers injected, 36 per pulse at the SOI of the OpenFOAM case's 15 pulses, each with its pulse's U0 "
          "and diameter (%.1f-%.1f um), load apiLoad (d/apiLoadDiameter)^2, within 1 um of the inlet face (%d wrong)"
          % (1e6 * min(p[0] for p in pl), 1e6 * max(p[0] for p in pl), bad))
    expect = sum(c["w"] * c["load"] for c in injs)
    check(abs(inj - expect) <= TOL_SELF * inj and tot["injectedCarriers"] == len(injs),
          "injected %.12g kg = sum over the injections (%.12g kg), %g carriers" % (inj, expect, tot["injectedCarriers"]))
    lag = [v for r in resus for v in rows(os.path.join(r, "lagrangian.log"))]
    lag_inj = sum(int(v[4]) for v in lag)
    lag_out = sum(int(v[6]) for v in lag)
    lost = sum(int(v[10]) for v in lag)
    escaped = sum(p["escapedParcels"] for p in s["patches"].values())
    check(lag_inj == len(injs) and lag_out == escaped and lost == 0,
          "code_saturne's lagrangian.log: %d injected, %d exited = the adapter's escaped %d, %d lost"
          % (lag_inj, lag_out, escaped, lost))
    check(tot["carriersInDomain"] + tot["escapedCarriers"] == tot["injectedCarriers"],
          "carriers in domain %g + escaped %g = injected" % (tot["carriersInDomain"], tot["escapedCarriers"]))

    # conservation at every step (the adapter sums the particles' load every step)
    tr = [r for resu in resus for r in read_totals(resu)]
    worst = max(abs(r["residual_kg"]) for r in tr) / inj
    cnt = {int(v[0]): int(v[2]) for v in lag}
    badn = sum(1 for r in tr if cnt.get(int(round(r["Time"] / dt))) != r["parcelsInDomain"])
    check(worst <= TOL_SELF and badn == 0,
          "%d steps: injected - released - deposited - escaped = the API on the particles (max rel residual %.1e); "
          "the particles counted = lagrangian.log's at every step" % (len(tr), worst))
    check(abs(tr[-1]["released_kg"] - tot["released_kg"]) <= TOL_SELF * inj and tr[-1]["nImpacts"] == tot["impacts"],
          "totals.dat's last line = summary.json")

    line = None
    for resu in resus:
        for l in open(os.path.join(resu, "run_solver.log"), errors="replace"):
            if "wallImpactDetachment: impacts" in l:
                line = l.strip()
    m = LINE.search(line or "")
    check(m is not None and int(m.group(1)) == tot["impacts"] and int(m.group(9)) == tot["nonApproaching"]
          and all(abs(float(m.group(i)) - tot[k]) <= 1e-10 * inj for i, k in
                  ((2, "injected_kg"), (3, "released_kg"), (4, "deposited_kg"), (5, "onCarriers_kg"))),
          "the solver log's last model line = summary.json: %s" % line)

    # the impacts
    imp = [r for resu in resus for r in read_impacts(resu)]
    check(len(imp) == tot["impacts"] > 0, "impact log: %d rows = %d impacts" % (len(imp), tot["impacts"]))
    check(min(r["speed"] * math.sin(r["angle"]) for r in imp) > 0, "every logged impact moves into the wall")
    # each carrier's load chain, injection -> impacts -> escape
    start = {c["id"]: c for c in injs}
    esc = {}
    for resu in resus:
        for f in glob.glob(os.path.join(resu, "wallimpact", "escapes*.dat")):
            for v in rows(f):
                esc[float(v[2])] = (v[3], float(v[4]), float(v[5]))
    chain = {k: (c["load"], 0.0) for k, c in start.items()}
    badc = badh = 0
    per = {}
    for r in sorted(imp, key=lambda r: (r["key"], r["nt"])):     # stable: the file's order within a step
        load, hist = chain[r["key"]]
        d = start[r["key"]]["d"]
        badc += not (r["before"] == load and r["rem"] == min(max(load / ((kd2 * d) * d), 0.0), 1.0) and r["d"] == d)
        badh += r["hist"] != hist
        chain[r["key"]] = (load * (1 - r["frac"]), r["hist_after"])
        p = per.setdefault(r["zone"], [0.0, 0.0, 0])
        p[0] += r["w"] * (load * r["frac"] - load * r["dep"])
        p[1] += r["w"] * load * r["dep"]
        p[2] += 1
    bade = sum(1 for k, (z, w, l) in esc.items() if l != chain[k][0])
    check(badc == 0 and badh == 0 and bade == 0 and len(esc) == escaped,
          "load chains: every impact's load before = the carrier's injected load or its previous impact's load after, "
          "remaining = load / apiLoad0(d); each history = the previous history_after; each of the %d escapes leaves "
          "with its chain's load (%d, %d, %d wrong)" % (len(esc), badc, badh, bade))
    for zone, (rel, dep, n) in sorted(per.items()):
        sp = s["patches"][zone]
        check(n == sp["impacts"] and abs(rel - sp["released_kg"]) <= TOL_SELF * inj
              and abs(dep - sp["deposited_kg"]) <= TOL_SELF * inj,
              "zone %s: %d impacts, released %.6e kg, deposited %.6e kg recomputed from the log" % (zone, n, rel, dep))
    for zone, sp in s["patches"].items():
        if sp["kind"] == "outlet":
            el = sum(w * l for z, w, l in esc.values() if z == zone)
            check(abs(el - sp["onEscapedCarriers_kg"]) <= TOL_SELF * inj,
                  "zone %s: %g carriers left with %.6e kg, recomputed from the escape log" % (zone, sp["escapedCarriers"], el))
    const = [r for r in imp if r["rebound"] == "constant"]
    en = [r["vout"][2] / (r["speed"] * math.sin(r["angle"])) for r in const]
    if const:
        check(all(abs(x - e) <= 1e-9 for x in en), "e_n = e = %g on the %d impacts with the constant rebound "
              "(%.12f-%.12f)" % (e, len(const), min(en), max(en)))
    recompute(name, s, imp)
    print("  totals: injected %.9e kg, released %.9e, deposited %.9e, on carriers %.9e, %d impacts, %g carriers escaped"
          % (inj, tot["released_kg"], tot["deposited_kg"], tot["onCarriers_kg"], tot["impacts"], tot["escapedCarriers"]))
    return s, imp, injs


def compare(a_name, a, b_name, b, tol=TOL_RUNS, exact_injected=False):
    ta, tb = a["total"], b["total"]
    inj = ta["injected_kg"]
    print("%s vs %s:" % (a_name, b_name))
    if exact_injected:
        check(ta["injected_kg"] == tb["injected_kg"], "injected: %.17g = %.17g kg exactly" % (ta["injected_kg"], tb["injected_kg"]))
    worst = 0.0
    for k in ("injected_kg", "released_kg", "deposited_kg", "onCarriers_kg"):
        dd = abs(ta[k] - tb[k]) / inj
        worst = max(worst, dd)
        check(dd <= tol, "%s: %.15g, %.15g (rel %.1e)" % (k, ta[k], tb[k], dd))
    for zone in sorted(ta.get("patches", a["patches"])):
        pa, pb = a["patches"][zone], b["patches"][zone]
        dd = max(abs(pa["released_kg"] - pb["released_kg"]), abs(pa["deposited_kg"] - pb["deposited_kg"])) / inj
        worst = max(worst, dd)
        check(dd <= tol and pa["impacts"] == pb["impacts"],
              "zone %s: released/deposited rel diff %.1e, impacts %d, %d" % (zone, dd, pa["impacts"], pb["impacts"]))
    print("  info  impacts %d, %d; max relative difference %.2e" % (ta["impacts"], tb["impacts"], worst))
    return worst


def ballistic_case(name, resu):
    """check_run, then code_saturne against ballistic.py from the same injection points (both
    with the closed form)"""
    s, imp, injs = check_run(name, [resu])
    check(s["model"] == "closedForm", "%s: model closedForm (ballistic.py's)" % name)
    print("  info  %s: %g carriers still in the domain at 0.02 s (ballistic.py follows them out: their load "
          "is in onCarriers either way)" % (name, s["total"]["carriersInDomain"]))
    m = ballistic.lib().wi_model_closed_form()
    bimp, btot = ballistic.trace(injs, lambda k: m, {"walls": "elastic", "bendOuter": "sticky"},
                                 kd2=s["apiLoadPerD2_kg_m2"])
    b = {"total": {"injected_kg": s["total"]["injected_kg"],
                   "released_kg": sum(t["released_kg"] for t in btot.values()),
                   "deposited_kg": sum(t["deposited_kg"] for t in btot.values()),
                   "onCarriers_kg": sum(t["onEscapedCarriers_kg"] for t in btot.values()),
                   "impacts": len(bimp)},
         "patches": {z: dict(released_kg=t["released_kg"], deposited_kg=t["deposited_kg"], impacts=t["impacts"])
                     for z, t in btot.items()}}
    for z in s["patches"]:
        b["patches"].setdefault(z, dict(released_kg=0.0, deposited_kg=0.0, impacts=0))
    # impact by impact, carrier by carrier
    cs_by = {}
    for r in sorted(imp, key=lambda r: (r["key"], r["nt"])):
        cs_by.setdefault(r["key"], []).append(r)
    b_by = {}
    for r in bimp:
        b_by.setdefault(r["id"], []).append(r)
    same = sum(1 for k in b_by if [x["zone"] for x in b_by[k]] == [x["zone"] for x in cs_by.get(k, [])])
    dv = max(max(abs(x["speed"] - y["speed"]) / y["speed"], abs(x["angle"] - y["angle"]))
             for k in b_by if k in cs_by and len(b_by[k]) == len(cs_by[k]) for x, y in zip(cs_by[k], b_by[k]))
    check(same == len(b_by) == 540 and dv <= TOL_RUNS,
          "%s: each of the %d carriers hits the same walls in the same order in code_saturne and ballistic.py "
          "(%d do); impact speeds and angles agree to %.1e" % (name, len(b_by), same, dv))
    compare("%s (code_saturne)" % name, s, "ballistic.py", b)



def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", default=os.path.join(HERE, "build", "runs"))
    ap.add_argument("--only", nargs="*", default=None, help="default restart dem ballistic")
    ap.add_argument("--mpi", action="store_true", help="also the ballistic case on 2 ranks")
    a = ap.parse_args()
    want = lambda n: a.only is None or n in a.only
    t_all = time.monotonic()

    if want("default") or want("restart"):
        # the committed settings to 0.02 s (400 steps): every carrier has left by 0.0171 s, so
        # the totals are those of the committed 0.03 s, at two thirds of the cost
        df_resu = run(a.runs, "default", ["ntMax=400"])
        df, _, _ = check_run("default", [df_resu])
        p = df["patches"]
        check(df["model"] == "table" and all(p[z]["diameterOutside"] == p[z]["impacts"] > 0 for z in ("walls", "bendOuter")),
              "default: model table (the default tables, of one carrier: 100 um): all %d impacts on walls and %d on "
              "bendOuter flagged as outside the diameter range (no pulse is of 100 um)"
              % (p["walls"]["impacts"], p["bendOuter"]["impacts"]))

    if want("restart"):
        # to 0.01 s, then from that checkpoint to 0.02 s
        leg1 = run(a.runs, "restart", ["ntMax=200"])
        s1 = summary(leg1)
        leg2 = run(a.runs, "restart", ["ntMax=400"], cont="run")
        r, _, _ = check_run("restart", [leg1, leg2])
        t1, t2 = read_totals(leg1), read_totals(leg2)
        check(abs(t1[-1]["Time"] - 0.01) < 1e-12 and abs(t2[0]["Time"] - 0.01005) < 1e-12
              and abs(t2[-1]["Time"] - 0.02) < 1e-12 and os.path.exists(os.path.join(leg1, "wallimpact", "summary.json")),
              "restart: the first leg's results (RESU/run, to 0.01 s) are kept, the second leg (RESU/continue) goes "
              "from 0.01005 s to 0.02 s")
        check(r["total"]["injected_kg"] > s1["total"]["injected_kg"] and t2[0]["injected_kg"] >= t1[-1]["injected_kg"],
              "restart: totals count from t = 0 (injected %.6e kg at 0.01 s, %.6e kg at 0.02 s)"
              % (s1["total"]["injected_kg"], r["total"]["injected_kg"]))
        chk = open(os.path.join(leg2, "run_solver.log"), errors="replace").read()
        check("restart: totals read from restart/wallimpact_totals" in chk,
              "restart: the second leg read the totals' checkpoint (and code_saturne its particles)")
        compare("default", df, "restart", r, exact_injected=True)
        key = lambda rr: (rr["key"], rr["nt"], rr["order"])
        fields = ("key", "nt", "zone", "speed", "angle", "spin", "frac", "dep", "before", "hist_after", "U", "nw")
        ia = [tuple(str(x[f]) for f in fields) for x in sorted(read_impacts(df_resu), key=key)]
        ib = [tuple(str(x[f]) for f in fields) for x in sorted(read_impacts(leg1) + read_impacts(leg2), key=key)]
        check(ia == ib, "restart: the impact log of the two legs = the uninterrupted run's, impact by impact, to the "
              "last digit (%d, %d impacts)" % (len(ia), len(ib)))

    if want("dem"):
        resu = run(a.runs, "dem", ["model=table", "rebound=dem", "ntMax=300",
                                   'elastic="$WALLIMPACT_ROOT/tables/table1-elastic-history.json"',
                                   'sticky="$WALLIMPACT_ROOT/tables/table1-sticky-sizes.json"'])
        s, imp, _ = check_run("dem", [resu])
        walls_h = [r["hist_after"] for r in imp if r["zone"] == "walls"]
        check(walls_h and min(walls_h) >= 0 and max(walls_h) <= 1 and max(walls_h) > 0,
              "dem: history table on walls: %d impacts, history_after in [%.3f, %.3f] (the state moves)"
              % (len(walls_h), min(walls_h or [0]), max(walls_h or [0])))
        p = s["patches"]
        check(p["bendOuter"]["deposited_kg"] > 0 and p["bendOuter"]["diameterOutside"] == 0
              and 0 < p["walls"]["diameterOutside"] <= p["walls"]["impacts"],
              "dem: deposition on the sticky wall (%.3e kg); the 100 um history table flags %d of %d impacts on walls "
              "(no pulse is of 100 um), the sized sticky table none"
              % (p["bendOuter"]["deposited_kg"], p["walls"]["diameterOutside"], p["walls"]["impacts"]))

    if want("ballistic"):
        resu = run(a.runs, "ballistic", BALLISTIC)
        ballistic_case("ballistic", resu)
        # the OpenFOAM tracker on the same carriers, when its adapter is built (CI builds it)
        import compare_openfoam
        if compare_openfoam.built() and shutil.which("blockMesh"):
            t0 = time.monotonic()
            injs = ballistic.read_injections(os.path.join(resu, "wallimpact", "injections.dat"))
            of = compare_openfoam.run_openfoam(a.runs, injs)
            print("openfoam-ballistic: the OpenFOAM case with these carriers took %.1f s" % (time.monotonic() - t0))
            worst, same = compare_openfoam.table(summary(resu), of, injs)
            check(same and worst <= TOL_RUNS and of["model"] == "closedForm",
                  "ballistic: code_saturne, OpenFOAM (icoUncoupledWallImpactParcelFoam, particleForces {}, "
                  "Allrun -closedForm: model %s) and ballistic.py, all with the closed form: the same impacts per "
                  "wall, totals to %.1e of the injected load" % (of["model"], worst))
        elif os.environ.get("WALLIMPACT_REQUIRE_OPENFOAM") == "1":
            check(False, "WALLIMPACT_REQUIRE_OPENFOAM=1 and the OpenFOAM adapter is not built: no comparison")
        else:
            print("  SKIP  the comparison with OpenFOAM: openfoam-example is not built (bash .ci/openfoam.sh)")

    if a.mpi:
        # not in CI (2 ranks on 2 busy cores: ~2 min): the totals summed over ranks, the per-rank logs
        ballistic_case("ballistic-np2", run(a.runs, "ballistic-np2", BALLISTIC, np=2))

    print("all runs and checks: %.1f s wall" % (time.monotonic() - t_all))
    if failures:
        print("code_saturne check: FAIL (%d)" % len(failures))
        for f in failures:
            print("  - " + f)
        return 1
    print("code_saturne check: PASS")
    return 0


if __name__ == "__main__":
    sys.exit(main())
