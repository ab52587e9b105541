#!/usr/bin/env python3
"""Runs the bend case with icoUncoupledWallImpactParcelFoam and checks what the
API load on the parcels gives:

- every run: conservation at every write time (injected = released + deposited
  + escaped + the sum of nParticle*apiLoad over the parcels written at that
  time, read from the lagrangian fields), the injected load against the
  carriers OpenFOAM's injectors added, the solver log's totals line, and with
  the impact log: each carrier's load chain from impact to impact (across
  ranks and restarts) and the per-patch totals recomputed from it;
- the committed settings (the default DEM tables, eta once the API layer has
  settled: one carrier size, so every carrier of the case is flagged as
  outside the diameter range), the closed form (Allrun -closedForm), the
  sized tables (-table) and the Weibull fits (-weibull); the committed
  settings serial = 2 ranks;
- table mode with the DEM rebound and the coverage-aware table ('dem', binary
  writes): serial = 2 ranks (simple) = 4 ranks (scotch) to 1e-6, and the same
  at a 10x time step (carriers hit walls on two ranks within one step);
- restart: half (to 0.01 s) + 'startFrom latestTime' to 0.03 s = the
  uninterrupted run (injected exactly, released and deposited to 1e-6),
  serial and continued on 2 ranks after decomposePar -latestTime; the first
  leg's output is kept, the totals count from t = 0;
- nParticle 2: every total is twice the nParticle 1 run's, the per-carrier
  loads are the same;
- hits with no normal velocity into the wall are no impacts: every logged
  impact moves into the wall, and a run that has such hits (6 um carriers of
  600 kg/m^3 at 10x the time step, whose step drag can turn them before the
  face; closed form, which answers them at their size) counts them apart;
- the load given as a surface loading = the same run with apiLoad;
- collisionModel pairCollision: refused without pairCollisionWalls (the
  FatalError names it), runs with 'pairCollisionWalls faceHits;';
- output under postProcessing/lagrangian/<cloud>/wallImpactDetachment/
  <startTime>/; no impact log unless impactLog is on; an unknown word in the
  dictionary stops the run with the valid words listed.

Python 3 standard library only. Exit status 0 = pass.
usage: check.py [--no-build] [--runs DIR]
"""
import argparse
import ctypes
import glob
import json
import math
import os
import re
import shutil
import struct
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
CASE = os.path.join(HERE, "case")
APP = "icoUncoupledWallImpactParcelFoam"
CLOUD = "kinematicCloud"
PP = os.path.join("postProcessing", "lagrangian", CLOUD, "wallImpactDetachment")
# where PatchInteractionModel's own output would go: the model writes nothing there
PP_BASE = os.path.join("postProcessing", "lagrangian", CLOUD, "patchInteractionModel")
# one run's books against themselves (ascii fields carry 12 digits) ...
TOL_SELF = 1e-9
# ... and two runs (rank splits, restart) against each other: the bound
TOL_RUNS = 1e-6

failures = []

# the cloud's pair collision (soft-sphere carrier-carrier and wall contacts)
PAIR_COLLISION = """    collisionModel  pairCollision;
    pairCollisionCoeffs
    {
        maxInteractionDistance  100e-6;     // the carriers' diameter
        writeReferredParticleCloud no;
        pairModel       pairSpringSliderDashpot;
        pairSpringSliderDashpotCoeffs
        {
            useEquivalentSize no; alpha 0.12; b 1.5; mu 0.52;
            cohesionEnergyDensity 0; collisionResolutionSteps 12;
        }
        wallModel       wallSpringSliderDashpot;
        wallSpringSliderDashpotCoeffs
        {
            useEquivalentSize no; collisionResolutionSteps 12;
            youngsModulus 1e10; poissonsRatio 0.23; alpha 0.12; b 1.5; mu 0.43;
            cohesionEnergyDensity 0;
        }
    }"""


def check(ok, what):
    print(("  ok    " if ok else "  FAIL  ") + what)
    if not ok:
        failures.append(what)


def edit(path, subs):
    """subs: list of (regex, replacement); each must match once."""
    s = open(path).read()
    for pat, rep in subs:
        s, n = re.subn(pat, rep, s, count=1, flags=re.M)
        assert n == 1, "%s: no match for %r" % (path, pat)
    open(path, "w").write(s)


def control(d, **kw):
    subs = []
    for k, v in kw.items():
        subs.append((r"^%s\s+.*;" % k, "%-15s %s;" % (k, v)))
    edit(os.path.join(d, "system", "controlDict"), subs)


def allrun(d, args):
    env = dict(os.environ, WALLIMPACT_SKIP_BUILD="1", WALLIMPACT_EXAMPLE=HERE, WALLIMPACT_ROOT=REPO)
    cmd = [os.path.join(d, "Allrun")] + args
    t0 = time.monotonic()
    r = subprocess.run(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                       universal_newlines=True)
    dt = time.monotonic() - t0
    if r.returncode != 0:
        print(r.stdout)
        raise SystemExit("FAIL: %s exited %d; logs in %s" % (" ".join(["Allrun"] + args), r.returncode, d))
    print("%s: Allrun %s took %.1f s" % (os.path.basename(d), " ".join(args), dt))
    for line in r.stdout.splitlines():
        if line.startswith(("tables:", "note:", "weibull:", "closedForm:")):
            print("  " + line)
    return dt


def allrun_fails(d, args):
    """Allrun must fail; returns its exit status and the solver log."""
    env = dict(os.environ, WALLIMPACT_SKIP_BUILD="1", WALLIMPACT_EXAMPLE=HERE, WALLIMPACT_ROOT=REPO)
    r = subprocess.run([os.path.join(d, "Allrun")] + args, env=env, stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT, universal_newlines=True)
    log = os.path.join(d, "log." + APP)
    return r.returncode, open(log).read() if os.path.exists(log) else r.stdout


