#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""Every source file of the repository carries the SPDX line of its license (LICENSE: Apache-2.0).

tools/spdx.py [--fix] [ROOT]: lists the tracked C++, Python, shell and CMake files without
`SPDX-License-Identifier: Apache-2.0` in their first three lines and exits 1 if there are any;
with --fix adds the line (after a #! line) and exits 0; outside a git checkout exits 77 (skipped). Scenario, data and documentation files
are not source files and carry none; nor do the files a command writes (GENERATED).
"""
import os
import subprocess
import sys

TAG = "SPDX-License-Identifier: Apache-2.0"
# written by a program of the project, not by hand: its output carries no license of ours (a
# user's ecu-config header is the user's); the test ecu.config.current keeps this one current
GENERATED = {"ecu/ecu_params.hpp"}


def comment(path: str) -> str | None:
    name = os.path.basename(path)
    if path.endswith((".cpp", ".hpp", ".h", ".cc")):
        return "// " + TAG
    if path.endswith((".py", ".sh", ".cmake", ".cmake.in")) or name == "CMakeLists.txt" or path == ".ci/run":
        return "# " + TAG
    return None


def main(argv: list[str]) -> int:
    fix = "--fix" in argv
    args = [a for a in argv if a != "--fix"]
    root = args[0] if args else os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    listed = subprocess.run(["git", "-C", root, "ls-files"], capture_output=True, text=True)
    if listed.returncode != 0:
        print(f"skipped: {root} is not a git checkout (the tracked files are the ones checked)")
        return 77
    files = listed.stdout.split("\n")
    missing = []
    for rel in files:
        line = comment(rel) if rel and rel not in GENERATED else None
        path = os.path.join(root, rel)
        if line is None or not os.path.isfile(path):
            continue
        with open(path, encoding="utf-8") as f:
            text = f.read()
        if TAG in "\n".join(text.split("\n")[:3]):
            continue
        missing.append(rel)
        if fix:
            lines = text.split("\n")
            at = 1 if lines and lines[0].startswith("#!") else 0
            lines.insert(at, line)
            with open(path, "w", encoding="utf-8") as f:
                f.write("\n".join(lines))
    for rel in missing:
        print(f"{rel}: {'added' if fix else 'no'} {TAG}")
    return 0 if fix or not missing else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
