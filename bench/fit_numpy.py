#!/usr/bin/python3
"""Dense NumPy references of the fits bench_fit times (issue 14), on the same snapshot matrices.

bench_fit writes, per grid point j, the trimmed snapshot matrices X0_j, X1_j, U0_j, U1_j, Y0_j and
the uncompressed run factors Lc_j (impulse runs) and Lo_j (adjoint runs) as .npy files into one
folder, plus its own models' Markov parameters. This script runs the same algorithms as a NumPy user
would write them (numpy.linalg.svd / qr / pinv, dense, one call per step):

  IOROM   seed 003 eqs. (9)-(13), (21): POD of the stacked X0 (SVD), per point the regression
          [Z1; Y0] = Theta [Z0; U0; U1] with Z = Q^T X, by pinv (MATLAB's tolerance).
  BMD     Gramians: each factor wider than n_x compressed by a QR of its transpose (as the library),
          H_j = Lc_j^T Lo_j and its SVD (the HSVs). Fit (Algorithm 1): orth(Lc_j U_j[:, :n_z]) stacked,
          V = its leading n_z left singular vectors, W_j = Lo_j Q R^-T from the QR of Lo_j^T V,
          regressions on W_j^T X as for IOROM.
  aDMDc   seed 003 eqs. (4)-(8) per point: SVD of Omega = [X0; U0; U1] truncated at r~, POD of X1 at
          n_z, F = U^T X1 V S^-1 U1~^T U, G, L likewise; outputs regressed on [Z0; U0; U1].

Prints one JSON line: best-of-R seconds per phase and, per method, the largest relative difference
of the Markov parameters D, H G, H F G, H F^2 G (basis invariant) against bench_fit's models.

usage: /usr/bin/python3 bench/fit_numpy.py FOLDER --points N --order NZ --rtilde R [--repeat R]
"""
import argparse
import json
import time

import numpy as np


def load(folder, name, j):
    return np.load(f"{folder}/{name}_{j}.npy")


def pinv_matlab(a):
    """pinv with MATLAB's default tolerance max(size) * eps(sigma_1) (the library's default)."""
    s = np.linalg.svd(a, compute_uv=False)
    rcond = max(a.shape) * np.finfo(float).eps
    return np.linalg.pinv(a, rcond=rcond) if s.size else np.zeros(a.T.shape)


def regress(z0, z1, p):
    nz = z0.shape[0]
    phi = np.vstack([z0, p["U0"], p["U1"]])
    theta = np.vstack([z1, p["Y0"]]) @ pinv_matlab(phi)
    nu = p["U0"].shape[0]
    return dict(F=theta[:nz, :nz], G=theta[:nz, nz:nz + nu], H=theta[nz:, :nz], D=theta[nz:, nz:nz + nu])


def iorom(points, nz):
    x0 = np.hstack([p["X0"] for p in points])
    u, _, _ = np.linalg.svd(x0, full_matrices=False)
    q = u[:, :nz]
    return [regress(q.T @ p["X0"], q.T @ p["X1"], p) for p in points]


def compress(factor):
    if factor.shape[1] <= factor.shape[0]:
        return factor
    return np.linalg.qr(factor.T, mode="r").T


def bmd_gramians(points):
    out = []
    for p in points:
        lc, lo = compress(p["Lc"]), compress(p["Lo"])
        u, s, _ = np.linalg.svd(lc.T @ lo)
        out.append((lc, lo, u, s))
    return out


def bmd_fit(points, gramians, nz):
    blocks = []
    for lc, _, u, _ in gramians:
        b, _, _ = np.linalg.svd(lc @ u[:, :nz], full_matrices=False)
        blocks.append(b[:, :nz])
    v, _, _ = np.linalg.svd(np.hstack(blocks), full_matrices=False)
    v = v[:, :nz]
    models = []
    for p, (_, lo, _, _) in zip(points, gramians):
        q, r = np.linalg.qr(lo.T @ v)
        wt = np.linalg.solve(r, q.T) @ lo.T  # W^T = R^-1 Q^T Lo^T
        models.append(regress(wt @ p["X0"], wt @ p["X1"], p))
    return models


def admdc(points, nz, rtilde):
    models = []
    for p in points:
        nx, nu = p["X0"].shape[0], p["U0"].shape[0]
        omega = np.vstack([p["X0"], p["U0"], p["U1"]])
        u, s, vt = np.linalg.svd(omega, full_matrices=False)
        uh = np.linalg.svd(p["X1"], full_matrices=False)[0][:, :nz]
        r = min(rtilde, s.size)
        m = (uh.T @ p["X1"]) @ vt[:r].T / s[:r]
        f = m @ (u[:nx, :r].T @ uh)
        g = m @ u[nx:nx + nu, :r].T
        z0 = uh.T @ p["X0"]
        phi = np.vstack([z0, p["U0"], p["U1"]])
        theta = p["Y0"] @ pinv_matlab(phi)
        models.append(dict(F=f, G=g, H=theta[:, :nz], D=theta[:, nz:nz + nu]))
    return models


def markov(models):
    """[D, HG, HFG, HF^2G] of every point, stacked: invariant under a change of reduced basis."""
    rows = []
    for m in models:
        g, blocks = m["G"], [m["D"]]
        for _ in range(3):
            blocks.append(m["H"] @ g)
            g = m["F"] @ g
        rows.append(np.hstack(blocks))
    return np.vstack(rows)


def best(repeat, f):
    t, out = 1e30, None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = f()
        t = min(t, time.perf_counter() - t0)
    return t, out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("folder")
    ap.add_argument("--points", type=int, required=True)
    ap.add_argument("--order", type=int, required=True)
    ap.add_argument("--rtilde", type=int, required=True)
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args()
    names = ["X0", "X1", "U0", "U1", "Y0", "Lc", "Lo"]
    points = [{n: load(a.folder, n, j) for n in names} for j in range(a.points)]
    res = {"numpy": np.__version__}
    t, models = best(a.repeat, lambda: iorom(points, a.order))
    res["iorom"], res["iorom_markov_diff"] = t, None
    ref = {m: np.load(f"{a.folder}/markov_{m}.npy") for m in ("iorom", "bmd", "admdc")}

    def diff(method, models):
        mine = markov(models)
        return float(np.max(np.abs(mine - ref[method])) / np.max(np.abs(ref[method])))

    res["iorom_markov_diff"] = diff("iorom", models)
    t, g = best(a.repeat, lambda: bmd_gramians(points))
    res["bmd_gramians"] = t
    t, models = best(a.repeat, lambda: bmd_fit(points, g, a.order))
    res["bmd_fit"], res["bmd_markov_diff"] = t, diff("bmd", models)
    res["bmd_total"] = res["bmd_gramians"] + res["bmd_fit"]
    t, models = best(a.repeat, lambda: admdc(points, a.order, a.rtilde))
    res["admdc"], res["admdc_markov_diff"] = t, diff("admdc", models)
    print(json.dumps(res))


if __name__ == "__main__":
    main()
