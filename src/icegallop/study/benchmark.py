"""The benchmark study of the paper, end to end, and its report.

:func:`run_benchmark` runs everything the paper compares, for both ice cases: the
no-wind modes (Table 4), the static state vs wind (Figs. 9–10, 14–15), frequencies and
damping ratios vs wind (Figs. 11–12, 16–17) and the galloping amplitudes vs wind by both
methods — the energy balance at every speed, the time-domain simulation at the speeds of
the galloping range (Figs. 13, 18; Tables 5–6). It writes ``summary.json`` and a
self-contained ``report.html`` (figures embedded) that set every result beside the
paper's. The time-domain cases run through :mod:`icegallop.study.sweep`, so they use
all cores (or a Dask cluster) and an interrupted study resumes.
"""

from __future__ import annotations

import contextlib
import datetime
import os
import threading
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from icegallop import __version__, interrupt
from icegallop import progress as _progress
from icegallop.analysis.energy import energy_balance
from icegallop.analysis.modal import modal_analysis
from icegallop.analysis.periodic import (
    ContinuationSettings,
    OrbitSettings,
    hopf_points,
    merge_branches,
    orbit_branches,
    periodic_orbits,
)
from icegallop.analysis.stability import stability
from icegallop.analysis.static import gravity_equilibrium, static_wind
from icegallop.analysis.timedomain import SimulationSettings
from icegallop.io.atomic import write_json_atomic
from icegallop.io.case import load_case
from icegallop.study import paper
from icegallop.study.pool import as_finished, worker_pool
from icegallop.study.sweep import Sweep, run_sweep

CASES = ("benchmark", "benchmark-plus10")

#: shooting step of the study's branches [s]: half the steps of the 20 m/s orbits; the
#: period error (ωΔt)²/12 stays below 2e-4 at the benchmark's 0.3–0.6 Hz
BRANCH_DT = 0.02
#: the study's branches: steps up to 1 m/s and 40 points (a bifurcation diagram, not the
#: last digit; `icegallop orbits --speeds` follows them finer)
BRANCH_CONTINUATION = ContinuationSettings(max_step=1.0, max_speed_step=1.0, max_points=40)

#: what the keys of summary.json mean (written into the file itself)
ABOUT = {
    "what": "icegallop's reproduction of the CRIEPI/POLIMI galloping benchmark (Zanelli et "
            "al.): a 400 m span of four-bundled ACSR, triangular ice at -10 deg (case "
            "'benchmark') and +10 deg ('benchmark-plus10'), wind up to 20 m/s",
    "units": "SI; a key's suffix is its unit: _m metres, _deg degrees, _hz hertz, _m_s m/s, "
             "_n newtons, _s seconds; ptp = peak-to-peak",
    "_20": "a key ending in _20 holds values at 20 m/s, midspan",
    "relative_error": "a fraction, (icegallop - paper) / paper: 0.11 means icegallop is 11 % "
                      "above the paper",
    "error_vs_criepi": "the same for Table 4: (icegallop - CRIEPI) / CRIEPI frequency",
    "[lo, hi]": "a pair in 'paper' is the range the paper's text and figures give (e.g. "
                "'slightly above 4 m' read as [4.0, 4.5])",
    "time_domain_settled": "the peak-to-peak of the two halves of the last 25 % of the run "
                           "agree within 5 %",
    "coefficients": "the triangular-ice coefficients are reconstructed from the paper's "
                    "static and onset statements, not measured; the amplitudes are an "
                    "independent check (docs/aerodynamics.md)",
}


