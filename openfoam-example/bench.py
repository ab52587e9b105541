#!/usr/bin/env python3
"""Cost of the wallImpactDetachment model at scale: the bend case with about
1e5 carriers (15 pulses of N x N carriers across the inlet, default 82 x 82:
100 860 carriers), run in one go, serial and on 2 ranks, as

  stock     icoUncoupledKinematicParcelFoam (Debian's), standardWallInteraction
            rebound (e 0.9, mu 0.1): OpenFOAM alone
  parcel    icoUncoupledWallImpactParcelFoam, standardWallInteraction rebound:
            the parcel layer's cost (one more field, the cloud layer)
  closedForm, table, dem
            icoUncoupledWallImpactParcelFoam with wallImpactDetachment: model
            closedForm / table (DEM tables, constant rebound e 0.9, mu 0.1) /
            table with the DEM rebound (more impacts: different trajectories)

Solver time: the wall time of the solver process (mpirun included; the
solver's own ClockTime has a 1 s resolution) and its ExecutionTime (CPU s of
rank 0; in parallel it includes MPI's busy waiting). The fastest of --repeat
interleaved runs counts. Memory: each rank's peak RSS (/usr/bin/time). No
impact log; fields written once, at the end, in binary. Not run in CI.

usage: bench.py [--grid 82] [--np 1 2] [--variants ...] [--repeat 1] [--out DIR]
Run it under 'nice -n 19' on a shared machine.
"""
import argparse
import os
import re
import shutil
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
CASE = os.path.join(HERE, "case")
VARIANTS = ("stock", "parcel", "closedForm", "table", "dem")


def env():
    e = dict(os.environ)
    out = subprocess.run(["bash", "-c", ". '%s/etc/bashrc' && env -0" % HERE], env=e,
                         stdout=subprocess.PIPE, check=True).stdout
    return dict(kv.split("=", 1) for kv in out.decode().split("\0") if "=" in kv)


def sh(cmd, cwd, log, e):
    with open(os.path.join(cwd, log), "w") as f:
        r = subprocess.run(cmd, cwd=cwd, env=e, stdout=f, stderr=subprocess.STDOUT)
    if r.returncode != 0:
        raise SystemExit("FAIL: %s in %s (see %s)" % (" ".join(cmd), cwd, log))


def edit(path, pat, rep):
    s = open(path).read()
    s, n = re.subn(pat, rep, s, count=1, flags=re.M | re.S)
    assert n == 1, "%s: no match for %r" % (path, pat)
    open(path, "w").write(s)


def prepare(base, grid, e):
    """The mesh, the air flow and the bench settings, once."""
    shutil.rmtree(base, ignore_errors=True)
    shutil.copytree(CASE, base, symlinks=True)
    subprocess.run([os.path.join(base, "Allclean")], check=True)
    shutil.copytree(os.path.join(base, "0.orig"), os.path.join(base, "0"))
    # the 6 x 6 grid of the case, refined to grid x grid over the same span
    ys = [-0.0140 + 0.0080 * i / (grid - 1) for i in range(grid)]
    zs = [0.0010 + 0.0080 * i / (grid - 1) for i in range(grid)]
    with open(os.path.join(base, "constant", "kinematicCloudPositions"), "w") as f:
        f.write("FoamFile { version 2.0; format ascii; class vectorField; object kinematicCloudPositions; }\n")
        f.write("%d\n(\n" % (grid * grid))
        for y in ys:
            for z in zs:
                f.write("(-0.0190 %.7f %.7f)\n" % (y, z))
        f.write(")\n")
    cd = os.path.join(base, "system", "controlDict")
    edit(cd, r"^writeInterval\s+.*?;", "writeInterval   0.03;")
    edit(cd, r"^writeFormat\s+.*?;", "writeFormat     binary;")
    cp = os.path.join(base, "constant", "kinematicCloudProperties")
    edit(cp, r"^(\s*impactLog\s+)true;", r"\1false;")
    for app, args in (("blockMesh", []), ("potentialFoam", []),
                      ("transformPoints", ["-scale", "(1e-3 1e-3 1e-3)"])):
        sh([app] + args, base, "log." + app, e)
    return grid * grid * 15


