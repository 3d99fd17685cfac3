#!/usr/bin/env python3
"""The shared libraries an executable is linked against (its ELF NEEDED entries, read with
readelf), checked against the libraries it must not need.

Usage: check_linked.py EXECUTABLE=FORBIDDEN[,FORBIDDEN...] ...
  FORBIDDEN is the start of a library's file name ("libompl" matches libompl.so.16).
Exit 0 when no executable needs a forbidden library, 1 with one line per finding otherwise,
2 when an executable cannot be read.
"""

import pathlib
import subprocess
import sys


def needed(executable: str):
    out = subprocess.run(["readelf", "--dynamic", "--wide", executable], capture_output=True,
                         text=True, check=True).stdout
    names = []
    for line in out.splitlines():
        if "(NEEDED)" in line and "[" in line:
            names.append(line[line.index("[") + 1:line.rindex("]")])
    return names


def main():
    if len(sys.argv) < 2:
        print(__doc__, file=sys.stderr)
        return 2
    findings = 0
    for argument in sys.argv[1:]:
        executable, _, forbidden = argument.partition("=")
        if not pathlib.Path(executable).is_file() or not forbidden:
            print(f"check_linked: cannot read '{argument}' (EXECUTABLE=FORBIDDEN,...)",
                  file=sys.stderr)
            return 2
        libraries = needed(executable)
        if not libraries:
            print(f"check_linked: {executable} needs no shared library: not a dynamic executable?",
                  file=sys.stderr)
            return 2
        name = pathlib.Path(executable).name
        bad = [lib for lib in libraries for f in forbidden.split(",") if lib.startswith(f)]
        for lib in bad:
            print(f"{name} needs {lib}, which it must not")
        findings += len(bad)
        print(f"{name}: {len(libraries)} libraries, none of {forbidden}" if not bad else
              f"{name}: {len(bad)} forbidden")
    return 1 if findings else 0


if __name__ == "__main__":
    sys.exit(main())
