"""The wind at the nodes of a span: mean profile, yaw, and a coherent turbulent field.

Everything here works on the bundle nodes of the finite-element model (positions ``X``,
shape ``(n, 3)``, ``x`` along the span, ``z ≤ 0`` below the supports; see
:mod:`icegallop.conventions`) and on a :class:`~icegallop.model.line.Wind`. The formulas, the
method and its references are in ``docs/wind.md``; in short:

Mean wind
    ``U(h)`` at the height ``h = support_height + z`` of every node above ground: uniform,
    power law ``U_ref (h/h_ref)**α`` or logarithmic ``U_ref ln(h/z0) / ln(h_ref/z0)``
    (:func:`mean_wind_at_nodes`, :func:`span_mean_wind`).

Yaw
    The quasi-steady law is applied to the component of the wind normal to the span,
    ``U cos(yaw)`` (independence principle, :func:`normal_component`); the axial component
    ``U sin(yaw)`` is ignored.

Turbulence
    Gaussian, stationary longitudinal ``u`` (and vertical ``w``) fluctuations with Kaimal or
    von Kármán point spectra (:func:`point_spectrum`) and Davenport's coherence
    ``exp(-c f Δx / U)`` between nodes (:func:`davenport_coherence`), synthesised by the
    spectral representation method (:func:`synthesize`): at every frequency the coherence
    matrix is factored (Cholesky), applied to unit phasors of random phase, scaled by the
    point spectra, and all nodes are brought to the time domain by one inverse real FFT.

The result is a :class:`WindField`: float32 tables on a fixed time step, interpolated
linearly in time (:meth:`WindField.at`, or the compiled :func:`normal_wind_into` and
:func:`vertical_wind_into` on :meth:`WindField.arrays` inside a time stepper).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import NamedTuple

import numpy as np
from numba import njit

from icegallop.errors import CaseError
from icegallop.model.line import MAX_WIND, Turbulence, Wind

#: Constant of the von Kármán spectra, ``4π Γ(1/3)² / Γ(5/6)² = 70.78`` (70.8 in most
#: texts): with it the spectra integrate to ``σ²`` exactly and ``L`` is the integral scale.
VON_KARMAN_K = 4.0 * math.pi * (math.gamma(1.0 / 3.0) / math.gamma(5.0 / 6.0)) ** 2

#: Default time step of a synthesised field [s]: Nyquist frequency 10 Hz, five times the
#: highest mode of the benchmark's damping fit (2 Hz).
DEFAULT_DT = 0.05

#: The turbulence of a case without ``[wind.turbulence]`` that is given only an intensity
#: (:func:`with_turbulence`, ``--turbulence``): Kaimal spectra with ``L_u`` = 150 m,
#: Davenport's decay ``c`` = 10, and a vertical component ``σ_w = σ_u / 2`` (the
#: surface-layer ratio; ``L_w`` then defaults to ``0.66/8.1 L_u`` = 12 m).
DEFAULT_LENGTH_SCALE = 150.0
DEFAULT_COHERENCE_DECAY = 10.0
DEFAULT_VERTICAL_RATIO = 0.5


# --------------------------------------------------------------------------- mean wind


def check_speed(speed: float) -> float:
    """``speed`` as a float [m/s]; a non-number, a negative or non-finite one, or one above
    :data:`~icegallop.model.line.MAX_WIND` (as for the case's ``wind.speeds``) is refused
    with a :class:`~icegallop.errors.CaseError` on ``wind``."""
    try:
        v = float(speed)
    except (TypeError, ValueError):
        raise CaseError("wind", f"must be a speed in m/s, got {speed!r}") from None
    if not math.isfinite(v) or v < 0.0:
        raise CaseError("wind", f"must be a non-negative speed in m/s, got {speed!r}")
    if v > MAX_WIND:
        raise CaseError("wind", f"{v:g} m/s is above any wind a line is designed for; "
                                f"icegallop takes up to {MAX_WIND:g} m/s")
    return v


def node_heights(wind: Wind, positions: np.ndarray) -> np.ndarray:
    """Height of every node above ground, ``support_height + z``.

    Parameters
    ----------
    wind : Wind
        Gives ``support_height`` [m].
    positions : ndarray, shape (n, 3)
        Node positions [m] (``z ≤ 0`` below the supports; the sag is included).

    Returns
    -------
    ndarray, shape (n,)
        Heights above ground [m].

    Raises
    ------
    CaseError
        ``wind.support_height`` when it is not given.
    """
    if wind.support_height is None:
        raise CaseError("wind.support_height", "needed to place the nodes above ground")
    X = np.asarray(positions, dtype=float)
    return wind.support_height + X[:, 2]


def mean_wind_at_nodes(wind: Wind, speed: float, heights: np.ndarray) -> np.ndarray:
    """Mean (along-wind) speed at the given heights, from the wind's profile.

    Parameters
    ----------
    wind : Wind
        Profile and its parameters.
    speed : float
        Reference speed ``U_ref`` [m/s] (one of ``wind.speeds``): the speed everywhere for
        the uniform profile, at ``wind.reference_height`` otherwise.
    heights : ndarray, shape (n,)
        Heights above ground [m] (:func:`node_heights`); the uniform profile uses only their
        number.

    Returns
    -------
    ndarray, shape (n,)
        Mean speed [m/s]; exactly ``speed`` everywhere for the uniform profile.

    Raises
    ------
    CaseError
        ``wind.support_height`` when a node is not above ground (power law) or not above
        the roughness length (log law).
    """
    U = check_speed(speed)
    h = np.asarray(heights, dtype=float)
    if wind.profile == "uniform":
        return np.full(h.shape, U)
    floor = 0.0 if wind.profile == "power" else wind.roughness_length
    if h.size and not np.all(h > floor):
        what = "ground" if wind.profile == "power" else \
            f"wind.roughness_length ({floor:g} m)"
        raise CaseError("wind.support_height",
                        f"puts the lowest node at {h.min():.4g} m, not above {what}")
    if wind.profile == "power":
        return U * (h / wind.reference_height) ** wind.exponent
    z0 = wind.roughness_length
    return U * (np.log(h / z0) / math.log(wind.reference_height / z0))


def span_mean_wind(wind: Wind, speed: float, positions: np.ndarray) -> np.ndarray:
    """Mean along-wind speed at the nodes of a span [m/s], shape (n,).

    :func:`mean_wind_at_nodes` at :func:`node_heights` (heights are needed, and
    ``wind.support_height`` with them, only by a non-uniform profile).

    Parameters
    ----------
    wind : Wind
    speed : float
        Reference speed [m/s].
    positions : ndarray, shape (n, 3)
        Node positions [m].

    Returns
    -------
    ndarray, shape (n,)
    """
    X = np.asarray(positions, dtype=float)
    h = X[:, 2] if wind.profile == "uniform" else node_heights(wind, X)
    return mean_wind_at_nodes(wind, speed, h)


def normal_component(speed: float | np.ndarray, yaw: float) -> float | np.ndarray:
    """Component of the wind normal to the span, ``speed · cos(yaw)``.

    The independence principle: the quasi-steady force per unit length of a yawed
    conductor is that of the normal component of the wind alone, as if the axial component
    ``speed · sin(yaw)`` were absent. It is an approximation for moderate yaw (tens of
    degrees) that worsens as the yaw grows: it ignores the axial skin friction, the
    different section an oblique flow sees on an iced profile and any axial flow along the
    span (``docs/wind.md``). ``yaw = 0`` returns ``speed`` bit for bit.

    Parameters
    ----------
    speed : float or ndarray
        Wind speed [m/s], any shape.
    yaw : float
        Angle between the wind and the normal to the span [deg].

    Returns
    -------
    float or ndarray
        Normal component [m/s], the shape of ``speed``.
    """
    return speed * math.cos(math.radians(yaw))


def span_normal_wind(wind: Wind, speed: float, positions: np.ndarray) -> np.ndarray:
    """The mean wind the force law sees at every node: normal component of the profile.

    This is the per-node ``wind (n,)`` of :func:`icegallop.aero.qst.aero_loads_into`;
    for the wind of a case with only ``speeds`` it is ``speed`` at every node, exactly.

    Parameters
    ----------
    wind : Wind
    speed : float
        Reference speed [m/s].
    positions : ndarray, shape (n, 3)
        Node positions [m].

    Returns
    -------
    ndarray, shape (n,)
        ``cos(yaw) U(h)`` [m/s].
    """
    return normal_component(span_mean_wind(wind, speed, positions), wind.yaw)


# --------------------------------------------------------------------------- spectra


def point_spectrum(f: np.ndarray, sigma: float, length_scale: float, speed: float | np.ndarray,
                   spectrum: str = "kaimal", component: str = "u") -> np.ndarray:
    """One-sided point spectrum of a turbulence component, ``S(f)`` with ``∫₀^∞ S df = σ²``.

    With ``a = L / U`` (``L`` the integral length scale of the component, so that
    ``S(0) = 4 σ² L / U``)::

        kaimal (u and w):   S = 4 σ² a / (1 + 6 f a)^(5/3)
        von_karman, u:      S = 4 σ² a / (1 + K (f a)²)^(5/6)
        von_karman, w:      S = 4 σ² a (1 + 8/3 · 4K (f a)²) / (1 + 4K (f a)²)^(11/6)

    with ``K = 70.78`` (:data:`VON_KARMAN_K`).

    Parameters
    ----------
    f : ndarray
        Frequencies [Hz], any shape, ≥ 0.
    sigma : float
        Standard deviation ``σ`` [m/s].
    length_scale : float
        Integral length scale ``L`` [m] of this component.
    speed : float or ndarray
        Mean speed ``U`` [m/s] > 0 (broadcasts against ``f``).
    spectrum : {"kaimal", "von_karman"}
    component : {"u", "w"}
        Longitudinal or vertical.

    Returns
    -------
    ndarray
        ``S(f)`` [m²/s²/Hz], the broadcast shape of ``f`` and ``speed``.
    """
    a = length_scale / np.asarray(speed, dtype=float)
    n = np.asarray(f, dtype=float) * a
    scale = 4.0 * sigma**2 * a
    if spectrum == "kaimal":
        return scale / (1.0 + 6.0 * n) ** (5.0 / 3.0)
    if spectrum != "von_karman":
        raise ValueError(f"unknown spectrum {spectrum!r}")
    if component == "u":
        return scale / (1.0 + VON_KARMAN_K * n**2) ** (5.0 / 6.0)
    b = 4.0 * VON_KARMAN_K * n**2
    return scale * (1.0 + 8.0 / 3.0 * b) / (1.0 + b) ** (11.0 / 6.0)


def davenport_coherence(f: np.ndarray, separation: float | np.ndarray, speed: float,
                        decay: float) -> np.ndarray:
    """Davenport's coherence (root-coherence) ``exp(-c f Δx / U)``.

    Parameters
    ----------
    f : ndarray
        Frequencies [Hz].
    separation : float or ndarray
        Distance between the two points ``Δx`` [m] (broadcasts against ``f``).
    speed : float
        Mean speed ``U`` [m/s] > 0.
    decay : float
        Decay coefficient ``c`` [-].

    Returns
    -------
    ndarray
        Coherence in (0, 1] [-]; its square is the magnitude-squared coherence that
        :func:`scipy.signal.coherence` estimates.
    """
    return np.exp(-decay * np.asarray(f, dtype=float) * np.asarray(separation) / speed)


def is_turbulent(wind: Wind) -> bool:
    """The wind has fluctuations: a ``[wind.turbulence]`` with a non-zero intensity."""
    t = wind.turbulence
    return t is not None and (t.intensity > 0.0 or (t.vertical_intensity or 0.0) > 0.0)


def _is_zero(value) -> bool:
    try:
        return float(value) == 0.0
    except (TypeError, ValueError):
        return False


def with_turbulence(wind: Wind, intensity: float | None = None, seed: int | None = None, *,
                    keys: tuple[str, str] = ("turbulence", "wind_seed")) -> Wind:
    """The wind with its turbulence intensity and/or seed replaced.

    ``intensity`` replaces ``I_u``; a vertical component keeps its ratio ``I_w / I_u`` to
    it (so ``intensity = 0`` gives the steady mean wind, and leaves a steady wind as it is).
    A wind without ``[wind.turbulence]`` gets the defaults :data:`DEFAULT_LENGTH_SCALE`,
    :data:`DEFAULT_COHERENCE_DECAY`, Kaimal spectra and ``I_w =``
    :data:`DEFAULT_VERTICAL_RATIO` ``· I_u``. ``seed`` replaces the seed of the phases
    (without turbulence it has nothing to seed and is ignored).

    Parameters
    ----------
    wind : Wind
    intensity : float, optional
        Longitudinal intensity ``σ_u / U_ref`` [-], 0 to 0.5.
    seed : int, optional
        Seed of the field, ≥ 0.
    keys : (str, str)
        Names of the two inputs in errors (e.g. ``("--turbulence", "--seed")``).

    Returns
    -------
    Wind
        ``wind`` itself when nothing is replaced.

    Raises
    ------
    CaseError
        Naming ``keys[0]`` or ``keys[1]`` for a bad intensity or seed.
    """
    turb = wind.turbulence
    if turb is None and (intensity is None or _is_zero(intensity)):
        return wind  # steady, and staying so: nothing to replace
    if intensity is None and seed is None:
        return wind
    named = {"wind.turbulence.intensity": keys[0], "wind.turbulence.seed": keys[1]}
    try:
        if intensity is not None:
            if turb is None:
                i_u = Turbulence(intensity, DEFAULT_LENGTH_SCALE, DEFAULT_COHERENCE_DECAY).intensity
                turb = Turbulence(i_u, DEFAULT_LENGTH_SCALE, DEFAULT_COHERENCE_DECAY,
                                  vertical_intensity=DEFAULT_VERTICAL_RATIO * i_u)
            else:
                i_u = replace(turb, intensity=intensity).intensity
                i_w = turb.vertical_intensity
                if i_w is not None and turb.intensity > 0.0:
                    i_w = i_w * (i_u / turb.intensity)
                turb = replace(turb, intensity=i_u, vertical_intensity=i_w)
        if seed is not None:
            turb = replace(turb, seed=seed)
    except CaseError as exc:
        raise CaseError(named.get(exc.key, exc.key), exc.problem) from None
    return replace(wind, turbulence=turb)


def turbulence_std(turbulence: Turbulence, speed: float) -> tuple[float, float]:
    """Standard deviations ``(σ_u, σ_w)`` [m/s] at reference speed ``speed`` [m/s].

    ``σ_w`` is 0 when the turbulence has no vertical component.
    """
    U = check_speed(speed)
    return turbulence.intensity * U, (turbulence.vertical_intensity or 0.0) * U


# --------------------------------------------------------------------------- the field


class FieldArrays(NamedTuple):
    """A :class:`WindField` as plain arrays for compiled code (see :func:`normal_wind_into`).

    Attributes
    ----------
    dt : float
        Time step of the tables [s].
    normal_mean : ndarray of float64, shape (n,)
        Mean wind normal to the span at every node, ``cos(yaw) U(h)`` [m/s].
    normal_gust : ndarray of float32, shape (m + 1, n)
        Longitudinal fluctuation projected on the normal, ``cos(yaw) u`` [m/s], at
        ``t = i·dt``; row ``m`` repeats row 0 (the field is periodic, period ``m·dt``).
    vertical : ndarray of float32, shape (m + 1, n)
        Vertical fluctuation ``w`` [m/s] (zeros without a vertical component).
    """

    dt: float
    normal_mean: np.ndarray
    normal_gust: np.ndarray
    vertical: np.ndarray


@njit(cache=True, inline="always")
def _locate(dt, rows, t):
    """Row ``i`` and weight ``a`` of time ``t`` [s] in a periodic table of ``rows`` rows."""
    m = rows - 1
    s = t / dt
    s -= m * math.floor(s / m)
    i = int(s)
    if i >= m or i < 0:  # s rounded up to m; or a NaN time, whose int() is any integer
        i = m - 1
    return i, s - i


@njit(cache=True)
def normal_wind_into(field, t, out):
    """Wind normal to the span at every node at time ``t`` [s] into ``out (n,)`` [m/s].

    ``field`` is a :class:`FieldArrays`; the fluctuation is interpolated linearly between
    the table's rows, and times beyond the period wrap around (the field is periodic).
    """
    i, a = _locate(field.dt, field.normal_gust.shape[0], t)
    g = field.normal_gust
    for j in range(out.shape[0]):
        out[j] = field.normal_mean[j] + ((1.0 - a) * g[i, j] + a * g[i + 1, j])


@njit(cache=True)
def vertical_wind_into(field, t, out):
    """Vertical wind at every node at time ``t`` [s] into ``out (n,)`` [m/s] (positive up)."""
    i, a = _locate(field.dt, field.vertical.shape[0], t)
    g = field.vertical
    for j in range(out.shape[0]):
        out[j] = (1.0 - a) * g[i, j] + a * g[i + 1, j]


@njit(cache=True)
def sample_field(field, times, normal, vertical):
    """The wind of :func:`normal_wind_into` and :func:`vertical_wind_into` at many times.

    ``times (k,)`` [s]; ``normal`` and ``vertical`` of shape ``(k, n)`` receive the wind
    at every node [m/s], computed as a time stepper computes it.
    """
    for i in range(times.shape[0]):
        normal_wind_into(field, times[i], normal[i])
        vertical_wind_into(field, times[i], vertical[i])


@dataclass(frozen=True, eq=False)
class WindField:
    """A synthesised wind over a span: mean at the nodes plus tabulated fluctuations.

    The fluctuations are tables on a fixed step ``dt`` covering one period ``m·dt`` (at
    least the requested duration); the field is periodic with that period, the last row
    repeating the first, and is interpolated linearly in time.

    Attributes
    ----------
    dt : float
        Time step of the tables [s].
    yaw : float
        Yaw of the wind [deg] (:func:`normal_component`).
    mean : ndarray of float64, shape (n,)
        Mean along-wind speed at every node [m/s].
    u : ndarray of float32, shape (m + 1, n)
        Longitudinal (along-wind) fluctuation [m/s] at ``t = i·dt``.
    w : ndarray of float32, shape (m + 1, n)
        Vertical fluctuation [m/s], positive up (zeros without a vertical component).
    seed : int or None
        Seed of the random phases (None for a steady field).
    """

    dt: float
    yaw: float
    mean: np.ndarray
    u: np.ndarray
    w: np.ndarray
    seed: int | None = None

    def __post_init__(self) -> None:
        for name in ("mean", "u", "w"):
            getattr(self, name).setflags(write=False)

    @property
    def n_nodes(self) -> int:
        """Number of nodes ``n``."""
        return self.mean.shape[0]

    @property
    def period(self) -> float:
        """Period of the field, ``m·dt`` [s]."""
        return (self.u.shape[0] - 1) * self.dt

    @property
    def times(self) -> np.ndarray:
        """Times of the table rows [s], shape (m + 1,)."""
        return np.arange(self.u.shape[0]) * self.dt

    def _interp(self, table: np.ndarray, t: float) -> np.ndarray:
        m = table.shape[0] - 1
        s = float(t) / self.dt
        s -= m * math.floor(s / m)
        i = min(int(s), m - 1)
        a = s - i
        return (1.0 - a) * table[i].astype(float) + a * table[i + 1].astype(float)

    def at(self, t: float) -> np.ndarray:
        """Along-wind speed at every node at time ``t`` [s], ``U(h) + u``.

        Returns
        -------
        ndarray, shape (n,)
            [m/s]; exactly :attr:`mean` when there is no turbulence.
        """
        return self.mean + self._interp(self.u, t)

    def vertical_at(self, t: float) -> np.ndarray:
        """Vertical wind at every node at time ``t`` [s], shape (n,) [m/s], positive up."""
        return self._interp(self.w, t)

    def normal_at(self, t: float) -> np.ndarray:
        """Wind normal to the span at every node at time ``t`` [s], ``cos(yaw) (U + u)``,
        shape (n,) [m/s]: the ``wind`` input of the quasi-steady force law."""
        return normal_component(self.at(t), self.yaw)

    def arrays(self) -> FieldArrays:
        """The field as plain arrays for compiled code, already projected on the normal."""
        c = math.cos(math.radians(self.yaw))
        gust = self.u if c == 1.0 else (c * self.u).astype(np.float32)
        return FieldArrays(float(self.dt), normal_component(self.mean, self.yaw), gust,
                           self.w)


def _time(key: str, value: float) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        v = math.nan
    if not (math.isfinite(v) and v > 0.0):
        raise CaseError(key, f"must be a positive time in s, got {value!r}")
    return v


def _table_rows(duration: float, dt: float) -> int:
    """Samples per period: at least ``duration / dt``, even, and fast for the FFT."""
    import scipy.fft  # here: a turbulent field needs it, a smooth run does not

    m = max(2, math.ceil(duration / dt - 1e-9))
    m = scipy.fft.next_fast_len(m, real=True)
    while m % 2:
        m = scipy.fft.next_fast_len(m + 1, real=True)
    return m


def _markov_correlate(rho: np.ndarray, eps: np.ndarray) -> np.ndarray:
    """Apply the Cholesky factor of a first-order Markov (exponential) coherence matrix.

    For points in order along a line, a coherence ``γ_jk = Π ρ_i`` (the product over the
    intervals between ``j`` and ``k``) is the correlation of the chain
    ``Z_j = ρ_j Z_{j-1} + √(1 - ρ_j²) ε_j``, so its lower Cholesky factor is
    ``L_jk = ρ_{k+1} ⋯ ρ_j √(1 - ρ_k²)`` (with ``√(1 - ρ_0²) = 1``) and ``Z = L ε`` costs
    ``O(n)`` per frequency instead of ``O(n³)``.

    Parameters
    ----------
    rho : ndarray, shape (n, nf)
        ``ρ_j`` between node ``j-1`` and ``j`` at every frequency (row 0 unused).
    eps : ndarray, shape (n, nf, ...)
        Inputs per node and frequency (any trailing shape).

    Returns
    -------
    ndarray, shape of ``eps``
        ``Z = L ε`` at every frequency.
    """
    z = np.empty(eps.shape, dtype=np.result_type(eps, rho))
    z[0] = eps[0]
    extra = (slice(None),) + (None,) * (eps.ndim - 2)
    for j in range(1, eps.shape[0]):
        r = rho[j][extra]
        z[j] = r * z[j - 1] + np.sqrt(1.0 - r * r) * eps[j]
    return z


def _lapack_correlate(tau: np.ndarray, decay: float, f: np.ndarray, eps: np.ndarray,
                      chunk: int = 256) -> np.ndarray:
    """``Z = L ε`` with ``L`` the Cholesky factor of ``exp(-c f |τ_j - τ_k|)`` from LAPACK.

    The general path (any positive-definite coherence fits it), batched over frequencies;
    ``eps`` has shape (n, nf).
    """
    d = decay * np.abs(tau[:, None] - tau[None, :])
    z = np.empty(eps.shape, dtype=complex)
    for s in range(0, f.size, chunk):
        L = np.linalg.cholesky(np.exp(-f[s:s + chunk, None, None] * d))
        e = eps[:, s:s + chunk].T[..., None]
        z[:, s:s + chunk] = (np.matmul(L, e.real) + 1j * np.matmul(L, e.imag))[..., 0].T
    return z


def synthesize(wind: Wind, speed: float, positions: np.ndarray, duration: float,
               dt: float = DEFAULT_DT, *, seed: int | None = None,
               factor: str = "markov") -> WindField:
    """Synthesise the turbulent wind at the nodes of a span over a run.

    The spectral representation method (Shinozuka & Deodatis 1991; Veers 1988). With
    ``T = m·dt`` the period and ``f_l = l / T`` (``l = 1 … m/2 - 1``), the Fourier
    coefficients of node ``j`` are ::

        c_j(f_l) = m √(S_j(f_l) Δf / 2) Σ_k L_jk(f_l) exp(i φ_kl),      Δf = 1 / T

    with ``S_j`` the point spectrum at the node's mean speed, ``L`` the lower Cholesky
    factor of the Davenport coherence matrix and ``φ_kl`` independent phases uniform in
    ``[0, 2π)``; one inverse real FFT per component gives every node's series. The
    coherence ``exp(-c f Δx / U)`` uses for ``Δx / U`` the transit time of the wind across
    the separation, ``∫ dx / U(x)`` between the nodes (exact for the uniform profile; the
    harmonic mean of ``U`` for a profile), which keeps the matrix positive definite and
    first-order Markov along the span, so that its Cholesky factor is known in closed form.

    Parameters
    ----------
    wind : Wind
        Profile, yaw and turbulence; without turbulence (or with zero intensities) the
        field is the mean wind exactly.
    speed : float
        Reference speed [m/s] (one of ``wind.speeds``).
    positions : ndarray, shape (n, 3)
        Node positions [m], in increasing ``x`` (``Structure.X``).
    duration : float
        Time the field must cover [s]; the period is the next FFT-friendly multiple of
        ``dt`` at or above it.
    dt : float, optional
        Time step of the tables [s]; frequencies up to ``1 / (2 dt)`` are represented.
    seed : int, optional
        Seed of the phases; default ``wind.turbulence.seed``.
    factor : {"markov", "lapack"}, optional
        How the coherence matrix is factored: the closed form (``O(n)`` per frequency) or
        batched LAPACK Cholesky (``O(n³)``, the general method); the same field to
        round-off.

    Returns
    -------
    WindField

    Raises
    ------
    CaseError
        For a bad speed, duration or step, or a profile the span does not fit.
    """
    X = np.asarray(positions, dtype=float)
    if X.ndim != 2 or X.shape[1] != 3 or X.shape[0] < 1:
        raise ValueError(f"positions must have shape (n, 3), got {X.shape}")
    x = X[:, 0]
    if np.any(np.diff(x) <= 0.0):
        raise ValueError("positions must be in strictly increasing x")
    U = span_mean_wind(wind, speed, X)
    duration, dt = _time("duration", duration), _time("dt", dt)
    if dt > duration:
        raise CaseError("dt", f"{dt:g} s is longer than the duration {duration:g} s")
    if factor not in ("markov", "lapack"):
        raise ValueError(f"factor must be 'markov' or 'lapack', got {factor!r}")
    turb = wind.turbulence
    sig_u, sig_w = turbulence_std(turb, speed) if turb is not None else (0.0, 0.0)
    n = X.shape[0]
    if sig_u == 0.0 and sig_w == 0.0:
        zero = np.zeros((2, n), dtype=np.float32)
        return WindField(dt=float(duration), yaw=wind.yaw, mean=U, u=zero, w=zero.copy(),
                         seed=None)

    m = _table_rows(duration, dt)
    period = m * dt
    f = np.arange(1, m // 2) / period
    # transit time of the wind from node 0 (trapezoidal rule on the slowness 1/U)
    tau = np.r_[0.0, np.cumsum(np.diff(x) * 0.5 * (1.0 / U[1:] + 1.0 / U[:-1]))]
    seed = turb.seed if seed is None else seed
    rng = np.random.default_rng(seed)

    def component(sigma: float, length_scale: float, name: str) -> np.ndarray:
        phases = rng.random((n, f.size))
        if sigma == 0.0:
            return np.zeros((m + 1, n), dtype=np.float32)
        phasors = np.exp(2j * np.pi * phases)
        if factor == "markov":
            rho = np.exp(-turb.coherence_decay * np.diff(tau)[:, None] * f[None, :])
            z = _markov_correlate(np.vstack([np.zeros((1, f.size)), rho]), phasors)
        else:
            z = _lapack_correlate(tau, turb.coherence_decay, f, phasors)
        S = point_spectrum(f[None, :], sigma, length_scale, U[:, None], turb.spectrum, name)
        coef = np.zeros((n, m // 2 + 1), dtype=complex)
        coef[:, 1:m // 2] = (m * np.sqrt(0.5 * S / period)) * z
        import scipy.fft

        series = scipy.fft.irfft(coef, n=m, axis=1)
        table = np.empty((m + 1, n), dtype=np.float32)
        table[:m] = series.T
        table[m] = table[0]
        return table

    # u first, then w, from one stream: adding a vertical component leaves u unchanged
    u = component(sig_u, turb.length_scale, "u")
    w = component(sig_w, turb.vertical_scale, "w")
    return WindField(dt=float(dt), yaw=wind.yaw, mean=U, u=u, w=w, seed=int(seed))
