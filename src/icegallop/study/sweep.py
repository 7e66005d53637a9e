"""Sweeps: independent cases over wind speed and ice angle, run locally or on Dask.

A sweep is a list of :class:`Task` — one per (ice angle, wind speed) for ``simulate``,
one per ice angle (covering all the speeds by continuation) for ``static``,
``stability`` and ``energy``. A ``simulate`` sweep may be an **ensemble** in turbulence:
one run per (ice angle, turbulence intensity, wind speed, seed), the seed giving both the
turbulent field and the initial perturbation; the combined dataset then has ``turbulence``
and ``seed`` dimensions and the ensemble statistics of the peak-to-peak across the seeds
(:func:`ensemble_statistics`). Tasks run in local processes by default, or on an existing
Dask distributed cluster when a scheduler address is given; the workers only compute and
return an :class:`xarray.Dataset`, and the client writes it, so the workers need no
shared output directory (coefficient tables given as files must be readable on them).

Persistence: every finished task is written atomically to ``DIR/cases/<key>.nc`` and
recorded in ``DIR/manifest.json`` (also written atomically). Re-running the same sweep
skips the recorded cases, so a sweep killed halfway loses only the cases in flight (and
removes the temporary files a kill may leave); a different sweep in the same directory is
refused. At the end the cases are combined into
``DIR/combined.nc`` over the swept dimensions.
"""

from __future__ import annotations

import contextlib
import dataclasses
import hashlib
import json
import os
import threading
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import xarray as xr

from icegallop import interrupt
from icegallop import progress as _progress
from icegallop.aero.wind import with_turbulence
from icegallop.analysis.timedomain import SimulationSettings
from icegallop.errors import CaseError
from icegallop.io.atomic import write_json_atomic, write_netcdf_atomic
from icegallop.io.case import case_to_toml, parse_case_text
from icegallop.model.line import Line, Wind
from icegallop.study import ANALYSES
from icegallop.study.pool import (
    as_finished,
    check_stop,
    worker_pool,
)
from icegallop.study.registry import REGISTRY


@dataclass(frozen=True)
class Task:
    """One independent case of a sweep.

    Attributes
    ----------
    analysis : str
        One of ``simulate, energy, stability, static``.
    ice_angle : float
        [deg]
    speeds : tuple of float
        The wind speed (``simulate``) or all the speeds of the continuation [m/s].
    seed : int, optional
        Seed of an ensemble member: of its turbulent field and initial perturbation.
    turbulence : float, optional
        Turbulence intensity ``σ_u / U`` of an ensemble member [-].
    """

    analysis: str
    ice_angle: float
    speeds: tuple[float, ...]
    seed: int | None = None
    turbulence: float | None = None

    @property
    def key(self) -> str:
        """File-name key, e.g. ``simulate_icem10_U20`` or, in an ensemble,
        ``simulate_icem10_U20_I0.1_s3`` (m/p: minus/plus)."""
        tail = f"_U{self.speeds[0]:g}" if REGISTRY[self.analysis].per_speed else ""
        if self.seed is not None:
            tail += f"_I{self.turbulence:g}_s{self.seed}"
        return f"{self.analysis}_ice{self.ice_angle:+g}{tail}".replace("+", "p").replace("-", "m")


