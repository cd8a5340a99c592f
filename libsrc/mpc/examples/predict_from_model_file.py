#!/usr/bin/python3
"""Use a snaprom model file (docs/design.md §2.3) as the prediction model of another MPC tool.

Loads /grid/rho and /points/<id>/{F,G,L,H,D,P,zbar,ubar,ybar} with h5py, interpolates the local model
linearly at a frozen speed rho (as `snaprom mpc` does by default) and runs the prediction of
seed 003 eq. (20) step by step, with the conventions of libsrc/mpc/prediction.h:

    z_k = F z_{k-1} + G (u_{k-1} - ubar) + L (u_k - ubar)          (frozen: zbar terms cancel)
    y_k = ybar + H z_k + D (u_k - ubar) + P (u_{k+1} - ubar),       k = 0 .. N-1

starting from the previous state z_{-1} and input u_{-1}; the input after the horizon is held
(u_N = u_{N-1}). The first predicted output y_0 already depends on u_0 and u_1 (the L, P terms).

Usage:  predict_from_model_file.py MODEL.h5 CASE.json
CASE.json: {"rho": 33.0, "z_prev": [...], "u_prev": [...], "u": [[u_0], ..., [u_{N-1}]]}
Prints {"y": [[y_0], ..., [y_{N-1}]]} (absolute outputs) as JSON on stdout.
"""
import json
import sys

import h5py
import numpy as np


def load_points(path):
    with h5py.File(path, "r") as f:
        grid = np.asarray(f["grid/rho"])[:, 0]
        pts = []
        for name, g in f["points"].items():
            m = {k: np.asarray(g[k]) for k in ("F", "G", "L", "H", "D", "P", "zbar", "ubar", "ybar")}
            pts.append((int(g.attrs["index"]), m))
        pts.sort(key=lambda p: p[0])
        return grid, [m for _, m in pts]


def frozen_model(grid, pts, rho):
    """Linear interpolation between the bracketing grid points (clamped to the grid range)."""
    rho = min(max(rho, grid[0]), grid[-1])
    i = int(np.clip(np.searchsorted(grid, rho, side="right") - 1, 0, len(grid) - 2))
    t = (rho - grid[i]) / (grid[i + 1] - grid[i])
    return {k: (1 - t) * pts[i][k] + t * pts[i + 1][k] for k in pts[i]}


def predict(m, z_prev, u_prev, u):
    """y_0 .. y_{N-1} for the inputs u (N x n_u, absolute) from z_{-1}, u_{-1}."""
    N = u.shape[0]
    u_ext = np.vstack([u_prev, u, u[-1]])  # u_{-1}, u_0 .. u_{N-1}, u_N = u_{N-1}
    du = u_ext - m["ubar"]
    z = z_prev
    ys = []
    for k in range(N):
        z = m["F"] @ z + m["G"] @ du[k] + m["L"] @ du[k + 1]
        ys.append(m["ybar"] + m["H"] @ z + m["D"] @ du[k + 1] + m["P"] @ du[k + 2])
    return np.array(ys)


if __name__ == "__main__":
    grid, pts = load_points(sys.argv[1])
    case = json.load(open(sys.argv[2]))
    m = frozen_model(grid, pts, float(case["rho"]))
    y = predict(m, np.array(case["z_prev"]), np.array(case["u_prev"]), np.array(case["u"]))
    json.dump({"y": y.tolist()}, sys.stdout)
