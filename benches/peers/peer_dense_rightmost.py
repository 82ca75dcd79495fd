"""Peer: numpy Chebyshev collocation of the infinitesimal generator for a dense linear delay
system with any number of delays (a `[linear_system]` problem file with dense `[[...]]`
matrices, such as those of `cargo run --release --example planted_dense_problem`); uncertified.

The method (Breda, Maset & Vermiglio, SIAM J. Sci. Comput. 27 (2005) 482-495): Chebyshev extremal
nodes theta_j = tau_max (cos(pi j / N) - 1) / 2 on [-tau_max, 0]; block row 0 is the DDE
x'(0) = A0 x(0) + sum_k A_k x(-tau_k), the values x(-tau_k) by barycentric Lagrange
interpolation on the nodes; block rows 1..N the differentiation (2 / tau_max) D (x) I_n. Dense
`numpy.linalg.eigvals` at N = 8, 12, 16, 24, 32, ... ; every eigenvalue with |s| tau_max / 2 < N / 2
(the resolved part) and Im s >= 0 is polished by Newton's method on det M(s),
M(s) = s I - A0 - sum_k A_k e^{-s tau_k}, with the step det M / (det M)' = 1 / tr(M^{-1} M'(s)),
to |ds| <= 1e-12 (1 + |s|); duplicates (within 1e-8 (1 + |s|)) merged. The smallest N is taken at
which the polished rightmost root (mode `rightmost`) or the polished roots in the region
(mode `--region`) agree with those of the previous N: nothing certifies that no root is missed.

Timings: median of R repeats (default 3), the file's reading and parsing excluded.

Usage: peer_dense_rightmost.py FILE.toml [FILE.toml ...] [--region RE_MIN,RE_MAX,IM_MIN,IM_MAX]
                               [--repeats 3]
Prints one JSON object per file on its own line: `file, n, delays, nodes, seconds, rightmost`
(and with `--region`, `roots` in the region and their number).
"""
import argparse, json, statistics, sys, time, tomllib

import numpy as np


def read_system(path):
    with open(path, "rb") as f:
        doc = tomllib.load(f)
    sysd = doc["linear_system"]
    a0 = np.array(sysd["a0"], dtype=float)
    terms = [(float(t["tau"]), np.array(t["a"], dtype=float)) for t in sysd.get("delayed", [])]
    return a0, terms


def cheb(N):
    x = np.cos(np.pi * np.arange(N + 1) / N)
    c = np.ones(N + 1)
    c[0] = c[-1] = 2
    c = c * (-1) ** np.arange(N + 1)
    X = np.tile(x, (N + 1, 1)).T
    D = np.outer(c, 1 / c) / (X - X.T + np.eye(N + 1))
    D = D - np.diag(D.sum(axis=1))
    return x, D


def barycentric_row(x, t):
    """Weights l_j(t) of the Lagrange interpolant on the Chebyshev extremal nodes x."""
    N = len(x) - 1
    w = np.ones(N + 1)
    w[0] = w[-1] = 0.5
    w = w * (-1) ** np.arange(N + 1)
    d = t - x
    hit = np.isclose(d, 0.0, atol=1e-14)
    if hit.any():
        row = np.zeros(N + 1)
        row[np.argmax(hit)] = 1.0
        return row
    q = w / d
    return q / q.sum()


def generator(a0, terms, N):
    n = a0.shape[0]
    tmax = max(t for t, _ in terms)
    x, D = cheb(N)
    M = np.kron(D * (2.0 / tmax), np.eye(n))
    M[:n, :] = 0.0
    M[:n, :n] += a0
    for tau, a in terms:
        row = barycentric_row(x, 2.0 * (-tau) / tmax + 1.0)
        M[:n, :] += np.kron(row[None, :], a)
    return M


def newton(a0, terms, s, tol=1e-12, iters=30):
    n = a0.shape[0]
    eye = np.eye(n)
    for _ in range(iters):
        e = [np.exp(-s * tau) for tau, _ in terms]
        m = s * eye - a0 - sum(ek * a for ek, (_, a) in zip(e, terms))
        dm = eye + sum(tau * ek * a for ek, (tau, a) in zip(e, terms))
        try:
            tr = np.trace(np.linalg.solve(m, dm))
        except np.linalg.LinAlgError:
            return s, True
        if tr == 0:
            return s, False
        ds = 1.0 / tr
        s = s - ds
        if abs(ds) <= tol * (1 + abs(s)):
            return s, True
    return s, False


def polished_roots(a0, terms, N, keep):
    tmax = max(t for t, _ in terms)
    ev = np.linalg.eigvals(generator(a0, terms, N))
    ev = ev[(np.abs(ev) * tmax / 2 < N / 2) & (ev.imag >= -1e-9)]
    out = []
    for e in ev:
        s, ok = newton(a0, terms, complex(e))
        if not ok or not np.isfinite(s) or not keep(s):
            continue
        s = complex(s.real, abs(s.imag))
        if all(abs(s - r) > 1e-8 * (1 + abs(s)) for r in out):
            out.append(s)
    return out


def solve(a0, terms, region):
    previous = None
    for N in [8, 12, 16, 24, 32, 48, 64, 96]:
        if region is None:
            roots = polished_roots(a0, terms, N, lambda s: True)
            top = max(roots, key=lambda s: s.real) if roots else None
            if previous is not None and top is not None and abs(top - previous) <= 1e-8 * (1 + abs(top)):
                return N, top, roots
            previous = top
        else:
            lo, hi, ilo, ihi = region
            inside = lambda s: lo <= s.real <= hi and ilo <= s.imag <= ihi
            roots = sorted(polished_roots(a0, terms, N, inside), key=lambda s: (s.imag, s.real))
            if previous is not None and len(roots) == len(previous) and all(
                    abs(a - b) <= 1e-8 * (1 + abs(a)) for a, b in zip(roots, previous)):
                top = max(roots, key=lambda s: s.real) if roots else None
                return N, top, roots
            previous = roots
    top = max(previous, key=lambda s: s.real) if previous else None
    return N, top, previous or []


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("files", nargs="+")
    ap.add_argument("--region", default=None)
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    region = None if args.region is None else [float(v) for v in args.region.split(",")]
    for path in args.files:
        a0, terms = read_system(path)
        times = []
        for _ in range(args.repeats):
            t0 = time.perf_counter()
            N, top, roots = solve(a0, terms, region)
            times.append(time.perf_counter() - t0)
        out = dict(file=path, n=a0.shape[0], delays=[t for t, _ in terms], nodes=N,
                   seconds=statistics.median(times),
                   rightmost=None if top is None else [top.real, top.imag])
        if region is not None:
            out["count"] = len(roots)
            out["roots"] = [[r.real, r.imag] for r in roots]
        print(json.dumps(out), flush=True)


if __name__ == "__main__":
    sys.exit(main())