@dataclass(frozen=True)
class Sweep:
    """A sweep of one analysis over wind speeds and ice angles.

    Parameters
    ----------
    line : Line
        The base case.
    analysis : str
        One of ``simulate, energy, stability, static``.
    speeds : tuple of float
        Wind speeds [m/s] (default: the case's).
    ice_angles : tuple of float
        Ice angles [deg] (default: the case's).
    settings : SimulationSettings
        For ``simulate``.
    seeds : tuple of int
        ``simulate`` only: an ensemble over these seeds (each one seeds the turbulent field
        and the initial perturbation of its run).
    turbulence : tuple of float
        ``simulate`` only: an ensemble over these turbulence intensities ``σ_u / U``
        (:func:`~icegallop.aero.wind.with_turbulence`; default: the case's).

    With ``seeds`` or ``turbulence`` the sweep is an ensemble; given only one of them, the
    seeds default to the case's ``[wind.turbulence] seed`` (0 without one) and the
    intensities to the case's.
    """

    line: Line
    analysis: str
    speeds: tuple[float, ...] = ()
    ice_angles: tuple[float, ...] = ()
    settings: SimulationSettings = field(default_factory=SimulationSettings)
    seeds: tuple[int, ...] = ()
    turbulence: tuple[float, ...] = ()

    def __post_init__(self) -> None:
        if self.analysis not in ANALYSES:
            raise CaseError("--analysis", f"must be one of {', '.join(ANALYSES)}, got "
                                          f"{self.analysis!r}")
        try:
            speeds = Wind(tuple(self.speeds) or self.line.wind.speeds).speeds
        except CaseError as exc:
            raise CaseError("--speeds", exc.problem) from None
        angles = tuple(float(a) for a in (self.ice_angles or (self.line.ice.angle,)))
        if not all(np.isfinite(angles)):
            raise CaseError("--ice-angles", "must be finite numbers")
        if len(set(angles)) != len(angles):
            raise CaseError("--ice-angles", "must not repeat")
        object.__setattr__(self, "speeds", speeds)
        object.__setattr__(self, "ice_angles", angles)
        self._check_ensemble()

    def _check_ensemble(self) -> None:
        seeds, levels = tuple(self.seeds), tuple(self.turbulence)
        if not seeds and not levels:
            return
        if self.analysis != "simulate":
            raise CaseError("--seeds" if seeds else "--turbulence",
                            f"an ensemble is for -a simulate, not {self.analysis}")
        for v in seeds:
            if isinstance(v, bool) or not isinstance(v, int | np.integer) or v < 0:
                raise CaseError("--seeds", f"must be whole numbers >= 0, got {v!r}")
        case = self.line.wind.turbulence
        if not levels:
            if case is None:
                raise CaseError("--seeds", "the case has no [wind.turbulence]: give the "
                                           "intensities with --turbulence")
            levels = (case.intensity,)
        levels = tuple(_intensity(self.line, v) for v in levels)
        seeds = tuple(int(v) for v in seeds) or ((case.seed if case else 0),)
        for key, values in (("--seeds", seeds), ("--turbulence", levels)):
            if len(set(values)) != len(values):
                raise CaseError(key, "must not repeat")
        object.__setattr__(self, "seeds", seeds)
        object.__setattr__(self, "turbulence", levels)

    @property
    def ensemble(self) -> bool:
        """The sweep runs an ensemble over seeds and turbulence intensities."""
        return bool(self.seeds)

    def tasks(self) -> list[Task]:
        """The independent cases, in a stable order."""
        if self.ensemble:
            return [Task(self.analysis, a, (s,), seed, level) for a in self.ice_angles
                    for level in self.turbulence for s in self.speeds for seed in self.seeds]
        if REGISTRY[self.analysis].per_speed:
            return [Task(self.analysis, a, (s,)) for a in self.ice_angles for s in self.speeds]
        return [Task(self.analysis, a, self.speeds) for a in self.ice_angles]

    def spec(self) -> dict:
        """Everything that determines the results, readable (the tables' data included)."""
        from icegallop.aero.polynomial import PolynomialLaw
        from icegallop.aero.table import load_table

        # a polynomial law is its own description; a table file is described by its data
        refs = sorted(set(self.line.ice.table_names(self.line.bundle.subconductors)), key=str)
        tables = {str(t): t.to_toml() if isinstance(t, PolynomialLaw) else load_table(t).to_csv()
                  for t in refs}
        spec = {"case": case_to_toml(self.line), "tables": tables, "analysis": self.analysis,
                "speeds": list(self.speeds), "ice_angles": list(self.ice_angles),
                "settings": dataclasses.asdict(self.settings)
                if REGISTRY[self.analysis].per_speed else None}
        if self.ensemble:  # only then: the fingerprints of other sweeps stay as they were
            spec.update(seeds=list(self.seeds), turbulence=list(self.turbulence))
        return spec

    def fingerprint(self) -> str:
        """Hash of :meth:`spec`."""
        return _hash(self.spec())


