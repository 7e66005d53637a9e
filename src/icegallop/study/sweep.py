"""Sweeps: independent cases over wind speed and ice angle, run locally or on Dask.

A sweep is a list of :class:`Task` — one per (ice angle, wind speed) for ``simulate``,
one per ice angle (covering all the speeds by continuation) for ``static``,
``stability`` and ``energy``. Tasks run in local processes by default, or on an existing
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
import multiprocessing
import os
import tempfile
import time
from collections.abc import Callable, Iterable
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import xarray as xr

from icegallop.analysis.timedomain import SimulationSettings, write_netcdf_atomic
from icegallop.errors import CaseError
from icegallop.io.case import case_to_toml, parse_case
from icegallop.model.line import Line, Wind
from icegallop.study import ANALYSES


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
    """

    analysis: str
    ice_angle: float
    speeds: tuple[float, ...]

    @property
    def key(self) -> str:
        """File-name key, e.g. ``simulate_icem10_U20`` (m/p: minus/plus)."""
        tail = f"_U{self.speeds[0]:g}" if self.analysis == "simulate" else ""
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
    """

    line: Line
    analysis: str
    speeds: tuple[float, ...] = ()
    ice_angles: tuple[float, ...] = ()
    settings: SimulationSettings = field(default_factory=SimulationSettings)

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

    def tasks(self) -> list[Task]:
        """The independent cases, in a stable order."""
        if self.analysis == "simulate":
            return [Task(self.analysis, a, (s,)) for a in self.ice_angles for s in self.speeds]
        return [Task(self.analysis, a, self.speeds) for a in self.ice_angles]

    def fingerprint(self) -> str:
        """Hash of everything that determines the results (the tables' data included)."""
        from icegallop.aero.table import load_table

        tables = [load_table(t).to_csv() for t in
                  sorted(set(self.line.ice.table_names(self.line.bundle.subconductors)))]
        spec = {"case": case_to_toml(self.line), "tables": tables, "analysis": self.analysis,
                "speeds": self.speeds, "ice_angles": self.ice_angles,
                "settings": dataclasses.asdict(self.settings) if self.analysis == "simulate"
                else None}
        return hashlib.sha256(json.dumps(spec, sort_keys=True).encode()).hexdigest()[:16]


def run_task(task: Task, case_text: str, settings: dict) -> xr.Dataset:
    """Compute one task (runs in a worker process); returns its dataset.

    The line travels as case-file text; coefficient tables that are files (not built-ins)
    must be readable at the same path on the workers.
    """
    line = load_line_text(case_text).with_ice_angle(task.ice_angle)
    if task.analysis == "simulate":
        from icegallop.analysis.timedomain import simulate

        res = simulate(line, task.speeds[0], SimulationSettings(**_tuples(settings)))
        ds = res.to_dataset()
    elif task.analysis == "static":
        from icegallop.analysis.static import static_wind

        ds = _static_dataset(static_wind(line, task.speeds))
    elif task.analysis == "stability":
        from icegallop.analysis.stability import stability

        ds = _stability_dataset(stability(line, task.speeds))
    else:
        from icegallop.analysis.energy import energy_balance

        ds = _energy_dataset(energy_balance(line, task.speeds))
    ds.attrs.update({"task": task.key, "analysis": task.analysis, "ice_angle_deg":
                     task.ice_angle, "case": case_to_toml(line)})
    return ds


def _tuples(settings: dict) -> dict:
    out = dict(settings)
    if "stations" in out:
        out["stations"] = tuple(tuple(s) for s in out["stations"])
    return out


def _station_dataset(speeds, stations: dict[str, dict[str, np.ndarray]]) -> xr.Dataset:
    names = list(stations)
    data = {k: (("station", "speed"), np.array([stations[s][k] for s in names]),
                {"units": _unit(k)})
            for k in next(iter(stations.values()))}
    return xr.Dataset(data, coords={"station": names, "speed": ("speed", np.asarray(speeds),
                                                                 {"units": "m/s"})})


def _unit(key: str) -> str:
    return "deg" if key.endswith("_deg") else "m" if key.endswith("_m") else "-"


def _static_dataset(res) -> xr.Dataset:
    ds = _station_dataset(res.speeds, {s: res.station(s) for s in ("quarter", "mid")})
    t = res.tensions()
    ds["max_tension_n"] = (("speed",), t.max(axis=(1, 2)), {"units": "N"})
    ds["mean_tension_n"] = (("speed",), t.mean(axis=(1, 2)), {"units": "N"})
    return ds


def _stability_dataset(res) -> xr.Dataset:
    labels = [m.label for m in res.modes]
    return xr.Dataset(
        {"frequency_hz": (("mode", "speed"), res.frequency_hz, {"units": "Hz"}),
         "damping_ratio": (("mode", "speed"), res.damping_ratio, {"units": "-"}),
         "onset_speed_m_s": ((), np.nan if res.onset_speed is None else res.onset_speed)},
        coords={"mode": np.arange(len(labels)), "mode_label": ("mode", labels),
                "speed": ("speed", res.speeds, {"units": "m/s"})},
        attrs={"onset_mode": res.onset_mode or ""})


def _energy_dataset(res) -> xr.Dataset:
    ds = _station_dataset(res.speeds, res.envelope())
    ds["onset_speed_m_s"] = ((), np.nan if res.onset_speed is None else res.onset_speed)
    return ds


def _summary_dataset(ds: xr.Dataset, task: Task) -> xr.Dataset:
    """What a task contributes to the combined dataset (simulations: the statistics)."""
    if task.analysis == "simulate":
        keep = [v for v in ds.data_vars if ds[v].dims == ("station",)]
        out = ds[keep].drop_vars([c for c in ds.coords if c not in ("station",)],
                                 errors="ignore")
        out = out.expand_dims(speed=[task.speeds[0]])
        out.attrs = {}
    else:
        out = ds.copy()
        out.attrs = {}
        if "mode_label" in out.coords:  # labels differ between ice angles: keep per angle
            out = out.reset_coords("mode_label")
    return out.expand_dims(ice_angle=[task.ice_angle])


def _write_json_atomic(obj: dict, path: Path) -> None:
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    with os.fdopen(fd, "w") as fh:
        json.dump(obj, fh, indent=1)
    os.replace(tmp, path)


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
              on_done: Callable[[str], None] | None = None) -> SweepReport:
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
        Progress bar with cases done / total and an ETA (stderr).
    on_done : callable, optional
        Called with every key as it is written.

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
    fp = sweep.fingerprint()
    if manifest_path.exists():
        manifest = json.loads(manifest_path.read_text())
        if manifest.get("fingerprint") != fp:
            raise CaseError("--out", f"{out} holds a different sweep "
                                     f"({manifest.get('analysis')} of {manifest.get('case')}); "
                                     "use another directory or remove it")
    else:
        manifest = {"fingerprint": fp, "case": sweep.line.name, "analysis": sweep.analysis,
                    "speeds": list(sweep.speeds), "ice_angles": list(sweep.ice_angles),
                    "done": {}}
        _write_json_atomic(manifest, manifest_path)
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
    bar = None
    if progress and todo:
        from tqdm import tqdm

        bar = tqdm(total=len(tasks), initial=len(tasks) - len(todo), unit="case",
                   desc=f"{sweep.analysis} sweep", dynamic_ncols=True)

    def finish(task: Task, ds: xr.Dataset) -> None:
        name = f"{task.key}.nc"
        write_netcdf_atomic(ds, out / "cases" / name)
        manifest["done"][task.key] = name
        _write_json_atomic(manifest, manifest_path)
        computed.append(task.key)
        if bar is not None:
            bar.update(1)
        if on_done is not None:
            on_done(task.key)

    try:
        for task, ds in _execute(todo, case_text, settings, scheduler, workers):
            finish(task, ds)
    finally:
        if bar is not None:
            bar.close()
    combined = combine(out, tasks)
    write_netcdf_atomic(combined, out / "combined.nc")
    return SweepReport(out=out, done_before=sorted(done), computed=computed, combined=combined,
                       wall_time_s=time.perf_counter() - t0)


