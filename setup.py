# SPDX-License-Identifier: Apache-2.0
"""Builds epclutch._core with CMake for `pip install .` (the metadata is in pyproject.toml).

The module is the CMake target epclutch_python, built for the interpreter that runs pip
(-DPython_EXECUTABLE=sys.executable) in build/pip, or in EPCLUTCH_BUILD_DIR when set (an existing
build tree, e.g. build/release: only what changed is rebuilt). Offline and without build
isolation: pip install --no-build-isolation --no-index .
"""
import os
import pathlib
import shutil
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = pathlib.Path(__file__).resolve().parent


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        build = pathlib.Path(os.environ.get("EPCLUTCH_BUILD_DIR") or ROOT / "build" / "pip").resolve()
        if not (build / "CMakeCache.txt").exists():
            generator = ["-G", "Ninja"] if shutil.which("ninja") else []
            subprocess.run(["cmake", "-S", str(ROOT), "-B", str(build), *generator, "-DCMAKE_BUILD_TYPE=Release",
                            f"-DPython_EXECUTABLE={sys.executable}", "-DEPCLUTCH_BUILD_TESTS=OFF", "-DEPCLUTCH_BUILD_BENCH=OFF"],
                           check=True)
        jobs = str(os.cpu_count() or 2)
        subprocess.run(["cmake", "--build", str(build), "--target", "epclutch_python", "-j", jobs], check=True)
        built = sorted((build / "python" / "epclutch").glob("_core*.so"))
        if not built:
            raise RuntimeError(f"CMake built no epclutch/_core module in {build / 'python' / 'epclutch'}")
        target = pathlib.Path(self.get_ext_fullpath(ext.name))
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(built[-1], target)


setup(ext_modules=[Extension("epclutch._core", sources=[])], cmdclass={"build_ext": CMakeBuild})
