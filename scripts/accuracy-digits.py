#!/usr/bin/env python3
"""Mean |Δη| of a table against the DEM references its `wallimpact-dem accuracy` run cached, to
five digits (the report prints three), through the C ABI; also without the worst point, and the
two worst. Usage: scripts/accuracy-digits.py TABLE [CACHE] (default target/accuracy-cache.jsonl),
after `cargo build --release`."""
import ctypes, json, sys
lib = ctypes.CDLL("target/release/libwallimpact.so")
lib.wi_model_from_table.restype = ctypes.c_void_p
lib.wi_model_from_table.argtypes = [ctypes.c_char_p]
lib.wi_detachment_fraction.argtypes = [ctypes.c_void_p, ctypes.c_double, ctypes.c_double, ctypes.c_double, ctypes.POINTER(ctypes.c_double)]
table = sys.argv[1]; cache = sys.argv[2] if len(sys.argv) > 2 else "target/accuracy-cache.jsonl"
ck = json.load(open(table))["checksum"]
m = lib.wi_model_from_table(table.encode())
errs = []
for line in open(cache):
    c = json.loads(line)
    if c["table_checksum"] != ck: continue
    r = c["reference"]
    f = ctypes.c_double()
    lib.wi_detachment_fraction(m, r["speed_m_s"], r["angle_rad"], r["spin_y_rad_s"], ctypes.byref(f))
    errs.append((abs(f.value - r["detached_fraction"]), r["speed_m_s"], r["angle_rad"]*57.2958, r["spin_y_rad_s"]))
errs.sort(reverse=True)
print(table, len(errs), "mean %.5f" % (sum(e[0] for e in errs)/len(errs)), "without worst %.5f" % (sum(e[0] for e in errs[1:])/(len(errs)-1)), "worst", errs[:2])
