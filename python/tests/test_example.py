"""examples/fit_and_plot.py runs end to end (generates a small set, fits, simulates, plots)."""
import os
import subprocess
import sys

from conftest import cli_path  # noqa: F401  (same environment as the other tests)


def test_example_writes_the_png(workdir, dataset_path):
    src = os.environ["SNAPROM_SOURCE_DIR"]
    png = workdir / "fit.png"
    r = subprocess.run([sys.executable, os.path.join(src, "examples", "fit_and_plot.py"), str(dataset_path),
                        "-o", str(png)], capture_output=True, text=True, env=dict(os.environ, MPLBACKEND="Agg"))
    assert r.returncode == 0, r.stderr
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10000
    errors = [float(line.split("error")[1].split("%")[0]) for line in r.stdout.splitlines() if "error" in line]
    assert len(errors) == 3 and all(e < 100 for e in errors), r.stdout


def test_example_generates_its_own_data(workdir):
    src = os.environ["SNAPROM_SOURCE_DIR"]
    png = workdir / "own.png"
    r = subprocess.run([sys.executable, os.path.join(src, "examples", "fit_and_plot.py"), "-o", str(png),
                        "--order", "4"], capture_output=True, text=True, env=dict(os.environ, MPLBACKEND="Agg"))
    assert r.returncode == 0, r.stderr
    assert png.exists()
