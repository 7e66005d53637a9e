"""Aerodynamic coefficient tables of an iced sub-conductor.

A table gives ``C_D(α)``, ``C_L(α)`` and ``C_M(α)`` of one sub-conductor against the
angle of attack ``α`` [deg] of its iced profile (see :mod:`icegallop.conventions`),
based on the conductor diameter ``D`` (``C_M`` on ``D²``), over the whole circle. It is
read from a CSV file with the columns ``angle_deg,cd,cl,cm`` (``#`` starts a comment) and
interpolated by a periodic cubic spline, which has a continuous first (and second)
derivative — the aeroelastic stiffness and damping need ``dC/dα``.

A table is refused, with the reason and the line of the file, when a column is missing, a
value is not finite, the angles repeat or are not increasing, span more than one turn, the
data leave a gap across the seam wider than their largest spacing (they do not cover the
circle) or a hole inside it wider than :data:`~icegallop.bounds.MAX_TABLE_GAP_DEG`,
a coefficient exceeds :data:`~icegallop.bounds.MAX_COEFFICIENT` in magnitude, or the
drag is negative. Angles given over another turn than [−180, 180) (e.g. 0..360) are
wrapped.
"""

from __future__ import annotations

import csv
import io
import math
import warnings
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources
from pathlib import Path

import numpy as np

from icegallop.bounds import MAX_COEFFICIENT, MAX_TABLE_GAP_DEG, UNUSUAL_COEFFICIENT
from icegallop.errors import PlausibilityWarning, TableError

COLUMNS = ("angle_deg", "cd", "cl", "cm")


def periodic_spline(knots: np.ndarray, values: np.ndarray) -> np.ndarray:
    """The periodic cubic interpolating spline through ``values`` at ``knots``.

    The spline of :class:`scipy.interpolate.CubicSpline` with ``bc_type="periodic"``,
    computed with its own arithmetic, step for step (the knots' slopes from the condensed
    cyclic tridiagonal system by :func:`scipy.linalg.solve_banded`, then the cubic Hermite
    coefficients), so that the coefficients are scipy's bit for bit — here because
    importing :mod:`scipy.interpolate` costs more than every table a case reads.

    Parameters
    ----------
    knots : ndarray, shape (n + 1,)
        Increasing; the last is the first plus the period (n ≥ 2).
    values : ndarray, shape (n, k)
        At the first ``n`` knots (the last one's are the first's), ``k`` columns.

    Returns
    -------
    ndarray, shape (n, k, 4)
        On interval ``i`` the coefficients of ``(x − knots[i])**3, **2, **1, **0`` (the
        rows of :attr:`scipy.interpolate.PPoly.c`, interval by interval).
    """
    from scipy.linalg import solve_banded

    x = np.asarray(knots, dtype=float)
    dx = np.diff(x)
    out = np.empty((values.shape[0], values.shape[1], 4))
    for j in range(values.shape[1]):
        y = np.r_[values[:, j], values[0, j]]
        slope = np.diff(y) / dx
        s = _periodic_slopes(x, dx, slope, solve_banded)
        t = (s[:-1] + s[1:] - 2 * slope) / dx
        out[:, j, 0] = t / dx
        out[:, j, 1] = (slope - s[:-1]) / dx - t
        out[:, j, 2] = s[:-1]
        out[:, j, 3] = y[:-1]
    return out


