#!/usr/bin/env python3
"""Runs the transient case (case-dpm: DPMWallImpactFoam, k-epsilon air flow,
stochasticDispersionRAS) serial and on 2 ranks and checks each run's books:

- conservation at every write time: injected = released + deposited + on the
  carriers, where "on the carriers" is the sum of nParticle*apiLoad over the
  parcels written at that time (lagrangian fields) plus the API that left
  through the outlet on carriers; the per-patch totals add up to the totals;
- the injected load = apiLoad x the carriers OpenFOAM's injectors report;
- impacts happened on both wall patches; every logged impact moves into the
  wall; the per-patch released and deposited totals recomputed from the
  impact log; each carrier's load chain from impact to impact;
- turbulent dispersion is on: the parcels carry a turbulent velocity (UTurb)
  and the air a turbulent kinetic energy;
- the solver log's last totals line = summary.json;

and compares the two runs. The dispersion is random and each rank draws from
its own generator (seeded with its rank), so the 2-rank run's carriers take
other paths than the serial run's: the totals must agree within the sampling
noise of the carriers (each run's per-carrier spread / sqrt(carriers)), not
to round-off. Injection is deterministic: the injected carriers and load
agree exactly. The same pair with 'dispersionModel none' shows where the
difference comes from: without the random draws serial = 2 ranks to 1e-6 of
the injected load (the parallel flow solution differs at the solvers'
tolerance only) and with the same number of impacts.

Python 3 standard library only. Exit status 0 = pass.
usage: check_dpm.py [--no-build] [--runs DIR]
"""
import argparse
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
CASE = os.path.join(HERE, "case-dpm")
APP = "DPMWallImpactFoam"
CLOUD = "kinematicCloud"
PP = os.path.join("postProcessing", "lagrangian", CLOUD, "wallImpactDetachment")
WALLS = ("walls", "bendOuter")
# one run's books against themselves (ascii fields carry 12 digits)
TOL_SELF = 1e-9
# two random runs: their difference against the sampling noise, in sigmas
N_SIGMA = 4.0
# two runs without dispersion (rank splits), relative to the injected load
TOL_RUNS = 1e-6

failures = []


def check(ok, what):
    print(("  ok    " if ok else "  FAIL  ") + what)
    if not ok:
        failures.append(what)


def allrun(d, args):
    env = dict(os.environ, WALLIMPACT_SKIP_BUILD="1", WALLIMPACT_EXAMPLE=HERE, WALLIMPACT_ROOT=REPO)
    t0 = time.monotonic()
    r = subprocess.run([os.path.join(d, "Allrun")] + args, env=env, stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT, universal_newlines=True)
    dt = time.monotonic() - t0
    if r.returncode != 0:
        print(r.stdout)
        raise SystemExit("FAIL: %s exited %d; logs in %s" % (" ".join(["Allrun"] + args), r.returncode, d))
    print("%s: Allrun %s took %.1f s" % (os.path.basename(d), " ".join(args), dt))
    return dt


def new_case(runs, name, dispersion=True):
    d = os.path.join(runs, name)
    shutil.rmtree(d, ignore_errors=True)
    shutil.copytree(CASE, d, symlinks=True)
    subprocess.run([os.path.join(d, "Allclean")], check=True)
    if not dispersion:
        p = os.path.join(d, "constant", "kinematicCloudProperties")
        s, n = re.subn(r"^(\s*dispersionModel\s+)stochasticDispersionRAS;", "\\1none;",
                       open(p).read(), count=1, flags=re.M)
        assert n == 1, "%s: no dispersionModel stochasticDispersionRAS entry" % p
        open(p, "w").write(s)
    return d


# ---------------------------------------------------------------- reading

def foam_body(path):
    """(binary, class, bytes after the header) of an OpenFOAM field file."""
    b = open(path, "rb").read()
    head_end = b.index(b"}", b.index(b"FoamFile")) + 1
    binary = re.search(rb"format\s+binary", b[:head_end]) is not None
    cls = re.search(rb"class\s+(\w+)", b[:head_end]).group(1).decode()
    return binary, cls, b, head_end


