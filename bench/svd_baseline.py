#!/usr/bin/python3
"""Python baselines for bench_svd: scikit-learn randomized_svd and numpy.linalg.svd on the same
matrix (a .npy written by bench_svd). Prints 'key value' lines: times (best of --repeat) and the
error ratios ||A - U S V^T||_2 / sigma_{k+1} (2-norm exactly via the largest eigenvalue of E^T E).

randomized_svd runs once per --normalizers entry: "QR" is the algorithm snaprom implements (HMT
Alg. 4.4, re-orthonormalisation after every product); "auto" is scikit-learn's default, which for
n_iter <= 2 means no normalisation between the power-iteration products (cheaper, less stable)."""
import argparse
import time

import numpy as np
from sklearn.utils.extmath import randomized_svd


def residual_norm(A, U, s, Vt):
    E = A - (U * s) @ Vt
    return float(np.sqrt(max(0.0, np.linalg.eigvalsh(E.T @ E)[-1])))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("npy")
    ap.add_argument("--rank", type=int, default=20)
    ap.add_argument("--oversampling", type=int, default=10)
    ap.add_argument("--power-iterations", type=int, default=2)
    ap.add_argument("--sigma-k1", type=float, required=True)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--normalizers", default="QR,auto")
    ap.add_argument("--no-numpy", action="store_true")
    a = ap.parse_args()
    A = np.load(a.npy)
    k = a.rank
    for norm in [n for n in a.normalizers.split(",") if n]:
        best = np.inf
        for r in range(a.repeat):
            t0 = time.perf_counter()
            U, s, Vt = randomized_svd(A, n_components=k, n_oversamples=a.oversampling, n_iter=a.power_iterations,
                                      power_iteration_normalizer=norm, random_state=r)
            best = min(best, time.perf_counter() - t0)
        print(f"sklearn_{norm}_time", best)
        print(f"sklearn_{norm}_error_ratio", residual_norm(A, U, s, Vt) / a.sigma_k1)
    if not a.no_numpy:
        t0 = time.perf_counter()
        U, s, Vt = np.linalg.svd(A, full_matrices=False)
        print("numpy_time", time.perf_counter() - t0)
        print("numpy_error_ratio", residual_norm(A, U[:, :k], s[:k], Vt[:k]) / a.sigma_k1)


if __name__ == "__main__":
    main()
