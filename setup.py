# SPDX-License-Identifier: Apache-2.0
"""Builds epclutch._core with CMake for `pip install .` (the metadata is in pyproject.toml).

The module is the CMake target epclutch_python, built for the interpreter that runs pip
(-DPython_EXECUTABLE=sys.executable), with the command-line program (epclutch_cli, as
epclutch/bin/epclutch behind the `epclutch` entry point) and the scenarios (epclutch/scenarios)
beside it, in build/pip, or in EPCLUTCH_BUILD_DIR when set (an existing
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
        subprocess.run(["cmake", "--build", str(build), "--target", "epclutch_python", "epclutch_cli", "-j", jobs], check=True)
        built = sorted((build / "python" / "epclutch").glob("_core*.so"))
        if not built:
            raise RuntimeError(f"CMake built no epclutch/_core module in {build / 'python' / 'epclutch'}")
        target = pathlib.Path(self.get_ext_fullpath(ext.name))
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(built[-1], target)
        # the command-line program and the scenarios, found by name from any folder (epclutch/__main__.py)
        cli = build / "bin" / "epclutch"
        if not cli.is_file():
            raise RuntimeError(f"CMake built no command-line program {cli}")
        (target.parent / "bin").mkdir(exist_ok=True)
        shutil.copy2(cli, target.parent / "bin" / "epclutch")
        shutil.rmtree(target.parent / "scenarios", ignore_errors=True)
        shutil.copytree(ROOT / "scenarios", target.parent / "scenarios")


setup(ext_modules=[Extension("epclutch._core", sources=[])], cmdclass={"build_ext": CMakeBuild})