def foam_list(path):
    """The values of an IOField<scalar> or <label> (ascii or binary, 'N(...)'
    or 'N{v}'; labels are 32-bit in this build)."""
    binary, cls, b, head_end = foam_body(path)
    fmt, size = ("i", 4) if cls == "labelField" else ("d", 8)
    m = re.compile(rb"(\d+)\s*([({])").search(b, head_end)
    n, kind, p = int(m.group(1)), m.group(2), m.end()
    if binary:
        if kind == b"{":
            return [struct.unpack("<" + fmt, b[p:p + size])[0]] * n
        return list(struct.unpack("<%d%s" % (n, fmt), b[p:p + size * n]))
    if kind == b"{":
        return [float(b[p:b.index(b"}", p)])] * n
    return [float(x) for x in b[p:b.index(b")", p)].split()]


def foam_vectors(path):
    """The values of an ascii IOField<vector> (lagrangian U, UTurb)."""
    binary, cls, b, head_end = foam_body(path)
    assert not binary, "%s: binary vector fields are not read here" % path
    m = re.compile(rb"(\d+)\s*([({])").search(b, head_end)
    n, kind, p = int(m.group(1)), m.group(2), m.end()
    if kind == b"{":
        v = tuple(float(x) for x in b[p:b.index(b"}", p)].strip(b"() \n").split())
        return [v] * n
    vs = [tuple(float(x) for x in t.split()) for t in re.findall(rb"\(([^()]*)\)", b[p:])[:n]]
    assert len(vs) == n
    return vs


def internal_scalars(path):
    """internalField of an ascii volScalarField (uniform or nonuniform)."""
    s = open(path).read()
    i = s.index("internalField")
    m = re.match(r"internalField\s+uniform\s+(\S+);", s[i:])
    if m:
        return [float(m.group(1))]
    m = re.search(r"\n(\d+)\s*\(", s[i:])
    n = int(m.group(1))
    return [float(x) for x in s[i + m.end():].split(")", 1)[0].split()][:n]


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
    """sum nParticle*apiLoad of the parcels written at time tname, and the
    number of carriers."""
    lag = os.path.join(d, tname, "lagrangian", CLOUD)
    if not os.path.isdir(lag):
        return 0.0, 0.0
    load = foam_list(os.path.join(lag, "apiLoad"))
    npart = foam_list(os.path.join(lag, "nParticle"))
    assert len(load) == len(npart)
    return sum(n * l for n, l in zip(npart, load)), sum(npart)


def read_dat(d):
    """Rows of wallImpactDetachment.dat, by time (column names from its header)."""
    rows = {}
    for f in glob.glob(os.path.join(d, PP, "*", "wallImpactDetachment*.dat")):
        names = None
        for line in open(f):
            if line.startswith("# Time"):
                names = ["Time"] + [c.strip() for c in line[1:].split("\t")[1:]]
            elif line.strip() and not line.startswith("#"):
                r = dict(zip(names, [float(x) for x in line.split()]))
                rows[r["Time"]] = r
    return rows


def row_at(rows, t):
    k = min(rows, key=lambda x: abs(x - t))
    assert abs(k - t) < 1e-9, "no totals row at t = %g" % t
    return rows[k]


def summary(d):
    folders = sorted(glob.glob(os.path.join(d, PP, "*", "summary.json")),
                     key=lambda p: float(os.path.basename(os.path.dirname(p))))
    return json.load(open(folders[-1]))


LINE = re.compile(r"wallImpactDetachment: impacts (\d+), injected (\S+) kg, released (\S+) kg, "
                  r"deposited (\S+) kg, on carriers (\S+) kg")


def log_text(d):
    return open(os.path.join(d, "log." + APP)).read()


def injector_carriers(text, nparticle=1):
    """Carriers OpenFOAM's injectors added: the last 'parcels added' of each
    injector, times nParticle."""
    last = text[text.rindex("Cloud: " + CLOUD):]
    return sum(int(x) for x in re.findall(r"parcels added\s*=\s*(\d+)", last)) * nparticle


