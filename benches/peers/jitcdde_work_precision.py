"""JiTCDDE work-precision on the JiTCDDE problem of benches/peers/README.md.

The paper's coupled system at wbar = 1, extended DR (alpha = 1, branch l = 2), F = 1 N m at
w = w_n, zero history, [0, 2] s. For each rtol = atol the integration (JiTCDDE's adaptive
Bogacki-Shampine 3(2) with dense Hermite history) is timed REPS times after one compilation of the
C code (compile time excluded), and the median time and the error at t = 2 are printed as CSV:
error per component relative to the component's largest value over [0, 2], against the reference
final state of the README.

Run from the repository root (needs jitcdde and model.py beside this script):
    .venv/bin/python benches/peers/jitcdde_work_precision.py > docs/data/jitcdde_work_precision.csv
"""
import datetime
import os
import platform
import statistics
import sys
import time

PEERS = sys.argv[1] if len(sys.argv) > 1 else os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, PEERS)

import jitcdde  # noqa: E402
import symengine  # noqa: E402
from jitcdde import jitcdde as make_dde, t, y  # noqa: E402

import model  # noqa: E402


def read_reference():
    """The reference final state and scales of docs/data/jitcdde_reference.csv."""
    path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "docs", "data",
                        "jitcdde_reference.csv")
    state, scale = [], []
    with open(path) as f:
        rows = [line for line in f if line.strip() and not line.startswith("#")]
    for line in rows[1:]:
        _, x, s = line.strip().split(",")
        state.append(float(x))
        scale.append(float(s))
    return state, scale


REFERENCE, SCALE = read_reference()
TOLERANCES = [1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12]
REPS = 5


def error(x):
    return max(abs(a - r) / s for a, r, s in zip(x, REFERENCE, SCALE))


def main():
    w = model.WN
    gp, gv, tau = model.tune("extended", w)
    A0, A1 = model.matrices(gp, gv)
    f = [sum(A0[i, k] * y(k) + A1[i, k] * y(k, t - tau) for k in range(4)) for i in range(4)]
    f[3] = f[3] + symengine.sin(w * t) / model.P["J1"]
    dde = make_dde(f, verbose=False)
    dde.compile_C(verbose=False)
    rows = []
    for tol in TOLERANCES:
        times = []
        for _ in range(REPS):
            dde.purge_past()
            dde.constant_past([0.0, 0.0, 0.0, 0.0], time=0.0)
            dde.set_integration_parameters(atol=tol, rtol=tol)
            dde.adjust_diff()
            t0 = time.perf_counter()
            x = dde.integrate(2.0)
            times.append(time.perf_counter() - t0)
        rows.append((tol, statistics.median(times), error(x)))
    print("# JiTCDDE work-precision on the JiTCDDE problem (benches/peers/README.md): coupled system,")
    print("# wbar = 1, extended DR, F = 1 N m, zero history, [0, 2] s; rtol = atol = tol.")
    print("# seconds: median of %d integrations after one compile_C (compile time excluded;" % REPS)
    print("#   purge_past/constant_past/adjust_diff before each run, outside the timing).")
    print("# error: max over components of |x(2) - x_ref(2)| / max_[0,2] |x|, x_ref of docs/data/jitcdde_reference.csv.")
    print("# command: .venv/bin/python benches/peers/jitcdde_work_precision.py")
    print("# date: %s UTC; machine: %s, %d cores (shared, noisy); python %s; jitcdde %s" % (
        datetime.datetime.utcnow().strftime("%Y-%m-%d %H:%M"), platform.machine(),
        os.cpu_count(), platform.python_version(), getattr(jitcdde, "__version__", "unknown")))
    print("tol,seconds,error")
    for tol, sec, err in rows:
        print("%.0e,%.6e,%.6e" % (tol, sec, err))


if __name__ == "__main__":
    main()
