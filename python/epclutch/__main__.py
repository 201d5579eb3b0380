# SPDX-License-Identifier: Apache-2.0
"""The ``epclutch`` command of the installed package: the same command-line program as the build's
``build/release/bin/epclutch``, shipped in the package (``epclutch/bin/epclutch``) with the
scenarios (``epclutch/scenarios``), which it finds by name from any folder
(``epclutch simulate thesis-ch6-observer-dual-mode --out run``).

``python3 -m epclutch ARGS`` is the same; ``python3 -m epclutch --version`` prints the version.
"""
from __future__ import annotations

import os
import pathlib
import sys
from typing import Optional, Sequence

PACKAGE = pathlib.Path(__file__).resolve().parent


def program() -> Optional[pathlib.Path]:
    """The command-line program: the package's own, else EPCLUTCH_CLI (a build tree's); None if neither."""
    own = PACKAGE / "bin" / "epclutch"
    if own.is_file() and os.access(own, os.X_OK):
        return own
    env = os.environ.get("EPCLUTCH_CLI")
    if env and pathlib.Path(env).is_file():
        return pathlib.Path(env)
    return None


def scenarios_path() -> str:
    """EPCLUTCH_SCENARIOS_PATH with the package's scenarios first (what the program searches by name)."""
    own = PACKAGE / "scenarios"
    rest = os.environ.get("EPCLUTCH_SCENARIOS_PATH", "")
    if not own.is_dir():
        return rest
    return str(own) + (":" + rest if rest else "")


def main(argv: Optional[Sequence[str]] = None) -> int:
    args = list(sys.argv[1:] if argv is None else argv)
    exe = program()
    if args == ["--version"] and exe is None:
        from importlib import metadata

        try:
            print(f"epclutch {metadata.version('epclutch')}")
        except metadata.PackageNotFoundError:
            print("epclutch (not installed: run from a build tree)")
        return 0
    if exe is None:
        print("epclutch: the command-line program is not in this package (a build tree's Python module): "
              "run build/release/bin/epclutch, or set EPCLUTCH_CLI to it", file=sys.stderr)
        return 2
    os.environ["EPCLUTCH_SCENARIOS_PATH"] = scenarios_path()
    sys.stdout.flush()
    sys.stderr.flush()
    os.execv(str(exe), [str(exe), *args])
    return 0  # not reached


if __name__ == "__main__":
    sys.exit(main())