@dataclass(frozen=True)
class BenchmarkPlan:
    """What the study runs.

    Attributes
    ----------
    speeds : tuple of float
        Wind speeds of the static, stability and energy analyses [m/s].
    simulation_speeds : tuple of float
        Wind speeds of the time-domain runs [m/s].
    settings : SimulationSettings
        Time-domain settings (the full study: Table 1, 800 s at 1 ms).
    orbit_starts : tuple of str
        Starting guesses of the periodic orbits at 20 m/s.
    branches : int
        Branches of periodic orbits followed, from the lowest Hopf points (0: none).
    verdict_speeds : tuple of float
        Speeds where the energy-method cycles are judged by their Floquet multipliers
        (empty: all).
    orbit_settings : OrbitSettings
        Shooting of the periodic orbits at 20 m/s.
    """

    speeds: tuple[float, ...]
    simulation_speeds: tuple[float, ...]
    settings: SimulationSettings
    orbit_starts: tuple[str, ...] = ("time_domain", "energy")
    branches: int = 2
    verdict_speeds: tuple[float, ...] = ()
    orbit_settings: OrbitSettings = field(default_factory=OrbitSettings)

    @classmethod
    def full(cls) -> BenchmarkPlan:
        """The paper's study: 0–20 m/s by 1, simulations 10–20 m/s, Table 1 settings; the
        periodic orbits at 20 m/s from the time domain and every energy-method cycle, and
        the branches of the first two Hopf points."""
        return cls(tuple(float(s) for s in range(21)),
                   tuple(float(s) for s in range(10, 21)), SimulationSettings())

    @classmethod
    def quick(cls) -> BenchmarkPlan:
        """A short version: 0–20 m/s by 2, 200 s simulations at 16 and 20 m/s, the orbit at
        20 m/s from the time domain only, shot at the branches' step (0.02 s: half the cost
        of a shooting iteration, the period 2e-4 off), no branches, energy cycles judged at
        20 m/s."""
        return cls(tuple(float(s) for s in range(0, 21, 2)), (16.0, 20.0),
                   SimulationSettings(duration=200.0, dt=0.01), ("time_domain",), 0, (20.0,),
                   OrbitSettings(dt=BRANCH_DT))


def _rel(a: float, b: float) -> float:
    return float(a / b - 1.0) if b else float("nan")


def time_domain_cycle(cycles: list[dict], frequency_hz: float, station: str = "mid",
                      share: float = 0.1) -> dict | None:
    """The energy-method cycle to set beside a time-domain motion at ``station``.

    Among the cycles (``EnergyCycle.to_dict()``) that move the station — a vertical or
    horizontal peak-to-peak there of at least ``share`` of the cycle's largest along the
    span, so that a mode with a node at the station is not compared there — the one whose
    frequency is nearest ``frequency_hz`` [Hz]; ``None`` when no cycle moves the station.
    """
    def moves(c: dict) -> bool:
        return any(c["stations"][station][k] >= share * c["span_max"][k] > 0
                   for k in ("vertical_ptp_m", "horizontal_ptp_m"))

    cands = [c for c in cycles if moves(c)]
    return min(cands, key=lambda c: abs(c["frequency_hz"] - frequency_hz)) if cands else None


#: largest spread of a settled tail's windows of ~10 periods (the settled test's 5 %)
WINDOW_SPREAD = 0.05


def window_spread(td: dict) -> float:
    """The largest spread of a summary's time-domain motion over its windows of about ten
    periods, among its components (0 without windows)."""
    return max((w["spread"] for w in td.get("windows", {}).values()), default=0.0)


def one_amplitude(td: dict) -> bool:
    """Whether a time-domain motion of the summary (``amplitudes_20.time_domain``) has one
    amplitude to quote: its tail settled (the halves within 5 %) and its windows of about
    ten periods within :data:`WINDOW_SPREAD` of one another. A motion whose halves happen
    to agree while its windows differ by a third (the +10° benchmark) has none: its window
    range is what to quote."""
    return bool(td.get("settled")) and window_spread(td) <= WINDOW_SPREAD


def _td_onset(speeds, ptp, threshold: float = 0.1) -> float | None:
    """Lowest simulated speed whose settled vertical peak-to-peak exceeds ``threshold`` m."""
    above = [s for s, p in zip(speeds, ptp, strict=True) if p > threshold]
    return float(min(above)) if above else None


