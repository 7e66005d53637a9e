"""The speed figures of the README, measured in one run.

    python benchmarks/speed.py [--time-domain] [--study | --quick-study] [--record docs/speed.json]

Prints, for the benchmark span (ice −10°) on one core, with the BLAS thread setting and a
speed yardstick of this machine measured in the same run (a compiled loop of dependent
multiply-adds): the time domain's real-time factor at 1 ms and 10 ms, the static and
stability sweep over 21 speeds, the energy method over 21 speeds with the verdicts of its
cycles, one periodic orbit at 20 m/s with all its Floquet multipliers, the synthesis of a
turbulent field over 800 s and the cost of a turbulent run against a smooth one, and the
stability sweep with one BLAS thread against the library's default. With ``--record`` the
figures are also written as JSON, from which ``tools/docs_numbers.py`` writes the README's
speed table; ``--time-domain`` prints only the time domain's figures (the real-time factors
and the turbulent over smooth ratios at 10 ms and 1 ms, with Newton iterations and
refactorisations per step), and merges them into the record. Every run also times the
start-up of two small commands in fresh processes (``icegallop modes benchmark --json``
and a 1 s ``simulate``: the best of three, the kernels' cache warm); ``--study`` times
``icegallop benchmark --quick`` and the full study as well (about twenty minutes more);
``--quick-study`` times only the quick study and merges it into the record.
The other scripts in this
folder go deeper into each analysis; ``benchmarks/profile_timedomain.md`` is where the time
of a step goes.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from timedomain import machine_reference  # benchmarks/timedomain.py: the speed yardstick


def timed(fn, repeat: int = 1):
    """Best wall time of ``repeat`` calls and the last result."""
    best, out = np.inf, None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


#: the small commands whose start-up is timed, with the issue's targets [s]
STARTUP = {
    "modes_json_s": (["modes", "benchmark", "--json"], 1.0),
    "simulate_1_s_s": (["simulate", "benchmark", "--wind", "20", "--duration", "1", "--dt",
                        "0.01", "--json"], 1.5),
}


def command_wall(args: list[str], repeat: int = 3) -> float:
    """Best wall time of ``icegallop ARGS`` in a fresh process [s] (its output dropped)."""
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-m", "icegallop.cli", *args, "--quiet"], check=True,
                       stdout=subprocess.DEVNULL)
        best = min(best, time.perf_counter() - t0)
    return best


def startup(out: dict) -> None:
    """Time the small commands' start-up into ``out`` and print it."""
    for key, (args, target) in STARTUP.items():
        out[key] = command_wall(args)
        print(f"icegallop {' '.join(args)}: {out[key]:.2f} s wall (target {target:g} s)")