def _intensity(line: Line, value) -> float:
    """A checked turbulence intensity of an ensemble (errors name ``--turbulence``)."""
    t = with_turbulence(line.wind, value, keys=("--turbulence", "--seeds")).turbulence
    return 0.0 if t is None else t.intensity


def _hash(spec: dict) -> str:
    return hashlib.sha256(json.dumps(spec, sort_keys=True).encode()).hexdigest()[:16]


def _differences(old: dict, new: dict) -> list[str]:
    """What differs between two sweep specifications, in words."""
    out = []
    for key in ("analysis", "speeds", "ice_angles", "seeds", "turbulence"):
        if old.get(key) != new.get(key):
            out.append(f"{key.replace('_', ' ')} {old.get(key)} here, {new.get(key)} asked")
    so, sn = old.get("settings") or {}, new.get("settings") or {}
    for key in sorted(set(so) | set(sn)):
        if so.get(key) != sn.get(key):
            out.append(f"{key} {so.get(key)} here, {sn.get(key)} asked")
    if old.get("case") != new.get("case"):
        lo = set(str(old.get("case", "")).splitlines())
        changed = [ln for ln in str(new.get("case", "")).splitlines() if ln not in lo]
        out.append("the case (" + ("; ".join(changed[:3]) or "lines removed") + ")")
    if old.get("tables") != new.get("tables"):
        out.append("the coefficient tables' data")
    return out


def run_task(task: Task, case_text: str, settings: dict) -> xr.Dataset:
    """Compute one task (runs in a worker process); returns its dataset.

    The line travels as case-file text; coefficient tables that are files (not built-ins)
    must be readable at the same path on the workers.
    """
    line = parse_case_text(case_text).with_ice_angle(task.ice_angle)
    sim = SimulationSettings(**_tuples(settings))
    if task.seed is not None:  # an ensemble member: its field and perturbation
        line = dataclasses.replace(line, wind=with_turbulence(line.wind, task.turbulence,
                                                              task.seed))
        sim = dataclasses.replace(sim, seed=task.seed)
    result = REGISTRY[task.analysis].run(line, task.speeds, sim)
    ds = result.to_xarray()
    ds.attrs.update({"task": task.key, "analysis": task.analysis, "ice_angle_deg":
                     task.ice_angle, "case": case_to_toml(line),
                     "diagnostics": json.dumps(_jsonable(result.diagnostics.to_dict()))})
    return ds


def _jsonable(obj):
    from icegallop.io.jsonable import jsonable

    return jsonable(obj)


def _tuples(settings: dict) -> dict:
    out = dict(settings)
    if "stations" in out:
        out["stations"] = tuple(tuple(s) for s in out["stations"])
    return out


def _summary_dataset(ds: xr.Dataset, task: Task) -> xr.Dataset:
    """What a task contributes to the combined dataset (simulations: the statistics)."""
    spec = REGISTRY[task.analysis]
    keep = spec.summary_vars(ds) if spec.summary_vars else list(ds.data_vars)
    out = ds[keep]
    out = out.drop_vars([c for c in out.coords if c not in out.dims and c not in
                         ("mode_label",)], errors="ignore")
    if spec.per_speed:
        out = out.expand_dims(speed=[task.speeds[0]])
    if task.seed is not None:
        out = out.expand_dims(seed=[task.seed]).expand_dims(turbulence=[task.turbulence])
    out.attrs = {}
    if "mode_label" in out.coords:  # labels differ between ice angles: keep per angle
        out = out.reset_coords("mode_label")
    return out.expand_dims(ice_angle=[task.ice_angle])


@dataclass
class SweepReport:
    """What :func:`run_sweep` did.

    Attributes
    ----------
    out : Path
    done_before : list of str
        Keys found finished and skipped.
    computed : list of str
        Keys computed in this run.
    combined : xarray.Dataset
    wall_time_s : float
    """

    out: Path
    done_before: list[str]
    computed: list[str]
    combined: xr.Dataset
    wall_time_s: float


