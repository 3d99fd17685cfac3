"""The GIL is released while planning: two Python threads planning at once finish in less than
1.6x the time one plan takes (on two cores; each figure the best of three, the machine otherwise
idle: CTest runs this test alone)."""

import threading
import time

import uamp
from test_client import SOURCE


def test_two_threads_plan_in_parallel():
    task = uamp.load_task(SOURCE / "examples" / "cabinet.json")
    reference = uamp.plan(task, include_timing=False).to_json()

    def one():
        start = time.perf_counter()
        uamp.plan(task)
        return time.perf_counter() - start

    def two():
        results = []
        threads = [threading.Thread(target=lambda: results.append(uamp.plan(task, include_timing=False)))
                   for _ in range(2)]
        start = time.perf_counter()
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        elapsed = time.perf_counter() - start
        assert [r.to_json() for r in results] == [reference, reference]  # and both plans the same
        return elapsed

    single = min(one() for _ in range(3))
    double = min(two() for _ in range(3))
    print(f"one plan {single:.3f} s, two in parallel {double:.3f} s ({double / single:.2f}x)")
    assert double < 1.6 * single, f"two threads took {double:.3f} s, one plan {single:.3f} s"
