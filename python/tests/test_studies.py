"""snaprom.plant.generate equals `snaprom plant generate` (same seeded arrays), snaprom.reduce equals
`snaprom reduce`, snaprom.compare runs the studies; progress callbacks and their exceptions."""
import numpy as np
import pytest

import snaprom
from conftest import SMALL, rel_err, run_cli


def test_generate_equals_cli(dataset):
    calls = []
    d = snaprom.plant.generate(SMALL, progress=lambda s, a, b: calls.append((s, a, b)))
    assert calls and calls[-1][1] <= calls[-1][2]
    assert d.point_ids == dataset.point_ids and d.sweeps == dataset.sweeps
    for pid in d.point_ids:
        for name in d.runs(pid):
            a, b = d.run(pid, name), dataset.run(pid, name)
            for k in ("x", "u", "y"):
                assert np.array_equal(a[k], b[k]), (pid, name, k)


def test_generate_errors_and_cancel():
    with pytest.raises(snaprom.OptionError, match="speeds"):
        snaprom.plant.generate(dict(SMALL, speeds=[-20, 30]))

    class Stop(Exception):
        pass

    def stop(stage, done, total):
        raise Stop(stage)

    with pytest.raises(Stop):
        snaprom.plant.generate(SMALL, progress=stop)


def test_reduce_equals_cli(workdir, dataset_path):
    lin = workdir / "linear.h5"
    run_cli("plant", "export-linear", dataset_path, "-o", lin)
    out = workdir / "oblique4.h5"
    run_cli("reduce", "--method", "oblique", "--order", 4, lin, "-o", out)
    cli = snaprom.load_model(str(out))
    d = snaprom.load_dataset(str(lin))
    py = snaprom.reduce(d, method="oblique", order=4)
    assert py.method == cli.method == "oblique_projection" and py.nz == 4
    # basis-invariant comparison: the frozen transfer behaviour (Markov parameters) at every point
    for j in range(len(py.point_ids)):
        a, b = py.local_model(j), cli.local_model(j)
        for k in range(6):
            ma = a["H"] @ np.linalg.matrix_power(a["F"], k) @ a["G"]
            mb = b["H"] @ np.linalg.matrix_power(b["F"], k) @ b["G"]
            assert rel_err(ma, mb) <= 1e-10
    # the dataset object is also accepted after adding the operators in Python
    g = snaprom.plant.export_linear(snaprom.load_dataset(str(dataset_path)))
    assert snaprom.reduce(g, method="oblique", order=4).nz == 4
    with pytest.raises(snaprom.FileError, match="model"):
        snaprom.reduce(str(dataset_path), method="oblique", order=4)


def test_compare_runs_the_studies(workdir, dataset):
    r = snaprom.compare(dataset, methods="iorom,bmd", orders=[2, 4], studies=["S1", "S2"], detail_order=4,
                        report=str(workdir / "report"))
    assert "S1" in r["studies_run"] and "S2" in r["studies_run"]
    curves = [c for c in r["curves"] if c["study"] == "S2"]
    assert {c["method"] for c in curves} == {"iorom", "bmd"}
    for c in curves:
        assert c["errors_percent"].shape == (2, dataset.ny)
        assert np.all(np.isfinite(c["errors_percent"]))
        assert len(c["error_floored"]) == 2 and all(len(f) == dataset.ny for f in c["error_floored"])
    assert "f·R·√M" in r["error_rule"]  # the metric is stated (issue 19)
    assert (workdir / "report" / "report.html").exists()