def run_benchmark(out: str | Path, *, quick: bool = False, workers: int | None = None,
                  scheduler: str | None = None, progress: bool = False,
                  log: Callable[[str], None] | None = None) -> dict:
    """Run the whole benchmark study and write ``summary.json`` and ``report.html``.

    Parameters
    ----------
    out : path
        Output directory.
    quick : bool
        Fewer speeds and a shorter, coarser simulation (about a minute).
    workers, scheduler
        Where the time-domain cases run (see :func:`icegallop.study.sweep.run_sweep`).
    progress : bool
        Show the progress (a bar per phase on a terminal, a line every few seconds
        otherwise) where the program has not set up :mod:`icegallop.progress` itself; the
        study reports to it in any case.
    log : callable, optional
        Called with a line of text as every stage starts and ends (the command line prints
        them to stderr).

    Returns
    -------
    dict
        The content of ``summary.json``.
    """
    from icegallop.study.report import write_report

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    plan = BenchmarkPlan.quick() if quick else BenchmarkPlan.full()
    t0 = time.perf_counter()

    def say(message: str) -> None:
        if log is not None:
            log(f"[{time.perf_counter() - t0:5.0f} s] {message}")

    say(f"{'quick' if quick else 'full'} study into {out}")
    lines = {case: load_case(case) for case in CASES}
    shown = contextlib.nullcontext()
    if progress and not _progress.configured():
        shown = _progress.display("auto")
    # the time-domain runs go to the workers (local processes or Dask) while this process
    # computes the other analyses; `stop` ends them when this process stops (an error, or
    # Ctrl-C: the interrupt's flag stops them as well)
    sims: dict = {}
    stop = threading.Event()
    runs = threading.Thread(target=_simulations, daemon=True,
                            args=(lines, plan, out, workers, scheduler, say, sims, stop))
    # modes; per case static and stability; the energy method, orbits and branches (in
    # workers); the time-domain runs' end; the summary and report
    phases = 4 + len(CASES) * 2
    with shown, _progress.task(f"benchmark study ({'quick' if quick else 'full'})",
                               total=phases, unit="phases") as top:
        runs.start()
        try:
            results, grav, modes = _analyses(lines, plan, top, say, workers, stop)
            with _phase(top, "time-domain runs (the workers)"):
                while runs.is_alive():  # waiting, but still answering Ctrl-C at once
                    runs.join(0.2)
                    interrupt.check()
        except BaseException as exc:
            stop.set()
            runs.join(10.0)
            if isinstance(exc, KeyboardInterrupt):
                _keep_note(out)
            raise
        if "error" in sims:
            raise sims["error"]
        with _phase(top, "summary and report"):
            for case in CASES:
                results[case]["simulations"] = sims[case].combined.sel(
                    ice_angle=lines[case].ice.angle)
                results[case]["simulation_dir"] = sims[case].out
            summary = _summary(plan, grav, modes, results, quick)
            summary["wall_time_s"] = time.perf_counter() - t0
            write_json_atomic(out / "summary.json", summary)
            write_report(out, summary, modes, results)
    say(f"report written to {out / 'report.html'}")
    return summary


@contextlib.contextmanager
def _phase(top: _progress.Task, what: str) -> Iterator[_progress.Task]:
    """One phase of the study: a task of its own inside the study's (one unit of it)."""
    top.note(what)
    with _progress.task(what) as t:
        yield t
    top.advance()


def _analyses(lines: dict, plan: BenchmarkPlan, top: _progress.Task,
              say: Callable[[str], None], workers: int | None = None,
              stop: threading.Event | None = None) -> tuple[dict, object, object]:
    """The analyses beside the time-domain runs: in this process the modes and, per case,
    the static states and the stability; then, in worker processes, every case's energy
    method, periodic orbits at 20 m/s and each of its orbit branches (independent of one
    another, the longest first)."""
    base = lines["benchmark"]
    with _phase(top, "modes without wind (Table 4)"):
        grav = gravity_equilibrium(base)
        modes = modal_analysis(base, count=12)
    say("modes without wind (Table 4) done")
    results: dict[str, dict] = {}
    calls: list[tuple[str, str, str | None]] = []
    for case, line in lines.items():
        with _phase(top, f"{case}: static states at {len(plan.speeds)} speeds"):
            st = static_wind(line, plan.speeds)
        say(f"{case}: static states at {len(plan.speeds)} speeds done")
        with _phase(top, f"{case}: stability"):
            stab = stability(line, static=st)
        say(f"{case}: stability done (onset {stab.onset_speed:.2f} m/s)"
            if stab.onset_speed is not None else f"{case}: stability done (stable)")
        results[case] = {"line": line, "static": st, "stability": stab, "branches": None}
        if plan.branches and stab.onset_speed is not None:
            hopf = hopf_points(line, _branch_range(stab), stab=stab)
            calls += [(case, "branch", h.label) for h in hopf[:plan.branches]]
        calls += [(case, "orbits", None), (case, "energy", None)]
    calls.sort(key=lambda c: ("orbits", "branch", "energy").index(c[1]))  # longest first
    found: dict[str, dict[str, list]] = {case: {"branch": []} for case in lines}
    n = min(workers or os.cpu_count() or 1, len(calls))
    with _phase(top, f"energy method, orbits and branches ({len(calls)} analyses on "
                     f"{n} processes)") as bar, worker_pool(n) as pool:
        bar.total = len(calls)
        todo = [(_case_analysis, (case, kind, label, plan, results[case]["static"],
                                  results[case]["stability"]))
                for case, kind, label in calls]
        for i, res in as_finished(pool, todo, stop):
            case, kind, label = calls[i]
            say(f"{case}: {_WHAT[kind]}{f' of {label}' if label else ''} done "
                f"({res.diagnostics.message})")
            if kind == "branch":
                found[case]["branch"].append((label, res))
            else:
                found[case][kind] = res
            bar.advance()
    for case, r in results.items():
        r["energy"], r["orbits"] = found[case]["energy"], found[case]["orbits"]
        got = dict(found[case]["branch"])
        labels = [label for c, kind, label in calls if c == case and kind == "branch"]
        if labels:  # in the order of their Hopf points, as one call would give them
            r["branches"] = merge_branches([got[label] for label in labels])
    return results, grav, modes


