"""Peer: numpy/scipy stability charts, Chebyshev collocation N = 40 and the rightmost eigenvalue
at every grid point (uncertified, no boundaries traced), for the two charts of
`cargo bench --bench chart`:

- the delayed-feedback oscillator x'' + 2 zeta x' + x = -k x(t - tau), zeta = 0.05, over
  (tau, k) in [0.1, 20] x [0.01, 1] (an 82 x 82 eigenproblem per point);
- the extended DR (l = 2) over (wbar, alpha) in [0.3, 3] x [0, 2] (164 x 164 per point).

Usage: peer_chart.py [N]  (an N x N grid, default 200; a smaller N gives the per-point cost).
Prints JSON {chart: {points, seconds, seconds_per_point}}.
"""
import json, sys, time
import numpy as np, scipy.linalg as sl
sys.path.insert(0, __import__("os").path.dirname(__file__))
import model

n = int(sys.argv[1]) if len(sys.argv) > 1 else 200
ZETA = 0.05


def rightmost(A0, A1, tau):
    ev = sl.eigvals(model.cheb_generator(A0, A1, tau, 40))
    ev = ev[np.abs(ev) < 5e3]
    return ev.real.max()


def oscillator():
    A0 = np.array([[0.0, 1.0], [-1.0, -2 * ZETA]])
    out = np.empty((n, n))
    for j, k in enumerate(np.linspace(0.01, 1.0, n)):
        A1 = np.array([[0.0, 0.0], [-k, 0.0]])
        for i, tau in enumerate(np.linspace(0.1, 20.0, n)):
            out[j, i] = rightmost(A0, A1, tau)
    return out


def resonator():
    out = np.empty((n, n))
    for j, alpha in enumerate(np.linspace(0.0, 2.0, n)):
        for i, wbar in enumerate(np.linspace(0.3, 3.0, n)):
            gp, gv, tau = model.tune("extended", wbar * model.WN, alpha)
            A0, A1 = model.matrices(gp, gv)
            out[j, i] = rightmost(A0, A1, tau)
    return out


result = {}
for name, f in (("oscillator", oscillator), ("extended_dr", resonator)):
    t0 = time.perf_counter()
    f()
    s = time.perf_counter() - t0
    result[name] = {"points": n * n, "seconds": s, "seconds_per_point": s / (n * n)}
print(json.dumps(result))