def read_impacts(d):
    """The impact log (one file serial, one per rank in parallel), by time;
    columns by the names of its header line."""
    rows = []
    for f in glob.glob(os.path.join(d, PP, "*", "impacts*.dat")):
        names = None
        for line in open(f):
            if line.startswith("# time "):
                names = line[1:].split()
            if line.startswith("#") or not line.strip():
                continue
            v = dict(zip(names, line.split()))
            rows.append(dict(t=float(v["time"]), key=(int(v["origProc"]), int(v["origId"])), patch=v["patch"],
                             n=float(v["nParticle"]), speed=float(v["speed_m_s"]), angle=float(v["angle_rad"]),
                             frac=float(v["fraction"]), dep=float(v["deposited_fraction"]),
                             before=float(v["load_before_kg_per_carrier"])))
    return sorted(rows, key=lambda r: (r["t"], r["key"]))


# ---------------------------------------------------------------- checks

CARRIER_D_M = 100e-6   # case-dpm's fixedValue size distribution


def check_run(name, d, dispersion=True):
    """One run's books; returns its summary and the per-carrier outcomes."""
    print("%s: checks" % name)
    s = summary(d)
    tot = s["total"]
    # the load of a carrier of d is apiLoadPerD2 d^2; the case injects 100 um carriers only
    api = s["apiLoadPerD2_kg_m2"] * CARRIER_D_M * CARRIER_D_M
    inj = tot["injected_kg"]
    rows = read_dat(d)
    text = log_text(d)

    nof = injector_carriers(text)
    check(tot["injectedCarriers"] == nof > 0,
          "carriers injected %g = OpenFOAM's injectors %d" % (tot["injectedCarriers"], nof))
    check(abs(inj - api * tot["injectedCarriers"]) <= 1e-12 * inj,
          "injected %.12g kg = apiLoad x carriers injected" % inj)
    check(tot["carriersInDomain"] + tot["escapedCarriers"] == tot["injectedCarriers"],
          "carriers in domain %g + escaped %g = injected" % (tot["carriersInDomain"], tot["escapedCarriers"]))

    # conservation at every write time, against the parcels' own fields and
    # the per-patch totals of the same line
    tds = time_dirs(d)
    worst = 0.0
    for t, tname in tds:
        r = row_at(rows, t)
        field, ncar = on_carriers(d, tname)
        rel = sum(r["%s:released_kg" % p] for p in WALLS)
        dep = sum(r["%s:deposited_kg" % p] for p in WALLS)
        books = r["released_kg"] + r["deposited_kg"] + field + r["onEscapedCarriers_kg"]
        worst = max(worst, abs(books - r["injected_kg"]) / inj)
        check(abs(books - r["injected_kg"]) <= TOL_SELF * inj and ncar == r["carriersInDomain"]
              and abs(rel - r["released_kg"]) <= 1e-12 * inj and abs(dep - r["deposited_kg"]) <= 1e-12 * inj,
              "t = %s: injected %.9e kg = released %.9e + deposited %.9e + on the %d parcels written "
              "%.9e + escaped on carriers %.9e (patches: released %.9e, deposited %.9e)"
              % (tname, r["injected_kg"], r["released_kg"], r["deposited_kg"], ncar, field,
                 r["onEscapedCarriers_kg"], rel, dep))
    check(len(tds) >= 3, "%d write times checked (max rel %.1e)" % (len(tds), worst))

    m = None
    for line in text.splitlines():
        m = LINE.search(line) or m
    check(m is not None and int(m.group(1)) == tot["impacts"] and all(
        abs(float(a) - b) <= 1e-10 * inj for a, b in
        zip(m.groups()[1:], (inj, tot["released_kg"], tot["deposited_kg"], tot["onCarriers_kg"]))),
        "the solver log's last totals line = summary.json's")

    # impacts on the walls, recomputed from the impact log
    imp = read_impacts(d)
    check(len(imp) == tot["impacts"] > 0, "impact log: %d rows = %d impacts" % (len(imp), tot["impacts"]))
    vn_min = min(r["speed"] * math.sin(r["angle"]) for r in imp)
    check(vn_min > 0, "every logged impact moves into the wall (min normal speed %.3g m/s)" % vn_min)
    last, per, carrier = {}, {}, {}
    worst_chain = 0.0
    for r in imp:
        b = r["before"]
        worst_chain = max(worst_chain, abs(b - last.get(r["key"], api)) / api)
        last[r["key"]] = b * (1 - r["frac"])
        p = per.setdefault(r["patch"], [0.0, 0.0, 0])
        p[0] += r["n"] * b * (r["frac"] - r["dep"])
        p[1] += r["n"] * b * r["dep"]
        p[2] += 1
        c = carrier.setdefault(r["key"], {"released_kg": 0.0, "deposited_kg": 0.0, "impacts": 0})
        c["released_kg"] += r["n"] * b * (r["frac"] - r["dep"])
        c["deposited_kg"] += r["n"] * b * r["dep"]
        c["impacts"] += 1
    check(worst_chain <= 1e-14, "carrier load chains: load before each impact = after the previous "
          "(%d carriers hit a wall; max rel %.1e)" % (len(carrier), worst_chain))
    for patch in WALLS:
        rel, dep, n = per.get(patch, (0.0, 0.0, 0))
        sp = s["patches"][patch]
        check(n == sp["impacts"] > 0 and abs(rel - sp["released_kg"]) <= 1e-12 * inj
              and abs(dep - sp["deposited_kg"]) <= 1e-12 * inj,
              "patch %s: %d impacts, released %.6e kg, deposited %.6e kg recomputed from the log"
              % (patch, n, rel, dep))
    check(tot["deposited_kg"] > 0, "API deposited on the sticky wall: %.6e kg" % tot["deposited_kg"])

    # the turbulent dispersion is on: parcels with a turbulent velocity, air with k
    uturb, nparc = 0.0, 0
    for t, tname in tds:
        f = os.path.join(d, tname, "lagrangian", CLOUD, "UTurb")
        if os.path.exists(f):
            vs = foam_vectors(f)
            uturb += sum(math.sqrt(x * x + y * y + z * z) for x, y, z in vs)
            nparc += len(vs)
    k = internal_scalars(os.path.join(d, tds[-1][1], "k.air"))
    if dispersion:
        check(nparc > 0 and uturb / nparc > 0.1 and min(k) > 0,
              "turbulent dispersion on: mean |UTurb| %.3g m/s over %d written parcels; k.air %.3g..%.3g "
              "m2/s2 at t = %s" % (uturb / max(nparc, 1), nparc, min(k), max(k), tds[-1][1]))
    else:
        check(nparc > 0 and uturb == 0 and min(k) > 0,
              "dispersion off: UTurb = 0 on all %d written parcels (k.air %.3g..%.3g m2/s2)"
              % (nparc, min(k), max(k)))
    print("  totals: injected %.9e kg, released %.9e, deposited %.9e, on carriers %.9e, %d impacts, "
          "%g carriers escaped" % (inj, tot["released_kg"], tot["deposited_kg"], tot["onCarriers_kg"],
                                   tot["impacts"], tot["escapedCarriers"]))
    # every injected carrier is a sample, also the ones that hit no wall
    ncar = int(tot["injectedCarriers"])
    samples = list(carrier.values()) + [{"released_kg": 0.0, "deposited_kg": 0.0, "impacts": 0}] * (
        ncar - len(carrier))
    return s, samples