#: what each worker's analysis is, in the log
_WHAT = {"energy": "energy method", "orbits": "periodic orbits at 20 m/s",
         "branch": "orbit branch"}


def _branch_range(stab) -> tuple[float, float]:
    """The speeds the branches are followed over: from just below the onset to 20 m/s."""
    return (stab.onset_speed - 0.5, 20.0)


def _case_analysis(case: str, kind: str, label: str | None, plan: BenchmarkPlan,
                   static, stab):
    """One of a case's analyses, in a worker process (the line read from its name)."""
    line = load_case(case)
    if kind == "energy":
        return energy_balance(line, static=static, verdict=plan.verdict_speeds or True,
                              onset=stab)
    if kind == "orbits":
        return periodic_orbits(line, 20.0, plan.orbit_starts,
                               simulation=SimulationSettings(duration=300.0, dt=0.01),
                               settings=plan.orbit_settings)
    return orbit_branches(line, _branch_range(stab), modes=[label], stab=stab,
                          settings=OrbitSettings(dt=BRANCH_DT),
                          continuation=BRANCH_CONTINUATION)


def _keep_note(out: Path) -> None:
    """Say what an interrupted study keeps: its finished time-domain runs."""
    done = sorted((out / "simulations").glob("*/cases/*.nc"))
    if done:
        interrupt.kept(f"{len(done)} time-domain runs in {out / 'simulations'} (the same "
                       "command resumes them); no report written")


def _simulations(lines, plan, out, workers, scheduler, say, sims, stop) -> None:
    """The time-domain sweeps of the study, one case after the other (run in a thread)."""
    try:
        for case, line in lines.items():
            say(f"{case}: {len(plan.simulation_speeds)} time-domain runs of "
                f"{plan.settings.duration:g} s started")
            sims[case] = run_sweep(Sweep(line, "simulate", plan.simulation_speeds,
                                         (line.ice.angle,), plan.settings),
                                   out / "simulations" / case, workers=workers,
                                   scheduler=scheduler, stop=stop, note_kept=False,
                                   on_done=lambda key, case=case: say(f"{case}: {key} done"))
    except BaseException as exc:  # handed to the main thread
        sims["error"] = exc


def _orbits_summary(orbits, td: dict) -> dict:
    """The periodic orbits at 20 m/s: every one whole, and the stable one of the time
    domain's motion (nearest frequency) with its difference to the time domain."""
    found = []
    for o in orbits.orbits:
        found.append({"frequency_hz": o.frequency_hz, "period_s": o.period,
                      "stable": o.stable, "max_floquet_modulus": o.max_floquet_modulus,
                      "started_from": o.started_from, **o.stations["mid"],
                      "quarter": o.stations["quarter"], "span_max": o.span_max})
    stable = [o for o in found if o["stable"]]
    match = None
    if stable and td:
        match = min(stable, key=lambda o: abs(o["frequency_hz"] - td["frequency_hz"]))
        match = {**match, "difference_to_time_domain": {
            k: _rel(match[k], td[k]) for k in paper.COMPONENTS}}
    return {"orbits": found, "stable": len(stable), "time_domain_orbit": match,
            "failed_starts": [name for name, _ in orbits.failures]}


def _branches_summary(branches) -> dict | None:
    """The branches of periodic orbits: where each starts, where it is stable, where it
    ends, and the bifurcations."""
    if branches is None:
        return None
    out = []
    for b in branches.branches:
        pts = b.points
        ranges, lo = [], None
        for p, q in zip(pts, [*pts[1:], None], strict=True):
            if p.stable and lo is None:
                lo = p.wind
            if lo is not None and (q is None or not q.stable):
                ranges.append([lo, p.wind])
                lo = None
        top = pts[-1]
        out.append({"label": b.label, "hopf_speed_m_s": b.hopf.speed,
                    "hopf_frequency_hz": b.hopf.frequency_hz, "points": len(pts),
                    "stable_m_s": ranges, "end_speed_m_s": top.wind, "end_stable": top.stable,
                    "end": {**top.stations["mid"], "frequency_hz": 1.0 / top.period}})
    return {"branches": out, "bifurcations": [bf.to_dict() for bf in branches.bifurcations],
            "failures": [name for name, _ in branches.failures]}


