#!/usr/bin/python3
"""The FlexWing BMD sweep as a NumPy user writes it (issue 14), timed against one snaprom CLI call.

Pipeline (the seed authors' route, which `snaprom fit --method bmd --orders 1:30` takes on the
FlexWing data set, whose runs hold no impulse or adjoint responses):
  1. read every point's training run from the snaprom data set (h5py) and form the snapshot pairs
     with the authors' conventions (seed 003 eq. 3; the data set's attributes): state trim = mean of
     X0, output trim = first sample, output lag 1;
  2. per point, the identified IOROM of order r_g = 40: POD of X0 (numpy.linalg.svd), regression
     [Z1; Y0] = Theta [Z0; U0; U1] by pinv (MATLAB's tolerance), discrete Gramians of (F, G, H) by
     scipy.linalg.solve_discrete_lyapunov, factors from their eigendecompositions (eigenvalues above
     1e-13 lambda_max), lifted by the POD basis;
  3. BMD (seed 003 Algorithm 1) for every n_z of the sweep: SVD of H_j = Lc_j^T Lo_j once per point,
     orth(Lc_j U_j[:, :n_z]) stacked, V, W_j = Lo_j Q R^-T, regressions on W_j^T X.

usage: /usr/bin/python3 bench/flexwing_numpy.py DATASET.h5 --snaprom BIN [--orders 30] [--repeat 3]
       [--compare-order 14]
Runs the CLI (`BIN fit --method bmd --orders 1:N DATASET -o TMP --quiet`) and the pipeline
alternately, prints best-of-R wall times and their ratio, and the largest relative difference of
the Markov parameters D, HG, HFG, HF^2G (basis invariant) at --compare-order between the two models.
"""
import argparse
import os
import subprocess
import tempfile
import time

import h5py
import numpy as np
import scipy.linalg

from fit_numpy import markov  # [D, HG, HFG, HF²G] per point, the same comparison as bench_fit

EPS = np.finfo(float).eps


def pinv_matlab(a):
    return np.linalg.pinv(a, rcond=max(a.shape) * EPS)


def snapshots(path):
    points = []
    with h5py.File(path, "r") as f:
        for pid in sorted(f["points"].keys()):
            run = f["points"][pid]["runs"]["train"]
            x, u, y = run["x"][()].T, run["u"][()].T, run["y"][()].T  # n x T
            xbar = x[:, :-1].mean(axis=1, keepdims=True)
            ybar = y[:, :1]
            points.append(dict(X0=x[:, :-1] - xbar, X1=x[:, 1:] - xbar, U0=u[:, :-1], U1=u[:, 1:],
                               Y0=y[:, 1:] - ybar))
    return points


def regress(z0, z1, p):
    nz, nu = z0.shape[0], p["U0"].shape[0]
    theta = np.vstack([z1, p["Y0"]]) @ pinv_matlab(np.vstack([z0, p["U0"], p["U1"]]))
    return dict(F=theta[:nz, :nz], G=theta[:nz, nz:nz + nu], H=theta[nz:, :nz], D=theta[nz:, nz:nz + nu])


def psd_factor(x):
    lam, vec = np.linalg.eigh(0.5 * (x + x.T))
    keep = lam > 1e-13 * lam[-1]
    return vec[:, keep][:, ::-1] * np.sqrt(lam[keep][::-1])


def identified_gramians(p, rg=40):
    q = np.linalg.svd(p["X0"], full_matrices=False)[0][:, :rg]
    m = regress(q.T @ p["X0"], q.T @ p["X1"], p)
    wc = scipy.linalg.solve_discrete_lyapunov(m["F"], m["G"] @ m["G"].T)
    wo = scipy.linalg.solve_discrete_lyapunov(m["F"].T, m["H"].T @ m["H"])
    return q @ psd_factor(wc), q @ psd_factor(wo)


def bmd_sweep(points, orders):
    factors = [identified_gramians(p) for p in points]
    hankel = [np.linalg.svd(lc.T @ lo)[0] for lc, lo in factors]
    sweep = {}
    for nz in orders:
        blocks = [np.linalg.svd(lc @ u[:, :nz], full_matrices=False)[0][:, :nz]
                  for (lc, _), u in zip(factors, hankel)]
        v = np.linalg.svd(np.hstack(blocks), full_matrices=False)[0][:, :nz]
        models = []
        for p, (_, lo) in zip(points, factors):
            q, r = np.linalg.qr(lo.T @ v)
            wt = np.linalg.solve(r, q.T) @ lo.T
            models.append(regress(wt @ p["X0"], wt @ p["X1"], p))
        sweep[nz] = models
    return sweep


def markov_of_model_file(path):
    models = []
    with h5py.File(path, "r") as f:
        for pid in sorted(f["points"].keys()):
            g = f["points"][pid]
            models.append({k: np.atleast_2d(g[k][()]) for k in ("F", "G", "H", "D")})
    return markov(models)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("dataset")
    ap.add_argument("--snaprom", required=True)
    ap.add_argument("--orders", type=int, default=30)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--compare-order", type=int, default=14)
    a = ap.parse_args()
    orders = list(range(1, a.orders + 1))
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "bmd.h5")
        cmd = [a.snaprom, "fit", "--method", "bmd", "--orders", f"1:{a.orders}", a.dataset, "-o", out, "--quiet"]
        t_cli, t_np, sweep = 1e30, 1e30, None
        for _ in range(a.repeat):
            t0 = time.perf_counter()
            subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
            t_cli = min(t_cli, time.perf_counter() - t0)
            t0 = time.perf_counter()
            sweep = bmd_sweep(snapshots(a.dataset), orders)
            t_np = min(t_np, time.perf_counter() - t0)
        ours = markov_of_model_file(os.path.join(tmp, f"bmd_nz{a.compare_order}.h5"))
        theirs = markov(sweep[a.compare_order])
        diff = float(np.max(np.abs(ours - theirs)) / np.max(np.abs(ours)))
    print(f"FlexWing BMD sweep n_z = 1..{a.orders} (identified Gramians, r_g = 40), best of {a.repeat}:")
    print(f"  snaprom CLI (one call, incl. reading and writing) {t_cli:8.3f} s")
    print(f"  NumPy/SciPy pipeline (incl. reading)              {t_np:8.3f} s   = {t_np / t_cli:.2f} x the CLI")
    print(f"  Markov parameters at n_z = {a.compare_order}: largest relative difference {diff:.1e}")


if __name__ == "__main__":
    main()