def sigma_of_total(samples, key):
    """Sampling standard deviation of the sum over carriers of samples[key]."""
    n = len(samples)
    xs = [c[key] for c in samples]
    mean = sum(xs) / n
    var = sum((x - mean) ** 2 for x in xs) / (n - 1)
    return math.sqrt(n * var)


def compare(a_name, a, b_name, b):
    (sa, ca), (sb, cb) = a, b
    ta, tb = sa["total"], sb["total"]
    print("%s vs %s:" % (a_name, b_name))
    check(ta["injected_kg"] == tb["injected_kg"] and ta["injectedCarriers"] == tb["injectedCarriers"],
          "injected: %.17g = %.17g kg exactly (%g carriers; the injection is deterministic)"
          % (ta["injected_kg"], tb["injected_kg"], ta["injectedCarriers"]))
    for key in ("released_kg", "deposited_kg", "impacts"):
        sig = math.hypot(sigma_of_total(ca, key), sigma_of_total(cb, key))
        diff = tb[key] - ta[key]
        check(abs(diff) <= N_SIGMA * sig,
              "%s: %.9g, %.9g: difference %.3g = %.2f sigma of the carriers' sampling noise (sigma %.3g, "
              "%.2f %% of the serial value; bound %g sigma)"
              % (key, ta[key], tb[key], diff, diff / sig, sig, 100 * abs(diff) / max(abs(ta[key]), 1e-300),
                 N_SIGMA))
    for patch in WALLS:
        pa, pb = sa["patches"][patch], sb["patches"][patch]
        print("  info  patch %s: impacts %d, %d; released %.6e, %.6e kg; deposited %.6e, %.6e kg"
              % (patch, pa["impacts"], pb["impacts"], pa["released_kg"], pb["released_kg"],
                 pa["deposited_kg"], pb["deposited_kg"]))