def _periodic_slopes(x, dx, slope, solve_banded) -> np.ndarray:
    """The spline's first derivatives at the knots, as scipy's periodic CubicSpline."""
    n = x.size
    if n == 2:  # one interval of a periodic function: a constant
        return np.full(n, slope[0])
    if n == 3:
        t = (slope / dx).sum(0) / (1.0 / dx).sum(0)
        return np.full(n, t)
    A = np.zeros((3, n))
    b = np.empty(n)
    A[1, 1:-1] = 2 * (dx[:-1] + dx[1:])
    A[0, 2:] = dx[:-1]
    A[-1, :-2] = dx[1:]
    b[1:-1] = 3 * (dx[1:] * slope[:-1] + dx[:-1] * slope[1:])
    A = A[:, 0:-1]
    A[1, 0] = 2 * (dx[-1] + dx[0])
    A[0, 1] = dx[-1]
    b = b[:-1]
    a_m1_0, a_m1_m2 = dx[-2], dx[-1]
    a_m1_m1 = 2 * (dx[-1] + dx[-2])
    a_m2_m1, a_0_m1 = dx[-3], dx[0]
    b[0] = 3 * (dx[0] * slope[-1] + dx[-1] * slope[0])
    b[-1] = 3 * (dx[-1] * slope[-2] + dx[-2] * slope[-1])
    Ac = A[:, :-1]
    b1 = b[:-1]
    b2 = np.zeros_like(b1)
    b2[0] = -a_0_m1
    b2[-1] = -a_m2_m1
    m = b1.shape[0]
    s1 = solve_banded((1, 1), Ac, b1.reshape(m, -1), overwrite_ab=False, overwrite_b=False,
                      check_finite=False).reshape(b1.shape)
    s2 = solve_banded((1, 1), Ac, b2.reshape(m, -1), overwrite_ab=False, overwrite_b=False,
                      check_finite=False).reshape(b2.shape)
    s_m1 = ((b[-1] - a_m1_0 * s1[0] - a_m1_m2 * s1[-1])
            / (a_m1_m1 + a_m1_0 * s2[0] + a_m1_m2 * s2[-1]))
    s = np.empty(n)
    s[:-2] = s1 + s_m1 * s2
    s[-2] = s_m1
    s[-1] = s[0]
    return s