def run_sweep(sweep: Sweep, out: str | Path, *, scheduler: str | None = None,
              workers: int | None = None, progress: bool = False,
              on_done: Callable[[str], None] | None = None,
              stop: threading.Event | None = None, note_kept: bool = True) -> SweepReport:
    """Run (or resume) a sweep, writing every case as it finishes.

    Parameters
    ----------
    sweep : Sweep
    out : path
        Output directory (created).
    scheduler : str, optional
        Address of a Dask distributed scheduler (``tcp://HOST:PORT``); default: local
        processes.
    workers : int, optional
        Local worker processes (default: all cores).
    progress : bool
        Show the progress (cases done / total and an ETA: a bar on a terminal, a line every
        few seconds otherwise) where the program has not set up :mod:`icegallop.progress`
        itself; the sweep reports to it in any case.
    on_done : callable, optional
        Called with every key as it is written.
    stop : threading.Event, optional
        Set by another thread to stop the sweep as Ctrl-C does (``KeyboardInterrupt``;
        the finished cases are kept).
    note_kept : bool
        On Ctrl-C, say which cases are kept (:func:`icegallop.interrupt.kept`).

    Returns
    -------
    SweepReport

    Raises
    ------
    CaseError
        If ``out`` holds a different sweep.
    """
    out = Path(out)
    (out / "cases").mkdir(parents=True, exist_ok=True)
    manifest_path = out / "manifest.json"
    spec = sweep.spec()
    fp = _hash(spec)
    if manifest_path.exists():
        manifest = json.loads(manifest_path.read_text())
        if manifest.get("fingerprint") != fp:
            diff = _differences(manifest.get("spec") or {}, spec) or ["its settings"]
            raise CaseError("--out", f"{out} holds a different sweep ({manifest.get('analysis')}"
                                     f" of {manifest.get('case')}): " + "; ".join(diff) +
                                     ". Use another directory, or remove this one to start "
                                     "again")
    else:
        manifest = {"fingerprint": fp, "case": sweep.line.name, "analysis": sweep.analysis,
                    "speeds": list(sweep.speeds), "ice_angles": list(sweep.ice_angles),
                    "spec": spec, "done": {}}
        write_json_atomic(manifest_path, manifest)
    # temporary files of a run that was killed while writing: never a finished case
    for stale in [*out.glob(".*.tmp"), *(out / "cases").glob(".*.tmp")]:
        stale.unlink(missing_ok=True)
    tasks = sweep.tasks()
    done = {k for k, f in manifest["done"].items() if (out / "cases" / f).exists()}
    todo = [t for t in tasks if t.key not in done]
    case_text = case_to_toml(sweep.line)
    settings = dataclasses.asdict(sweep.settings)
    t0 = time.perf_counter()
    computed: list[str] = []
    shown = contextlib.nullcontext()
    if progress and not _progress.configured():
        shown = _progress.display("auto")

    def finish(task: Task, ds: xr.Dataset, bar: _progress.Task) -> None:
        name = f"{task.key}.nc"
        write_netcdf_atomic(ds, out / "cases" / name)
        manifest["done"][task.key] = name
        write_json_atomic(manifest_path, manifest)
        computed.append(task.key)
        bar.advance(note=f"last done {task.key}")
        if on_done is not None:
            on_done(task.key)

    try:
        with shown, _progress.task(f"{sweep.analysis} sweep of {sweep.line.name}",
                                   total=len(tasks), unit="cases",
                                   initial=len(tasks) - len(todo)) as bar:
            for task, ds in _execute(todo, case_text, settings, scheduler, workers, stop):
                finish(task, ds, bar)
    except KeyboardInterrupt:
        kept = len(done) + len(computed)
        if kept and note_kept:
            interrupt.kept(f"{kept} of {len(tasks)} {sweep.analysis} cases in "
                           f"{out / 'cases'} (the same command resumes the rest)")
        raise
    combined = combine(out, tasks)
    write_netcdf_atomic(combined, out / "combined.nc")
    return SweepReport(out=out, done_before=sorted(done), computed=computed, combined=combined,
                       wall_time_s=time.perf_counter() - t0)


