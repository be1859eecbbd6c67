"""What Python costs, measured side by side in one process (run it on an idle machine, with
the package installed: `target/python-venv/bin/python crates/naive-control-py/benches/overhead.py`).

1. The Python call overhead of a nominal study: the wall time of `nc.nominal(...)` (checking,
   the engine, converting the results to Python objects) against the engine's own time for the
   same study (`Study.engine_seconds`). Budget: under 5 %.
2. A PD written in Python against the built-in PD, the same nominal study (bit-for-bit the same
   runs), called once per run and RK4 stage, and recorded (``record=True``). Budget: within 30
   times.

Each figure is the median of several repetitions, printed with its spread.
"""

import statistics
import sys
import time

import naive_control as nc


class PD:
    states = 0
    odd = True  # as the built-in PD: one run of each mirror pair is simulated

    def __init__(self, k1=1.0, k2=1.25):
        self.k1, self.k2 = k1, k2

    def evaluate(self, tau, xc, y):
        return -self.k1 * y[0] - self.k2 * y[1], ()


def timed(call, repeat):
    walls, engines = [], []
    for _ in range(repeat):
        started = time.perf_counter()
        study = call()
        walls.append(time.perf_counter() - started)
        engines.append(study.engine_seconds)
    return walls, engines


def spread(values):
    return f"median {statistics.median(values):.4f} s (min {min(values):.4f}, max {max(values):.4f})"


def main():
    repeat = int(sys.argv[1]) if len(sys.argv) > 1 else 7
    laws = [nc.controller(i) for i in nc.table1_ids()]
    nc.nominal(laws)  # warm the caches once
    walls, engines = timed(lambda: nc.nominal(laws), repeat)
    overhead = [(w - e) / e for w, e in zip(walls, engines)]
    print(f"nominal study of the paper's thirteen, {repeat} times:")
    print(f"  wall   {spread(walls)}")
    print(f"  engine {spread(engines)}")
    print(f"  Python call overhead: median {100 * statistics.median(overhead):.2f} % of the engine's time "
          f"(budget 5 %)")

    builtin = [nc.controller("pd")]
    python = [nc.python_controller(PD(), name="python-pd")]
    record = [nc.python_controller(PD(), name="recorded-pd", record=True)]
    b_walls, _ = timed(lambda: nc.nominal(builtin), repeat)
    r_walls, _ = timed(lambda: nc.nominal(record), repeat)
    p_walls, _ = timed(lambda: nc.nominal(python), max(3, repeat // 2))
    print("nominal study of one PD:")
    print(f"  built-in {spread(b_walls)}")
    print(f"  recorded {spread(r_walls)}")
    print(f"  Python   {spread(p_walls)}")
    for what, walls in (("recorded", r_walls), ("called", p_walls)):
        ratio = statistics.median(walls) / statistics.median(b_walls)
        print(f"  Python PD {what} / built-in PD: {ratio:.1f}x (budget 30x)")


if __name__ == "__main__":
    main()
