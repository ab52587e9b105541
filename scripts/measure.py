#!/usr/bin/env python3
"""The per-call summary of docs/performance.md, from criterion's own records.

  scripts/measure.py [CRITERION_DIR]      (default target/criterion)

Reads every `new/estimates.json` and `new/benchmark.json` that `cargo bench --bench per_call
--bench evaluate_call` wrote, and prints one markdown table: the call, its median time per
call (per element for a batch, from the bench's throughput) with criterion's confidence
interval, the target of docs/design.md §7 (or of the one-table work) and how far it is. The
machine, the commit and the load are printed above it. `scripts/measure.sh` runs the benches
and then this.
"""
import json, os, subprocess, sys
from pathlib import Path

# (group/function, what, target ns per call or element, or None)
ROWS = [
    ("closed_form/c_abi_single", "closed form, `wi_detachment_fraction`", 10),
    ("closed_form/rust_evaluate", "closed form, Rust API", None),
    ("closed_form_batch/c_abi_batch_1024", "closed form, batch of 1024 (per impact)", 5),
    ("table/c_abi_single", "table, 3 axes (`tables/table1-elastic.json`), `wi_detachment_fraction`", 15),
    ("table/c_abi_single_in_range", "the same, in-range impacts only", 15),
    ("table/plain_c_index_map_in_range", "plain C trilinear, same grid (the yardstick)", None),
    ("table_batch/c_abi_batch_1024", "table, 3 axes, batch of 1024 (per impact)", 8),
    ("coverage_table/c_abi_fraction_remaining", "coverage-aware table, `wi_detachment_fraction_remaining`", 25),
    ("coverage_table/c_abi_rebound", "coverage-aware table, `wi_rebound`", None),
    ("weibull/c_abi_single", "Weibull, `wi_detachment_fraction`", None),
    ("evaluate_sized_table/wi_evaluate_50_to_200_um", "sized table, `wi_evaluate` at 50–200 µm", 25),
    ("evaluate_history_table/wi_evaluate_with_history", "history table, `wi_evaluate`", None),
    ("evaluate_5axis_table/wi_evaluate_diameter_history_drawn", "5-axis table, `wi_evaluate`, diameter and history drawn", 100),
    ("evaluate_5axis_table/wi_evaluate_one_carrier_state", "the same, the carrier state fixed (its cells stay in cache)", None),
    ("evaluate_5axis_table_batch/wi_evaluate_batch_1024", "5-axis table, `wi_evaluate_batch` (per query)", 80),
    ("evaluate_inhaler_table/wi_evaluate_diameter_history_drawn", "inhaler table (with remaining load), `wi_evaluate`, drawn", 100),
    ("evaluate_inhaler_table_batch/wi_evaluate_batch_1024", "inhaler table, `wi_evaluate_batch` (per query)", 80),
]


def sh(cmd):
    try:
        return subprocess.run(cmd, shell=True, capture_output=True, text=True).stdout.strip()
    except OSError:
        return ""


def machine():
    model = sh("lscpu | sed -n 's/^Model name: *//p'") or "unknown CPU"
    flags = sh("grep -m1 '^flags' /proc/cpuinfo")
    simd = "AVX-512" if "avx512f" in flags else ("AVX2, no AVX-512" if "avx2" in flags else "no AVX2")
    fam = sh("grep -m1 '^cpu family' /proc/cpuinfo | cut -d: -f2").strip()
    mod = sh("grep -m1 '^model[[:space:]]*:' /proc/cpuinfo | cut -d: -f2").strip()
    cores = os.cpu_count()
    return f"{model} (family {fam}, model {mod}), {cores} cores, {simd}"


def load(crit):
    out = {}
    for est in Path(crit).glob("**/new/estimates.json"):
        meta = json.load(open(est.parent / "benchmark.json"))
        key = meta.get("full_id") or f"{meta['group_id']}/{meta['function_id']}"
        e = json.load(open(est))["median"]
        per = 1.0
        tp = meta.get("throughput") or {}
        if "Elements" in tp and tp["Elements"]:
            per = float(tp["Elements"])
        out[key] = (e["point_estimate"] / per, e["confidence_interval"]["lower_bound"] / per,
                    e["confidence_interval"]["upper_bound"] / per)
    return out


def verdict(t, target):
    if target is None:
        return "—"
    return "met" if t <= target else f"**missed by {t / target:.2g}×**" if t >= 1.5 * target \
        else f"**missed by {100 * (t / target - 1):.0f} %**"


def main():
    crit = sys.argv[1] if len(sys.argv) > 1 else "target/criterion"
    res = load(crit)
    if not res:
        sys.exit(f"no criterion results under {crit}: run scripts/measure.sh (or cargo bench) first")
    commit = sh("git rev-parse --short HEAD") or "?"
    dirty = " (uncommitted changes)" if sh("git status --porcelain --untracked-files=no") else ""
    print(f"Machine: {machine()}. Commit {commit}{dirty}, {sh('date -u +%Y-%m-%dT%H:%MZ')}, "
          f"1-minute load before the benches {os.environ.get('MEASURE_LOAD_BEFORE', '(not recorded)')}, "
          f"now {open('/proc/loadavg').read().split()[0]}"
          + (" — not idle: read these as upper bounds." if float(open('/proc/loadavg').read().split()[0]) > 1.2 else "."))
    print()
    print("| call | median [ns] (criterion's interval) | target [ns] | |")
    print("|---|---|---|---|")
    for key, what, target in ROWS:
        if key not in res:
            print(f"| {what} (`{key}`) | not measured | {target or '—'} | |")
            continue
        t, lo, hi = res[key]
        print(f"| {what} (`{key}`) | **{t:.1f}** ({lo:.1f}–{hi:.1f}) | {target or '—'} | {verdict(t, target)} |")


if __name__ == "__main__":
    main()
