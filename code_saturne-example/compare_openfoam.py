#!/usr/bin/env python3
"""The two trackers on the same case where they can agree: the bend with no drag and no
gravity (and, in code_saturne, no pressure-gradient force), the closed form in all three
(the committed settings of both cases are the default tables: each run here asks for the
closed form), e 0.9, mu 0.1, spin from friction, the same 540 carriers (points, velocities,
diameters, loads).

1. code_saturne: run.py --set model=closedForm --set drag=off --set gravity=off --set
   ntMax=400 (check.py's 'ballistic' run), which logs each carrier's injection point;
2. OpenFOAM: a copy of openfoam-example/case whose 15 pulses inject at those points
   (one positions file per pulse), with 'particleForces {}' (no sphereDrag, no gravity),
   to 0.02 s, run with Allrun -closedForm and the built icoUncoupledWallImpactParcelFoam
   (openfoam-example/Allwmake, after .ci/openfoam.sh);
3. ballistic.py on the same points, with the closed form;

and prints the totals of the three side by side, with the largest relative difference.
Needs code_saturne and a built openfoam-example (.ci/openfoam.sh). check.py makes the same
comparison after its ballistic run when the OpenFOAM adapter is built (CI builds it before the
tests). Python 3 standard library only.
usage: compare_openfoam.py [--runs DIR] [--reuse]
"""
import argparse
import json
import os
import re
import shutil
import subprocess
import sys

import ballistic
import check

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
OF = os.path.join(REPO, "openfoam-example")


def built():
    return os.path.exists(os.path.join(OF, "build", "bin", "icoUncoupledWallImpactParcelFoam"))


def run_openfoam(runs, injs):
    """The OpenFOAM case with these carriers (code_saturne's injections.dat), no forces, the
    closed form (Allrun -closedForm); its summary.json"""
    d = os.path.join(runs, "openfoam-ballistic")
    shutil.rmtree(d, ignore_errors=True)
    shutil.copytree(os.path.join(OF, "case"), d, symlinks=True)
    subprocess.run([os.path.join(d, "Allclean")], check=True, stdout=subprocess.DEVNULL)
    kcp = os.path.join(d, "constant", "kinematicCloudProperties")
    s = open(kcp).read()
    s, n = re.subn(r"particleForces\s*\{[^}]*\}", "particleForces\n    {\n    }", s, count=1)
    assert n == 1
    for k in range(15):
        pts = [c["x"] for c in injs if (c["nt"] - 1) // 20 == k]
        assert len(pts) == 36
        with open(os.path.join(d, "constant", "positions%d" % k), "w") as f:
            f.write("FoamFile { version 2.0; format ascii; class vectorField; object positions%d; }\n(\n" % k)
            for p in pts:
                f.write("(%.17g %.17g %.17g)\n" % tuple(p))
            f.write(")\n")
        s, n = re.subn(r"(pulse%d\s*\{\s*\$pulse;)" % k, "\\1\n            positionsFile \"positions%d\";" % k, s,
                       count=1)
        assert n == 1
    open(kcp, "w").write(s)
    cd = os.path.join(d, "system", "controlDict")
    t = re.sub(r"^endTime\s+.*;", "endTime         0.02;", open(cd).read(), flags=re.M)
    open(cd, "w").write(t)
    env = dict(os.environ, WALLIMPACT_SKIP_BUILD="1", WALLIMPACT_EXAMPLE=OF, WALLIMPACT_ROOT=REPO)
    r = subprocess.run([os.path.join(d, "Allrun"), "-closedForm"], env=env, stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT, universal_newlines=True)
    if r.returncode != 0:
        print(r.stdout[-3000:])
        raise SystemExit("compare_openfoam.py: the OpenFOAM run failed in %s" % d)
    pp = os.path.join(d, "postProcessing", "lagrangian", "kinematicCloud", "wallImpactDetachment")
    return json.load(open(sorted(os.path.join(pp, x, "summary.json") for x in os.listdir(pp))[-1]))


def table(cs, of, injs):
    """Prints code_saturne, OpenFOAM and ballistic.py side by side; returns the largest
    difference of a total between two of them (relative to the injected load) and whether
    the impact counts per wall are equal"""
    m = ballistic.lib().wi_model_closed_form()
    bimp, btot = ballistic.trace(injs, lambda k: m, {"walls": "elastic", "bendOuter": "sticky"},
                                 kd2=cs["apiLoadPerD2_kg_m2"])
    inj = cs["total"]["injected_kg"]
    rows = [("injected_kg", cs["total"]["injected_kg"], of["total"]["injected_kg"], inj),
            ("released_kg", cs["total"]["released_kg"], of["total"]["released_kg"],
             sum(t["released_kg"] for t in btot.values())),
            ("deposited_kg", cs["total"]["deposited_kg"], of["total"]["deposited_kg"],
             sum(t["deposited_kg"] for t in btot.values())),
            ("onCarriers_kg", cs["total"]["onCarriers_kg"], of["total"]["onCarriers_kg"],
             sum(t["onEscapedCarriers_kg"] for t in btot.values())),
            ("impacts", cs["total"]["impacts"], of["total"]["impacts"], len(bimp))]
    for z in ("walls", "bendOuter"):
        rows.append(("%s impacts" % z, cs["patches"][z]["impacts"], of["patches"][z]["impacts"], btot[z]["impacts"]))
        rows.append(("%s released_kg" % z, cs["patches"][z]["released_kg"], of["patches"][z]["released_kg"],
                     btot[z]["released_kg"]))
    print("  %-22s %-22s %-22s %-22s" % ("", "code_saturne", "OpenFOAM", "ballistic.py"))
    worst, same = 0.0, True
    for name, x, y, z in rows:
        print("  %-22s %-22.15g %-22.15g %-22.15g" % (name, x, y, z))
        if name.endswith("_kg"):
            worst = max(worst, abs(x - y) / inj, abs(y - z) / inj, abs(x - z) / inj)
        else:
            same = same and x == y == z
    print("  largest difference, relative to the injected load: %.2e" % worst)
    return worst, same


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", default=os.path.join(HERE, "build", "runs"))
    ap.add_argument("--reuse", action="store_true", help="reuse RUNS/ballistic if it is there (a closed-form run)")
    a = ap.parse_args()
    if not built():
        raise SystemExit("compare_openfoam.py: build the OpenFOAM adapter first (bash .ci/openfoam.sh)")
    resu = os.path.join(a.runs, "ballistic", "RESU", "run")
    if not (a.reuse and os.path.exists(os.path.join(resu, "wallimpact", "summary.json"))
            and check.summary(resu)["model"] == "closedForm"):
        resu = check.run(a.runs, "ballistic", check.BALLISTIC)
    injs = ballistic.read_injections(os.path.join(resu, "wallimpact", "injections.dat"))
    of = run_openfoam(a.runs, injs)
    table(check.summary(resu), of, injs)
    print("OpenFOAM run: %s" % os.path.join(a.runs, "openfoam-ballistic"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