def _execute(tasks: list[Task], case_text: str, settings: dict, scheduler: str | None,
             workers: int | None, stop: threading.Event | None = None
             ) -> Iterable[tuple[Task, xr.Dataset]]:
    if not tasks:
        return
    if scheduler:
        yield from _execute_dask(tasks, case_text, settings, scheduler, stop)
        return
    n = min(workers or os.cpu_count() or 1, len(tasks))
    with worker_pool(n) as pool:
        for i, result in as_finished(pool, [(run_task, (t, case_text, settings))
                                            for t in tasks], stop):
            yield tasks[i], result



#: seconds to wait for a Dask scheduler to answer
DASK_TIMEOUT = 10.0


def _execute_dask(tasks: list[Task], case_text: str, settings: dict, scheduler: str,
                  stop: threading.Event | None = None) -> Iterable[tuple[Task, xr.Dataset]]:
    from distributed import as_completed as dask_completed

    client = connect(scheduler)
    futures = {client.submit(run_task, t, case_text, settings, pure=False): t for t in tasks}
    try:
        for fut in dask_completed(futures, loop=client.loop):
            check_stop(stop)
            yield futures[fut], fut.result()
    except BaseException:
        client.cancel(list(futures))
        raise
    finally:
        client.close()


def connect(scheduler: str):
    """A Dask client for ``scheduler``, or a one-line :class:`CaseError` saying why not.

    Parameters
    ----------
    scheduler : str
        ``tcp://HOST:PORT`` (``HOST:PORT`` is taken as TCP).

    Raises
    ------
    CaseError
        When the address is malformed, nothing answers there within ``DASK_TIMEOUT``
        seconds, or what answers is not a Dask scheduler.
    """
    import logging
    from urllib.parse import urlsplit

    from distributed import Client

    address = scheduler if "://" in scheduler else f"tcp://{scheduler}"
    parts = urlsplit(address)
    try:
        port = parts.port
    except ValueError:
        port = None
    if parts.scheme not in ("tcp", "tls", "inproc", "ws", "wss") or not parts.hostname or \
            port is None:
        raise CaseError("--scheduler", f"{scheduler!r} is not a scheduler address; expected "
                                       "tcp://HOST:PORT")
    quiet = logging.getLogger("distributed")
    level = quiet.level
    quiet.setLevel(logging.CRITICAL)  # the one-line error below says it all
    try:
        kind = _probe(address)
    except Exception as exc:  # a refused connection, a timeout, garbage from another service
        reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        if isinstance(exc, MemoryError | UnicodeDecodeError) or "allocate" in reason:
            reason = "what answers there is not a Dask scheduler"
        raise CaseError("--scheduler", f"cannot use the Dask scheduler at {address}: "
                                       f"{reason}") from None
    finally:
        quiet.setLevel(level)
    if kind != "Scheduler":
        raise CaseError("--scheduler", f"what answers at {address} is a Dask {kind or 'service'}"
                                       ", not a scheduler")
    # only a scheduler that answered is given to a client: a client that fails half-way
    # leaves a global default and a finaliser that hangs at exit
    return Client(address, timeout=DASK_TIMEOUT, set_as_default=False)


def _probe(address: str) -> str:
    """Ask what answers at ``address`` (``"Scheduler"`` for a Dask scheduler).

    Runs the Dask handshake and an ``identity`` request on a private event loop, in a
    thread of its own so that it works inside a program that already runs one.
    """
    import asyncio
    import concurrent.futures

    from distributed.comm import connect as comm_connect

    async def ask() -> str:
        comm = await comm_connect(address, timeout=DASK_TIMEOUT)
        try:
            await comm.write({"op": "identity", "reply": True})
            reply = await asyncio.wait_for(comm.read(), DASK_TIMEOUT)
        finally:
            await comm.close()
        return reply.get("type", "") if isinstance(reply, dict) else ""

    with concurrent.futures.ThreadPoolExecutor(1) as pool:
        return pool.submit(asyncio.run, ask()).result()


