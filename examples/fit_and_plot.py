#!/usr/bin/env python3
"""Fit LPV reduced models with snaprom from Python, predict a speed-ramp manoeuvre and plot it.

    PYTHONPATH=build/python /usr/bin/python3 examples/fit_and_plot.py [DATASET.h5] [-o fit.png]

Without DATASET it generates a small data set of the built-in 2-D typical section (3 speeds, a few
seconds). It fits BMD, IOROM and aDMDc at n_z = --order, simulates the dataset's sweep 'ramp_sine'
(seed 003 eq. (20); aDMDc as a bank), prints the relative output error and writes a PNG.
"""
import argparse

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import snaprom  # noqa: E402

SMALL_TYPICAL_SECTION = {
    "plant": "typical_section",
    "typical_section": {"semi_chord": 0.15, "panels": 8, "wake_panels": 60, "omega_theta": 200.0,
                        "density": 1.225, "dt": 0.006, "cfl_one": False, "far_last": True},
    "speeds": [30, 40, 50], "s1_speeds": [40], "samples": 300, "gramian_samples": 120,
    "sweep_start": 30, "sweep_end": 50, "sweep_duration": 1.0, "seed": 3,
}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dataset", nargs="?", help="dataset file (default: generate a small one)")
    ap.add_argument("-o", "--output", default="fit_and_plot.png", help="PNG file")
    ap.add_argument("--order", type=int, default=6, help="reduced order n_z")
    ap.add_argument("--sweep", default="ramp_sine", help="sweep to predict")
    args = ap.parse_args()

    ds = snaprom.load_dataset(args.dataset) if args.dataset else snaprom.plant.generate(SMALL_TYPICAL_SECTION)
    print(ds)
    sweep = ds.sweep(args.sweep)
    rho, u, y = sweep["rho"], sweep["u"], sweep["y"]
    t = np.arange(len(u)) * ds.dt
    out = ds.outputs[0] if ds.outputs else "y0"

    fig, (ax_rho, ax_y) = plt.subplots(2, 1, figsize=(8, 6), sharex=True, height_ratios=[1, 3])
    ax_rho.plot(t, rho[:, 0], "k")
    ax_rho.set_ylabel(ds.parameter_names[0])
    ax_y.plot(t, y[:, 0], "k", lw=2.5, label="plant")
    for method in ("bmd", "iorom", "admdc"):
        model = snaprom.fit(ds, method=method, order=args.order)
        x0 = None if model.is_bank else sweep["x"][0]
        yhat = model.simulate(rho, u, x0=x0)
        err = 100 * np.linalg.norm(y[:, 0] - yhat[:, 0]) / np.linalg.norm(y[:, 0] - y[0, 0])
        print(f"{method:6s} n_z = {model.order:2d}: error {err:6.2f} % on {out}")
        ax_y.plot(t, yhat[:, 0], label=f"{method} (n_z = {model.order}, {err:.1f} %)")
    ax_y.set_xlabel("t [s]")
    ax_y.set_ylabel(out)
    ax_y.legend()
    fig.tight_layout()
    fig.savefig(args.output, dpi=100)
    print(f"wrote {args.output}")


if __name__ == "__main__":
    main()