def new_case(runs, name, controls=None, cloud_subs=None):
    d = os.path.join(runs, name)
    shutil.rmtree(d, ignore_errors=True)
    shutil.copytree(CASE, d, symlinks=True)
    subprocess.run([os.path.join(d, "Allclean")], check=True)
    if controls:
        control(d, **controls)
    if cloud_subs:
        edit(os.path.join(d, "constant", "kinematicCloudProperties"), cloud_subs)
    return d


# ---------------------------------------------------------------- reading

def foam_list(path):
    """The values of an IOField<scalar> or <label> (ascii or binary, 'N(...)'
    or 'N{v}'; labels are 32-bit in this build)."""
    b = open(path, "rb").read()
    head_end = b.index(b"}", b.index(b"FoamFile")) + 1
    binary = re.search(rb"format\s+binary", b[:head_end]) is not None
    fmt, size = ("i", 4) if re.search(rb"class\s+labelField", b[:head_end]) else ("d", 8)
    m = re.compile(rb"(\d+)\s*([({])").search(b, head_end)
    n, kind, p = int(m.group(1)), m.group(2), m.end()
    if binary:
        if kind == b"{":
            return [struct.unpack("<" + fmt, b[p:p + size])[0]] * n
        return list(struct.unpack("<%d%s" % (n, fmt), b[p:p + size * n]))
    if kind == b"{":
        return [float(b[p:b.index(b"}", p)])] * n
    return [float(x) for x in b[p:b.index(b")", p)].split()]


def patch_values(path, patch):
    """The face values of one patch of a volScalarField file (ascii or binary)."""
    b = open(path, "rb").read()
    head_end = b.index(b"}", b.index(b"FoamFile")) + 1
    binary = re.search(rb"format\s+binary", b[:head_end]) is not None
    bf = b.index(b"boundaryField", head_end)
    m = re.compile(rb"\n\s*" + re.escape(patch.encode()) + rb"\s*\{").search(b, bf)
    assert m, "%s: no patch %s" % (path, patch)
    v = re.compile(rb"value\s+(uniform\s+([^;]+);|nonuniform\s+List<scalar>\s*(\d+)\s*\()").search(b, m.end())
    if v.group(2) is not None:
        return [float(v.group(2))]   # uniform: the sum is not wanted then (only 0 here)
    n, p = int(v.group(3)), v.end()
    if binary:
        return list(struct.unpack("<%dd" % n, b[p:p + 8 * n]))
    return [float(x) for x in b[p:b.index(b")", p)].split()]


def time_dirs(d):
    out = []
    for e in os.listdir(d):
        try:
            t = float(e)
        except ValueError:
            continue
        if t > 0 and os.path.isdir(os.path.join(d, e)):
            out.append((t, e))
    return sorted(out)


def on_carriers(d, tname):
    """sum nParticle*apiLoad of the parcels written at time tname, the number of
    carriers, and the per-carrier loads keyed by (origProcId, origId)."""
    lag = os.path.join(d, tname, "lagrangian", CLOUD)
    if not os.path.isdir(lag):
        return 0.0, 0.0, {}
    load = foam_list(os.path.join(lag, "apiLoad"))
    npart = foam_list(os.path.join(lag, "nParticle"))
    proc = foam_list(os.path.join(lag, "origProcId"))
    oid = foam_list(os.path.join(lag, "origId"))
    assert len(load) == len(npart) == len(proc) == len(oid)
    keyed = {(int(a), int(b)): l for a, b, l in zip(proc, oid, load)}
    return sum(n * l for n, l in zip(npart, load)), sum(npart), keyed


def histories(d, tname):
    """apiHistory of the parcels written at time tname, keyed by (origProcId, origId)."""
    lag = os.path.join(d, tname, "lagrangian", CLOUD)
    if not os.path.isdir(lag):
        return {}
    h = foam_list(os.path.join(lag, "apiHistory"))
    proc = foam_list(os.path.join(lag, "origProcId"))
    oid = foam_list(os.path.join(lag, "origId"))
    assert len(h) == len(proc) == len(oid)
    return {(int(a), int(b)): x for a, b, x in zip(proc, oid, h)}


def read_dat(d):
    """Rows of wallImpactDetachment.dat of every start-time folder, by time;
    returns (rows, {startFolder: (first time, last time)})."""
    rows, legs = {}, {}
    for f in sorted(glob.glob(os.path.join(d, PP, "*", "wallImpactDetachment*.dat")),
                    key=lambda p: float(os.path.basename(os.path.dirname(p)))):
        names = None
        ts = []
        for line in open(f):
            if line.startswith("# Time"):
                names = ["Time"] + [c.strip() for c in line[1:].split("\t")[1:]]
            elif line.strip() and not line.startswith("#"):
                v = line.split()
                r = dict(zip(names, [float(x) for x in v]))
                rows[r["Time"]] = r
                ts.append(r["Time"])
        legs[os.path.basename(os.path.dirname(f))] = (ts[0], ts[-1]) if ts else None
    return rows, legs


def row_at(rows, t):
    k = min(rows, key=lambda x: abs(x - t))
    assert abs(k - t) < 1e-9, "no totals row at t = %g" % t
    return rows[k]


def summary(d):
    folders = sorted(glob.glob(os.path.join(d, PP, "*", "summary.json")),
                     key=lambda p: float(os.path.basename(os.path.dirname(p))))
    return json.load(open(folders[-1]))


LINE = re.compile(r"wallImpactDetachment: impacts (\d+), injected (\S+) kg, released (\S+) kg, "
                  r"deposited (\S+) kg, on carriers (\S+) kg \(in domain (\S+), escaped (\S+)\), residual (\S+) kg, non-approaching hits (\d+)")