def _execute(tasks: list[Task], case_text: str, settings: dict, scheduler: str | None,
             workers: int | None) -> Iterable[tuple[Task, xr.Dataset]]:
    if not tasks:
        return
    if scheduler:
        from distributed import Client
        from distributed import as_completed as dask_completed

        with Client(scheduler) as client:
            futures = {client.submit(run_task, t, case_text, settings, pure=False): t
                       for t in tasks}
            for fut in dask_completed(futures):
                yield futures[fut], fut.result()
        return
    n = min(workers or os.cpu_count() or 1, len(tasks))
    with _single_threaded_blas(), ProcessPoolExecutor(
            max_workers=n, mp_context=multiprocessing.get_context("spawn")) as pool:
        futures = {pool.submit(run_task, t, case_text, settings): t for t in tasks}
        for fut in as_completed(futures):
            yield futures[fut], fut.result()


#: what Dask's worker processes set: one BLAS/OpenMP thread per process
SINGLE_THREAD_ENV = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1",
                     "MKL_NUM_THREADS": "1"}


@contextlib.contextmanager
def _single_threaded_blas():
    """Start local workers as Dask starts its own: fresh processes, one BLAS thread each.

    Processes on every core do not oversubscribe them with BLAS threads, and the round-off
    of threaded linear algebra (static solve, eigenvalues) is that of a Dask worker, so a
    local sweep and a cluster sweep give the same numbers bit for bit. The variables only
    take effect in spawned processes (BLAS reads them when it loads).
    """
    saved = {k: os.environ.get(k) for k in SINGLE_THREAD_ENV}
    os.environ.update(SINGLE_THREAD_ENV)
    try:
        yield
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


def combine(out: str | Path, tasks: list[Task]) -> xr.Dataset:
    """Combine the finished cases of a sweep directory over the swept dimensions."""
    out = Path(out)
    parts = []
    for t in tasks:
        path = out / "cases" / f"{t.key}.nc"
        with xr.open_dataset(path, engine="h5netcdf") as ds:
            parts.append(_summary_dataset(ds.load(), t))
    combined = xr.combine_by_coords(parts, combine_attrs="drop")
    manifest = json.loads((out / "manifest.json").read_text())
    combined.attrs = {"case": manifest["case"], "analysis": manifest["analysis"],
                      "fingerprint": manifest["fingerprint"]}
    return combined


def load_line_text(text: str) -> Line:
    """Parse case-file text (helper for workers and tests)."""
    import tomllib

    return parse_case(tomllib.loads(text))
