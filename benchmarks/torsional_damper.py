"""A tuned torsional damper on the benchmark span: its cost in the time domain, and what it
does to the galloping at 20 m/s.

The damper sits at midspan, ``--mu`` times the 1-loop torsional mode's modal inertia there
(balanced, 10 kg), tuned to Den Hartog's optimum (``f/(1 + μ)``, ``√(3μ/8(1 + μ)³)``). Its
node beside the midspan node makes the equivalent model's matrices block banded
(bandwidth 2) instead of block tridiagonal: the run without and with it, at 20 m/s for
``--duration`` s at ``--dt``, one core; prints the wall and CPU times, the Newton
iterations and refactorisations, the midspan peak-to-peak amplitudes, and the stability
onsets of the two (the first one, and the 1-loop torsional mode's).

    ICEGALLOP_BLAS_THREADS=1 python benchmarks/torsional_damper.py [--duration 800]
                                  [--dt 0.01] [--mu 0.05]
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import os
import time

import numpy as np

from icegallop.analysis.modal import modal_analysis
from icegallop.analysis.stability import stability
from icegallop.analysis.timedomain import SimulationSettings, simulate
from icegallop.conventions import RX
from icegallop.io.case import load_case
from icegallop.model.devices import Device


def tuned_damper(line, mu: float, position: float = 200.0) -> Device:
    """A balanced 10 kg damper of ``mu`` times the 1-loop torsional mode's modal inertia at
    ``position``, at Den Hartog's optimum."""
    modes = modal_analysis(line, count=12)
    i = [lab.text for lab in modes.labels].index("1-loop torsional")
    hub = int(np.argmin(np.abs(modes.model.X[:, 0] - position)))
    J = mu / modes.shapes[i, hub, RX] ** 2
    return Device(type="torsional_damper", position=position, mass=10.0, rotary_inertia=J,
                  frequency=float(modes.frequency_hz[i]) / (1.0 + mu),
                  damping_ratio=math.sqrt(3.0 * mu / (8.0 * (1.0 + mu) ** 3)))


def run(line, duration: float, dt: float) -> dict:
    """One timed run at 20 m/s (after a short one that compiles the kernels)."""
    simulate(line, 20.0, SimulationSettings(duration=1.0, dt=dt))
    c0, w0 = time.process_time(), time.perf_counter()
    res = simulate(line, 20.0, SimulationSettings(duration=duration, dt=dt),
                   estimate_settling=False)
    cpu, wall = time.process_time() - c0, time.perf_counter() - w0
    mid = res.summary()["mid"]
    return {"nodes": res.model.n_nodes, "band": res.model.mesh.bandwidth, "wall": wall,
            "cpu": cpu, "iterations": res.stats["newton_iterations"],
            "refactorisations": res.stats["refactorisations"],
            "mid": (mid["vertical_ptp_m"], mid["horizontal_ptp_m"], mid["rotation_ptp_deg"])}


def onsets(line) -> tuple[float, float]:
    """The first onset and the 1-loop torsional mode's [m/s] over 10–20 m/s."""
    s = stability(line, np.arange(10.0, 20.01, 1.0))
    tors = [m.onset_speed for m in s.modes if m.label == "1-loop torsional"]
    return float(s.onset_speed), float(tors[0]) if tors and tors[0] else math.nan


def main() -> None:
    """Print the comparison."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--duration", type=float, default=800.0)
    p.add_argument("--dt", type=float, default=0.01)
    p.add_argument("--mu", type=float, default=0.05)
    a = p.parse_args()
    line = load_case("benchmark")
    dev = tuned_damper(line, a.mu)
    k, c = dev.joint(line.fem.gravity)
    print(f"damper: mu = {a.mu:g}, J = {dev.rotary_inertia:.3f} kg m2, f = "
          f"{dev.frequency:.4f} Hz, zeta = {dev.damping_ratio:.4f} (k = {k:.2f} N m/rad, "
          f"c = {c:.3f} N m s/rad)")
    print(f"20 m/s, {a.duration:g} s at dt = {a.dt:g} s, one core "
          f"(OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS', 'unset')}, "
          f"ICEGALLOP_BLAS_THREADS={os.environ.get('ICEGALLOP_BLAS_THREADS', 'unset')})")
    print(f"{'case':10s} {'nodes':>5s} {'band':>4s} {'wall [s]':>9s} {'cpu [s]':>8s} "
          f"{'Newton':>7s} {'refact.':>7s}  midspan ptp: vert [m], horiz [m], rot [deg]  "
          f"onset, 1-loop torsional [m/s]")
    for name, ln in (("bare", line), ("damper", dataclasses.replace(line, devices=(dev,)))):
        r = run(ln, a.duration, a.dt)
        first, tors = onsets(ln)
        v, h, t = r["mid"]
        print(f"{name:10s} {r['nodes']:5d} {r['band']:4d} {r['wall']:9.1f} {r['cpu']:8.1f} "
              f"{r['iterations']:7d} {r['refactorisations']:7d}  {v:.3f}, {h:.3f}, {t:.1f}"
              f"{'':22s}{first:.2f}, {tors:.2f}", flush=True)


if __name__ == "__main__":
    main()