def _time_domain_20(sims) -> dict:
    """The 20 m/s run at midspan: peak-to-peak, frequency, settled and window statistics."""
    if 20.0 not in sims.speed:
        return {}
    at = sims.sel(speed=20.0, station="mid")
    out = {k: float(at[k]) for k in paper.COMPONENTS}
    out["frequency_hz"] = float(at["frequency_hz"])
    out["settled"] = bool(at["settled"])
    out["windows"] = {k: {stat: float(at[f"{k.rsplit('_', 1)[0]}_window_{stat}"
                                         + ("" if stat == "spread" else
                                            "_" + k.rsplit("_", 1)[1])])
                          for stat in ("median", "min", "max", "spread")}
                      for k in paper.COMPONENTS}
    return out


def _summary(plan: BenchmarkPlan, grav, modes, results: dict, quick: bool) -> dict:
    table4 = []
    for (label, crie, poli), lab, f in zip(paper.TABLE4, modes.labels, modes.frequency_hz,
                                           strict=True):
        table4.append({"paper_label": label, "label": lab.text, "frequency_hz": float(f),
                       "criepi_hz": crie, "polimi_hz": poli,
                       "error_vs_criepi": _rel(f, crie), "error_vs_polimi": _rel(f, poli)})
    cases = {}
    for case, r in results.items():
        st, stab, en, sims = r["static"], r["stability"], r["energy"], r["simulations"]
        i20 = int(np.argmin(np.abs(st.speeds - 20.0)))
        mid = st.station("mid")
        td = _time_domain_20(sims)
        # the energy method gives one cycle per unstable mode; the one to set beside the
        # paper is the cycle of the motion the time domain settles on
        cycles = en.cycles_at(i20)
        near = time_domain_cycle([c.to_dict() for c in cycles], td["frequency_hz"]) \
            if td and cycles else None
        em = {**near["stations"]["mid"], "mode": near["mode"],
              "frequency_hz": near["frequency_hz"], "verdict": near["verdict"]} if near else {}
        amp = {"time_domain": td, "energy": em}
        errors = {}
        for method, vals in amp.items():
            for model, ref in paper.AMPLITUDES_20[case].items():
                errors[f"{method}_vs_{model}"] = {k: _rel(vals[k], r_) for k, r_ in
                                                  zip(paper.COMPONENTS, ref, strict=True)
                                                  if k in vals}
        ratio = float(np.mean(stab.frequency_hz[:, i20] / stab.frequency_hz[:, 0]))
        cases[case] = {
            "ice_angle_deg": paper.ICE_ANGLE[case],
            "static_20": {"rotation_deg": float(mid["rotation_deg"][i20]),
                          "vertical_m": float(mid["vertical_m"][i20]),
                          "horizontal_m": float(mid["horizontal_m"][i20]),
                          "paper": paper.STATIC_20[case]},
            "frequency_ratio_20": ratio,
            "frequency_trend": "increase" if ratio > 1 else "decrease",
            "paper_frequency_trend": paper.FREQUENCY_TREND[case],
            "onset_m_s": {"paper": paper.ONSET[case], "stability": stab.onset_speed,
                          "stability_mode": stab.onset_mode, "energy": en.onset_speed,
                          "time_domain_first_galloping_speed": _td_onset(
                              sims.speed.values, sims["vertical_ptp_m"].sel(station="mid"))},
            "amplitudes_20": {"time_domain": td, "energy": em,
                              "energy_cycles": [c.to_dict() for c in cycles],
                              "paper": {m: dict(zip(paper.COMPONENTS, v, strict=True))
                                        for m, v in paper.AMPLITUDES_20[case].items()},
                              "relative_error": errors,
                              "time_domain_settled": td.get("settled")},
            "energy_unstable_modes_20": [c.label for c in cycles],
            "orbits_20": _orbits_summary(r["orbits"], td),
            "branches": _branches_summary(r.get("branches")),
        }
    return {"about": ABOUT, "icegallop_version": __version__,
            "date": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
            "cases_run": list(CASES),
            "quick": quick, "speeds_m_s": list(plan.speeds),
            "simulation_speeds_m_s": list(plan.simulation_speeds),
            "simulation": {"duration_s": plan.settings.duration, "dt_s": plan.settings.dt},
            "static_no_wind": {"sag_m": grav.sag_m, "paper_sag_m": paper.SAG_M,
                               "horizontal_tension_n": grav.horizontal_tension_n},
            "table4": table4,
            "table4_max_error_vs_criepi": max(abs(r["error_vs_criepi"]) for r in table4),
            "table4_order_and_labels_match": all(r["label"] == r["paper_label"]
                                                 for r in table4),
            "cases": cases}


