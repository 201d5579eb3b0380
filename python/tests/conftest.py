# SPDX-License-Identifier: Apache-2.0
"""Shared fixtures: the source tree, the CLI, and a short Appendix A log."""
import os
import pathlib
import subprocess

import pytest

SRC = pathlib.Path(os.environ.get("EPCLUTCH_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
CLI = os.environ.get("EPCLUTCH_CLI", str(SRC / "build" / "release" / "bin" / "epclutch"))


def cli(*args, check=True):
    r = subprocess.run([CLI, *map(str, args)], capture_output=True, text=True)
    if check and r.returncode != 0:
        raise AssertionError(f"epclutch {' '.join(map(str, args))} exited {r.returncode}: {r.stderr}")
    return r


@pytest.fixture(scope="session")
def src():
    return SRC


@pytest.fixture(scope="session")
def appendix_a_log(tmp_path_factory):
    d = tmp_path_factory.mktemp("alog") / "log"
    cli("simulate", SRC / "scenarios/thesis-appendix-a-log.toml", "--set", "reference.repeat=4", "--out", d, "--quiet")
    return d / "trace.csv"
