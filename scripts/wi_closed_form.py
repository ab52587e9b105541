"""The paper's closed form (table1 parameters) through the C ABI, for the scripts that quote
it (`figure-numbers.py`, `table-stats.py closed-form`): `closed_form(lib)(v_m_s, angle_rad)`
returns a `WiDetachment` (fraction, north, south, deposited). Build the library first with
`cargo build --release` (target/release/libwallimpact.so)."""
import ctypes
import sys


class WiDetachment(ctypes.Structure):
    _fields_ = [(n, ctypes.c_double) for n in ("fraction", "north", "south", "deposited")]


def closed_form(lib_path="target/release/libwallimpact.so"):
    lib = ctypes.CDLL(lib_path)
    lib.wi_model_closed_form.restype = ctypes.c_void_p
    lib.wi_detachment.argtypes = [ctypes.c_void_p, ctypes.c_double, ctypes.c_double, ctypes.c_double,
                                  ctypes.POINTER(WiDetachment)]
    m = lib.wi_model_closed_form()

    def cf(v_m_s, angle_rad):
        out = WiDetachment()
        if lib.wi_detachment(m, float(v_m_s), float(angle_rad), 0.0, ctypes.byref(out)) > 1:
            sys.exit(f"closed form refused {v_m_s} m/s, {angle_rad} rad")
        return out

    return cf