def compare_exact(a_name, a, b_name, b):
    """Without dispersion: b = a to TOL_RUNS of the injected load."""
    ta, tb = a[0]["total"], b[0]["total"]
    inj = ta["injected_kg"]
    print("%s vs %s:" % (a_name, b_name))
    check(ta["impacts"] == tb["impacts"] and ta["escapedCarriers"] == tb["escapedCarriers"],
          "impacts %d = %d, escaped carriers %g = %g" % (ta["impacts"], tb["impacts"], ta["escapedCarriers"],
                                                         tb["escapedCarriers"]))
    worst = 0.0
    for k in ("injected_kg", "released_kg", "deposited_kg", "onCarriers_kg"):
        worst = max(worst, abs(ta[k] - tb[k]) / inj)
    for patch in WALLS:
        pa, pb = a[0]["patches"][patch], b[0]["patches"][patch]
        worst = max(worst, abs(pa["released_kg"] - pb["released_kg"]) / inj,
                    abs(pa["deposited_kg"] - pb["deposited_kg"]) / inj)
    check(worst <= TOL_RUNS, "totals and per-patch released/deposited: max rel difference %.1e (bound %g)"
          % (worst, TOL_RUNS))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--no-build", action="store_true", help="do not run Allwmake first")
    ap.add_argument("--runs", default=os.path.join(HERE, "build", "runs-dpm"), help="where the case copies run")
    args = ap.parse_args()
    if not args.no_build:
        subprocess.run([os.path.join(HERE, "Allwmake")], check=True)
    os.makedirs(args.runs, exist_ok=True)
    t_all = time.monotonic()

    d = new_case(args.runs, "dpm-np1")
    t1 = allrun(d, [])
    r1 = check_run("dpm-np1", d)
    d = new_case(args.runs, "dpm-np2")
    t2 = allrun(d, ["-np", "2", "-method", "simple"])
    r2 = check_run("dpm-np2", d)
    compare("dpm-np1", r1, "dpm-np2", r2)

    # the same without the random draws: the rank split alone changes nothing
    d = new_case(args.runs, "nodispersion-np1", dispersion=False)
    allrun(d, [])
    n1 = check_run("nodispersion-np1", d, dispersion=False)
    d = new_case(args.runs, "nodispersion-np2", dispersion=False)
    allrun(d, ["-np", "2", "-method", "simple"])
    n2 = check_run("nodispersion-np2", d, dispersion=False)
    compare_exact("nodispersion-np1", n1, "nodispersion-np2", n2)

    print("all runs and checks: %.1f s wall (Allrun with dispersion: serial %.1f s, 2 ranks %.1f s)"
          % (time.monotonic() - t_all, t1, t2))
    if failures:
        print("openfoam dpm check: FAIL (%d)" % len(failures))
        for f in failures:
            print("  - " + f)
        return 1
    print("openfoam dpm check: PASS")
    return 0


if __name__ == "__main__":
    sys.exit(main())
