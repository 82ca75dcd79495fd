"""Peer: scipy.sparse ARPACK shift-invert on the Chebyshev collocation of the generator, for the
torsional chain with the extended delayed resonator (`spectral::testing::torsional_chain` with
`ChainParameters::example()`), m = 2 .. 2048 inertias, n = 2 m + 2 states; uncertified.

The chain, its parameters and its state order are duplicated from spectral/src/testing/chain.rs
(state x = [th_a, th_a', th_1, th_1', ..., th_m, th_m'], inertia 1 the free end carrying the
absorber, shaft m to the fixed base); `--check DIR` compares them with the Matrix Market files
that `cargo run --release --example chain_problem -- --m M --format mtx --out DIR` writes.

The collocation is the crate's (spectral/src/collocation.rs, as benches/peers/model.py): Chebyshev
extremal nodes theta_j = tau (cos(pi j / N) - 1) / 2, block row 0 the DDE (A0 at node 0, A1 at
node N since the only delay is the largest), block rows 1..N the differentiation (2 / tau) D (x)
I_n. Here assembled as a scipy.sparse CSC matrix of size n (N + 1), N = 40 by default (the
rightmost roots have |s| tau / 2 < 4, far inside the resolved range; Newton then takes them to
1e-10).

Shifts (documented choice): the rightmost roots of a chain with stiffness-proportional damping
are its lightly damped low modes (Re s = -beta w^2 / 2 for the passive chain), so ARPACK is run
in shift-invert mode (`eigs(A, k, sigma, which='LM')`, the k eigenvalues nearest sigma) at
sigma = i w_1, w_1 = 2 sqrt(k/J) sin(pi / (2 (2 m + 1))) the passive chain's lowest frequency,
and at sigma = i w_DR, w_DR = 20 rad/s the resonator's tuned frequency (the modes the absorber
moves), k = 12 each. The rightmost of the eigenvalues found (it is the first or second mode in
every case run) is polished by Newton's method on M(s) v = 0, M(s) = s I - A0 - A1 e^{-s tau}
(the bordered Newton step u = M(s)^{-1} M'(s) v, s <- s - (c^H v) / (c^H u), one sparse LU per
step, c the starting vector), to |ds| <= 1e-12 (1 + |s|). Nothing certifies that no root lies
right of it: that is the crate's job.

Timings: median of R repeats (default 3; 1 for the dense variant above 3000 rows), imports and
matrix construction excluded and reported separately (`build_s`); `eigs_s` is ARPACK (both
shifts, including its sparse LU factorisations), `newton_s` the polish. The dense variant
(numpy.linalg.eigvals on the dense collocation matrix, the rightmost eigenvalue with |s| < 400,
then the same Newton) runs while n (N + 1) <= 6000.

Usage: peer_sparse_rightmost.py [--m 2,8,32,128,512,2048] [--nodes 40] [--repeats 3]
                                [--no-dense] [--check DIR]
Prints one JSON object per m on its own line.
"""
import argparse, json, math, os, sys, time

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

# ChainParameters::example() (spectral/src/testing/chain.rs).
P = dict(J=0.045, k=450.0, beta=1e-3, Ja=0.009, ka=320.0, ba=0.01, gv=0.01, gp=316.4,
         tau=math.pi / 10.0)
W_DR = 20.0


def chain(m, p=P):
    """A0, A1 (scipy.sparse CSC) of torsional_chain(m, p), state order as in the module docs."""
    n = 2 * m + 2
    J, k, c = p["J"], p["k"], p["beta"] * p["k"]
    Ja, ka, ba, gv, gp = p["Ja"], p["ka"], p["ba"], p["gv"], p["gp"]
    keff = ka - gp
    r, q, v = [], [], []

    def add(i, j, x):
        r.append(i); q.append(j); v.append(x)

    add(0, 1, 1.0)
    add(1, 0, -keff / Ja); add(1, 1, -ba / Ja); add(1, 2, ka / Ja); add(1, 3, ba / Ja)
    add(3, 0, keff / J); add(3, 1, ba / J); add(3, 2, -ka / J); add(3, 3, -ba / J)
    for i in range(m):
        th, om = 2 + 2 * i, 3 + 2 * i
        add(th, om, 1.0)
        shafts = 1.0 if i == 0 else 2.0
        add(om, th, -shafts * k / J); add(om, om, -shafts * c / J)
        if i + 1 < m:
            add(om, th + 2, k / J); add(om, om + 2, c / J)
        if i > 0:
            add(om, th - 2, k / J); add(om, om - 2, c / J)
    A0 = sp.csc_matrix((v, (r, q)), shape=(n, n))  # duplicates summed
    A1 = sp.csc_matrix(([gv / Ja, -gv / J], ([1, 3], [1, 1])), shape=(n, n))
    return A0, A1


def cheb_d(N):
    """Chebyshev differentiation matrix on x_j = cos(pi j / N), negative-sum diagonal."""
    x = np.cos(np.pi * np.arange(N + 1) / N)
    c = np.ones(N + 1); c[0] = c[-1] = 2
    c = c * (-1) ** np.arange(N + 1)
    X = np.tile(x, (N + 1, 1)).T
    D = np.outer(c, 1 / c) / (X - X.T + np.eye(N + 1))
    return D - np.diag(D.sum(axis=1))