def log_line(d):
    logs = [os.path.join(d, "log." + APP + s) for s in ("", ".continue")]
    last = None
    for p in logs:
        if os.path.exists(p):
            for line in open(p):
                if "wallImpactDetachment: impacts" in line:
                    last = line.strip()
    return last


def injector_carriers(d, nparticle):
    """Carriers OpenFOAM's injectors added: the last 'parcels added' of each
    injector in the last log, times nParticle."""
    logs = [os.path.join(d, "log." + APP + s) for s in (".continue", "")]
    for p in logs:
        if os.path.exists(p):
            text = open(p).read()
            last = text[text.rindex("Cloud: " + CLOUD):]
            added = [int(x) for x in re.findall(r"parcels added\s*=\s*(\d+)", last)]
            return sum(added) * nparticle
    return None


def pulse_diameters(d):
    """{injector name: carrier diameter [m]} from the case's kinematicCloudProperties
    (one fixedValue per pulse)."""
    s = open(os.path.join(d, "constant", "kinematicCloudProperties")).read()
    return {m.group(1): float(m.group(2)) for m in
            re.finditer(r"^\s*(pulse\d+)\s*\{\s*\$pulse;\s*sizeDistribution\s*\{[^}]*\{\s*value\s+(\S+);", s, re.M)}


def injector_added(d):
    """{injector name: parcels added} from the last cloud report of the last log."""
    for p in [os.path.join(d, "log." + APP + s) for s in (".continue", "")]:
        if os.path.exists(p):
            text = open(p).read()
            last = text[text.rindex("Cloud: " + CLOUD):]
            return {m.group(1): int(m.group(2)) for m in
                    re.finditer(r"Injector (\S+):\s*\n\s*- parcels added\s*=\s*(\d+)", last)}
    return {}


def read_impacts(d):
    rows = []
    for f in glob.glob(os.path.join(d, PP, "*", "impacts*.dat")):
        for line in open(f):
            if line.startswith("#") or not line.strip():
                continue
            v = line.split()
            rows.append(dict(t=float(v[0]), key=(int(v[1]), int(v[2])), patch=v[3], n=float(v[5]),
                             speed=float(v[6]), angle=float(v[7]), frac=float(v[9]), dep=float(v[10]),
                             clamped=int(v[11]), before=float(v[12]), rem=float(v[13]), rebound=v[14],
                             vz=float(v[17]), reflected=int(v[19]), spin=float(v[8]), d=float(v[20]),
                             U=[float(x) for x in v[21:24]], omega=[float(x) for x in v[24:27]],
                             nw=[float(x) for x in v[27:30]], dout=int(v[30]), hist=float(v[31]),
                             hist_after=float(v[32])))
    return sorted(rows, key=lambda r: (r["t"], r["key"]))


# ---------------------------------------------------------------- the library (ctypes)

class WiImpact(ctypes.Structure):
    _fields_ = [("speed_m_s", ctypes.c_double), ("angle_rad", ctypes.c_double),
                ("spin_y_rad_s", ctypes.c_double), ("spin_par_rad_s", ctypes.c_double),
                ("spin_per_rad_s", ctypes.c_double), ("x_axis", ctypes.c_double * 3),
                ("y_axis", ctypes.c_double * 3), ("z_axis", ctypes.c_double * 3)]


class WiQuery(ctypes.Structure):
    _fields_ = [(n, ctypes.c_double) for n in
                ("speed_m_s", "angle_rad", "spin_y_rad_s", "remaining", "carrier_diameter_m", "history")]


class WiResult(ctypes.Structure):
    _fields_ = [(n, ctypes.c_double) for n in
                ("fraction", "north", "south", "deposited", "remaining_after", "history_after")] + \
               [("velocity_over_speed", ctypes.c_double * 3), ("spin_rad_s", ctypes.c_double * 3),
                ("flags", ctypes.c_uint32)]


WI_OK, WI_CLAMPED = 0, 1
_lib = None
_models = {}


def lib():
    """libwallimpact.so, the one the adapter links (WALLIMPACT_LIBDIR as Allwmake, else target/release)."""
    global _lib
    if _lib is None:
        libdir = os.environ.get("WALLIMPACT_LIBDIR") or os.path.join(
            os.environ.get("CARGO_TARGET_DIR") or os.path.join(REPO, "target"), "release")
        _lib = ctypes.CDLL(os.path.join(libdir, "libwallimpact.so"))
        _lib.wi_model_closed_form.restype = ctypes.c_void_p
        _lib.wi_model_from_table.restype = ctypes.c_void_p
        _lib.wi_model_from_table.argtypes = [ctypes.c_char_p]
        _lib.wi_model_weibull.restype = ctypes.c_void_p
        _lib.wi_model_weibull.argtypes = [ctypes.c_char_p]
        _lib.wi_impact_frame.argtypes = [ctypes.POINTER(ctypes.c_double)] * 3 + [ctypes.POINTER(WiImpact)]
        _lib.wi_evaluate.argtypes = [ctypes.c_void_p, ctypes.POINTER(WiQuery), ctypes.POINTER(WiResult)]
    return _lib


def model(kind_name, path):
    key = (kind_name, path)
    if key not in _models:
        L = lib()
        m = {"closedForm": lambda: L.wi_model_closed_form(),
             "table": lambda: L.wi_model_from_table(path.encode()),
             "weibull": lambda: L.wi_model_weibull(path.encode())}[kind_name]()
        assert m, "libwallimpact could not make the %s model from %r" % (kind_name, path)
        _models[key] = m
    return _models[key]


def vec(v):
    return (ctypes.c_double * 3)(*v)


