"""``icegallop design``: search the places and sizes of anti-galloping devices."""

from __future__ import annotations

from pathlib import Path

import click

from icegallop.cli.common import (
    CASE,
    JSON,
    PROGRESS_HELP,
    QUIET,
    TERMS,
    check_directory,
    check_workers,
    emit_json,
    handle_errors,
    load_line,
)
from icegallop.cli.group import main
from icegallop.io.options import parse_speeds


def _bounds(text: str | None, option: str) -> tuple[float, float] | None:
    """``LOW:HIGH``, or one value ``V`` (fixed: ``V:V``); None when not given."""
    if text is None:
        return None
    from icegallop.errors import CaseError

    try:
        values = [float(v) for v in text.split(":")]
    except ValueError:
        values = []
    if len(values) not in (1, 2):
        raise CaseError(option, f"must be LOW:HIGH or one value, got {text!r}")
    return values[0], values[-1]


def _table(text: str | None) -> str | None:
    """A built-in table's name, or a CSV path made absolute (the workers may run
    elsewhere)."""
    if text is None:
        return None
    from icegallop.io.common import resolve_tables

    return resolve_tables(text, Path.cwd())


@main.command(epilog=TERMS)
@CASE
@click.option("--device", type=click.Choice(["pendulum", "mass", "interphase", "spoiler"]),
              default="pendulum", show_default=True,
              help="What to place: detuning pendulums, added masses, interphase spacers "
                   "(a circuit: where and between which adjacent phases) or air-flow "
                   "spoilers (where they start and how long; --coefficients).")
@click.option("--count", type=int, default=1, show_default=True, help="How many devices.")
@click.option("--objective", type=click.Choice(["onset", "amplitude", "clearance"]),
              default="onset", show_default=True,
              help="onset: raise the stability onset (the cheap screening); amplitude: "
                   "lower the largest time-domain amplitude at the top speed; clearance: "
                   "raise a circuit's smallest clearance between phases there.")
@click.option("--speeds", help="Wind speeds of the stability analysis [m/s]: START:STOP:STEP "
                               "or a comma list; the top one is the design wind (default: "
                               "the case's).")
@click.option("--mass", "mass_bounds", help="Bounds of a device's mass [kg], LOW:HIGH, or "
                                            "one value (fixed); default 2:40, an "
                                            "interphase spacer's 5:40.")
@click.option("--arm", "arm_bounds", help="Bounds of a pendulum's arm [m], LOW:HIGH "
                                          "(default 0.2:0.6).")
@click.option("--stiffness", "stiffness_bounds",
              help="Bounds of an interphase spacer's axial stiffness EA [N], LOW:HIGH "
                   "(default: fixed at 3.2e7, a 30 mm fibreglass rod).")
@click.option("--length", "length_bounds",
              help="Bounds of a spoiler's length, fractions of its span, LOW:HIGH "
                   "(default 0.05:1).")
@click.option("--coefficients", help="The spoilers' coefficient table: a built-in name or "
                                     "a CSV path (required for --device spoiler).")
@click.option("--generations", type=int, default=6, show_default=True,
              help="Generations of the differential evolution.")
@click.option("--population", type=int, default=6, show_default=True,
              help="Population per variable of the differential evolution.")
@click.option("--seed", type=int, default=0, show_default=True, help="Seed of the search.")
@click.option("--verify", type=int, default=2, show_default=True,
              help="Verify this many of the best designs in the time domain.")
@click.option("--duration", type=float, default=300.0, show_default=True,
              help="Time-domain runs (amplitude objective, verification) [s].")
@click.option("--dt", type=float, default=0.01, show_default=True,
              help="Their solver step [s].")
@click.option("--out", "out_dir", help="Journal directory (default: design-CASE-DEVICE); a "
                                       "search run again there resumes.")
@click.option("--scheduler", help="Evaluate on this Dask scheduler (tcp://HOST:PORT).")
@click.option("--workers", type=int, help="Local worker processes (default: all cores).")
@click.option("--progress/--no-progress", default=None, help=PROGRESS_HELP)
@JSON
@QUIET
@handle_errors
def design(case: str, device: str, count: int, objective: str, speeds: str | None,
           mass_bounds: str | None, arm_bounds: str | None, stiffness_bounds: str | None,
           length_bounds: str | None, coefficients: str | None, generations: int,
           population: int, seed: int, verify: int, duration: float, dt: float,
           out_dir: str | None, scheduler: str | None, workers: int | None,
           progress: bool | None, as_json: bool) -> None:
    """Search where to put COUNT devices and how large (differential evolution; resumable;
    local or Dask), with the best designs verified in the time domain.

    Prints the chosen design, the objective before and after, and the verification runs.
    """
    from icegallop import progress as prog
    from icegallop.study.design import DesignProblem, describe
    from icegallop.study.design import design as search

    check_workers(workers)
    line = load_line(case)
    problem = DesignProblem(line, device=device, count=count, objective=objective,
                            speeds=tuple(parse_speeds(speeds) or ()),
                            mass_bounds=_bounds(mass_bounds, "--mass"),
                            arm_bounds=_bounds(arm_bounds, "--arm"),
                            stiffness_bounds=_bounds(stiffness_bounds, "--stiffness"),
                            length_bounds=_bounds(length_bounds, "--length"),
                            coefficients=_table(coefficients),
                            duration=duration, dt=dt)
    out = Path(out_dir or f"design-{line.name}-{device}")
    check_directory(out, "--out")
    if scheduler:
        from icegallop.study.sweep import connect

        connect(scheduler).close()
    total = (generations + 1) * population * len(problem.bounds())
    with prog.task(f"design of {count} {device}(s) on {line.name}", total=total,
                   unit="designs") as t:
        def report(done: int, _total: int) -> None:
            t.set(done)

        res = search(problem, out, scheduler=scheduler, workers=workers,
                     generations=generations, population=population, seed=seed,
                     verify=verify, progress=report)
    d = res.to_dict()
    if as_json:
        emit_json(d)
        return
    unit = "m/s" if objective == "onset" else "m"
    what = {"onset": "onset", "amplitude": "largest vertical peak-to-peak",
            "clearance": "smallest clearance between phases"}[objective]
    c = res.diagnostics.counters
    click.echo(f"{line.name}: {count} {device}(s) by {objective}, {c['evaluations']} "
               f"candidates evaluated ({c['resumed']} from the journal), {c['designs']} "
               f"distinct designs, {c['computed']} analyses run now")
    click.echo(f"  {what} without them: {res.before['value']:.3f} {unit}"
               + (f" ({res.before.get('onset_mode')})" if res.before.get('onset_mode') else ""))
    click.echo(f"  {what} with the best:  {res.after['value']:.3f} {unit}"
               + (" (stable over all the speeds)" if res.after.get("stable") else "")
               + (f" ({res.after.get('onset_mode')})" if res.after.get('onset_mode') else ""))
    for dev in d["design"]:
        click.echo(f"    {describe(dev)}")
    if not res.improves:
        click.echo("  no design of these bounds does better than the line without devices")
    click.echo(f"  time domain at {problem.speeds[-1]:g} m/s, {duration:g} s:")
    for v in d["verification"]:
        label = "without devices" if not v["devices"] else \
            "; ".join(describe(x) for x in v["devices"])
        state = "settled" if v.get("settled") else "not settled: a motion still changing"
        click.echo(f"    {label}: {v['vertical_ptp_m']:.3f} m vertical peak-to-peak "
                   f"at its largest (at {v['station']}; {state})")
    click.echo(f"journal: {c['journal']}")