def collocation(A0, A1, tau, N):
    """The crate's collocation of the generator, sparse (CSC), size n (N + 1)."""
    n = A0.shape[0]
    D = cheb_d(N) * (2 / tau)
    top = sp.hstack([A0, sp.csc_matrix((n, (N - 1) * n)), A1]) if N > 1 else None
    rest = sp.kron(sp.csr_matrix(D[1:, :]), sp.identity(n, format="csr"))
    return sp.vstack([top, rest]).tocsc()


def newton(A0, A1, tau, s, v, tol=1e-12, maxit=30):
    """Newton on M(s) v = 0 from (s, v); returns (s, relative residual, iterations)."""
    n = A0.shape[0]
    I = sp.identity(n, format="csc")
    c = v / np.linalg.norm(v)
    v = v / (np.vdot(c, v))
    for it in range(1, maxit + 1):
        e = np.exp(-s * tau)
        M = (s * I - A0 - e * A1).tocsc()
        Md = (I + tau * e * A1).tocsc()
        u = spla.spsolve(M, Md @ v)
        ds = np.vdot(c, v) / np.vdot(c, u)
        s = s - ds
        v = u / np.vdot(c, u)
        if abs(ds) <= tol * (1 + abs(s)):
            break
    e = np.exp(-s * tau)
    M = (s * I - A0 - e * A1).tocsc()
    res = np.linalg.norm(M @ v) / (spla.norm(M, 1) * np.linalg.norm(v))
    return s, res, it


def w1(m, p=P):
    return 2 * math.sqrt(p["k"] / p["J"]) * math.sin(math.pi / (2 * (2 * m + 1)))


def sparse_rightmost(A0, A1, tau, AN, m, nev=12):
    n = A0.shape[0]
    vals, vecs = [], []
    for sigma in (1j * w1(m), 1j * W_DR):
        k = min(nev, AN.shape[0] - 2)
        ev, V = spla.eigs(AN, k=k, sigma=sigma, which="LM")
        vals.append(ev); vecs.append(V)
    ev = np.concatenate(vals); V = np.hstack(vecs)
    i = int(np.argmax(ev.real + 0.0 * (ev.imag < 0)))  # rightmost (either of a pair)
    s0, v0 = ev[i], V[:n, i]
    if s0.imag < 0:
        s0, v0 = np.conj(s0), np.conj(v0)
    return s0, v0, ev


def median_time(f, repeats):
    ts, out = [], None
    for _ in range(repeats):
        t0 = time.perf_counter(); out = f(); ts.append(time.perf_counter() - t0)
    return float(np.median(ts)), out


def check(dirname, m, A0, A1):
    import scipy.io
    for name, A in (("a0", A0), ("a1", A1)):
        path = os.path.join(dirname, f"chain_m{m}_{name}.mtx")
        B = scipy.io.mmread(path).tocsc()
        d = abs(A - B).max() if (A - B).nnz else 0.0
        if d > 1e-12 * max(1.0, abs(A).max()):
            sys.exit(f"{path}: differs from the peer's chain by {d:e}")
    print(f"# {dirname}: chain_m{m}_a0.mtx and _a1.mtx equal the peer's chain", file=sys.stderr)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--m", default="2,8,32,128,512,2048")
    ap.add_argument("--nodes", type=int, default=40)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--no-dense", action="store_true")
    ap.add_argument("--check", metavar="DIR")
    a = ap.parse_args()
    N, tau = a.nodes, P["tau"]
    for m in (int(x) for x in a.m.split(",")):
        A0, A1 = chain(m)
        n = A0.shape[0]
        if a.check:
            check(a.check, m, A0, A1)
        t0 = time.perf_counter()
        AN = collocation(A0, A1, tau, N)
        build = time.perf_counter() - t0
        row = dict(m=m, n=n, nodes=N, rows=AN.shape[0], nnz=AN.nnz, build_s=build)
        t_eigs, (s0, v0, ev) = median_time(lambda: sparse_rightmost(A0, A1, tau, AN, m), a.repeats)
        t_newton, (s, res, its) = median_time(lambda: newton(A0, A1, tau, s0, v0), a.repeats)
        row.update(eigs_s=t_eigs, newton_s=t_newton, total_s=t_eigs + t_newton,
                   arpack_estimate=[s0.real, s0.imag], rightmost=[s.real, s.imag],
                   residual=res, newton_iterations=its,
                   newton_correction=abs(s - s0))
        if not a.no_dense and AN.shape[0] <= 6000:
            reps = a.repeats if AN.shape[0] <= 3000 else 1
            Ad = AN.toarray()

            def dense():
                e = np.linalg.eigvals(Ad)
                e = e[np.abs(e) < 400]
                return e[np.argmax(e.real)]

            t_dense, sd = median_time(dense, reps)
            sd = np.conj(sd) if sd.imag < 0 else sd
            # the dense eigenvector is not computed: Newton from the sparse one's vector
            sdn, resd, _ = newton(A0, A1, tau, sd, v0)
            row.update(dense_eigvals_s=t_dense, dense_repeats=reps,
                       dense_rightmost=[sd.real, sd.imag],
                       dense_vs_sparse=abs(sdn - s))
        print(json.dumps(row), flush=True)


if __name__ == "__main__":
    main()