def recompute_impacts(name, s, imp):
    """Every logged impact again: speed, angle and spin_y from the logged velocity, angular velocity
    and face normal (by hand, and by wi_impact_frame, the adapter's call), then the fraction and the
    deposited part by wi_evaluate with the same query the adapter makes; any difference above
    round-off fails."""
    L = lib()
    worst_geo = worst_lib = 0.0
    bad = []
    for r in imp:
        U, w, nw = r["U"], r["omega"], r["nw"]
        speed = math.sqrt(sum(x * x for x in U))
        un = sum(a * b for a, b in zip(U, nw))                      # into the wall (nw outward)
        ut = [a - un * b for a, b in zip(U, nw)]
        utm = math.sqrt(sum(x * x for x in ut))
        angle = math.atan2(un, utm)
        dg = max(abs(speed - r["speed"]) / speed, abs(angle - r["angle"]))
        if utm > 1e-6 * speed:
            # frame: z = -nw (into the fluid), x = Ut/|Ut|, y = z x x
            z = [-x for x in nw]
            x = [c / utm for c in ut]
            y = [z[1] * x[2] - z[2] * x[1], z[2] * x[0] - z[0] * x[2], z[0] * x[1] - z[1] * x[0]]
            spin = sum(a * b for a, b in zip(w, y))
            dg = max(dg, abs(spin - r["spin"]) / max(1.0, math.sqrt(sum(c * c for c in w))))
        worst_geo = max(worst_geo, dg)

        f = WiImpact()
        st = L.wi_impact_frame(vec(U), vec(w), vec([-x for x in nw]), ctypes.byref(f))
        kind = s["patches"][r["patch"]]["kind"]
        m = model(s["model"], s["files"][kind] if s["model"] != "closedForm" else "")
        q = WiQuery(f.speed_m_s, f.angle_rad, f.spin_y_rad_s, r["rem"], r["d"], r["hist"])
        res = WiResult()
        se = L.wi_evaluate(m, ctypes.byref(q), ctypes.byref(res))
        probe = WiQuery(1.0, 0.5, 0.0, 1.0, r["d"], 0.0)
        sp = L.wi_evaluate(m, ctypes.byref(probe), ctypes.byref(WiResult()))
        dl = max(abs(f.speed_m_s - r["speed"]), abs(f.angle_rad - r["angle"]), abs(f.spin_y_rad_s - r["spin"]),
                 abs(res.fraction - r["frac"]), abs(res.deposited - r["dep"]),
                 abs(res.history_after - r["hist_after"]))
        worst_lib = max(worst_lib, dl)
        ok = (st in (WI_OK, WI_CLAMPED) and se in (WI_OK, WI_CLAMPED) and dl == 0
              and int(st == WI_CLAMPED or se == WI_CLAMPED) == r["clamped"]
              and int(se == WI_CLAMPED and sp == WI_CLAMPED) == r["dout"])
        if not ok and len(bad) < 3:
            bad.append("t %.9g carrier %s: logged speed %r angle %r spin %r fraction %r deposited %r clamped %d "
                       "outside %d; library %r %r %r %r %r (status %d, %d, probe %d)"
                       % (r["t"], r["key"], r["speed"], r["angle"], r["spin"], r["frac"], r["dep"], r["clamped"],
                          r["dout"], f.speed_m_s, f.angle_rad, f.spin_y_rad_s, res.fraction, res.deposited, st, se, sp))
        if not ok:
            worst_lib = max(worst_lib, float("inf") if dl == 0 else dl)
    for b in bad:
        print("  FAIL  " + b)
    check(worst_geo <= 1e-12,
          "%s: speed, angle, spin_y of all %d logged impacts recomputed from the logged U, omega, nw "
          "(max rel %.1e)" % (name, len(imp), worst_geo))
    check(worst_lib == 0,
          "%s: wi_impact_frame + wi_evaluate (ctypes, %s) on the logged inputs give the logged speed, angle, "
          "spin, fraction, deposited, history after, clamped and diameter flag of every impact (max diff %.1e)"
          % (name, s["model"], worst_lib))


# ---------------------------------------------------------------- checks

