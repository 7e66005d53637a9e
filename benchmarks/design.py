"""Speed of the device search: pendulums, interphase spacers or spoilers.

Runs the search of ``icegallop design`` with the given size on the local cores, the best
designs verified in the time domain at the top speed, and prints the wall time of the
search and of the whole command, the evaluations, the seconds per evaluation, and the
objective (the stability onset over 6 to 20 m/s in 2 m/s steps) before and after:

``--device pendulum`` (default)
    up to four pendulums on the 8 spacers of ``examples/benchmark-8-spacers.toml``
    (masses 2-40 kg, arms 0.2-0.6 m);
``--device interphase``
    interphase spacers on ``examples/three-phase-circuit.toml`` (its twentieths, the
    adjacent pairs A-B and B-C, 5-40 kg; its own rod and pendulum stay);
``--device spoiler``
    spoilers on the benchmark span with the table ``--coefficients`` (default
    ``denhartog-synthetic``).

    OPENBLAS_NUM_THREADS=1 python benchmarks/design.py [--device pendulum] [--count 4]
                                    [--generations 2] [--population 2] [--workers 2]
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

from icegallop.io.case import load_case
from icegallop.study.design import DesignProblem, describe, design

EXAMPLES = Path(__file__).parents[1] / "examples"
CASES = {"pendulum": EXAMPLES / "benchmark-8-spacers.toml",
         "interphase": EXAMPLES / "three-phase-circuit.toml", "spoiler": "benchmark"}


def main() -> None:
    """Print the figures."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--device", choices=sorted(CASES), default="pendulum")
    p.add_argument("--count", type=int, default=4)
    p.add_argument("--generations", type=int, default=2)
    p.add_argument("--population", type=int, default=2)
    p.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    p.add_argument("--duration", type=float, default=300.0)
    p.add_argument("--coefficients", default="denhartog-synthetic")
    a = p.parse_args()
    line = load_case(CASES[a.device])
    extra = {"coefficients": a.coefficients} if a.device == "spoiler" else {}
    problem = DesignProblem(line, device=a.device, count=a.count,
                            speeds=tuple(range(6, 21, 2)), duration=a.duration, **extra)
    n = len(problem.bounds())
    print(f"{a.count} {a.device}(s) on {line.name}: {len(problem.places)} places, {n} "
          f"variables, {a.generations} generations of {a.population} x {n}; {a.workers} "
          f"workers; BLAS threads: {os.environ.get('OPENBLAS_NUM_THREADS', 'unset')}")
    with tempfile.TemporaryDirectory() as out:
        t0 = time.perf_counter()
        res = design(problem, out, workers=a.workers, generations=a.generations,
                     population=a.population, verify=2)
        wall = time.perf_counter() - t0
    c = res.diagnostics.counters
    print(f"wall time {wall:.0f} s ({wall / 60:.1f} min), verification included; "
          f"{c['evaluations']} evaluations of {c['designs']} designs, {c['computed']} "
          f"analyses, {wall / c['computed']:.1f} s per analysis")
    print(f"onset without the {a.device}s {res.before['value']:.2f} m/s "
          f"({res.before.get('onset_mode')}), with the best {res.after['value']:.2f} m/s "
          f"({res.after.get('onset_mode')})")
    for d in res.to_dict()["design"]:
        print(f"  {describe(d)}")
    for v in res.verification:
        what = "without" if not v["devices"] else "with the design"
        print(f"  {what}: {v['vertical_ptp_m']:.3f} m vertical peak-to-peak at "
              f"{v['station']}, {problem.speeds[-1]:g} m/s, {a.duration:g} s "
              f"({'settled' if v.get('settled') else 'not settled'})")


if __name__ == "__main__":
    main()
