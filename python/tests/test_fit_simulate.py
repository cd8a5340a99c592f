"""Python fit + simulate against the CLI (`snaprom fit` + `snaprom simulate` on the same file), model
file round trips, and errors (library messages, exception classes)."""
import numpy as np
import pytest

import snaprom
from conftest import read_prediction, rel_err, run_cli

# Same C++ code on the same data in the same order: the two paths differ only by the model file's
# HDF5 round trip (exact for float64) and by OpenMP/BLAS scheduling. 1e-10 relative is the issue's
# bound; the observed differences are round-off (or zero).
TOL = 1e-10
ORDER = 6


def cli_fit_simulate(workdir, dataset_path, method, run, extra=()):
    model = workdir / f"cli_{method}.h5"
    pred = workdir / f"cli_{method}_{run.replace('/', '_')}.h5"
    if not model.exists():  # one CLI fit per method for both runs
        run_cli("fit", "--method", method, "--order", ORDER, *extra, dataset_path, "-o", model)
    run_cli("simulate", model, "--input", dataset_path, "--run", run, "-o", pred)
    return model, read_prediction(pred)


def run_arrays(dataset, run):
    if run.startswith("sweeps/"):
        r = dataset.sweep(run.split("/", 1)[1])
        return r["rho"], r
    _, pid, _, name = run.split("/")
    r = dataset.run(pid, name)
    j = dataset.point_ids.index(pid)
    return float(dataset.grid[j, 0]), r


@pytest.mark.parametrize("method", ["bmd", "iorom", "admdc", "dmdc"])
@pytest.mark.parametrize("run", ["sweeps/ramp_sine", "points/P001/runs/validation_sine"])
def test_python_equals_cli(workdir, dataset_path, dataset, method, run):
    cli_model, y_cli = cli_fit_simulate(workdir, dataset_path, method, run)
    model = snaprom.fit(dataset, method=method, order=ORDER)
    assert model.method == method and model.order == ORDER
    assert model.is_bank == (method in ("admdc", "dmdc"))
    rho, r = run_arrays(dataset, run)
    # `snaprom simulate` starts LPV models from the run's x_0 (z_0 = W^T (x_0 - xbar)) and banks from
    # their trims.
    x0 = None if model.is_bank else r["x"][0]
    y = model.simulate(rho, r["u"], x0=x0)
    assert y.shape == y_cli.shape == (r["u"].shape[0], dataset.ny)
    assert rel_err(y, y_cli) <= TOL
    # the CLI's model file simulated from Python
    y_file = snaprom.load_model(str(cli_model)).simulate(rho, r["u"], x0=x0)
    assert rel_err(y_file, y_cli) <= TOL
    # and the prediction is a real one (not the trim): it tracks the recorded outputs
    assert np.linalg.norm(y - r["y"]) < np.linalg.norm(r["y"] - r["y"].mean(axis=0))


def test_sweep_form_equals_cli_orders(workdir, dataset_path, dataset):
    out = workdir / "sweep.h5"
    run_cli("fit", "--method", "iorom", "--orders", "2,4", dataset_path, "-o", out)
    models = snaprom.fit(dataset, method="iorom", orders=[4, 2])
    assert [m.order for m in models] == [2, 4]
    sw = dataset.sweep("ramp_chirp")
    for m in models:
        cli = snaprom.load_model(str(workdir / f"sweep_nz{m.order}.h5"))
        assert rel_err(m.simulate(sw["rho"], sw["u"]), cli.simulate(sw["rho"], sw["u"])) <= TOL
    assert [m.order for m in snaprom.fit(dataset, method="bmd", orders="2:2:6")] == [2, 4, 6]  # MATLAB A:STEP:B


@pytest.mark.parametrize("method", ["bmd", "admdc"])
def test_save_load_round_trip_is_exact(workdir, dataset, method):
    model = snaprom.fit(dataset, method=method, order=4)
    path = workdir / f"rt_{method}.h5"
    model.save(str(path))
    back = snaprom.load_model(str(path))
    assert back.file == str(path) and back.is_bank == model.is_bank
    for j in range(len(model.point_ids)):
        a, b = model.local_model(j), back.local_model(j)
        for k in ("F", "G", "L", "H", "D", "P", "zbar", "ubar", "ybar"):
            assert np.array_equal(a[k], b[k]), k
    sw = dataset.sweep("ramp_prbs")
    assert np.array_equal(model.simulate(sw["rho"], sw["u"]), back.simulate(sw["rho"], sw["u"]))
    if not model.is_bank:
        assert np.array_equal(model.V, back.V)
        lifted = back.simulate(sw["rho"], sw["u"], lift_states=True, full=True)
        assert lifted["x"].shape == (sw["u"].shape[0], dataset.nx)


