#!/usr/bin/env python3
"""The layering of uamp's libraries, checked on the sources.

Each library's folder and the libraries it may include (its own headers always): an arrow points
down only. A file of one library including a header of a library above it, or another module's
private `src/` folder, is an error, and so is a public header (`include/`) that includes a
third-party header other than Eigen's (public headers use the standard library, Eigen and uamp's
own headers only; shared/style.md).

Usage: check_includes.py SOURCE_DIR     exit 0 when every include is allowed, 1 with one line per
                                        violation (file:line: what and why) otherwise.
       check_includes.py --self-test    the check on a small tree with one violation of each kind:
                                        exit 0 when it finds exactly those.
"""

import pathlib
import re
import sys

# library: (folder, libraries whose public headers it may include). The include path names the
# library: "uamp/<name>/header.h" (the bench suite's headers are "uamp/bench/...").
LAYERS = {
    "symbolic": ("planner/symbolic", set()),
    "model": ("planner/model", set()),
    "model_io": ("planner/model_io", {"model"}),
    "collision": ("planner/collision", {"model", "model_io"}),
    "planner": ("planner/planning", {"model", "model_io", "collision", "symbolic"}),
    "control": ("control", {"model"}),
    "sim": ("sim", {"control", "model", "model_io"}),
    "bench": ("bench/suite", {"symbolic", "planner", "collision", "model_io", "model"}),
    "exec": ("exec", {"symbolic", "sim", "control", "planner", "collision", "model_io", "model"}),
    "proto": ("proto", {"symbolic", "bench", "exec", "sim", "control", "planner", "collision", "model_io",
                        "model"}),
    "report": ("report", {"symbolic", "exec", "sim", "control", "planner", "collision", "model_io", "model"}),
    "server": ("server", {"symbolic", "proto", "bench", "exec", "sim", "control", "planner", "collision",
                          "model_io", "model"}),
    "cli": ("cli", {"symbolic", "server", "report", "proto", "bench", "exec", "sim", "control", "planner",
                    "collision", "model_io", "model"}),
}

INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^">]+)[">]')
STANDARD_HEADER = re.compile(r"^[a-z_0-9]+$")  # <vector>, <cstdint>, <string_view>


def library_of(relative: pathlib.PurePosixPath):
    best = None
    for name, (folder, _) in LAYERS.items():
        if str(relative).startswith(folder + "/"):
            if best is None or len(folder) > len(LAYERS[best][0]):
                best = name
    return best


def check(source_dir: pathlib.Path):
    problems = []
    for path in sorted(source_dir.rglob("*")):
        if path.suffix not in (".h", ".hpp", ".cpp", ".cc") or not path.is_file():
            continue
        relative = pathlib.PurePosixPath(path.relative_to(source_dir).as_posix())
        if relative.parts[0].startswith("build") or relative.parts[0] in ("tests", ".git"):
            continue
        library = library_of(relative)
        if library is None:
            continue  # the micro-benchmarks in bench/<module>/ are clients, not layers
        folder, allowed = LAYERS[library]
        public = str(relative).startswith(folder + "/include/")
        for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
            match = INCLUDE.match(line)
            if not match:
                continue
            delimiter, header = match.groups()
            where = f"{relative}:{number}"
            if delimiter == '"' and header.startswith("uamp/"):
                target = header.split("/")[1]
                if target != library and target not in allowed:
                    problems.append(f"{where}: {library} includes {header} of the library "
                                    f"'{target}', which is not below it")
            elif delimiter == '"' and ".." in header:
                problems.append(f"{where}: {library} includes {header}, a path out of its folder "
                                f"(another module's private files)")
            elif public and delimiter == "<" and not (
                    header.startswith("Eigen/") or STANDARD_HEADER.match(header)):
                problems.append(f"{where}: the public header includes <{header}>: public headers "
                                f"use the standard library, Eigen and uamp's headers only")
    return problems


def self_test():
    import tempfile
    with tempfile.TemporaryDirectory() as tmp:
        root = pathlib.Path(tmp)
        for _, (folder, _) in LAYERS.items():
            (root / folder / "src").mkdir(parents=True, exist_ok=True)
        files = {
            "planner/model/src/ok.cpp": '#include "uamp/model/model.h"\n#include <vector>\n',
            "planner/model/src/up.cpp": '#include "uamp/collision/collision.h"\n',
            "control/src/up.cpp": '#include "uamp/planner/sampling.h"\n',
            "sim/src/private.cpp": '#include "../../server/src/envelope.h"\n',
            "planner/collision/include/uamp/collision/third.h": '#include <fcl/fcl.h>\n',
            "planner/collision/include/uamp/collision/fine.h": '#include <Eigen/Core>\n#include <memory>\n',
        }
        for name, text in files.items():
            (root / name).parent.mkdir(parents=True, exist_ok=True)
            (root / name).write_text(text, encoding="utf-8")
        found = sorted(problem.split(":")[0] for problem in check(root))
        expected = sorted(["planner/model/src/up.cpp", "control/src/up.cpp",
                           "sim/src/private.cpp",
                           "planner/collision/include/uamp/collision/third.h"])
        if found != expected:
            print(f"check_includes self-test: found {found}, expected {expected}")
            return 1
        print("check_includes self-test: the four violations found, nothing else")
        return 0


def main():
    if sys.argv[1:] == ["--self-test"]:
        return self_test()
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    source_dir = pathlib.Path(sys.argv[1])
    for name, (folder, _) in LAYERS.items():
        if not (source_dir / folder).is_dir():
            print(f"check_includes: the folder {folder} of the library '{name}' does not exist",
                  file=sys.stderr)
            return 1
    problems = check(source_dir)
    for problem in problems:
        print(problem)
    print(f"check_includes: {len(problems)} include(s) against the layering")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
