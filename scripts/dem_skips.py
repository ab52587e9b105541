#!/usr/bin/env python3
"""Measure each "skip what a scene doesn't need" of the DEM engine (docs/design.md §3.5, issue 6 part 2):
run wallimpact-dem on a few cases with each skip switched off by its developer flag
(environment variable WALLIMPACT_DEM_DEV, see DevFlags in src/dem/mod.rs), interleaved over
repetitions, check that the outcome is the same as the default's and print a markdown table of
time and counters.

Usage: scripts/dem_skips.py [--bin PATH] [--reps N] [--fixed-end-us T] [--cases low,high,sticky,nofric]
The binary defaults to $CARGO_TARGET_DIR/release/wallimpact-dem (build it first:
cargo build --release --bin wallimpact-dem).
"""
import argparse
import json
import os
import statistics
import subprocess
import sys

CASES = {
    "low": ("1 m/s, 45°, elastic", ["--speed", "1", "--angle-deg", "45", "--wall", "elastic"]),
    "high": ("20 m/s, 45°, elastic", ["--speed", "20", "--angle-deg", "45", "--wall", "elastic"]),
    "sticky": ("10 m/s, 45°, sticky", ["--speed", "10", "--angle-deg", "45", "--wall", "sticky"]),
    "nofric": ("10 m/s, 45°, elastic, μ = 0", ["--speed", "10", "--angle-deg", "45", "--wall", "elastic", "--friction", "0"]),
}
# (label, WALLIMPACT_DEM_DEV value, extra CLI args, outcome keys allowed to differ)
VARIANTS = [
    ("default", "", [], []),
    ("all_api_pairs (no Verlet list: every API–API pair every step)", "all_api_pairs", [], []),
    ("all_wall (every sphere tested against the wall)", "all_wall", [], []),
    ("beyond_cutoff (pair law evaluated beyond the adhesion cut-off)", "beyond_cutoff", [], []),
    ("always_spin (spin arithmetic although nothing can spin)", "always_spin", [], []),
    ("fixed_end (no early stop: run to a fixed end time of {fe} µs)", "fixed_end", ["--max-time-us", "{fe}"],
     ["steps", "simulated_time_s", "energy_final_j", "max_overlaps", "max_overlap_over_radius"]),
    ("default, reading only at t_off + settle (--readings-us 2)", "", ["--readings-us", "2"],
     ["steps", "simulated_time_s", "energy_final_j", "max_overlaps", "max_overlap_over_radius", "readings"]),
]
KEYS = ["steps", "carrier_api_tests", "carrier_api_interactions", "api_api_pair_tests", "api_api_interactions",
        "wall_tests", "contact_steps", "max_live_contacts", "neighbor_rebuilds", "wall_list_rebuilds", "spin_steps"]


def run(binary, args, dev):
    env = dict(os.environ)
    env.pop("WALLIMPACT_DEM_DEV", None)
    if dev:
        env["WALLIMPACT_DEM_DEV"] = dev
    with open("/proc/loadavg") as f:
        load = float(f.read().split()[0])
    out = subprocess.run([binary, "run", "--preset", "table1", "--json"] + args, env=env, check=True,
                         capture_output=True, text=True).stdout
    return json.loads(out), load


def same(a, b, allowed):
    skip = {"wall_time_s", "counters"} | set(allowed)
    ka = {k: v for k, v in a.items() if k not in skip}
    kb = {k: v for k, v in b.items() if k not in skip}
    return ka == kb


def main():
    ap = argparse.ArgumentParser()
    tgt = os.environ.get("CARGO_TARGET_DIR", os.path.join(os.path.dirname(__file__), "..", "target"))
    ap.add_argument("--bin", default=os.path.join(tgt, "release", "wallimpact-dem"))
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--fixed-end-us", default="20")
    ap.add_argument("--cases", default="low,high,sticky,nofric")
    a = ap.parse_args()
    fe = a.fixed_end_us
    for case in a.cases.split(","):
        title, args = CASES[case]
        variants = [(l.format(fe=fe), d, [x.format(fe=fe) for x in e], al) for (l, d, e, al) in VARIANTS]
        if case != "nofric":
            # μ > 0 makes everything spin: always_spin changes nothing there.
            variants = [v for v in variants if v[1] != "always_spin"]
        res = {v[0]: [] for v in variants}
        for _ in range(a.reps):
            for label, dev, extra, _al in variants:  # interleaved: every variant once per round
                res[label].append(run(a.bin, args + extra, dev))
                print("  %s / %s: %.3f s" % (case, label.split(" ")[0], res[label][-1][0]["wall_time_s"]), file=sys.stderr)
        base = res[variants[0][0]][0][0]
        bt = statistics.median(o["wall_time_s"] for o, _ in res[variants[0][0]])
        print("\n#### %s (`wallimpact-dem run --preset table1 %s`)\n" % (title, " ".join(args)))
        print("| variant | η | e_n | outcome = default's | engine time [s] median (min-max) | × default | load1 | "
              + " | ".join(KEYS) + " |")
        print("|---|---|---|---|---|---|---|" + "---|" * len(KEYS))
        for label, dev, extra, allowed in variants:
            runs = res[label]
            o = runs[0][0]
            ts = [r["wall_time_s"] for r, _ in runs]
            ok = all(same(base, r, allowed) for r, _ in runs)
            en = o.get("restitution_normal")
            c = o["counters"]
            print("| %s | %.4f | %s | %s | %.3f (%.3f-%.3f) | %.2f | %s | %s |" % (
                label, o["detached_fraction"], "n/a" if en is None else "%.6f" % en,
                "yes, bit for bit" + (" apart from the run-length keys %s" % ", ".join(allowed) if allowed else "") if ok else "**NO**",
                statistics.median(ts), min(ts), max(ts), statistics.median(ts) / bt,
                " ".join("%.2f" % l for _, l in runs), " | ".join("%d" % c.get(k, 0) for k in KEYS)))


if __name__ == "__main__":
    main()