def test_options_reach_the_library(dataset):
    a = snaprom.fit(dataset, method="admdc", order=4, truncation_rule="fixed", truncation=8)
    assert set(a.diagnostics["truncation_rank"]) == {8}
    b = snaprom.fit(dataset, method="admdc", order=4)  # order_plus_offset: 4 + 10
    assert set(b.diagnostics["truncation_rank"]) == {14}
    n = snaprom.fit(dataset, method="bmd", order=4, algebraic=False)
    assert not n.algebraic and "L" not in n.local_model(0)
    c = snaprom.fit(dataset, method="bmd", order=4, interpolation="monotone_cubic", out_of_grid="clamp")
    assert (c.interpolation, c.out_of_grid) == ("monotone_cubic", "clamp")
    assert "BMD" in c.summary() or "bmd" in c.summary()
    d = c.diagnostics
    assert len(d["spectral_radius"]) == 3 and len(d["points"]) == 3 and "max_relative_jump" in d


def test_progress_callback_and_its_exception(dataset):
    calls = []
    snaprom.fit(dataset, method="iorom", order=3, progress=lambda s, d, t: calls.append((s, d, t)))
    assert calls[0] == ("fit iorom", 0, 2) and calls[-1] == ("fit iorom", 2, 2)

    class Stop(Exception):
        pass

    def stop(stage, done, total):
        if done == 1:
            raise Stop(stage)

    with pytest.raises(Stop):
        snaprom.fit(dataset, method="iorom", order=3, progress=stop)


def test_errors_carry_the_library_messages(workdir, dataset):
    assert issubclass(snaprom.InputError, ValueError) and issubclass(snaprom.InputError, snaprom.Error)
    assert issubclass(snaprom.FileError, snaprom.InputError)
    assert issubclass(snaprom.NumericalError, ArithmeticError)
    missing = workdir / "missing.h5"
    with pytest.raises(snaprom.FileError) as e:
        snaprom.load_model(str(missing))
    assert e.value.file == str(missing)
    # the CLI reports the same library message (exit code 2)
    r = run_cli("simulate", missing, "--input", missing, "--run", "sweeps/x", check=False)
    assert r.returncode == 2 and str(e.value) in r.stderr
    with pytest.raises(snaprom.FileError):
        snaprom.load_dataset(str(missing))

    model = snaprom.fit(dataset, method="bmd", order=3)
    T = 20
    with pytest.raises(snaprom.InputError) as e:
        model.simulate(np.full(T, 40.0), np.zeros((T, dataset.nu + 1)))
    assert str(e.value) == f"simulate: input has {dataset.nu + 1} channels, the model has n_u = {dataset.nu}"
    with pytest.raises(snaprom.InputError) as e:
        model.simulate(np.full(T - 1, 40.0), np.zeros((T, dataset.nu)))
    assert str(e.value) == f"simulate: parameter trajectory is 1 × {T - 1}, expected n_rho × (T+1) = 1 × {T}"
    with pytest.raises(snaprom.InputError) as e:
        model.simulate(np.full(T, 80.0), np.zeros((T, dataset.nu)))  # out of grid, policy error
    assert "80" in str(e.value)
    with pytest.raises(snaprom.InputError) as e:
        model.simulate(40.0, np.zeros((T, dataset.nu)), x0=np.zeros(dataset.nx + 2))
    assert str(e.value) == f"initial state: x_0 has {dataset.nx + 2} entries, the model has n_x = {dataset.nx}"
    with pytest.raises(snaprom.OptionError) as e:
        snaprom.fit(dataset, method="iorom", order=0)
    assert str(e.value).startswith("order = 0:")
    with pytest.raises(snaprom.InputError):
        snaprom.fit(dataset, method="admdc", order=4, truncation_rule="nonsense")
    with pytest.raises(snaprom.InputError):
        snaprom.fit(dataset, method="iorom", order=10 ** 6)