def study(out: dict, full: bool = True) -> None:
    """Time the quick (and the full) benchmark study into ``out`` and print it."""
    for key, extra, target in (("study_quick_s", ["--quick"], 60.0),
                               ("study_full_s", [], 240.0))[:2 if full else 1]:
        with tempfile.TemporaryDirectory() as tmp:
            t0 = time.perf_counter()
            subprocess.run([sys.executable, "-m", "icegallop.cli", "benchmark", *extra,
                            "--out", tmp, "--quiet"], check=True, stdout=subprocess.DEVNULL)
            out[key] = time.perf_counter() - t0
        print(f"icegallop benchmark {' '.join(extra)}: {out[key]:.0f} s wall on "
              f"{os.cpu_count()} cores (target {target:g} s)")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--record", help="also write the figures to this JSON file")
    ap.add_argument("--time-domain", action="store_true",
                    help="only the time domain's figures (real-time factors, turbulent runs)")
    ap.add_argument("--study", action="store_true",
                    help="also time the quick and the full benchmark study")
    ap.add_argument("--quick-study", action="store_true",
                    help="only time the quick benchmark study, merged into the record")
    args = ap.parse_args()
    if args.quick_study:
        out = {}
        study(out, full=False)
        if args.record:
            path = Path(args.record)
            record = json.loads(path.read_text()) if path.exists() else {}
            path.write_text(json.dumps({**record, **out}, indent=1) + "\n")
            print(f"merged into {args.record}")
        return

    import icegallop as ig
    from icegallop.aero.wind import synthesize
    from icegallop.analysis.periodic import periodic_orbit
    from icegallop.fem.structure import build_structure
    from icegallop.threads import blas_threads

    line = ig.load_case("benchmark")
    S = ig.SimulationSettings
    ig.simulate(line, 20.0, S(duration=1.0, dt=0.01))  # compile / load the kernels
    ig.simulate(line, 20.0, S(duration=1.0, dt=0.01), turbulence=0.1)
    if not args.time_domain:
        ig.stability(line, [0.0, 2.0])
    out: dict = {"blas": f"OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS', 'unset')}"
                         ", icegallop's own limit: one BLAS thread below 2000 unknowns",
                 "machine_reference_ns": machine_reference()}
    print(f"BLAS: {out['blas']}; machine reference {out['machine_reference_ns']:.2f} ns per "
          "dependent multiply-add")
    startup(out)
    if args.study:
        study(out)

    for dt, duration in ((0.001, 100.0), (0.01, 400.0)):
        wall, run = timed(lambda dt=dt, d=duration: ig.simulate(
            line, 20.0, S(duration=d, dt=dt), estimate_settling=False), repeat=2)
        key = f"time_domain_dt_{dt:g}"
        out[key] = {"real_time_factor": duration / wall,
                    "us_per_step": 1e6 * wall / run.stats["steps"],
                    "newton_iterations_per_step": run.stats["newton_iterations"]
                    / run.stats["steps"]}
        print(f"time domain, 20 m/s, dt = {dt:g} s: real-time factor "
              f"{out[key]['real_time_factor']:.0f} ({out[key]['us_per_step']:.0f} µs per step, "
              f"{out[key]['newton_iterations_per_step']:.2f} Newton iterations per step)")

    def stepping(dt: float, duration: float, turbulence: float | None) -> dict:
        """Best of two runs: the whole call's wall time and the stepper's counters."""
        wall, run = timed(lambda: ig.simulate(line, 20.0, S(duration=duration, dt=dt),
                                              turbulence=turbulence, estimate_settling=False),
                          repeat=2)
        st = run.stats
        return {"wall_s": wall, "stepping_s": st["wall_time_s"],
                "iterations_per_step": st["newton_iterations"] / st["steps"],
                "refactorisations_per_1000_steps": 1e3 * st["refactorisations"] / st["steps"]}

    for dt, duration in ((0.01, 200.0), (0.001, 50.0)):
        smooth, turb = stepping(dt, duration, None), stepping(dt, duration, 0.1)
        key = f"turbulent_over_smooth_dt_{dt:g}"
        out[key] = turb["wall_s"] / smooth["wall_s"]
        out[key + "_runs"] = {"smooth": smooth, "turbulent": turb}
        print(f"turbulent (10 %) over smooth run, dt = {dt:g} s, {duration:g} s: "
              f"{out[key]:.2f} (stepping alone {turb['stepping_s'] / smooth['stepping_s']:.2f}; "
              f"Newton iterations per step {turb['iterations_per_step']:.2f} against "
              f"{smooth['iterations_per_step']:.2f}, refactorisations per 1000 steps "
              f"{turb['refactorisations_per_1000_steps']:.1f} against "
              f"{smooth['refactorisations_per_1000_steps']:.1f})")
    if args.time_domain:
        out["machine_reference_end_ns"] = machine_reference()
        print(f"machine reference at the end: {out['machine_reference_end_ns']:.2f} ns")
        if args.record:  # merged into the record: the other figures stay as they were
            path = Path(args.record)
            record = json.loads(path.read_text()) if path.exists() else {}
            path.write_text(json.dumps({**record, **out}, indent=1) + "\n")
            print(f"merged into {args.record}")
        return

    speeds = np.arange(0.0, 21.0)
    t_static, st = timed(lambda: ig.static_wind(line, speeds))
    t_stab, _ = timed(lambda: ig.stability(line, speeds, static=st))
    out["static_21_speeds_s"], out["stability_21_speeds_s"] = t_static, t_stab
    print(f"static continuation over 21 speeds {t_static:.2f} s; stability {t_stab:.2f} s")

    from threadpoolctl import ThreadpoolController

    default = ThreadpoolController().info()[0].get("num_threads")
    os.environ["ICEGALLOP_BLAS_THREADS"] = str(default)
    t_thr, _ = timed(lambda: ig.stability(line, speeds, static=st))
    del os.environ["ICEGALLOP_BLAS_THREADS"]
    out["stability_21_speeds_default_blas_s"] = t_thr
    out["default_blas_threads"] = default
    print(f"stability with the library's {default} BLAS threads: {t_thr:.2f} s "
          f"({t_thr / t_stab:.2f}× the single-threaded time)")

    t_energy, en = timed(lambda: ig.energy_balance(line, static=st))
    cycles = sum(1 for m in en.modes for c in m.cycles if c)
    out["energy_21_speeds_s"], out["energy_cycles"] = t_energy, cycles
    print(f"energy method over 21 speeds, {cycles} cycles each with its Floquet verdict: "
          f"{t_energy:.1f} s")

    run = ig.simulate(line, 20.0, S(duration=800.0, dt=0.01), estimate_settling=False)
    t_orbit, orbit = timed(lambda: periodic_orbit(line, 20.0, start=run))
    out["orbit_20_s"] = t_orbit
    out["orbit_20"] = {"frequency_hz": orbit.frequency_hz, "stable": orbit.stable,
                       **orbit.stations["mid"]}
    print(f"one periodic orbit at 20 m/s from the time domain's end state, with all "
          f"{orbit.multipliers.size} Floquet multipliers: {t_orbit:.1f} s")

    X = build_structure(line).X
    wind = ig.Wind(speeds=(20.0,))
    from dataclasses import replace

    from icegallop.model.line import Turbulence

    turbulent = replace(wind, turbulence=Turbulence(intensity=0.1, length_scale=150.0,
                                                    coherence_decay=10.0))
    with blas_threads(1):
        t_field, _ = timed(lambda: synthesize(turbulent, 20.0, X, 800.0), repeat=2)
    out["field_synthesis_800_s_s"] = t_field
    print(f"turbulent field for the benchmark mesh over 800 s: {t_field:.2f} s")
    out["machine_reference_end_ns"] = machine_reference()
    print(f"machine reference at the end: {out['machine_reference_end_ns']:.2f} ns")
    if args.record:
        Path(args.record).write_text(json.dumps(out, indent=1) + "\n")
        print(f"recorded in {args.record}")


if __name__ == "__main__":
    main()