def check_run(name, d, nparticle=1, impact_log=True):
    print("%s: checks" % name)
    s = summary(d)
    tot = s["total"]
    kd2 = s["apiLoadPerD2_kg_m2"]     # full load of a carrier of d: (kd2*d)*d
    inj = tot["injected_kg"]
    rows, legs = read_dat(d)
    check(not os.path.exists(os.path.join(d, PP_BASE)),
          "output in %s/<startTime>/, nothing in %s" % (PP, PP_BASE))

    # the injected load is what the injectors added, times the coefficient
    nof = injector_carriers(d, nparticle)
    check(tot["injectedCarriers"] == nof and nof > 0,
          "carriers injected %g = OpenFOAM's injectors %s (x nParticle %d)" % (tot["injectedCarriers"], nof, nparticle))
    # the load follows the size: sum over the injectors of carriers x (kd2*d)*d
    dia, added = pulse_diameters(d), injector_added(d)
    expect = sum(nparticle * n * (kd2 * dia[k]) * dia[k] for k, n in added.items())
    check(sorted(added) == sorted(dia) and abs(inj - expect) <= 1e-12 * inj,
          "injected %.12g kg = sum over the %d pulses of carriers x apiLoad (d/apiLoadDiameter)^2 (%.12g kg; "
          "d %.1f-%.1f um)" % (inj, len(dia), expect, 1e6 * min(dia.values()), 1e6 * max(dia.values())))
    # OpenFOAM's own count of parcels that left (KinematicParcel::hitPatch books them): the
    # model must not add to it (it once did, counting every escape twice)
    fates = [int(m.group(1)) for p in [os.path.join(d, "log." + APP + x) for x in ("", ".continue")]
             if os.path.exists(p) for m in re.finditer(r"- escape\s+=\s+(\d+),", open(p).read())]
    ours = sum(v["escapedParcels"] for v in s["patches"].values())
    check(bool(fates) and fates[-1] == ours,
          "OpenFOAM's 'Parcel fate: escape' %s = the model's escaped parcels %d" % (fates[-1:] or "missing", ours))
    check(tot["carriersInDomain"] + tot["escapedCarriers"] == tot["injectedCarriers"],
          "carriers in domain %g + escaped %g = injected" % (tot["carriersInDomain"], tot["escapedCarriers"]))

    # conservation at every write time, against the parcels' own fields
    worst = 0.0
    tds = time_dirs(d)
    for t, tname in tds:
        r = row_at(rows, t)
        field, ncar, _ = on_carriers(d, tname)
        books = r["injected_kg"] - r["released_kg"] - r["deposited_kg"] - r["onEscapedCarriers_kg"]
        worst = max(worst, abs(books - field) / inj, abs(r["onCarriersInDomain_kg"] - field) / inj)
        check(abs(books - field) <= TOL_SELF * inj and ncar == r["carriersInDomain"],
              "t = %s: injected - released - deposited - escaped = %.9e kg = sum nParticle*apiLoad of the "
              "%d parcels written (%.9e kg, %g carriers)" % (tname, books, ncar, field, r["carriersInDomain"]))
    check(len(tds) >= 3, "%d write times checked (max rel %.1e)" % (len(tds), worst))

    # where the API goes: the per-face fields' wall-patch sums = the totals file's per-patch columns
    walls = [k for k, v in s["patches"].items() if v["kind"] != "outlet"]
    worst_f, nonzero = 0.0, 0
    for t, tname in tds:
        r = row_at(rows, t)
        for patch in walls:
            for field, col in (("apiReleased", "released_kg"), ("apiDeposited", "deposited_kg")):
                vals = patch_values(os.path.join(d, tname, field), patch)
                nonzero += sum(1 for x in vals if x != 0)
                diff = abs(sum(vals) - r["%s:%s" % (patch, col)]) / inj
                worst_f = max(worst_f, diff)
                if diff > TOL_SELF:
                    check(False, "t = %s: %s on %s sums to %.12e kg, the totals file says %.12e kg"
                          % (tname, field, patch, sum(vals), r["%s:%s" % (patch, col)]))
    check(worst_f <= TOL_SELF and nonzero > 0,
          "apiReleased/apiDeposited: every wall patch's face sum = the totals file's released/deposited at "
          "all %d write times (max rel %.1e; %d face values > 0 in all)" % (len(tds), worst_f, nonzero))
    check(abs(tot["residual_kg"]) <= 1e-12 * inj, "summary residual %.1e kg" % tot["residual_kg"])

    # the log's last totals line
    line = log_line(d)
    m = LINE.search(line or "")
    check(m is not None, "solver log's last model line: %s" % line)
    if m:
        vals = [float(x) for x in m.groups()]
        ok = int(vals[0]) == tot["impacts"] and int(vals[-1]) == tot["nonApproaching"] and all(
            abs(a - b) <= 1e-10 * inj for a, b in
            zip(vals[1:5], (inj, tot["released_kg"], tot["deposited_kg"], tot["onCarriers_kg"])))
        check(ok, "the log line's totals = summary.json's (cumulative since t = 0)")

    if impact_log:
        imp = read_impacts(d)
        check(len(imp) == tot["impacts"] > 0, "impact log: %d rows = %d impacts" % (len(imp), tot["impacts"]))
        vn_min = min(r["speed"] * math.sin(r["angle"]) for r in imp)
        check(vn_min > 0, "every logged impact moves into the wall (min normal speed %.3g m/s; %d "
              "non-approaching hits counted apart)" % (vn_min, tot["nonApproaching"]))
        check(sum(p["nonApproaching"] for p in s["patches"].values()) == tot["nonApproaching"],
              "non-approaching hits: the patches' sum = the total")
        outside = {}
        for r in imp:
            outside[r["patch"]] = outside.get(r["patch"], 0) + r["dout"]
        check(all(outside.get(k, 0) == v["diameterOutside"] for k, v in s["patches"].items())
              and sum(outside.values()) == tot["diameterOutside"],
              "carriers outside the model's diameter range: %d impacts flagged in the log = the patches' counts "
              "= the total" % tot["diameterOutside"])
        recompute_impacts(name, s, imp)
        # each carrier's load chain: the load before an impact is the load after
        # the previous one (whichever rank or run leg booked it)
        last = {}
        worst_chain = 0.0
        per = {}
        hits = {}
        for r in imp:
            b = r["before"]
            full = (kd2 * r["d"]) * r["d"]
            prev = last.get(r["key"], full)
            worst_chain = max(worst_chain, abs(b - prev) / full)
            # the remaining fraction the library got is this carrier's load over its size's full load
            worst_chain = max(worst_chain, abs(r["rem"] - min(max(b / full, 0.0), 1.0)))
            rel = b * r["frac"] - b * r["dep"]
            last[r["key"]] = b * (1 - r["frac"])
            p = per.setdefault(r["patch"], [0.0, 0.0, 0])
            p[0] += r["n"] * rel
            p[1] += r["n"] * b * r["dep"]
            p[2] += 1
            hits[r["key"]] = hits.get(r["key"], 0) + 1
        check(worst_chain <= 1e-14, "carrier load chains: load before each impact = after the previous, the "
              "first = apiLoad (d/apiLoadDiameter)^2, remaining = load/that (%d carriers hit, up to %d times; "
              "max rel %.1e)" % (len(hits), max(hits.values()), worst_chain))
        # the history state: 0 for a fresh carrier, then the last history_after, on the parcel
        # (apiHistory) across ranks and restarts; at every write time each parcel's field value is
        # the history_after of its last logged impact (0 when it has none)
        lasth, worst_h = {}, 0.0
        for r in imp:
            worst_h = max(worst_h, abs(r["hist"] - lasth.get(r["key"], 0.0)))
            lasth[r["key"]] = r["hist_after"]
        nh = 0
        for t, tname in tds:
            upto = {}
            for r in imp:
                if r["t"] <= t + 1e-12:
                    upto[r["key"]] = r["hist_after"]
            for k, x in histories(d, tname).items():
                worst_h = max(worst_h, abs(x - upto.get(k, 0.0)))
                nh += 1
        check(worst_h == 0, "apiHistory: each impact's history = the carrier's previous history_after (0 when fresh), "
              "and the %d parcel values written at the %d write times = their last impact's (max diff %.1e; "
              "every history %s)" % (nh, len(tds), worst_h,
                                      "0" if all(r["hist_after"] == 0 for r in imp) else "not 0"))
        ov = os.path.join(d, "constant", "wallImpactOverrides")
        if os.path.exists(ov) and "table1-elastic-history.json" in open(ov).read():
            walls_h = [r["hist_after"] for r in imp if r["patch"] == "walls"]
            check(walls_h and min(walls_h) >= 0 and max(walls_h) <= 1 and max(walls_h) > 0,
                  "history table on walls: %d impacts, history_after in [%.3f, %.3f] (the state moves)"
                  % (len(walls_h), min(walls_h or [0]), max(walls_h or [0])))
        for patch, (rel, dep, n) in sorted(per.items()):
            sp = s["patches"][patch]
            check(n == sp["impacts"] and abs(rel - sp["released_kg"]) <= 1e-12 * inj
                  and abs(dep - sp["deposited_kg"]) <= 1e-12 * inj,
                  "patch %s: %d impacts, released %.6e kg, deposited %.6e kg recomputed from the log"
                  % (patch, n, rel, dep))
        ens = {}
        for r in imp:
            vn = r["speed"] * math.sin(r["angle"])
            if vn > 0:
                ens.setdefault((r["patch"], r["rebound"]), []).append(r["vz"] / vn)
        for (patch, rb), en in sorted(ens.items()):
            print("  info  patch %s (rebound %s): mean e_n %.4f (min %.4f, max %.4f) over %d impacts"
                  % (patch, rb, sum(en) / len(en), min(en), max(en), len(en)))
            if rb == "constant":
                check(all(abs(e - 0.9) <= 1e-9 for e in en), "patch %s: e_n = e = 0.9 on every impact" % patch)
        nclamped = sum(r["clamped"] for r in imp)
        reused = sum(1 for r in imp if r["rem"] < 1)
        print("  info  %d of %d impacts clamped; %d impacts of carriers that had lost API (remaining < 1)"
              % (nclamped, len(imp), reused))
    print("  totals: injected %.9e kg, released %.9e, deposited %.9e, on carriers %.9e, %d impacts, "
          "%g carriers escaped" % (inj, tot["released_kg"], tot["deposited_kg"], tot["onCarriers_kg"],
                                   tot["impacts"], tot["escapedCarriers"]))
    return s