def variant_case(base, runs, name, np_, e):
    d = os.path.join(runs, "%s-np%d" % (name, np_))
    shutil.rmtree(d, ignore_errors=True)
    shutil.copytree(base, d, symlinks=True)
    cp = os.path.join(d, "constant", "kinematicCloudProperties")
    if name in ("stock", "parcel"):
        edit(cp, r"^(\s*patchInteractionModel\s+)wallImpactDetachment;",
             r"\1standardWallInteraction;\n    standardWallInteractionCoeffs { type rebound; e 0.9; mu 0.1; }")
    elif name == "closedForm":
        # the case's committed model is the default table: the closed form is an override
        with open(os.path.join(d, "constant", "wallImpactOverrides"), "w") as f:
            f.write("model closedForm;\n")
    elif name in ("table", "dem"):
        with open(os.path.join(d, "constant", "wallImpactOverrides"), "w") as f:
            elastic = "table1-elastic-coverage.json" if name == "dem" else "table1-elastic.json"
            f.write('model table;\n%stables { elastic "$WALLIMPACT_ROOT/tables/%s"; }\n'
                    % ("rebound dem;\n" if name == "dem" else "", elastic))
    if np_ > 1:
        with open(os.path.join(d, "system", "decomposeParDict"), "w") as f:
            f.write("FoamFile { version 2.0; format ascii; class dictionary; object decomposeParDict; }\n"
                    "numberOfSubdomains %d;\nmethod simple;\ncoeffs { n (1 %d 1); }\n" % (np_, np_))
        sh(["decomposePar"], d, "log.decomposePar", e)
    return d


def run_solver(d, name, np_, e):
    app = "icoUncoupledKinematicParcelFoam" if name == "stock" else "icoUncoupledWallImpactParcelFoam"
    # one RSS file per rank: the rank number comes from Open MPI's environment
    wrap = ["sh", "-c", '/usr/bin/time -f "%%M" -o rss.$OMPI_COMM_WORLD_RANK %s%s' %
            (app, " -parallel" if np_ > 1 else "")]
    cmd = (["mpirun", "-np", str(np_)] + wrap) if np_ > 1 else \
        ["sh", "-c", '/usr/bin/time -f "%%M" -o rss.0 %s' % app]
    t0 = time.monotonic()
    sh(cmd, d, "log." + app, e)
    wall = time.monotonic() - t0
    log = open(os.path.join(d, "log." + app)).read()
    m = re.findall(r"ExecutionTime = (\S+) s\s+ClockTime = (\S+) s", log)
    cpu, clock = float(m[-1][0]), float(m[-1][1])
    rss = [int(open(os.path.join(d, "rss.%d" % r)).read().split()[-1]) for r in range(np_)]
    line = [l for l in log.splitlines() if "wallImpactDetachment: impacts" in l]
    parcels = re.findall(r"Current number of parcels\s*=\s*(\d+)", log)
    peak = max(int(p) for p in parcels) if parcels else 0
    added = sum(int(x) for x in re.findall(r"parcels added\s*=\s*(\d+)", log[log.rindex("Cloud: "):]))
    return dict(cpu=cpu, clock=clock, wall=wall, rss=rss, line=line[-1].strip() if line else "",
                peak=peak, added=added)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--grid", type=int, default=82, help="carriers per pulse = grid^2 (15 pulses)")
    ap.add_argument("--np", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--variants", nargs="+", default=list(VARIANTS), choices=VARIANTS)
    ap.add_argument("--repeat", type=int, default=1, help="runs per variant; the fastest counts")
    ap.add_argument("--out", default=os.path.join(HERE, "build", "bench"))
    args = ap.parse_args()
    e = env()
    e.update(WALLIMPACT_ROOT=REPO)
    os.makedirs(args.out, exist_ok=True)
    base = os.path.join(args.out, "base")
    n = prepare(base, args.grid, e)
    print("bench: %d carriers (15 pulses of %d x %d), %s" % (n, args.grid, args.grid, time.strftime("%Y-%m-%d %H:%M")))
    res = {}
    for np_ in args.np:
        for rep in range(args.repeat):
            for name in args.variants:       # interleaved: the same machine state for all
                d = variant_case(base, args.out, name, np_, e)
                r = run_solver(d, name, np_, e)
                print("  np %d %-10s run %d: wall %.1f s, ExecutionTime %.1f s, peak RSS per rank %s MB, "
                      "%d parcels added, at most %d in the domain %s"
                      % (np_, name, rep + 1, r["wall"], r["cpu"], [round(x / 1024) for x in r["rss"]],
                         r["added"], r["peak"], ("\n      " + r["line"]) if r["line"] else ""))
                sys.stdout.flush()
                key = (np_, name)
                if key not in res or r["wall"] < res[key]["wall"]:
                    res[key] = r
    print("\n| ranks | variant | solver wall [s] | ExecutionTime [s] | vs stock (wall / Execution) | peak RSS per rank [MB] |")
    print("| --- | --- | --- | --- | --- | --- |")
    for np_ in args.np:
        s = res.get((np_, "stock"))
        for name in args.variants:
            r = res[(np_, name)]
            ratio = ("%.2f / %.2f" % (r["wall"] / s["wall"], r["cpu"] / s["cpu"])) if s else "-"
            print("| %d | %s | %.1f | %.1f | %s | %s |" % (np_, name, r["wall"], r["cpu"], ratio,
                                                          ", ".join(str(round(x / 1024)) for x in r["rss"])))
    return 0


if __name__ == "__main__":
    sys.exit(main())
