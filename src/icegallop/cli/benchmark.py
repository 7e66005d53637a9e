"""``icegallop benchmark``: the paper's study and its report."""

from __future__ import annotations

from pathlib import Path

import click

from icegallop.cli.common import (
    PROGRESS_HELP,
    QUIET,
    TERMS,
    check_directory,
    check_workers,
    handle_errors,
)
from icegallop.cli.group import main


@main.command(epilog=TERMS)
@click.option("--out", "out_dir", type=str, default="benchmark-report",
              show_default=True, help="Output directory.")
@click.option("--quick", is_flag=True, help="Fewer speeds and short simulations (~1 minute).")
@click.option("--workers", type=int, help="Processes for the time-domain runs.")
@click.option("--scheduler", help="Run the time-domain runs on this Dask scheduler.")
@click.option("--progress/--no-progress", default=None,
              help=PROGRESS_HELP)
@QUIET
@handle_errors
def benchmark(out_dir: str, quick: bool, workers: int | None, scheduler: str | None,
              progress: bool | None) -> None:
    """Reproduce the paper's whole comparison and write report.html and summary.json."""
    from icegallop.study.benchmark import run_benchmark

    check_workers(workers)
    check_directory(out_dir, "--out")
    if scheduler:
        from icegallop.study.sweep import connect

        connect(scheduler).close()
    from icegallop import progress as shown

    def log(message: str) -> None:
        if shown.mode() != "off":
            click.echo(f"icegallop benchmark: {message}", err=True)

    s = run_benchmark(Path(out_dir), quick=quick, workers=workers, scheduler=scheduler,
                      log=log)
    click.echo(f"benchmark study ({'quick' if quick else 'full'}) in {s['wall_time_s']:.0f} s")
    click.echo(f"  Table 4: labels and order match: {s['table4_order_and_labels_match']}, "
               f"largest error vs CRIEPI {100 * s['table4_max_error_vs_criepi']:.2f} %")
    for case, c in s["cases"].items():
        for text in benchmark_case_lines(case, c):
            click.echo(text)
    click.echo(f"report: {Path(out_dir) / 'report.html'}")


def benchmark_case_lines(case: str, c: dict) -> list[str]:
    """What the benchmark found for one ice case, one method per line: the three methods
    answer different questions and are never run together into one list of numbers."""
    o = c["onset_m_s"]
    amp = c["amplitudes_20"]
    td, em, paper = amp["time_domain"], amp["energy"], amp["paper"]
    onset = "none up to 20 m/s" if o["stability"] is None else f"{o['stability']:.2f} m/s"
    out = [f"  {case} (ice {c['ice_angle_deg']:+g} deg): galloping onset {onset} (paper "
           f"{o['paper']:g} m/s); at 20 m/s, vertical peak-to-peak at midspan:"]
    from icegallop.study.benchmark import one_amplitude, window_spread

    if not td:
        tdt = "no run at 20 m/s"
    elif one_amplitude(td):
        tdt = f"{td['vertical_ptp_m']:.2f} m (settled)"
    else:
        w = td["windows"]["vertical_ptp_m"]
        why = "" if not td.get("settled") else (
            f": its windows differ by up to "
            f"{100 * window_spread(td):.0f} %")
        tdt = (f"{w['min']:.2f} to {w['max']:.2f} m over windows of ~10 periods (not "
               f"settled{why}; {td['vertical_ptp_m']:.2f} m over the whole tail)")
    out.append(f"    time domain:     {tdt}; paper (CRIEPI) "
               f"{paper['CRIEPI']['vertical_ptp_m']:g} m")
    orbits = c.get("orbits_20", {}).get("orbits", [])
    stable = [f"{x['vertical_ptp_m']:.2f} m" for x in orbits if x["stable"]]
    unstable = len(orbits) - len(stable)
    if stable:
        each = " and ".join(stable) if len(stable) < 3 else ", ".join(stable)
        ort = (f"{len(stable)} stable: {each}" + (f" ({unstable} unstable not listed)"
                                                 if unstable else ""))
    else:
        ort = f"none stable ({unstable} unstable found)" if orbits else "none found"
    out.append(f"    periodic orbits: {ort}")
    if em:
        from icegallop.glossary import VERDICT_WORDS

        verdict = em.get("verdict") or "not assessed"
        words = VERDICT_WORDS.get(verdict)
        emt = (f"{em['vertical_ptp_m']:.2f} m, the cycle of the {em['mode']} mode nearest "
               f"the time-domain frequency (verdict: {verdict}"
               + (f": {words})" if words else ")"))
    else:
        emt = "no cycle"
    out.append(f"    energy method:   {emt}; paper (POLIMI) "
               f"{paper['POLIMI']['vertical_ptp_m']:g} m")
    return out