def compare(a_name, a, b_name, b, scale=1.0, tol=TOL_RUNS, exact_injected=False):
    """b = scale * a, to tol relative to a's injected load."""
    ta, tb = a["total"], b["total"]
    inj = ta["injected_kg"]
    print("%s vs %s%s:" % (a_name, b_name, "" if scale == 1 else " (x %g)" % scale))
    if exact_injected:
        check(tb["injected_kg"] == ta["injected_kg"] * scale,
              "injected: %.17g = %.17g kg exactly" % (ta["injected_kg"], tb["injected_kg"]))
    worst = 0.0
    for k in ("injected_kg", "released_kg", "deposited_kg", "onCarriers_kg"):
        d = abs(ta[k] * scale - tb[k]) / (inj * scale)
        worst = max(worst, d)
        check(d <= tol, "%s: %.15g, %.15g (rel %.1e)" % (k, ta[k] * scale, tb[k], d))
    for k in ("injectedCarriers", "escapedCarriers"):
        check(ta[k] * scale == tb[k], "%s: %g = %g" % (k, ta[k] * scale, tb[k]))
    for patch in sorted(a["patches"]):
        pa, pb = a["patches"][patch], b["patches"][patch]
        d = max(abs(pa["released_kg"] * scale - pb["released_kg"]),
                abs(pa["deposited_kg"] * scale - pb["deposited_kg"])) / (inj * scale)
        worst = max(worst, d)
        check(d <= tol, "patch %s: released/deposited rel diff %.1e (impacts %d, %d)"
              % (patch, d, pa["impacts"], pb["impacts"]))
    check(all(a["patches"][p].get("diameterOutside") == b["patches"][p].get("diameterOutside") for p in a["patches"]),
          "diameterOutside per patch: %s = %s" % ({p: v.get("diameterOutside") for p, v in a["patches"].items()},
                                                  {p: v.get("diameterOutside") for p, v in b["patches"].items()}))
    print("  info  impacts %d, %d; max relative difference %.2e" % (ta["impacts"], tb["impacts"], worst))
    return worst


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--no-build", action="store_true", help="do not run Allwmake first")
    ap.add_argument("--runs", default=os.path.join(HERE, "build", "runs"), help="where the case copies run")
    args = ap.parse_args()
    if not args.no_build:
        subprocess.run([os.path.join(HERE, "Allwmake")], check=True)
    os.makedirs(args.runs, exist_ok=True)
    t_all = time.monotonic()
    binary = dict(writeFormat="binary")

    # the committed settings (model table, the default tables tables/table1-{elastic,sticky}.json),
    # serial and on 2 ranks; the closed form, the sized tables, the Weibull fits
    d = new_case(args.runs, "default-np1")
    allrun(d, [])
    df1 = check_run("default-np1", d)
    p = df1["patches"]
    log = open(os.path.join(d, "log." + APP)).read()
    check(df1["model"] == "table" and all(p[k]["diameterOutside"] == p[k]["impacts"] > 0 for k in ("walls", "bendOuter"))
          and log.count("FOAM Warning") == 1 and "diameter is outside the model's diameter range" in log,
          "default-np1: the default tables are of one carrier (100 um): all %d impacts on walls and %d on bendOuter "
          "are flagged diameterOutside (no pulse is of 100 um), one warning in the log says so"
          % (p["walls"]["impacts"], p["bendOuter"]["impacts"]))
    d = new_case(args.runs, "default-np2")
    allrun(d, ["-np", "2", "-method", "simple"])
    df2 = check_run("default-np2", d)
    compare("default-np1", df1, "default-np2", df2)
    d = new_case(args.runs, "closedForm-np1")
    allrun(d, ["-closedForm"])
    cf1 = check_run("closedForm-np1", d)
    check(cf1["model"] == "closedForm" and cf1["total"]["deposited_kg"] == 0,
          "closedForm-np1: model closedForm (Allrun -closedForm), nothing deposited on either wall kind")
    sized = {}
    for mode in ("table", "weibull"):
        d = new_case(args.runs, mode + "-np1")
        allrun(d, ["-" + mode])
        sized[mode] = check_run(mode + "-np1", d)
    # the sized tables answer every carrier of 50-200 um at its size, the closed form and the
    # Weibull fits any carrier larger than its APIs
    check(all(r["total"]["diameterOutside"] == 0 for r in (cf1, sized["table"], sized["weibull"])),
          "diameter range: the closed form, the sized tables and the Weibull fits flag none of their impacts")

    # DEM rebound, coverage-aware table, binary writes: 1 = 2 = 4 ranks
    dem = {}
    for np_, method in ((1, None), (2, "simple"), (4, "scotch")):
        name = "dem-np%d" % np_
        d = new_case(args.runs, name, binary)
        allrun(d, ["-dem"] + (["-np", str(np_), "-method", method] if method else []))
        dem[np_] = check_run(name, d)
    compare("dem-np1", dem[1], "dem-np2", dem[2])
    compare("dem-np1", dem[1], "dem-np4", dem[4])
    # the history table on the elastic walls is of 100 um carriers only: the others are flagged
    # there, and nowhere on the sized sticky table
    p = dem[1]["patches"]
    log = open(os.path.join(args.runs, "dem-np1", "log." + APP)).read()
    check(log.count("FOAM Warning") == 1 and "diameter is outside the model's diameter range" in log,
          "dem-np1: one warning in the log about the carriers outside the diameter range")
    check(0 < p["walls"]["diameterOutside"] <= p["walls"]["impacts"] and p["bendOuter"]["diameterOutside"] == 0,
          "dem-np1: the 100 um history table flags %d of %d impacts on walls (no pulse is of 100 um), "
          "the sized sticky table none of %d on bendOuter" % (p["walls"]["diameterOutside"], p["walls"]["impacts"],
                                                              p["bendOuter"]["impacts"]))

    # the same at 10x the time step: carriers hit walls on two ranks in one step
    coarse = {}
    for np_ in (1, 2):
        name = "dem-coarse-np%d" % np_
        d = new_case(args.runs, name, dict(binary, deltaT="5e-4"))
        allrun(d, ["-dem"] + (["-np", "2", "-method", "simple"] if np_ == 2 else []))
        coarse[np_] = check_run(name, d)
    compare("dem-coarse-np1", coarse[1], "dem-coarse-np2", coarse[2])

    # restart: to 0.01 s, then startFrom latestTime to 0.03 s
    for name, np_ in (("dem-restart", 1), ("dem-restart-np2", 2)):
        d = new_case(args.runs, name, dict(binary, endTime="0.01"))
        allrun(d, ["-dem"])
        leg1 = summary(d)
        _, legs1 = read_dat(d)
        control(d, startFrom="latestTime", endTime="0.03")
        allrun(d, ["-dem", "-continue"] + (["-np", "2", "-method", "simple"] if np_ == 2 else []))
        r = check_run(name, d)
        _, legs = read_dat(d)
        print("  info  output folders (first, last time): %s" % legs)
        check(legs.get("0") == legs1.get("0") and abs(legs1["0"][1] - 0.01) < 1e-9
              and "0.01" in legs and legs["0.01"][0] > 0.01 and abs(legs["0.01"][1] - 0.03) < 1e-9,
              "%s: the first leg's totals file (0/, to 0.01 s) is kept, the second leg's (0.01/) goes on to 0.03 s"
              % name)
        check(r["total"]["injected_kg"] > leg1["total"]["injected_kg"],
              "%s: totals count from t = 0 (injected %.6e kg at 0.01 s, %.6e kg at 0.03 s)"
              % (name, leg1["total"]["injected_kg"], r["total"]["injected_kg"]))
        compare("dem-np1", dem[1], name, r, exact_injected=True)

    # two carriers per parcel: every total doubles, the per-carrier load is the same
    d = new_case(args.runs, "dem-nParticle2", binary,
                 [(r"nParticle\s+1;\s*//.*$", "nParticle       2;")])
    allrun(d, ["-dem"])
    n2 = check_run("dem-nParticle2", d, nparticle=2)
    compare("dem-np1", dem[1], "dem-nParticle2", n2, scale=2.0, tol=1e-12)
    _, _, l1 = on_carriers(os.path.join(args.runs, "dem-np1"), "0.01")
    _, _, l2 = on_carriers(d, "0.01")
    check(l1.keys() == l2.keys() and all(l1[k] == l2[k] for k in l1),
          "dem-nParticle2: the %d parcels at 0.01 s carry the same apiLoad per carrier as dem-np1's" % len(l1))

    # small, light carriers at 10x the time step (6 um, 600 kg/m^3, with the closed form, which
    # answers them at their size and refuses a carrier not larger than its 5 um APIs; a one-size
    # table would answer them at 100 um): the drag of the step before the face can turn a carrier
    # (KinematicParcel::move calls calc before hitFace): no impact, counted apart
    d = new_case(args.runs, "closedForm-6um", dict(deltaT="5e-4"),
                 [(r"apiLoadDiameter\s+100e-6;", "apiLoadDiameter 6e-6;"), (r"rho0\s+1500;", "rho0            600;")])
    kcp = os.path.join(d, "constant", "kinematicCloudProperties")
    text = re.sub(r"value\s+[0-9.]+e-6;", "value 6e-6;", open(kcp).read())
    open(kcp, "w").write(text)
    allrun(d, ["-closedForm"])
    s6 = check_run("closedForm-6um", d)
    check(s6["total"]["nonApproaching"] > 0,
          "closedForm-6um: %d hits with no normal velocity into the wall, not booked (%d impacts)"
          % (s6["total"]["nonApproaching"], s6["total"]["impacts"]))

    # the load as a surface loading: 1.5e-11 kg at 100 um is 1.5e-11/(pi 1e-8) kg/m^2, the same run
    d = new_case(args.runs, "default-surfaceLoading", cloud_subs=[
        (r"^(\s*)apiLoad\s+1.5e-11;.*$", "\\1apiSurfaceLoading %.17g;" % (1.5e-11 / (math.pi * 1e-8))),
        (r"^\s*apiLoadDiameter\s+100e-6;.*$", "")])
    allrun(d, [])
    compare("default-np1", df1, "default-surfaceLoading", check_run("default-surfaceLoading", d), tol=1e-12)
    # a bare per-carrier load (every carrier the same whatever its size) is refused
    d = new_case(args.runs, "bare-apiLoad", dict(endTime="0.005"),
                 [(r"^\s*apiLoadDiameter\s+100e-6;.*$", "")])
    rc, log = allrun_fails(d, [])
    check(rc != 0 and "FOAM FATAL IO ERROR" in log and "apiLoadDiameter" in log and "apiSurfaceLoading" in log,
          "'apiLoad' without 'apiLoadDiameter': refused at start-up, the error names both forms")

    # pairCollision: the second wall treatment must be configured
    pair = [(r"^\s*collisionModel\s+none;", PAIR_COLLISION)]
    d = new_case(args.runs, "pairCollision-refused", dict(endTime="0.015"), pair)
    rc, log = allrun_fails(d, [])
    check(rc != 0 and "FOAM FATAL" in log and "pairCollisionWalls" in log,
          "pairCollision without pairCollisionWalls: refused at start-up (exit %d), the FatalError names "
          "the entry" % rc)
    # with the entry it runs (1 ms only: pairCollision costs ~0.8 s a step here)
    d = new_case(args.runs, "pairCollision-faceHits", dict(endTime="0.001"),
                 pair + [(r"^(\s*impactLog\s+true;.*)$", "\\1\n        pairCollisionWalls faceHits;")])
    allrun(d, [])
    log = open(os.path.join(d, "log." + APP)).read()
    m = LINE.search(log[log.rfind("wallImpactDetachment: impacts"):])
    check("pairCollisionWalls faceHits" in log and "End" in log[-200:] and m is not None,
          "pairCollision with 'pairCollisionWalls faceHits;': starts and runs to the end (%s impacts at 1 ms)"
          % (m.group(1) if m else "?"))

    # the impact log is off by default: without the switch no impacts*.dat
    d = new_case(args.runs, "impactLog-default", dict(endTime="0.005"),
                 [(r"^\s*impactLog\s+true;.*$", "")])
    allrun(d, [])
    check(glob.glob(os.path.join(d, PP, "*", "wallImpactDetachment.dat")) != []
          and glob.glob(os.path.join(d, PP, "*", "impacts*")) == [],
          "impactLog-default: no impactLog entry: the totals file, no impact log")

    # dictionary words are read with OpenFOAM's Enum: a bad word lists the valid ones
    for key, bad, valid in (("rebound", "bouncy", ("constant", "dem")),
                            ("model", "closedFrom", ("closedForm", "table", "weibull"))):
        d = new_case(args.runs, "bad-" + key, dict(endTime="0.005"),
                     [(r"^(\s*%s\s+)\w+;" % key, "\\g<1>%s;" % bad)])
        rc, log = allrun_fails(d, [])
        check(rc != 0 and "FOAM FATAL IO ERROR" in log and bad in log and all(v in log for v in valid),
              "'%s %s;': refused at start-up, the error lists %s" % (key, bad, " ".join(valid)))

    # steady-state tracking is refused at start-up, naming the option
    d = new_case(args.runs, "steady-refused", dict(endTime="0.005"),
                 [(r"^(\s*)transient\s+yes;", "\\1transient       no;\n\\1calcFrequency   1;\n\\1maxTrackTime    0.005;"),
                  (r"^(\s*)massTotal\s+0;", "\\1massTotal       0;\n\\1massFlowRate    constant 0;")])
    rc, log = allrun_fails(d, [])
    check(rc != 0 and "FOAM FATAL IO ERROR" in log and "transient yes" in log,
          "'transient no;': refused at start-up (exit %d), the error names the option" % rc)

    print("all runs and checks: %.1f s wall" % (time.monotonic() - t_all))
    if failures:
        print("openfoam check: FAIL (%d)" % len(failures))
        for f in failures:
            print("  - " + f)
        return 1
    print("openfoam check: PASS")
    return 0


if __name__ == "__main__":
    sys.exit(main())
