#!/usr/bin/env python3
"""η of every recommended model at a few impacts, through the C ABI (the table of docs/guide.md).

usage: scripts/guide-table.py [LIB]   (run from the repository root after `cargo build --release`;
LIB defaults to target/release/libwallimpact.so). Missing table files are left out, named on stderr.
"""
import ctypes, math, os, sys

lib = ctypes.CDLL(sys.argv[1] if len(sys.argv) > 1 else "target/release/libwallimpact.so")
lib.wi_model_from_table.restype = ctypes.c_void_p
lib.wi_model_from_table.argtypes = [ctypes.c_char_p]
lib.wi_model_weibull.restype = ctypes.c_void_p
lib.wi_model_weibull.argtypes = [ctypes.c_char_p]
lib.wi_model_closed_form.restype = ctypes.c_void_p
lib.wi_last_error.restype = ctypes.c_char_p
lib.wi_model_free.argtypes = [ctypes.c_void_p]
lib.wi_detachment_fraction.argtypes = [ctypes.c_void_p, ctypes.c_double, ctypes.c_double, ctypes.c_double,
                                       ctypes.POINTER(ctypes.c_double)]

MODELS = [
    ("closed form (paper)", None),
    ("default: settled, μ_r 0.01", "tables/table1-elastic.json"),
    ("band: μ_r 0.005", "tables/table1-elastic-mur0.005.json"),
    ("band: μ_r 0.02", "tables/table1-elastic-mur0.02.json"),
    ("sticky wall, settled", "tables/table1-sticky.json"),
    ("impact-only (t_off + 2 µs)", "tables/table1-elastic-t2us.json"),
    ("T* (t_off + 25 µs)", "tables/table1-elastic-t25us.json"),
    ("Weibull fit to the default", "tables/table1-elastic.weibull.json"),
]
IMPACTS = [(1, 45), (1, 90), (3, 45), (5, 10), (5, 45), (10, 45), (20, 10), (20, 90)]

cols, models = [], []
for name, path in MODELS:
    if path is None:
        m = lib.wi_model_closed_form()
    elif not os.path.exists(path):
        print(f"missing {path}: left out", file=sys.stderr)
        continue
    elif path.endswith(".weibull.json"):
        m = lib.wi_model_weibull(path.encode())
    else:
        m = lib.wi_model_from_table(path.encode())
    if not m:
        sys.exit(f"{path}: {lib.wi_last_error().decode()}")
    cols.append(name)
    models.append(m)
print("| v [m/s], θ (w_y = 0) | " + " | ".join(cols) + " |")
print("|---" * (len(cols) + 1) + "|")
for v, a in IMPACTS:
    cells = []
    for m in models:
        eta = ctypes.c_double()
        s = lib.wi_detachment_fraction(m, float(v), math.radians(a), 0.0, ctypes.byref(eta))
        if s > 1:
            sys.exit(lib.wi_last_error().decode())
        cells.append(f"{eta.value:.3f}")
    print(f"| {v} m/s, {a}° | " + " | ".join(cells) + " |")
for m in models:
    lib.wi_model_free(m)
