"""Aeroelastic stability vs wind speed: complex eigenvalues of the linearised system.

At every wind speed the model is linearised about its static equilibrium
(:mod:`icegallop.analysis.linear`) and the complex eigenvalues ``λ = −ζω ± iω√(1−ζ²)`` of
``M ẍ + C ẋ + K x = 0`` give the frequency ``Im λ / 2π`` and damping ratio
``ζ = −Re λ / |λ|`` of every mode (paper Figs. 11–12, 16–17). Modes are followed from one
speed to the next by their eigenvalues and shapes (modal assurance criterion, optimal
assignment) and keep the label of the no-wind mode they start from: a sweep that starts in
wind is reached from 0 m/s through unreported lead-in speeds (a model of a few DoF, whose
eigenvalue problems are cheap, is followed on a fine grid of 200 steps), so the labels do not
depend on where the sweep starts.

The **onset** of a mode is where its growth rate ``Re λ`` changes sign: bracketed between two
computed speeds and refined by the secant method on the model itself (a static state and an
eigenvalue problem at every iterate) to 1e-10 m/s — the Hopf point of the static state, or
a static divergence when a real eigenvalue crosses zero. The onset of the model is the
lowest of them: one number, the same in every analysis that reports it.

Two solvers give the same eigenvalues: ``"full"`` (the whole finite-element model: dense for
a model of a few DoF, shift-invert Arnoldi otherwise; the reference) and ``"modal"`` (the
structural modes of the static state as a Ritz basis, as in the POLIMI method).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg as sl
import scipy.sparse as sp
import scipy.sparse.linalg as spl

from icegallop import interrupt
from icegallop.analysis.linear import LinearSystem, linearise
from icegallop.analysis.modal import modal_analysis, solve_modes
from icegallop.analysis.static import StaticWindResult, solve_wind_state, static_wind
from icegallop.models import Model, as_model
from icegallop.results import Diagnostics, Result
from icegallop.threads import blas_threads

#: models with at most this many free DoF are solved densely and followed on a fine grid
SMALL_MODEL = 60
#: speeds of the fine tracking grid of a small model, from zero to the highest speed
FINE_GRID = 201
#: ``stability(refine=ALL)``: refine the onset of every mode
ALL = "all"


@dataclass(frozen=True, eq=False)
class ComplexModes:
    """Complex modes of one linearised system.

    Attributes
    ----------
    eigenvalues : ndarray of complex, shape (k,)
        ``λ`` with ``Im λ ≥ 0`` (real ones included: an overdamped or diverging mode),
        increasing frequency [1/s].
    shapes : ndarray of complex, shape (k, n_free)
        Displacement part of the eigenvectors on the free DoFs (unit mass norm, largest
        component real and positive).
    """

    eigenvalues: np.ndarray
    shapes: np.ndarray

    @property
    def frequency_hz(self) -> np.ndarray:
        """Damped frequencies ``Im λ / 2π`` [Hz], shape (k,)."""
        return self.eigenvalues.imag / (2.0 * math.pi)

    @property
    def damping_ratio(self) -> np.ndarray:
        """Damping ratios ``−Re λ / |λ|`` [-], shape (k,)."""
        return _zeta(self.eigenvalues)


def _zeta(lam: np.ndarray) -> np.ndarray:
    a = np.abs(lam)
    return np.where(a > 0, -np.real(lam) / np.where(a > 0, a, 1.0), 0.0)


def state_space(system: LinearSystem, free: np.ndarray):
    """The pencil ``A z = λ B z`` of ``M ẍ + C ẋ + K x = 0`` on the free DoFs.

    ``A = [[0, I], [−K, −C]]``, ``B = diag(I, M)`` with ``z = (x, ẋ)``.

    Returns
    -------
    A, B : scipy.sparse.csc_matrix, shape (2 n_free, 2 n_free)
    M : scipy.sparse.csc_matrix, shape (n_free, n_free)
    """
    K = system.K.to_sparse(free).tocsc()
    C = system.C.to_sparse(free).tocsc()
    M = system.M.to_sparse(free).tocsc()
    eye = sp.identity(K.shape[0], format="csc")
    A = sp.bmat([[None, eye], [-K, -C]], format="csc")
    B = sp.bmat([[eye, None], [None, M]], format="csc")
    return A, B, M


def _normalised(vec: np.ndarray, M) -> np.ndarray:
    """Columns of ``vec (n_free, k)`` as rows of unit mass norm, largest component real and
    positive."""
    out = vec.T.copy()
    for i in range(out.shape[0]):
        x = out[i]
        x = x / np.sqrt(abs(np.vdot(x, M @ x)))
        j = int(np.argmax(np.abs(x)))
        out[i] = x * (abs(x[j]) / x[j])
    return out


def complex_modes(system: LinearSystem, free: np.ndarray, count: int,
                  method: str = "full", basis: int | None = None) -> ComplexModes:
    """The ``count`` lowest-frequency complex modes of a linearised system.

    Parameters
    ----------
    system : LinearSystem
    free : ndarray of bool, shape (n, 6)
    count : int
        Number of modes (pairs of conjugate eigenvalues, or real eigenvalues) wanted.
    method : {"full", "modal"}
        The whole model (dense up to :data:`SMALL_MODEL` free DoF, shift-invert Arnoldi
        beyond), or a projection on the structural modes.
    basis : int, optional
        Structural modes in the Ritz basis for ``"modal"`` (default ``3 count``).

    Returns
    -------
    ComplexModes
    """
    K = system.K.to_sparse(free).tocsc()
    C = system.C.to_sparse(free).tocsc()
    M = system.M.to_sparse(free).tocsc()
    nf = K.shape[0]
    if method == "modal":
        nb = min(basis or 3 * count, nf)
        _, phi = solve_modes(system.Ks, system.M, free, nb)
        Kr = phi.T @ (K @ phi)
        Cr = phi.T @ (C @ phi)
        Mr = phi.T @ (M @ phi)
        A = np.block([[np.zeros((nb, nb)), np.eye(nb)],
                      [-np.linalg.solve(Mr, Kr), -np.linalg.solve(Mr, Cr)]])
        lam, vec = sl.eig(A)
        vec = phi @ vec[:nb]
    elif method == "full" and nf <= SMALL_MODEL:
        Md = M.toarray()
        A = np.block([[np.zeros((nf, nf)), np.eye(nf)],
                      [-np.linalg.solve(Md, K.toarray()), -np.linalg.solve(Md, C.toarray())]])
        lam, vec = sl.eig(A)
        vec = vec[:nf]
    elif method == "full":
        # shift-invert about 0: the eigenvalues of (A⁻¹B) largest in modulus are the
        # lowest-frequency ones of A z = λ B z, A = [[0, I], [−K, −C]], B = diag(I, M)
        A, B, _ = state_space(system, free)
        lu = spl.splu(A)
        op = spl.LinearOperator(A.shape, matvec=lambda x: lu.solve(B @ x), dtype=float)
        k = min(2 * count + 8, 2 * nf - 2)
        # ARPACK's random start vector, seeded: the same system gives the same eigenvalues
        v0 = np.random.default_rng(0).uniform(-1.0, 1.0, A.shape[0])
        mu, vec = spl.eigs(op, k=k, ncv=min(2 * nf, max(2 * k + 1, 40)), which="LM", tol=1e-12,
                           v0=v0)
        lam = 1.0 / mu
        vec = vec[:nf]
    else:
        raise ValueError(f"method must be 'full' or 'modal', got {method!r}")
    keep = lam.imag > 1e-9 * np.abs(lam)
    real = np.abs(lam.imag) <= 1e-9 * np.abs(lam)
    if np.any(real) and (method != "full" or nf <= SMALL_MODEL):
        keep |= real  # every eigenvalue is known: an overdamped or diverging mode counts
    lam, vec = lam[keep], vec[:, keep]
    order = np.argsort(lam.imag + np.where(lam.imag == 0, np.abs(lam), 0.0), kind="stable")
    order = order[:count]
    return ComplexModes(eigenvalues=lam[order], shapes=_normalised(vec[:, order], M))


@dataclass(frozen=True)
class TrackedMode:
    """One mode followed over wind speed.

    Attributes
    ----------
    label : str
        Label of the no-wind mode it starts from (e.g. ``"2-loop vertical"``, ``"heave"``).
    frequency_hz : ndarray, shape (m,)
        Damped frequency ``Im λ / 2π`` [Hz].
    damping_ratio : ndarray, shape (m,)
    onset_speed : float or None
        Lowest speed [m/s] where its growth rate turns positive (refined on the model), or
        None.
    eigenvalues : ndarray of complex, shape (m,)
        ``λ`` at every speed [1/s].
    mac : ndarray, shape (m,)
        Modal assurance criterion between its shape at each speed and at the speed
        before (lead-in speeds included); 1 at zero wind. Low values mean the mode changed
        its shape abruptly or the tracking is ambiguous.
    onset_bracket : (float, float) or None
        The two computed speeds [m/s] between which the growth rate changes sign. When the
        lower one lies below the requested speeds the onset was found on the lead-in from
        zero wind.
    onset_kind : str or None
        ``"galloping"`` (a complex pair crosses: an oscillation grows, a Hopf point) or
        ``"divergence"`` (a real eigenvalue crosses zero: the static state buckles).
    onset_refined : bool
        The onset was refined on the model (to 1e-10 m/s); otherwise it is the linear
        interpolation of the growth rates between the bracketing speeds.
    """

    label: str
    frequency_hz: np.ndarray = field(repr=False)
    damping_ratio: np.ndarray = field(repr=False)
    onset_speed: float | None = None
    eigenvalues: np.ndarray = field(repr=False, default=None)
    mac: np.ndarray = field(repr=False, default=None)
    onset_bracket: tuple[float, float] | None = None
    onset_kind: str | None = None
    onset_refined: bool = False

    @property
    def natural_frequency_hz(self) -> np.ndarray:
        """Undamped natural frequency ``|λ| / 2π`` [Hz], shape (m,)."""
        return np.abs(self.eigenvalues) / (2.0 * math.pi)


class TrackedModes:
    """What results with tracked modes share: onsets, frequencies and damping over speeds.

    Needs the attributes ``speeds`` (ndarray, shape (m,)) and ``modes`` (list of
    :class:`TrackedMode`).
    """

    def _first(self) -> TrackedMode | None:
        cands = [m for m in self.modes if m.onset_speed is not None]
        return min(cands, key=lambda m: m.onset_speed) if cands else None

    @property
    def onset_speed(self) -> float | None:
        """Lowest wind speed with a growing mode [m/s] (None when stable)."""
        first = self._first()
        return None if first is None else first.onset_speed

    @property
    def onset_mode(self) -> str | None:
        """Label of the first mode to become unstable."""
        first = self._first()
        return None if first is None else first.label

    @property
    def onset_kind(self) -> str | None:
        """``"galloping"`` or ``"divergence"`` at the onset (see :class:`TrackedMode`)."""
        first = self._first()
        return None if first is None else first.onset_kind

    @property
    def onset_below_range(self) -> bool:
        """The onset lies below the first requested speed (found on the lead-in)."""
        o = self.onset_speed
        return bool(o is not None and o < self.speeds[0])

    def onset_text(self) -> str:
        """The onset in words, e.g. ``"galloping onset at 13.99 m/s in the 1-loop vertical
        mode"`` (four significant digits; an onset below the first requested speed says
        so; ``"stable up to 20 m/s"``)."""
        onset = self.onset_speed
        if onset is None:
            return f"stable up to {self.speeds[-1]:g} m/s"
        what = "static divergence" if self.onset_kind == "divergence" else "galloping onset"
        text = f"{what} at {onset:.4g} m/s in the {self.onset_mode} mode"
        if self.onset_below_range:
            lo, hi = next(m for m in self.modes if m.label == self.onset_mode).onset_bracket
            text += (f" (below the first requested speed, {self.speeds[0]:g} m/s: found "
                     f"between {lo:g} and {hi:g} m/s on the way up from zero wind)")
        return text

    @property
    def frequency_hz(self) -> np.ndarray:
        """Frequencies, shape (n_modes, m) [Hz]."""
        return np.array([m.frequency_hz for m in self.modes])

    @property
    def damping_ratio(self) -> np.ndarray:
        """Damping ratios, shape (n_modes, m) [-]."""
        return np.array([m.damping_ratio for m in self.modes])

    def eigenvalue(self, mode: int, speed_index: int) -> complex:
        """``λ`` of a tracked mode at a speed [1/s] (growth rate = real part)."""
        return complex(self.modes[mode].eigenvalues[speed_index])

    def unstable(self, speed_index: int) -> list[int]:
        """Indices of the modes with a negative damping ratio at a speed."""
        return [i for i, m in enumerate(self.modes) if m.damping_ratio[speed_index] < 0.0]

    def _tracked_dataset(self, extra: dict, attrs: dict):
        """The dataset (mode × speed) of frequencies, damping ratios, growth rates and
        onsets, with ``extra`` variables and ``attrs`` (needs ``case``)."""
        import xarray as xr

        onset = np.array([np.nan if m.onset_speed is None else m.onset_speed
                          for m in self.modes])
        return xr.Dataset(
            {"frequency_hz": (("mode", "speed"), self.frequency_hz, {"units": "Hz"}),
             "natural_frequency_hz": (("mode", "speed"),
                                      np.array([m.natural_frequency_hz for m in self.modes]),
                                      {"units": "Hz"}),
             "damping_ratio": (("mode", "speed"), self.damping_ratio, {"units": "1"}),
             "growth_rate_per_s": (("mode", "speed"),
                                   np.array([m.eigenvalues.real for m in self.modes]),
                                   {"units": "1/s"}),
             **extra,
             "mode_onset_speed_m_s": ("mode", onset, {"units": "m/s"}),
             "onset_speed_m_s": ((), np.nan if self.onset_speed is None
                                 else self.onset_speed, {"units": "m/s"})},
            coords={"mode": np.arange(len(self.modes)),
                    "mode_label": ("mode", [m.label for m in self.modes]),
                    "speed": ("speed", self.speeds, {"units": "m/s"})},
            attrs={"case": self.case, "analysis": "stability", **attrs,
                   "onset_mode": self.onset_mode or "", "onset_kind": self.onset_kind or ""})


@dataclass(frozen=True, eq=False)
class StabilityResult(TrackedModes, Result):
    """Result of :func:`stability`.

    Attributes
    ----------
    case : str
    speeds : ndarray, shape (m,)
        [m/s]
    modes : list of TrackedMode
    static : StaticWindResult
        The static states linearised about.
    shapes : list of ndarray
        Complex shapes of the tracked modes at every speed, each (n_modes, n_free).
    method : str
    onsets : dict
        Per mode label whose onset was refined, what the refinement found: ``speed``,
        ``static_state`` (n, 6), ``shape`` (complex, n_free), ``eigenvalue`` and
        ``growth_slope`` ``d Re λ / dU`` [1/s per m/s] at the onset (the Hopf points of
        :mod:`icegallop.analysis.periodic`).
    brackets : dict
        Per mode label with an onset between two computed speeds: the lower and upper speed,
        and the mode's eigenvalue, shape and static state at the lower one (what
        :func:`refine_onsets` starts from).
    diagnostics : Diagnostics
        Counters: ``min_mac`` (the least certain step of the mode tracking),
        ``lead_in_speeds_m_s``, ``eigensolves``, ``free_dofs``.
    """

    case: str
    speeds: np.ndarray
    modes: list[TrackedMode]
    static: StaticWindResult = field(repr=False)
    shapes: list[np.ndarray] = field(repr=False)
    method: str = "full"
    onsets: dict = field(default_factory=dict, repr=False)
    brackets: dict = field(default_factory=dict, repr=False)
    diagnostics: Diagnostics = field(default_factory=Diagnostics)

    @property
    def model(self) -> Model:
        """The model analysed."""
        return self.static.model

    def mode_shape(self, mode: int, speed_index: int) -> np.ndarray:
        """Complex shape of a tracked mode at a speed on all nodes, shape (n, 6).

        Mass-normalised, its largest component real and positive.
        """
        m = self.model
        full = np.zeros(m.n_nodes * 6, dtype=complex)
        full[m.free.ravel()] = self.shapes[speed_index][mode]
        return full.reshape(m.n_nodes, 6)

    def to_dict(self) -> dict:
        """JSON-ready content: tracked modes, onset speed and mode, diagnostics."""
        first = self._first()
        return {"case": self.case, "model": self.model.kind, "speeds_m_s": self.speeds.tolist(),
                "modes": [{"label": m.label, "frequency_hz": m.frequency_hz.tolist(),
                           "natural_frequency_hz": m.natural_frequency_hz.tolist(),
                           "damping_ratio": m.damping_ratio.tolist(),
                           "growth_rate_per_s": m.eigenvalues.real.tolist(),
                           "mac": m.mac.tolist(),
                           "onset_speed_m_s": m.onset_speed, "onset_kind": m.onset_kind,
                           "onset_refined": m.onset_refined,
                           "onset_bracket_m_s": None if m.onset_bracket is None
                           else list(m.onset_bracket)} for m in self.modes],
                "onset_speed_m_s": self.onset_speed, "onset_mode": self.onset_mode,
                "onset_kind": self.onset_kind,
                "onset_bracket_m_s": None if first is None else list(first.onset_bracket),
                "onset_below_range": self.onset_below_range,
                "method": self.method, "diagnostics": self.diagnostics.to_dict()}

    def to_xarray(self):
        """Frequencies, damping ratios, growth rates and MAC as a dataset (mode × speed)."""
        return self._tracked_dataset(
            {"mac": (("mode", "speed"), np.array([m.mac for m in self.modes]),
                     {"units": "1"})},
            {"method": self.method, "model": self.model.kind})

    def plot(self):
        """Frequencies and damping ratios vs wind (Figs. 11–12, 16–17)."""
        from icegallop.plot.stability import plot_stability

        return plot_stability(self)


def _mac(a: np.ndarray, b: np.ndarray, M) -> np.ndarray:
    """Mass-weighted modal assurance criterion between two sets of complex shapes."""
    Mb = (M @ b.T).T
    Ma = (M @ a.T).T
    cross = np.abs(a.conj() @ Mb.T) ** 2
    na = np.real(np.einsum("ij,ij->i", a.conj(), Ma))
    nb = np.real(np.einsum("ij,ij->i", b.conj(), Mb))
    return cross / np.outer(na, nb)


def _assign(prev_lam: np.ndarray, prev: np.ndarray, cm: ComplexModes, M0,
            fine: bool) -> tuple[np.ndarray, np.ndarray]:
    """Which of the new modes continues each tracked one: the optimal assignment on the
    shapes' dissimilarity ``1 − MAC`` — plus, on a fine grid of speeds (where eigenvalues
    move little from one to the next), the relative change of the eigenvalue, which tells
    apart modes whose shapes are alike; a tracked pair that split into two real eigenvalues
    (a static divergence) continues as the larger of them.

    Returns
    -------
    chosen : ndarray of int, shape (k,)
        Index among ``cm`` of every tracked mode.
    mac : ndarray, shape (k,)
        Its MAC with the tracked mode's previous shape.
    """
    lam = cm.eigenvalues
    mac = _mac(prev, cm.shapes, M0)
    rel = np.abs(lam[None, :] - prev_lam[:, None]) / np.maximum(np.abs(prev_lam)[:, None],
                                                                1e-12)
    from scipy.optimize import linear_sum_assignment  # here: a 0.2 s import

    rows, cols = linear_sum_assignment((1.0 - mac) + (rel if fine else 0.0))
    chosen = cols[np.argsort(rows)]
    real = np.abs(lam.imag) <= 1e-9 * np.abs(lam)
    spare = [c for c in np.flatnonzero(real) if c not in chosen]
    for i, c in enumerate(chosen):
        if real[c] and spare:
            best = max(spare, key=lambda r: lam[r].real)
            if lam[best].real > lam[c].real:
                spare.remove(best)
                spare.append(c)
                chosen[i] = best
    return chosen, mac[np.arange(len(chosen)), chosen]


#: largest speed step of the lead-in from zero wind to the first requested speed [m/s]
LEAD_IN_STEP = 2.0


def lead_in_speeds(first: float) -> np.ndarray:
    """Speeds from 0 up to (not including) ``first`` [m/s], at most ``LEAD_IN_STEP`` apart.

    The stability analysis tracks its modes through them so that the labels are those of
    the no-wind modes whatever speed a sweep starts at (empty when ``first`` is 0).
    """
    if first <= 0.0:
        return np.zeros(0)
    n = math.ceil(first / LEAD_IN_STEP)
    return np.linspace(0.0, first, n + 1)[:-1]


def tracking_speeds(speeds: np.ndarray, small: bool) -> np.ndarray:
    """The speeds a stability analysis computes to follow its modes over ``speeds``: the
    lead-in from zero wind and the speeds themselves, or for a small model a fine grid from
    zero to the highest speed with the speeds in it."""
    if small:
        return np.union1d(np.linspace(0.0, float(speeds[-1]), FINE_GRID), speeds)
    return np.r_[lead_in_speeds(float(speeds[0])), speeds]


def stability(line, speeds=None, *, max_frequency: float | None = None,
              count: int | None = None, method: str = "full", basis: int | None = None,
              static: StaticWindResult | None = None, refine: bool | str = True,
              structure=None) -> StabilityResult:
    """Frequencies and damping ratios of the aeroelastic modes vs wind speed, and the onset.

    Parameters
    ----------
    line : Line, SectionLine or Model
    speeds : sequence of float, optional
        Wind speeds [m/s] (default ``line.wind.speeds``).
    max_frequency : float, optional
        Track the no-wind modes below this frequency [Hz] (default: the model's galloping
        band, :attr:`~icegallop.models.base.Model.modal_cutoff_hz`: 1 Hz for a span, every
        mode of a section).
    count : int, optional
        Track this many modes instead.
    method : {"full", "modal"}
        Eigenvalue solver, see the module docstring.
    basis : int, optional
        Structural modes in the basis of the ``"modal"`` solver (default ``3 count``).
    static : StaticWindResult, optional
        Reuse static states computed at the same speeds.
    refine : bool or "all"
        Refine the onset of the model on it to 1e-10 m/s — that of every mode whose bracket
        could hold the lowest onset (``"all"``: every mode's; False: none, the onsets are
        the linear interpolation of the growth rates between the bracketing speeds).
    structure : Structure, optional
        Reuse a built structure (a span's).

    Returns
    -------
    StabilityResult
    """
    from icegallop.errors import CaseError

    model = as_model(line, structure)
    if max_frequency is None:
        max_frequency = model.modal_cutoff_hz
    if not (max_frequency > 0.0 and not math.isnan(max_frequency)):
        raise CaseError("max_frequency", f"must be a positive frequency in Hz, got "
                                         f"{max_frequency!r}")
    if method not in ("full", "modal"):
        raise CaseError("method", f"must be 'full' or 'modal', got {method!r}")
    static = static or static_wind(model, speeds)
    with blas_threads(model.n_free):
        return _track(model, static, max_frequency, count, method, basis, refine)


def _track(model: Model, static: StaticWindResult, max_frequency, count, method, basis,
           refine: bool) -> StabilityResult:
    from icegallop.errors import CaseError

    speeds = static.speeds
    free = model.free
    small = model.n_free <= SMALL_MODEL
    path_speeds = tracking_speeds(speeds, small)
    keep = np.isin(path_speeds, speeds)
    extra = path_speeds[~keep]
    extra_states = iter(static_wind(model, extra).states) if extra.size else iter(())
    states = dict(zip(speeds.tolist(), static.states, strict=True))
    n_track = count
    labels: list[str] = []
    prev = prev_lam = None
    lams, path_shapes, macs, path_states = [], [], [], []
    M0 = None
    for w, kept in zip(path_speeds, keep, strict=True):
        interrupt.check()
        state = states[float(w)] if kept else next(extra_states)
        path_states.append(state)
        sysm = linearise(model, state, w)
        if n_track is None:
            res0 = modal_analysis(model, count=60, state=state)
            n_track = max(1, int(np.sum(res0.frequency_hz < max_frequency)))
        if basis is not None and basis < n_track:
            raise CaseError("basis", f"a modal basis of {basis} modes cannot track "
                                     f"{n_track} modes")
        # a few spare modes make the assignment robust; a modal basis has exactly `basis`
        want = n_track + 6 if basis is None else basis
        cm = complex_modes(sysm, free, want, method=method, basis=basis)
        if prev is None:
            M0 = sysm.M.to_sparse(free)
            full = np.zeros((cm.shapes.shape[0], model.n_nodes * 6))
            full[:, free.ravel()] = cm.shapes.real
            labs = model.label_modes(sysm.M, full.reshape(-1, model.n_nodes, 6))
            n_track = min(n_track, len(labs))
            labels = [lab.text for lab in labs[:n_track]]
            chosen = np.arange(n_track)
            mac_step = np.ones(n_track)
        else:
            chosen, mac_step = _assign(prev_lam, prev, cm, M0, small)
        prev = cm.shapes[chosen]
        prev_lam = cm.eigenvalues[chosen]
        lams.append(prev_lam)
        macs.append(mac_step)
        path_shapes.append(prev)
    lam_all = np.array(lams).T  # lead-in speeds included
    mac_all = np.array(macs).T
    lam = lam_all[:, keep]
    shapes = [sh for sh, kept in zip(path_shapes, keep, strict=True) if kept]
    brackets = [_crossing(path_speeds, lam_all[k]) for k in range(len(labels))]
    # the onset of the model is refined on it: every mode whose bracket could hold it
    tops = [b[1][1] for b in brackets if b is not None]
    candidates = {k for k, b in enumerate(brackets)
                  if b is not None and refine and (refine == ALL or b[1][0] < min(tops))}
    modes, onsets, solves, records = [], {}, len(path_speeds), {}
    for k, on in enumerate(brackets):
        onset = kind = bracket = None
        if on is not None:
            i, bracket = on
            kind = ("divergence" if abs(lam_all[k, i].imag) <= 1e-9 * abs(lam_all[k, i])
                    else "galloping")
            if i > 0:
                records[labels[k]] = (bracket, complex(lam_all[k, i - 1]),
                                      complex(lam_all[k, i]), path_shapes[i - 1][k],
                                      path_states[i - 1])
            if i == 0:
                onset = float(path_speeds[0])
            elif k in candidates:
                found = _refine(model, method, basis, *records[labels[k]])
                onset = found["speed"]
                solves += found.pop("eigensolves")
                onsets[labels[k]] = found
            else:
                s0, s1 = bracket  # linear in the damping ratio between them
                z0, z1 = _zeta(lam_all[k, i - 1:i + 1])
                onset = s0 + (s1 - s0) * z0 / (z0 - z1)
        modes.append(TrackedMode(label=labels[k], frequency_hz=lam[k].imag / (2.0 * math.pi),
                                 damping_ratio=_zeta(lam[k]), onset_speed=onset,
                                 eigenvalues=lam[k], mac=mac_all[k, keep],
                                 onset_bracket=bracket, onset_kind=kind,
                                 onset_refined=k in candidates))
    min_mac = float(mac_all.min())
    message = (f"{len(labels)} modes tracked over {len(path_speeds)} speeds "
               f"({len(path_speeds) - int(keep.sum())} of them lead-in from 0 m/s)")
    if min_mac < 0.5:
        message += (f"; the tracking is uncertain somewhere (smallest MAC {min_mac:.2f}): "
                    "use closer speeds")
    diag = Diagnostics(True, message, {"min_mac": min_mac, "eigensolves": solves,
                                       "lead_in_speeds_m_s": extra.tolist(),
                                       "free_dofs": model.n_free})
    return StabilityResult(case=model.name, speeds=speeds, modes=modes, static=static,
                           shapes=shapes, method=method, onsets=onsets, brackets=records,
                           diagnostics=diag)


def growth_rates(line, wind: float, state: np.ndarray | None = None, *,
                 max_frequency: float | None = None) -> np.ndarray:
    """The growth rates of the complex modes at one wind speed, not tracked from no wind.

    The modes below ``max_frequency`` (as many as the modal analysis finds below it without
    wind, as :func:`stability` tracks) of the system linearised about the static state at
    ``wind``: one static solve and one eigenproblem, where :func:`stability` follows every
    mode from no wind to name it. What a growth estimate needs (the least stable rate, how
    many grow), not which mode is which.

    Parameters
    ----------
    line : Line, SectionLine or Model
    wind : float
        [m/s].
    state : ndarray, shape (n, 6), optional
        The static state at ``wind`` if already solved.
    max_frequency : float, optional
        [Hz] (default: the model's modal cut-off).

    Returns
    -------
    ndarray, shape (k,)
        ``Re λ`` of the ``k`` modes [1/s], lowest frequency first.
    """
    model = as_model(line)
    cutoff = model.modal_cutoff_hz if max_frequency is None else max_frequency
    with blas_threads(model.n_free):
        if state is None:
            state, _ = solve_wind_state(model, wind)
        n = max(1, int(np.sum(modal_analysis(model, count=60).frequency_hz < cutoff)))
        cm = complex_modes(linearise(model, state, wind), model.free, n)
    return cm.eigenvalues[:n].real.copy()


def refine_onsets(stab: StabilityResult, labels) -> StabilityResult:
    """``stab`` with the onsets of the modes ``labels`` refined on the model (those already
    refined, or without a bracket, are left as they are)."""
    from dataclasses import replace

    todo = [lab for lab in labels if lab not in stab.onsets and lab in stab.brackets]
    if not todo:
        return stab
    onsets = dict(stab.onsets)
    modes = list(stab.modes)
    with blas_threads(stab.model.n_free):
        for lab in todo:
            found = _refine(stab.model, stab.method, None, *stab.brackets[lab])
            found.pop("eigensolves")
            onsets[lab] = found
            k = [m.label for m in modes].index(lab)
            modes[k] = replace(modes[k], onset_speed=found["speed"], onset_refined=True)
    return replace(stab, modes=modes, onsets=onsets)


def _crossing(speeds: np.ndarray, lam: np.ndarray) -> tuple[int, tuple[float, float]] | None:
    """The first computed speed where a mode grows (``Re λ > 0``), with its bracket."""
    grows = np.flatnonzero(lam.real > 0.0)
    if not grows.size:
        return None
    i = int(grows[0])
    lo = float(speeds[max(i - 1, 0)])
    return i, (lo, float(speeds[i]))


def _eigen_near(system: LinearSystem, free: np.ndarray, sigma: complex,
                shape: np.ndarray, method: str = "full", basis: int | None = None):
    """The eigenvalue of ``M ẍ + C ẋ + K x = 0`` that continues the mode ``(sigma, shape)``:
    among the eigenvalues nearest ``sigma``, the one of least ``1 − MAC`` plus relative
    distance to ``sigma`` (the cost of the tracking); with its shape (unit mass norm,
    largest component real and positive)."""
    nf = int(free.sum())
    if method == "modal" or nf <= SMALL_MODEL:
        cm = complex_modes(system, free, 2 * nf, method=method, basis=basis)
        lam, vec = cm.eigenvalues, cm.shapes
        M = system.M.to_sparse(free)
    else:
        A, B, M = state_space(system, free)
        lu = spl.splu((A - sigma * B).tocsc().astype(complex))
        op = spl.LinearOperator(A.shape, matvec=lambda x: lu.solve((B @ x).astype(complex)),
                                dtype=complex)
        # seeded as above: ARPACK's own start vector comes from a state every call
        # advances, so an onset would depend (to 1e-12) on what was computed before
        v0 = np.random.default_rng(0).uniform(-1.0, 1.0, A.shape[0])
        nu, v = spl.eigs(op, k=min(6, 2 * nf - 2), which="LM", tol=1e-12, v0=v0)
        lam = sigma + 1.0 / nu
        vec = _normalised(v[:nf], M)
    mac = _mac(shape[None, :], vec, M)[0]
    cost = (1.0 - mac) + np.abs(lam - sigma) / max(abs(sigma), 1e-12)
    i = int(np.argmin(cost))
    return complex(lam[i]), vec[i]


def _refine(model: Model, method: str, basis, speeds, lam0: complex, lam1: complex,
            shape0: np.ndarray, state0: np.ndarray) -> dict:
    """The onset of a mode between two speeds where its growth rate changes sign: Brent's
    method on ``Re λ(U)`` to 1e-10 m/s, each evaluation the static state continued from the
    lower speed, the linearised system and the eigenvalue that continues the mode there
    (:func:`_eigen_near` of its eigenvalue interpolated between the two speeds, ``lam0`` and
    ``lam1``, and its shape at the lower one).

    Returns
    -------
    dict
        ``speed`` [m/s], ``eigenvalue``, ``shape`` (free DoFs), ``static_state`` (n, 6),
        ``growth_slope`` [1/s per m/s] and ``eigensolves``.
    """
    from scipy.optimize import brentq

    lo, hi = float(speeds[0]), float(speeds[1])
    seen: dict[float, tuple] = {}

    def growth(u: float) -> float:
        if u in seen:
            return seen[u][0].real
        us = solve_wind_state(model, u, state0, lo)[0]
        guess = lam0 + (lam1 - lam0) * (u - lo) / (hi - lo)
        lam, shape = _eigen_near(linearise(model, us, u), model.free, guess, shape0, method,
                                 basis)
        seen[u] = (lam, shape, us)
        return lam.real

    g_lo, g_hi = growth(lo), growth(hi)
    if not g_lo * g_hi <= 0.0:  # the mode could not be followed across: interpolate
        onset = lo + (hi - lo) * lam0.real / (lam0.real - lam1.real)
        growth(onset)
    else:
        onset = float(brentq(growth, lo, hi, xtol=1e-10, rtol=1e-15))
        if onset not in seen:
            growth(onset)
    lam, shape, us = seen[onset]
    near = sorted(seen, key=lambda u: abs(u - onset))[:2]
    slope = ((seen[near[0]][0].real - seen[near[1]][0].real) / (near[0] - near[1])
             if len(near) == 2 and near[0] != near[1] else float("nan"))
    return {"speed": onset, "eigenvalue": lam, "shape": shape, "static_state": us,
            "growth_slope": slope, "eigensolves": len(seen)}
