#!/usr/bin/env python3
"""Two builds of `wallimpact-dem` on the late, free-flight phase of settled impacts.

    scripts/dem_late_phase.py compare OLD NEW        # every outcome key but wall_time_s and timers
    scripts/dem_late_phase.py time OLD NEW [--reps 5] # per-step CPU time, old and new alternated

`compare` runs a dozen varied cases (1/5/20 m/s, 10/45/90°, spin 0/±1e5 rad/s, elastic,
sticky and sticky-damping walls, μ_r 0 and 0.01, the settled reading with the 200 µs cap and
the default reading) with both binaries and compares the JSON outcomes key by key, counters
included; it exits 1 if any differ.

`time` runs each timing case with OLD, then NEW, then OLD, ... (`--reps` rounds), so both see
the same load, and prints per case the medians of the process's CPU time (user + sys, from
`wait4`) per step and of its wall time, with the 1-minute load average at the start. CPU time
per step is the figure to read on a shared machine: wall time counts the other jobs' slices.
"""
import json
import os
import statistics
import subprocess
import sys
import time

SETTLED = ["--reading", "settled", "--max-time-us", "200"]
BASE = ["run", "--preset", "table1", "--json"]

# (label, args): the bit-identity cases
COMPARE = [
    ("ref 5 m/s 45° ω_y 1e5 elastic μr .01 settled", "--speed 5 --angle-deg 45 --spin-y 1e5 --wall elastic --rolling-resistance 0.01 --seed 1", True),
    ("5 m/s 45° no spin elastic μr .01 settled", "--speed 5 --angle-deg 45 --spin-y 0 --wall elastic --rolling-resistance 0.01", True),
    ("1 m/s 45° no spin elastic μr .01 settled", "--speed 1 --angle-deg 45 --spin-y 0 --wall elastic --rolling-resistance 0.01", True),
    ("20 m/s 45° no spin elastic μr .01 settled", "--speed 20 --angle-deg 45 --spin-y 0 --wall elastic --rolling-resistance 0.01", True),
    ("20 m/s 10° ω_y -1e5 elastic μr .01 settled", "--speed 20 --angle-deg 10 --spin-y -1e5 --wall elastic --rolling-resistance 0.01 --seed 2", True),
    ("1 m/s 90° ω_y 1e5 sticky μr .01 settled", "--speed 1 --angle-deg 90 --spin-y 1e5 --wall sticky --rolling-resistance 0.01", True),
    ("5 m/s 45° ω_y 1e5 sticky μr 0 settled", "--speed 5 --angle-deg 45 --spin-y 1e5 --wall sticky", True),
    ("10 m/s 45° ω_y -1e5 sticky-damping μr .01 settled", "--speed 10 --angle-deg 45 --spin-y -1e5 --wall sticky-damping --rolling-resistance 0.01 --seed 3", True),
    ("20 m/s 90° no spin sticky, default reading", "--speed 20 --angle-deg 90 --spin-y 0 --wall sticky", False),
    ("5 m/s 10° ω_y 1e5 elastic, default reading", "--speed 5 --angle-deg 10 --spin-y 1e5 --wall elastic", False),
    ("1 m/s 45° elastic, default reading", "--speed 1 --angle-deg 45 --wall elastic", False),
    ("20 m/s 45° ω_y 1e5 elastic μr .01, default reading", "--speed 20 --angle-deg 45 --spin-y 1e5 --wall elastic --rolling-resistance 0.01", False),
]

TIMING = [
    ("ref: 5 m/s 45° ω_y 1e5 elastic μr .01", COMPARE[0][1]),
    ("5 m/s 45° no spin elastic μr .01", COMPARE[1][1]),
    ("1 m/s 45° no spin elastic μr .01", COMPARE[2][1]),
    ("20 m/s 45° no spin elastic μr .01", COMPARE[3][1]),
    ("5 m/s 45° ω_y 1e5 sticky μr 0", COMPARE[6][1]),
]


def run(binary, args, settled=True):
    cmd = [binary] + BASE + args.split() + (SETTLED if settled else [])
    t0 = time.monotonic()
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE)
    out = p.stdout.read()
    _, status, ru = os.wait4(p.pid, 0)
    p.stdout.close()
    wall = time.monotonic() - t0
    if status != 0:
        sys.exit(f"{' '.join(cmd)}: exit status {status}")
    return json.loads(out), ru.ru_utime + ru.ru_stime, wall


def strip(d):
    d = dict(d)
    d.pop("wall_time_s", None)
    d.pop("timers", None)
    return d


def compare(old, new):
    bad = 0
    for label, args, settled in COMPARE:
        a, _, _ = run(old, args, settled)
        b, _, _ = run(new, args, settled)
        a, b = strip(a), strip(b)
        keys = sorted(k for k in set(a) | set(b) if a.get(k) != b.get(k))
        if keys:
            bad += 1
            detail = []
            for k in keys:
                if isinstance(a.get(k), dict) and isinstance(b.get(k), dict):
                    sub = [s for s in set(a[k]) | set(b[k]) if a[k].get(s) != b[k].get(s)]
                    detail.append(f"{k}: {', '.join(f'{s} {a[k].get(s)} -> {b[k].get(s)}' for s in sorted(sub))}")
                else:
                    detail.append(k)
            print(f"DIFFERENT  {label}: {'; '.join(detail)}")
        else:
            print(f"identical  {label}: {a['steps']} steps, η {a['detached_fraction']}, {a['counters'].get('retired', 0)} retired")
    print(f"{len(COMPARE)} cases, {bad} differ")
    return bad


def timing(old, new, reps):
    cpu = os.popen("grep -m1 'model name' /proc/cpuinfo").read().split(":")[-1].strip()
    print(f"CPU: {cpu}; {os.cpu_count()} CPUs; old {old}, new {new}; {reps} rounds, old and new alternated\n")
    print("| case | steps | CPU per step old / new [µs] | new/old | wall old / new [s] | load1 at starts |")
    print("|---|---|---|---|---|---|")
    for label, args in TIMING:
        res = {old: [], new: []}
        loads = []
        steps = None
        for _ in range(reps):
            for b in (old, new):
                loads.append(os.getloadavg()[0])
                d, c, w = run(b, args)
                steps = d["steps"]
                res[b].append((c / steps * 1e6, w))
        mo = statistics.median(x for x, _ in res[old])
        mn = statistics.median(x for x, _ in res[new])
        wo = statistics.median(w for _, w in res[old])
        wn = statistics.median(w for _, w in res[new])
        print(f"| {label} | {steps} | {mo:.2f} / {mn:.2f} | **{mn / mo:.3f}** | {wo:.2f} / {wn:.2f} | {min(loads):.1f}–{max(loads):.1f} |")
        sys.stdout.flush()


if __name__ == "__main__":
    if len(sys.argv) < 4 or sys.argv[1] not in ("compare", "time"):
        sys.exit(__doc__)
    old, new = sys.argv[2], sys.argv[3]
    if sys.argv[1] == "compare":
        sys.exit(1 if compare(old, new) else 0)
    reps = int(sys.argv[sys.argv.index("--reps") + 1]) if "--reps" in sys.argv else 5
    timing(old, new, reps)