@dataclass(frozen=True, eq=False)
class CoefficientTable:
    """A periodic table of ``(C_D, C_L, C_M)`` against the angle of attack.

    Attributes
    ----------
    name : str
        Built-in name or file path.
    angle_deg : ndarray, shape (n,)
        Angles of attack [deg], strictly increasing, one period (no repeated seam point).
    cd, cl, cm : ndarray, shape (n,)
        Drag, lift and moment coefficients [-].
    knots : ndarray, shape (n+1,)
        Spline knots [rad], ``knots[-1] = knots[0] + 2π``.
    coef : ndarray, shape (n, 3, 4)
        Spline coefficients per interval and coefficient (cd, cl, cm), highest power
        first, in the local variable ``α − knots[i]`` [rad].
    """

    name: str
    angle_deg: np.ndarray
    cd: np.ndarray
    cl: np.ndarray
    cm: np.ndarray
    knots: np.ndarray
    coef: np.ndarray

    @classmethod
    def from_arrays(cls, angle_deg, cd, cl, cm, name: str = "table",
                    lines: list[int] | None = None) -> CoefficientTable:
        """Validate arrays and build the periodic spline.

        Parameters
        ----------
        angle_deg, cd, cl, cm : array_like, shape (n,)
            Angles [deg] and coefficients [-]. The angles may be given over any range of
            one turn (e.g. 0..360 or −180..180): they are wrapped into [−180, 180).
        name : str
            Used in error messages.
        lines : list of int, optional
            The line of the source file each row came from, for error messages (default:
            row numbers counted from 1).
        """
        a = np.asarray(angle_deg, dtype=float)
        cols = {"cd": np.asarray(cd, dtype=float), "cl": np.asarray(cl, dtype=float),
                "cm": np.asarray(cm, dtype=float)}
        if a.ndim != 1 or any(c.shape != a.shape for c in cols.values()):
            raise TableError(name, "angle_deg, cd, cl and cm must be columns of equal length")
        where = np.asarray(lines if lines is not None else np.arange(1, a.size + 1))
        word = "line" if lines is not None else "row"
        for key, c in {"angle_deg": a, **cols}.items():
            bad = np.flatnonzero(~np.isfinite(c))
            if bad.size:
                raise TableError(name, f"{key} is not finite at {word} {where[bad[0]]}")
        if a.size < 8:
            raise TableError(name, f"needs at least 8 angles over the circle, has {a.size}")
        steps = np.diff(a)
        if np.any(steps <= 0.0):
            i = int(np.flatnonzero(steps <= 0.0)[0])
            kind = "repeated" if steps[i] == 0.0 else "not increasing"
            raise TableError(name, f"angles {kind} at {word} {where[i + 1]} ({a[i]:g} then "
                                   f"{a[i + 1]:g} deg)")
        if a[-1] - a[0] > 360.0 + 1e-9:
            raise TableError(name, f"angles span more than one turn ({a[0]:g} to {a[-1]:g} "
                                   "deg)")
        if a[0] < -180.0 - 1e-9 or a[-1] > 180.0 + 1e-9:
            # one turn given in another range (0..360, -90..270): wrap into [-180, 180)
            wrapped = (a + 180.0) % 360.0 - 180.0
            if abs(a[-1] - a[0] - 360.0) < 1e-9:  # both ends of the turn: the same angle
                for key, c in cols.items():
                    if abs(c[0] - c[-1]) > 1e-6 * max(1.0, abs(c[0])):
                        raise TableError(name, f"{key} differs at {a[0]:g} and {a[-1]:g} deg "
                                               f"({c[0]:g} vs {c[-1]:g}): not periodic")
                wrapped, cols = wrapped[:-1], {k: c[:-1] for k, c in cols.items()}
                where = where[:-1]
            order = np.argsort(wrapped, kind="stable")
            a, where = wrapped[order], where[order]
            cols = {k: c[order] for k, c in cols.items()}
        seam = a[0] + 360.0 - a[-1]
        if seam < 1e-9:  # both -180 and 180 given: the same point twice
            for key, c in cols.items():
                if abs(c[0] - c[-1]) > 1e-6 * max(1.0, abs(c[0])):
                    raise TableError(name, f"{key} differs at -180 and 180 deg "
                                           f"({c[0]:g} vs {c[-1]:g}): not periodic")
            a = a[:-1]
            cols = {k: c[:-1] for k, c in cols.items()}
            where = where[:-1]
            seam = a[0] + 360.0 - a[-1]
        if seam > np.max(np.diff(a)) + 1e-9:
            raise TableError(name, f"does not cover the circle: no data between {a[-1]:g} and "
                                   f"{a[0] + 360.0:g} deg")
        edges = np.r_[a, a[0] + 360.0]
        gaps = np.diff(edges)
        i = int(np.argmax(gaps))
        if gaps[i] > MAX_TABLE_GAP_DEG + 1e-9:
            raise TableError(name, f"has a hole: no data between {edges[i]:g} and "
                                   f"{(edges[i + 1] + 180.0) % 360.0 - 180.0:g} deg "
                                   f"({word} {where[i]} and the next), {gaps[i]:g} deg the "
                                   f"spline would invent; give an angle at least every "
                                   f"{MAX_TABLE_GAP_DEG:g} deg (wind-tunnel tables are every "
                                   "1 to 10 deg)")
        for key, c in cols.items():
            big = np.flatnonzero(np.abs(c) > MAX_COEFFICIENT)
            if big.size:
                j = int(big[0])
                raise TableError(name, f"{key} = {c[j]:g} at {a[j]:g} deg ({word} {where[j]}) "
                                       f"is no aerodynamic coefficient of a conductor (drag "
                                       f"0.5 to 2.5, lift and moment within ±2; icegallop "
                                       f"takes |{key}| up to {MAX_COEFFICIENT:g}): a typo, or "
                                       "a force instead of a coefficient?")
        if np.any(cols["cd"] < 0.0):
            i = int(np.flatnonzero(cols["cd"] < 0.0)[0])
            raise TableError(name, f"negative drag cd = {cols['cd'][i]:g} at {a[i]:g} deg "
                                   f"({word} {where[i]})")
        knots = np.radians(np.r_[a, a[0] + 360.0])
        coef = periodic_spline(knots, np.stack([cols[k] for k in ("cd", "cl", "cm")], 1))
        for arr in (a, knots, coef, *cols.values()):
            arr.setflags(write=False)
        return cls(name=name, angle_deg=a, knots=knots, coef=coef, **cols)

    @classmethod
    def from_csv(cls, path: str | Path, name: str | None = None) -> CoefficientTable:
        """Read a table from CSV text with the header ``angle_deg,cd,cl,cm``."""
        path = Path(path)
        label = name or str(path)
        try:
            text = path.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as exc:
            raise TableError(label, f"cannot read the table ({exc})") from None
        return cls.from_text(text, label)

    @classmethod
    def from_text(cls, text: str, name: str = "table") -> CoefficientTable:
        """Parse CSV text (see :meth:`from_csv`)."""
        numbered = [(i, ln) for i, ln in enumerate(text.splitlines(), start=1)
                    if ln.strip() and not ln.lstrip().startswith("#")]
        if not numbered:
            raise TableError(name, "is empty")
        line_of = [i for i, _ in numbered]  # the file line of every kept line
        reader = csv.DictReader(io.StringIO("\n".join(ln for _, ln in numbered)))
        header = [h.strip() for h in (reader.fieldnames or [])]
        missing = [c for c in COLUMNS if c not in header]
        if missing:
            raise TableError(name, f"missing column {missing[0]!r} (header must be "
                                   f"{','.join(COLUMNS)})")
        data: dict[str, list[float]] = {c: [] for c in COLUMNS}
        lines = []
        for k, row in enumerate(reader, start=1):
            row = {key.strip(): v for key, v in row.items() if key is not None}
            for c in COLUMNS:
                try:
                    data[c].append(float(row[c]))
                except (TypeError, ValueError):
                    raise TableError(name, f"line {line_of[k]}: {c} = {row.get(c)!r} is not a "
                                           "number") from None
            lines.append(line_of[k])
        table = cls.from_arrays(data["angle_deg"], data["cd"], data["cl"], data["cm"], name,
                                lines=lines)
        table._warn_unusual()
        return table

    def _warn_unusual(self) -> None:
        """Warn of a measured table with a coefficient above
        :data:`~icegallop.bounds.UNUSUAL_COEFFICIENT` (a file; a polynomial law's
        extension beyond its range may well exceed it)."""
        for key in ("cd", "cl", "cm"):
            c = getattr(self, key)
            j = int(np.argmax(np.abs(c)))
            if abs(c[j]) > UNUSUAL_COEFFICIENT:
                warnings.warn(f"{self.name}: {key} reaches {c[j]:g} at {self.angle_deg[j]:g} "
                              "deg, unusual for a conductor (drag 0.5 to 2.5, lift and moment "
                              "within ±2)", PlausibilityWarning, stacklevel=4)

    def evaluate(self, alpha_deg) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Coefficients at angles of attack [deg] (any real angle; periodic)."""
        v, _ = self._eval(np.asarray(alpha_deg, dtype=float))
        return v[..., 0], v[..., 1], v[..., 2]

    def slope(self, alpha_deg) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Derivatives ``dC/dα`` per **radian** at angles of attack [deg]."""
        _, d = self._eval(np.asarray(alpha_deg, dtype=float))
        return d[..., 0], d[..., 1], d[..., 2]

    def den_hartog_sum(self, alpha_deg) -> np.ndarray:
        """Den Hartog's ``C_L′ + C_D`` [1/rad] at angles of attack [deg]: negative where
        a section free in heave alone gallops."""
        cd, _, _ = self.evaluate(alpha_deg)
        _, dcl, _ = self.slope(alpha_deg)
        return dcl + cd

    def _eval(self, alpha_deg: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        a = np.radians(alpha_deg)
        t0 = self.knots[0]
        a = t0 + np.mod(a - t0, 2.0 * math.pi)
        i = np.clip(np.searchsorted(self.knots, a, side="right") - 1, 0, len(self.knots) - 2)
        t = (a - self.knots[i])[..., None]
        c = self.coef[i]  # (..., 3, 4)
        value = ((c[..., 0] * t + c[..., 1]) * t + c[..., 2]) * t + c[..., 3]
        deriv = (3.0 * c[..., 0] * t + 2.0 * c[..., 1]) * t + c[..., 2]
        return value, deriv

    def to_csv(self, header: str = "") -> str:
        """CSV text of the table, ``header`` written as ``#`` comment lines."""
        out = [f"# {ln}".rstrip() for ln in header.splitlines()]
        out.append(",".join(COLUMNS))
        for row in zip(self.angle_deg, self.cd, self.cl, self.cm, strict=True):
            out.append(",".join(f"{v:.10g}" for v in row))
        return "\n".join(out) + "\n"


def builtin_tables() -> list[str]:
    """Names of the tables shipped with the package."""
    root = resources.files("icegallop.data.tables")
    return sorted(p.name[:-4] for p in root.iterdir() if p.name.endswith(".csv"))


@lru_cache(maxsize=128)
def load_table(ref) -> CoefficientTable:
    """A built-in table by name, a CSV file by path, or the table of a polynomial law
    (cached).

    Parameters
    ----------
    ref : str or PolynomialLaw
        Built-in name, CSV path, or :class:`~icegallop.aero.polynomial.PolynomialLaw`.

    Raises
    ------
    TableError
        If the table does not exist or is invalid.
    CaseError
        If a polynomial law cannot be made into a table.
    """
    if hasattr(ref, "table"):  # a coefficient law (a PolynomialLaw) makes its own table
        return ref.table()
    p = resources.files("icegallop.data.tables").joinpath(f"{ref}.csv")
    if p.is_file():
        return CoefficientTable.from_text(p.read_text(encoding="utf-8"), ref)
    path = Path(ref)
    if not path.is_file():
        raise TableError("ice.coefficients", f"no built-in table or file named {ref!r} "
                                             f"(built-ins: {', '.join(builtin_tables())}; "
                                             "files end in .csv)")
    return CoefficientTable.from_csv(path)


@dataclass(frozen=True, eq=False)
class TableSet:
    """The tables of the sub-conductors of a bundle, packed for the compiled kernels.

    Attributes
    ----------
    tables : tuple of CoefficientTable
        Distinct tables.
    index : ndarray of int, shape (Nc,)
        Table of every sub-conductor.
    knots : ndarray, shape (ntab, nmax+1)
        Knots [rad], padded with ``inf``.
    nknots : ndarray of int, shape (ntab,)
        Intervals per table.
    coef : ndarray, shape (ntab, nmax, 3, 4)
        Spline coefficients, zero-padded.
    """

    tables: tuple[CoefficientTable, ...]
    index: np.ndarray
    knots: np.ndarray
    nknots: np.ndarray
    coef: np.ndarray

    @classmethod
    def pack(cls, per_subconductor: list[CoefficientTable]) -> TableSet:
        """Pack one table per sub-conductor (shared tables stored once)."""
        distinct: list[CoefficientTable] = []
        index = []
        for t in per_subconductor:
            if t not in distinct:
                distinct.append(t)
            index.append(distinct.index(t))
        nmax = max(len(t.angle_deg) for t in distinct)
        knots = np.full((len(distinct), nmax + 1), np.inf)
        coef = np.zeros((len(distinct), nmax, 3, 4))
        nk = np.zeros(len(distinct), dtype=np.int64)
        for i, t in enumerate(distinct):
            n = len(t.angle_deg)
            knots[i, : n + 1] = t.knots
            coef[i, :n] = t.coef
            nk[i] = n
        return cls(tuple(distinct), np.asarray(index, dtype=np.int64), knots, nk, coef)


def leading_comment(text: str) -> str:
    """The comment lines at the top of a file, joined into one paragraph."""
    out = []
    for ln in text.splitlines():
        s = ln.strip()
        if not s.startswith("#"):
            break
        body = s.lstrip("#").strip()
        if body.startswith(("profile:", "achieved")):
            break
        out.append(body)
    return " ".join(out)


def table_description(name: str) -> str:
    """The description of a built-in table (the comment at the top of its file)."""
    p = resources.files("icegallop.data.tables").joinpath(f"{name}.csv")
    return leading_comment(p.read_text(encoding="utf-8")) if p.is_file() else ""