def combine(out: str | Path, tasks: list[Task]) -> xr.Dataset:
    """Combine the finished cases of a sweep directory over the swept dimensions."""
    out = Path(out)
    parts = []
    for t in tasks:
        path = out / "cases" / f"{t.key}.nc"
        with xr.open_dataset(path, engine="h5netcdf") as ds:
            parts.append(_summary_dataset(ds.load(), t))
    combined = xr.combine_by_coords(parts, combine_attrs="drop")
    if "seed" in combined.dims:
        combined = combined.merge(ensemble_statistics(combined))
    manifest = json.loads((out / "manifest.json").read_text())
    combined.attrs = {"case": manifest["case"], "analysis": manifest["analysis"],
                      "fingerprint": manifest["fingerprint"]}
    return combined


#: the ensemble statistics across seeds, by name, with their quantile (None: not one)
ENSEMBLE_STATISTICS = {"mean": None, "min": 0.0, "max": 1.0, "p5": 0.05, "p50": 0.5,
                       "p95": 0.95}


def ensemble_statistics(combined: xr.Dataset) -> xr.Dataset:
    """Statistics of the peak-to-peak of an ensemble across its seeds.

    For every peak-to-peak result (``vertical_ptp_m``, ``horizontal_ptp_m``,
    ``rotation_ptp_deg``) with a ``seed`` dimension: its mean, smallest, largest and the
    5, 50 and 95 % percentiles across the seeds (linear interpolation between the order
    statistics, :func:`numpy.percentile`'s default), named e.g.
    ``vertical_ptp_ensemble_p95_m``, at every station, speed, intensity and ice angle.

    Parameters
    ----------
    combined : xarray.Dataset
        A combined ensemble, with a ``seed`` dimension.

    Returns
    -------
    xarray.Dataset
        The statistics, without the ``seed`` dimension.
    """
    out = {}
    for name in (v for v in combined.data_vars if "seed" in combined[v].dims and
                 v.rsplit("_", 1)[0].endswith("_ptp")):
        x = combined[name]
        base, unit = name.rsplit("_", 1)
        for stat, q in ENSEMBLE_STATISTICS.items():
            if q is None:
                y = x.mean("seed")
            else:
                y = x.quantile(q, dim="seed").drop_vars("quantile")
            y.attrs = {"units": x.attrs.get("units", unit),
                       "long_name": f"{stat} of {name} across {combined.sizes['seed']} seeds"}
            out[f"{base}_ensemble_{stat}_{unit}"] = y
    return xr.Dataset(out)


def results_table(combined: xr.Dataset, station: str = "mid") -> list[dict]:
    """The sweep's results as rows: one per ice angle (and wind speed, where the results
    vary with it), the values at ``station`` where there are stations.

    Only scalar results per row are kept (onsets, peak-to-peak, static displacements,
    tensions); per-mode curves stay in the combined dataset. An ensemble has one row per
    ice angle, turbulence intensity and speed, with the number of ``seeds`` and the
    ensemble statistics (:func:`ensemble_statistics`); the runs one by one stay in the
    combined dataset.
    """
    ds = combined
    if "station" in ds.dims:
        names = [str(s) for s in ds.station.values]
        ds = ds.sel(station=station if station in names else names[0])
    row_dims = ("ice_angle", "turbulence", "speed")
    keep = [v for v in ds.data_vars if set(ds[v].dims) <= set(row_dims)
            and ds[v].dtype.kind in "fiub"]
    if not keep:
        return []
    table = ds[keep].drop_vars([c for c in ds[keep].coords if c not in row_dims])
    dims = [d for d in row_dims if d in table.dims]
    names = {"ice_angle": "ice_angle_deg", "turbulence": "turbulence_intensity",
             "speed": "wind_m_s"}
    rows = []
    for idx in np.ndindex(*(table.sizes[d] for d in dims)):
        at = dict(zip(dims, idx, strict=True))
        point = table.isel(at)
        row = {names[d]: float(point[d]) for d in dims}
        if "seed" in ds.dims:
            row["seeds"] = int(ds.sizes["seed"])
        for v in keep:
            value = point[v].values.item()
            row[v] = bool(value) if table[v].dtype.kind == "b" else value
        rows.append(row)
    return rows
