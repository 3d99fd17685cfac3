#!/usr/bin/env python3
"""End-to-end checks of `uamp generate` and `uamp bench --suite generated` (the real binary).

Usage: generate_check.py UAMP

- `uamp generate --family all --count 10`: ten task files, two of each family, each one valid by
  `uamp validate`; the same command again writes byte-identical files; another seed other files.
- A bad family, count or folder: exit 2 with a message.
- `uamp bench --suite generated --tasks 5`: one task per family planned and flown, generated.md
  with a row per family and generated.csv with a row per task, the tasks' documents kept; a bad
  --tasks exits 2.
"""

import csv
import pathlib
import subprocess
import sys
import tempfile

FAILURES = []


def check(condition, what):
    if not condition:
        FAILURES.append(what)
        print("FAIL:", what, flush=True)


def run(args, expect=0):
    result = subprocess.run([str(a) for a in args], capture_output=True, text=True)
    check(result.returncode == expect,
          f"{' '.join(map(str, args))}: exit {result.returncode}, expected {expect}\n"
          f"stdout: {result.stdout[-2000:]}\nstderr: {result.stderr[-2000:]}")
    return result


FAMILIES = ["cabinet", "drawer", "tables", "partnet", "goto"]


def main():
    uamp = sys.argv[1]
    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        a, b, c = tmp / "a", tmp / "b", tmp / "c"
        first = run([uamp, "generate", "--family", "all", "--count", "10", "--seed", "3",
                     "--out", a])
        files = sorted(p.name for p in a.glob("*.json"))
        expected = sorted(f"{f}_{s:04d}.json" for f in FAMILIES for s in (3, 4))
        check(files == expected, f"files {files}, expected {expected}")
        check(first.stdout.count("\n") == 10, f"a line per task: {first.stdout}")
        check("layout(s) rejected" in first.stdout, first.stdout)
        for name in files:
            run([uamp, "validate", a / name])
        run([uamp, "generate", "--family", "all", "--count", "10", "--seed", "3", "--out", b])
        for name in files:
            check((a / name).read_bytes() == (b / name).read_bytes(), f"{name} differs on a re-run")
        run([uamp, "generate", "--family", "tables", "--count", "2", "--seed", "3", "--out", c])
        check(sorted(p.name for p in c.glob("*.json")) == ["tables_0003.json", "tables_0004.json"],
              "one family, consecutive seeds")
        check((c / "tables_0003.json").read_bytes() == (a / "tables_0003.json").read_bytes(),
              "a family's task does not depend on the others generated with it")
        run([uamp, "generate", "--family", "all", "--count", "2", "--seed", "4", "--out", c])
        check((c / "cabinet_0004.json").read_bytes() != (a / "cabinet_0003.json").read_bytes(),
              "another seed, another task")

        bad = run([uamp, "generate", "--family", "kitchen"], expect=2)
        check("kitchen" in bad.stderr, bad.stderr)
        run([uamp, "generate", "--count", "0"], expect=2)
        blocker = tmp / "file"
        blocker.write_text("x")
        bad = run([uamp, "generate", "--out", blocker / "sub"], expect=2)
        check("cannot create" in bad.stderr, bad.stderr)

        out = tmp / "suite"
        suite = run([uamp, "bench", "--suite", "generated", "--tasks", "5", "--seed", "1",
                     "--jobs", "2", "--out", out])
        md = (out / "generated.md").read_text()
        for family in FAMILIES:
            check(f"| {family} | 1 | 1 |" in md, f"a row for {family}: {md}")
        check("| family | tasks |" in suite.stdout, suite.stdout)
        rows = list(csv.DictReader((out / "generated.csv").open()))
        check(len(rows) == 5, f"{len(rows)} rows")
        for row in rows:
            check((out / "tasks" / f"{row['name']}.json").exists(), f"{row['name']} kept")
            check(row["generated"] == "1", f"{row['name']} generated")
            if row["flown"] != "1":
                check(row["reason"] != "", f"{row['name']} failed without a reason")
        for value in ["0", "many", "1.5"]:
            bad = run([uamp, "bench", "--suite", "generated", "--tasks", value, "--out", out],
                      expect=2)
            check("number of tasks" in bad.stderr, bad.stderr)
    if FAILURES:
        print(f"{len(FAILURES)} check(s) failed")
        return 1
    print("all checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
