#!/usr/bin/env python3
"""Time to interactive of a report page in headless Chromium (file:// URL, network off).

Runs tests/report/browser_check.py RUNS times on each page and prints, per page, its size and the
median / max of `ready_ms` (performance.now() when the page has drawn the 3-D view and every plot and
accepts input, measured from navigation start) and of the wall time from the navigation command.

Usage: report_load_benchmark.py [--runs N] PAGE.html...
"""
import argparse, json, os, statistics, subprocess, sys

here = os.path.dirname(os.path.abspath(__file__))
check = os.path.join(here, "..", "..", "tests", "report", "browser_check.py")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("pages", nargs="+")
    args = ap.parse_args()
    print("| page | size | ready_ms median | ready_ms max | wall median |")
    print("|---|---|---|---|---|")
    for page in args.pages:
        ready, wall = [], []
        for _ in range(args.runs):
            out = subprocess.run([sys.executable, check, page], capture_output=True, text=True).stdout
            r = json.loads(out)
            if "failure" in r or r.get("ready_ms") is None or r.get("console_errors"):
                print(f"{page}: failed: {r.get('failure') or r.get('console_errors')}", file=sys.stderr)
                return 1
            ready.append(r["ready_ms"])
            wall.append(r["wall_ready_ms"])
        size = os.path.getsize(page)
        print(f"| {os.path.basename(page)} | {size / 1e6:.2f} MB | {statistics.median(ready):.0f} ms | "
              f"{max(ready):.0f} ms | {statistics.median(wall):.0f} ms |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
