"""Datasets from NumPy arrays: the same data give the same file content and the same fits as the
CLI-generated file; bad arrays raise InputError with the library's message."""
import numpy as np
import pytest

import snaprom
from conftest import rel_err


def arrays_of(ds):
    runs, trims = [], []
    for pid in ds.point_ids:
        runs.append([ds.run(pid, name) for name in ds.runs(pid)])
        trims.append(ds.trim(pid))
    sweeps = [ds.sweep(n) for n in ds.sweeps]
    return runs, trims, sweeps


def test_from_arrays_round_trip(workdir, dataset):
    runs, trims, sweeps = arrays_of(dataset)
    d = snaprom.Dataset.from_arrays(dataset.grid[:, 0], runs, dataset.dt, trims=trims,
                                    parameter_names=dataset.parameter_names, inputs=dataset.inputs,
                                    outputs=dataset.outputs, attributes=dataset.attributes, sweeps=sweeps,
                                    ids=dataset.point_ids)
    assert (d.nx, d.nu, d.ny, d.point_ids, d.sweeps) == (dataset.nx, dataset.nu, dataset.ny,
                                                           dataset.point_ids, dataset.sweeps)
    path = workdir / "from_arrays.h5"
    d.save(str(path))
    back = snaprom.load_dataset(str(path))
    for pid in dataset.point_ids:
        assert back.runs(pid) == dataset.runs(pid)
        for name in dataset.runs(pid):
            a, b = back.run(pid, name), dataset.run(pid, name)
            for k in ("x", "u", "y"):
                assert np.array_equal(a[k], b[k]), (pid, name, k)
            assert a["role"] == b["role"]
    # runs are time-major (T+1, n), C-ordered
    r = dataset.run(0, "train")
    assert r["u"].shape[1] == dataset.nu and r["u"].flags["C_CONTIGUOUS"]
    # the same fit from both
    sw = dataset.sweep("ramp_sine")
    y1 = snaprom.fit(back, method="iorom", order=5).simulate(sw["rho"], sw["u"])
    y2 = snaprom.fit(dataset, method="iorom", order=5).simulate(sw["rho"], sw["u"])
    assert rel_err(y1, y2) == 0.0


def test_from_arrays_minimal_and_errors():
    rng = np.random.default_rng(1)
    T, nx, nu, ny = 60, 4, 1, 2
    A = np.diag([0.9, 0.8, 0.7, 0.5])
    B = rng.standard_normal((nx, nu))
    C = rng.standard_normal((ny, nx))

    def run(scale):
        u = rng.standard_normal((T, nu))
        x = np.zeros((T, nx))
        for k in range(T - 1):
            x[k + 1] = scale * A @ x[k] + B @ u[k]
        return {"x": x, "u": u, "y": x @ C.T}

    zero = {"snapshot.state_trim": "zero", "snapshot.input_trim": "zero", "snapshot.output_trim": "zero"}
    d = snaprom.Dataset.from_arrays([1.0, 2.0], [[run(1.0)], [run(0.9)]], 0.01, attributes=zero)
    m = snaprom.fit(d, method="iorom", order=4, algebraic=False)
    # an exactly linear system of order 4 is identified exactly by IOROM at full order
    assert m.diagnostics["regression_residual"][0] < 1e-10
    with pytest.raises(snaprom.InputError) as e:
        snaprom.Dataset.from_arrays([1.0, 2.0], [[run(1.0)]], 0.01)
    assert "runs has 1 entries" in str(e.value)
    bad = run(1.0)
    bad["y"] = bad["y"][:-1]
    with pytest.raises(snaprom.InputError) as e:
        snaprom.Dataset.from_arrays([1.0], [[bad]], 0.01)
    assert "from_arrays" in str(e.value) and "run0" in str(e.value)
    with pytest.raises(snaprom.InputError):
        snaprom.Dataset.from_arrays([2.0, 1.0], [[run(1.0)], [run(1.0)]], 0.01)  # unsorted grid
    nan = run(1.0)
    nan["u"][3, 0] = np.nan
    with pytest.raises(snaprom.InputError):
        snaprom.Dataset.from_arrays([1.0], [[nan]], 0.01)
