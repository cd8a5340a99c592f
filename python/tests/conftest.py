"""Shared fixtures: a small dataset of the built-in typical-section plant (generated once per test
file by the CLI, so that Python and the CLI read the very same file) and a CLI runner."""
import json
import os
import subprocess

import numpy as np
import pytest

import snaprom

# Small but complete: 3 speeds, every run type the fits need (training, impulse, adjoint,
# initial-state runs for BMD's Gramians), validation runs and speed-ramp sweeps.
SMALL = {
    "plant": "typical_section",
    "typical_section": {"semi_chord": 0.15, "panels": 8, "wake_panels": 60, "omega_theta": 200.0,
                        "density": 1.225, "dt": 0.006, "cfl_one": False, "far_last": True},
    "speeds": [30, 40, 50],
    "s1_speeds": [40],
    "samples": 300,
    "gramian_samples": 120,
    "sweep_start": 30, "sweep_end": 50, "sweep_duration": 1.0,
    "seed": 3,
}


def cli_path():
    p = os.environ.get("SNAPROM_CLI", "")
    return p if p and os.path.exists(p) else ""


def run_cli(*args, check=True):
    exe = cli_path()
    if not exe:
        pytest.skip("snaprom CLI not built (SNAPROM_CLI unset)")
    r = subprocess.run([exe, "--quiet", *map(str, args)], capture_output=True, text=True)
    if check and r.returncode != 0:
        raise AssertionError(f"snaprom {' '.join(map(str, args))} exited {r.returncode}:\n{r.stderr}")
    return r


@pytest.fixture(scope="module")
def workdir(tmp_path_factory):
    return tmp_path_factory.mktemp("snaprom")


@pytest.fixture(scope="module")
def dataset_path(workdir):
    cfg = workdir / "small.json"
    cfg.write_text(json.dumps(SMALL))
    path = workdir / "small.h5"
    run_cli("--config", cfg, "plant", "generate", "-o", path)
    return path


@pytest.fixture(scope="module")
def dataset(dataset_path):
    return snaprom.load_dataset(str(dataset_path))


def read_prediction(path):
    h5py = pytest.importorskip("h5py")
    with h5py.File(path, "r") as f:
        return np.array(f["y"])


def rel_err(a, b):
    """max |a - b| / max |b| (the scale of the reference)."""
    a, b = np.asarray(a), np.asarray(b)
    assert a.shape == b.shape, f"shapes {a.shape} vs {b.shape}"
    return float(np.max(np.abs(a - b)) / max(np.max(np.abs(b)), 1e-300))
