"""Builds the compiled part of the `snaprom` package (target snaprom_python) with the project's
CMake build, for the interpreter running pip. Metadata lives in pyproject.toml.

    /usr/bin/python3 -m pip install --no-build-isolation .      (offline: the Debian packages suffice)

SNAPROM_PIP_BUILD_DIR (default build/pip) is the CMake build folder; CMAKE_ARGS is passed on.
"""
import os
import shlex
import subprocess
import sys
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

HERE = Path(__file__).resolve().parent


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        build = Path(os.environ.get("SNAPROM_PIP_BUILD_DIR", HERE / "build" / "pip")).resolve()
        jobs = os.environ.get("SNAPROM_JOBS", str(os.cpu_count() or 1))
        cfg = ["cmake", "-S", str(HERE), "-B", str(build), "-DCMAKE_BUILD_TYPE=Release",
               "-DSNAPROM_BUILD_PYTHON=ON", "-DSNAPROM_BUILD_TESTS=OFF", "-DSNAPROM_BUILD_BENCH=OFF",
               "-DSNAPROM_BUILD_TOOLS=OFF", f"-DPython_EXECUTABLE={sys.executable}"]
        cfg += shlex.split(os.environ.get("CMAKE_ARGS", ""))
        subprocess.run(cfg, check=True)
        subprocess.run(["cmake", "--build", str(build), "--target", "snaprom_python", "-j", jobs], check=True)
        built = next((build / "python" / "snaprom").glob("_snaprom*.so"))
        dest = Path(self.get_ext_fullpath(ext.name))
        dest.parent.mkdir(parents=True, exist_ok=True)
        self.copy_file(str(built), str(dest))


setup(ext_modules=[Extension("snaprom._snaprom", sources=[])], cmdclass={"build_ext": CMakeBuild})
