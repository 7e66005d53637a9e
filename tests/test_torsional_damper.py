"""Tuned torsional dampers (issue 22): a body on a joint of its own at a bundle node.

The damper is a node of the mesh beside its bundle node, pinned to it, turning about the
line on its joint's spring and dashpot. Held against the bundle's own matrices with the
damper's one DoF added by hand (every frequency and damping ratio), Den Hartog's two-DoF
tuned mass damper on the torsional mode, the rigid devices (a rigid joint is a clamped
mass or pendulum), the nothing-changes limit, the gravity stiffness of an eccentric mass
and the energy a free swing keeps or its dashpot takes.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg as sl

from icegallop.analysis.modal import modal_analysis
from icegallop.conventions import RX, STANDARD_GRAVITY
from icegallop.errors import CaseError
from icegallop.io.case import case_to_toml, load_case, parse_case_text
from icegallop.model.devices import Device
from icegallop.models import as_model

from .lines import make_line

EXAMPLES = Path(__file__).parents[1] / "examples"

G = STANDARD_GRAVITY
#: the benchmark's bundle on a 40 m span of 2 m elements, no structural damping (the
#: damper's dashpot alone): 19 free nodes, dense eigenproblems in milliseconds
LENGTH, ELEMENT, MID = 40.0, 2.0, 20.0
INF = float("inf")


@pytest.fixture(scope="module")
def line():
    return make_line(4, 0.4, length=LENGTH, element_length=ELEMENT, tension=26094.0,
                     damping={"frequencies": [0.5, 2.0], "ratios": [0.0, 0.0]})


def _with(line, *devices):
    return dataclasses.replace(line, devices=tuple(devices))


def _damper(**kw):
    return Device(type="torsional_damper", position=kw.pop("position", MID), **kw)


def _complex_modes(M, K, C):
    """Frequencies [Hz] and damping ratios of ``M ẍ + C ẋ + K x = 0`` (dense), lowest
    first (one of each conjugate pair)."""
    n = M.shape[0]
    Minv = np.linalg.inv(M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ K, -Minv @ C]])
    lam = sl.eigvals(A)
    lam = lam[lam.imag > 0.0]
    lam = lam[np.argsort(np.abs(lam))]
    return np.abs(lam) / (2.0 * math.pi), -lam.real / np.abs(lam)


def _dense(model):
    free = model.free
    _, K = model.tangent(model.zeros())
    return (model.mass().to_dense(free), K.to_dense(free),
            model.damping(model.zeros()).to_dense(free))


def _bundle_plus_damper(base, hub: int, J: float, k: float, c: float):
    """The bundle's matrices (``base``: the line with the damper's mass clamped at its
    hub) with the damper's rotation ``φ`` added by hand: ``J φ̈ + c (φ̇ − θ̇) + k (φ − θ)
    = 0`` on the hub's twist ``θ``."""
    M, K, C = _dense(base)
    idx = np.flatnonzero(base.free.ravel())
    t = int(np.flatnonzero(idx == 6 * hub + RX)[0])
    e = np.zeros(M.shape[0] + 1)
    e[t], e[-1] = -1.0, 1.0
    grow = [np.pad(A, ((0, 1), (0, 1))) for A in (M, K, C)]
    grow[0][-1, -1] = J
    grow[1] += k * np.outer(e, e)
    grow[2] += c * np.outer(e, e)
    return grow


@pytest.mark.parametrize("c", [0.0, 3.0])
def test_the_damper_is_the_bundle_with_its_joint_added_by_hand(line, c):
    """Every complex mode below 6 Hz of the span with a balanced damper at midspan (its
    own node, pin, numbering, joint kernel and dashpot) equals that of the bundle's own
    matrices with the damper's one DoF added by hand. The pin is a penalty 100 times the
    sub-conductors' ``EA/ℓ``: the modes agree to its compliance, measured 4e-8 in
    frequency and 1e-12 in damping ratio; bound 1e-6. The dashpot damps the modes that
    turn the damper against its hub (up to 0.29 here), the others not at all."""
    m, J, k = 5.0, 0.4, 60.0
    base = as_model(_with(line, Device(type="mass", position=MID, mass=m)))
    hub = int(np.argmin(np.abs(base.X[:, 0] - MID)))
    f0, z0 = _complex_modes(*_bundle_plus_damper(base, hub, J, k, c))
    model = as_model(_with(line, _damper(mass=m, rotary_inertia=J, stiffness=k, damping=c)))
    assert model.n_nodes == base.n_nodes + 1 and model.mesh.bandwidth == 2
    f, z = _complex_modes(*_dense(model))
    low = f0 < 6.0
    np.testing.assert_allclose(f[:low.sum()], f0[low], rtol=1e-6)
    np.testing.assert_allclose(z[:low.sum()], z0[low], rtol=1e-6, atol=1e-9)
    if c > 0.0:
        assert z0.max() > 0.01


def test_a_tuned_damper_splits_the_torsional_mode_as_den_hartog_s_two_dof_system(line):
    """A damper of 2 % of the 1-loop torsional mode's modal inertia at midspan, given by
    its tuning (``frequency`` f/(1+μ), ``damping_ratio`` √(3μ/8(1+μ)³), Den Hartog's
    optimum), against the two-DoF system of that mode and the damper: both complex modes
    within 0.5 % in frequency (measured 0.15 %: the other torsional modes, at three times
    the frequency and more, are left out of the two DoF) and 5 % in damping ratio
    (measured 1.3 and 2.9 %). At the optimum both modes of the pair are damped alike,
    0.042 each (about half of ``ζ_opt``)."""
    m = 5.0
    base = _with(line, Device(type="mass", position=MID, mass=m))
    modes = modal_analysis(base, count=12)
    i = [lab.text for lab in modes.labels].index("1-loop torsional")
    fb = float(modes.frequency_hz[i])
    hub = int(np.argmin(np.abs(modes.model.X[:, 0] - MID)))
    Jb = 1.0 / modes.shapes[i, hub, RX] ** 2  # modal inertia of the mode at the hub
    mu = 0.02
    J = mu * Jb
    f_opt, z_opt = fb / (1.0 + mu), math.sqrt(3.0 * mu / (8.0 * (1.0 + mu) ** 3))
    dev = _damper(mass=m, rotary_inertia=J, frequency=f_opt, damping_ratio=z_opt)
    k, c = dev.joint(G)
    assert k == pytest.approx(J * (2.0 * math.pi * f_opt) ** 2, rel=1e-12)  # balanced
    kb = Jb * (2.0 * math.pi * fb) ** 2
    f2, z2 = _complex_modes(np.diag([Jb, J]), np.array([[kb + k, -k], [-k, k]]),
                            np.array([[c, -c], [-c, c]]))
    f, z = _complex_modes(*_dense(as_model(_with(line, dev))))
    for want, zeta in zip(f2, z2, strict=True):
        j = int(np.argmin(np.abs(f - want)))
        assert f[j] == pytest.approx(want, rel=5e-3)
        assert z[j] == pytest.approx(zeta, rel=5e-2)
        assert zeta > 0.03  # both modes of the pair take the dashpot's damping


def test_den_hartog_s_tuning_flattens_the_torsional_peak(line):
    """The twist at the hub under a harmonic moment there, near the 1-loop torsional mode,
    with a damper of μ = 2 % at Den Hartog's optimum: two peaks of one height (his fixed
    points), the highest ``√(1 + 2/μ)`` times the mode's static twist (his closed form,
    10.05). The span's other modes add a background the two-DoF theory leaves out: the
    peaks are equal to 5 % (measured 2.8 %) and the highest within 3 % of the closed form
    (measured 2.2 %). Tuned to the mode itself instead, the peaks part (12.6 and 8.2) and
    the highest rises by more than 15 %."""
    m = 5.0
    base = _with(line, Device(type="mass", position=MID, mass=m))
    modes = modal_analysis(base, count=12)
    i = [lab.text for lab in modes.labels].index("1-loop torsional")
    fb = float(modes.frequency_hz[i])
    hub = int(np.argmin(np.abs(modes.model.X[:, 0] - MID)))
    Jb = 1.0 / modes.shapes[i, hub, RX] ** 2
    kb = Jb * (2.0 * math.pi * fb) ** 2  # the mode's static twist per moment: 1/kb
    mu = 0.02
    zeta = math.sqrt(3.0 * mu / (8.0 * (1.0 + mu) ** 3))
    w = 2.0 * math.pi * fb * np.linspace(0.85, 1.15, 601)
    tops = []
    for f in (fb / (1.0 + mu), fb):
        model = as_model(_with(line, _damper(mass=m, rotary_inertia=mu * Jb, frequency=f,
                                             damping_ratio=zeta)))
        M, K, C = _dense(model)
        at = int(model.mesh.points.node[model.mesh.hinges.a[-1]])  # the hub
        t = int(np.flatnonzero(np.flatnonzero(model.free.ravel()) == 6 * at + RX)[0])
        e = np.zeros(M.shape[0])
        e[t] = 1.0
        H = kb * np.array([abs(np.linalg.solve(K - x * x * M + 1j * x * C, e)[t]) for x in w])
        peaks = H[1:-1][(H[1:-1] > H[:-2]) & (H[1:-1] > H[2:])]
        assert peaks.size == 2
        tops.append(peaks)
    opt, tuned = tops
    assert opt.min() == pytest.approx(opt.max(), rel=5e-2)
    assert opt.max() == pytest.approx(math.sqrt(1.0 + 2.0 / mu), rel=3e-2)
    assert tuned.max() > 1.15 * opt.max() and tuned.min() < 0.85 * tuned.max()


@pytest.mark.parametrize("where", ["span", "spacers", "section", "circuit"])
def test_a_rigid_joint_is_the_clamped_mass(line, where):
    """``stiffness = inf``: the damper turns with its bundle node, the clamped added mass of
    the same mass and rotary inertia (on a span, on a spacer of a span with spacers, on a
    line section's node, on a circuit's phase). Frequencies to 1e-6 (measured 1e-8 to
    9e-8: the pin and the rigid joint are penalties 100 times the conductor's ``EA/ℓ``)."""
    rigid = dict(mass=8.0, rotary_inertia=0.9)
    if where in ("span", "spacers"):
        if where == "spacers":
            spacers = load_case(EXAMPLES / "benchmark-8-spacers.toml").spacers
            line = dataclasses.replace(
                line, spacers=dataclasses.replace(spacers, positions=(10.0, MID, 30.0)))
        place = {"position": MID}
    elif where == "section":
        line = load_case(EXAMPLES / "two-span-section.toml")
        place = {"span": 2, "position": 100.0}
    else:
        line = load_case(EXAMPLES / "three-phase-circuit.toml")
        place = {"position": 100.0, "phase": "C"}
    hinge = Device(type="torsional_damper", stiffness=INF, **place, **rigid)
    clamp = Device(type="mass", **place, **rigid)
    a = modal_analysis(_with(line, *line.devices, hinge), count=10)
    b = modal_analysis(_with(line, *line.devices, clamp), count=10)
    assert a.model.n_nodes == b.model.n_nodes + 1
    np.testing.assert_allclose(a.frequency_hz, b.frequency_hz, rtol=1e-6)


def test_a_rigid_eccentric_damper_is_the_clamped_pendulum(line):
    """An eccentric damper (20 kg, 0.3 m off the hinge, turned 25° off hanging down) on a
    rigid joint: a detuning pendulum with its bob's own rotary inertia clamped beside it.
    Its weight's moment twists the span alike (stations' rotations to 1e-6 of the twist,
    measured 3e-8: the pin's compliance) and the frequencies agree to 1e-5 (measured
    9.8e-7, the same with a pin ten times stiffer: the damper's node turns about the line
    only, so the bob's tilt inertia ``m r²`` that the clamped pendulum gives the bundle's
    tilts is left out)."""
    m, arm, d, J0 = 20.0, 0.3, 25.0, 0.15
    hinge = _damper(mass=m, arm=arm, direction=d, rotary_inertia=J0 + m * arm ** 2,
                    stiffness=INF)
    clamp = (Device(type="pendulum", position=MID, mass=m, arm=arm, direction=d),
             Device(type="mass", position=MID, mass=0.0, rotary_inertia=J0))
    a, b = as_model(_with(line, hinge)), as_model(_with(line, *clamp))
    for s in ("mid", "quarter"):
        ra = a.settlement_stations[s]["rotation_deg"]
        rb = b.settlement_stations[s]["rotation_deg"]
        assert abs(rb) > 0.1 and ra == pytest.approx(rb, rel=1e-6)
    fa = modal_analysis(a, count=10).frequency_hz
    fb = modal_analysis(b, count=10).frequency_hz
    np.testing.assert_allclose(fa, fb, rtol=1e-5)


def test_an_eccentric_damper_s_weight_stiffens_its_joint_by_m_g_r(line):
    """Hanging straight down, the damper's weight on its arm adds ``m g r`` to its joint's
    stiffness about the hinge: the tangent's diagonal on the damper's twist is ``k + m g
    r`` (its points are the pin's, at the hinge, and its centre of mass; round-off:
    bound 1e-9, measured 0), and the frequency it is tuned to counts it."""
    m, arm, k = 12.0, 0.25, 40.0
    model = as_model(_with(line, _damper(mass=m, arm=arm, rotary_inertia=1.0, stiffness=k)))
    node = int(model.mesh.points.node[model.mesh.hinges.b[-1]])
    D = model.tangent(model.zeros())[1].D
    assert D[node, RX, RX] == pytest.approx(k + m * G * arm, rel=1e-9)
    tuned = _damper(mass=m, arm=arm, rotary_inertia=1.0, frequency=1.5)
    assert tuned.joint(G)[0] + m * G * arm == pytest.approx((2 * math.pi * 1.5) ** 2,
                                                            rel=1e-12)


@pytest.mark.parametrize("where", ["span", "spacers", "section"])
def test_the_reference_is_an_equilibrium_with_the_damper_s_weight_on_its_pin(line, where):
    """An eccentric 8 kg damper turned 20° off hanging down: the settled no-wind state is
    the reference, its pin stretched by the damper's weight over the pin's stiffness (its
    gap kept with the pin, ~1e-7 m, apart from the nodes' positions) and its joint turned by
    the weight's moment; ``u = 0`` is an equilibrium to the settling's tolerance (1e-7 of
    the force scale, measured 1e-8) — without the kept gap the damper's weight, 78 N, is
    left over."""
    place = {"position": MID}
    if where == "spacers":
        spacers = load_case(EXAMPLES / "benchmark-8-spacers.toml").spacers
        line = dataclasses.replace(
            line, spacers=dataclasses.replace(spacers, positions=(10.0, MID, 30.0)))
    elif where == "section":
        line, place = load_case(EXAMPLES / "two-span-section.toml"), {"position": 100.0}
    model = as_model(_with(line, Device(type="torsional_damper", mass=8.0, arm=0.3,
                                        direction=20.0, rotary_inertia=0.9, stiffness=30.0,
                                        **place)))
    f = model.force(model.zeros())
    assert np.abs(f[model.free]).max() < 1e-7 * model.force_scale
    gap = model.mesh.hinges.dX[-1]
    assert gap[2] == pytest.approx(-8.0 * G / model.mesh.hinges.kt[-1], rel=1e-3)


def test_a_massless_damper_changes_nothing(line):
    """No mass, no rotary inertia: the joint holds nothing, no node is added and every
    frequency is the bare span's, bit for bit."""
    a = as_model(line)
    b = as_model(_with(line, _damper(mass=0.0, rotary_inertia=0.0, stiffness=50.0,
                                     damping=2.0)))
    assert b.n_nodes == a.n_nodes
    np.testing.assert_array_equal(modal_analysis(b, count=8).frequency_hz,
                                  modal_analysis(a, count=8).frequency_hz)


@pytest.mark.parametrize("c", [0.0, 0.5])
def test_a_free_swing_keeps_its_energy_or_loses_what_the_dashpot_takes(line, c):
    """A free swing (no wind, no Rayleigh damping) of the mode in which the damper turns
    most against its hub (the 3-loop torsional mode at 2 Hz), 0.3 rad of relative
    rotation: without a dashpot the energy is kept to 1e-4 of the motion's (measured
    3e-7: the trapezoidal rule at Δt = 2.5 ms and the residual tolerance), with one the
    energy lost (96 % of it in 3 s) is ``∫ c (φ̇ − θ̇)² dt`` to 1e-3 (measured 2.6e-4,
    1.0e-3 at Δt = 5 ms: the quadrature of the rate on the steps, second order in Δt)."""
    from icegallop.analysis.timedomain import SimulationSettings, simulate

    m = as_model(_with(line, _damper(mass=5.0, rotary_inertia=0.4, stiffness=60.0,
                                     damping=c)))
    pts = m.mesh.points.node
    a, b = int(pts[m.mesh.hinges.a[-1]]), int(pts[m.mesh.hinges.b[-1]])
    modes = modal_analysis(m, 12)
    rel = np.abs(modes.shapes[:, b, RX] - modes.shapes[:, a, RX])
    j = int(np.argmax(rel))
    u0 = modes.shapes[j] * (0.3 / rel[j])
    s = SimulationSettings(duration=3.0, dt=0.0025, output_dt=0.0025, snapshot_dt=0.0025,
                           perturbation=0.0)
    run = simulate(m, 0.0, s, initial=(u0, np.zeros_like(u0)), aerodynamics=False,
                   estimate_settling=False)
    e = run.energy()
    swing = e[0] - m.energy(m.zeros())
    rate = run.snapshot_velocities[:, b, RX] - run.snapshot_velocities[:, a, RX]
    t = run.snapshot_time
    lost = c * np.r_[0.0, np.cumsum(0.5 * (rate[1:] ** 2 + rate[:-1] ** 2) * np.diff(t))]
    miss = np.abs((e[0] - e) - lost).max()
    if c == 0.0:
        assert miss < 1e-4 * swing
    else:
        assert lost[-1] > 0.5 * swing
        assert miss < 1e-3 * lost[-1]


def test_a_damper_runs_in_every_analysis_and_writes_back_to_its_case():
    """The benchmark span with a damper at midspan tuned near its 1-loop torsional mode:
    static states in wind, the stability's complex modes (at no wind, the modes of the
    model's own matrices: frequencies to 1e-6, damping ratios to 1e-5: two eigensolvers'
    round-off on a spectrum spread over the pin's stiffness), the energy method on its
    modal basis (every mode below the cutoff) and a short run, every state finite; the
    damper's node is never read as a station or a section, and the case's text gives the
    same damper back. Its split pair is labelled ``1-loop torsional`` and ``1-loop
    torsional (2)``, and the true 3-loop torsional mode keeps its label."""
    from icegallop.analysis.energy import energy_balance
    from icegallop.analysis.stability import stability
    from icegallop.analysis.static import static_wind
    from icegallop.analysis.timedomain import SimulationSettings, simulate

    dev = _damper(position=200.0, mass=10.0, arm=0.05, rotary_inertia=2.0, frequency=0.33,
                  damping_ratio=0.1)
    ln = _with(load_case("benchmark"), dev)
    assert parse_case_text(case_to_toml(ln)).devices == (dev,)
    model = as_model(ln)
    damper_node = int(model.mesh.points.node[model.mesh.hinges.b[-1]])
    assert all(damper_node not in s.nodes for s in model.stations)
    assert not model.section_matrix[:, damper_node].any()
    st = static_wind(ln, [0.0, 10.0])
    assert np.all(np.isfinite(st.states))
    stab = stability(ln, [0.0, 10.0])
    f, z = _complex_modes(*_dense(model))
    lam = np.array([m.eigenvalues[0] for m in stab.modes])
    lam = lam[np.argsort(np.abs(lam))]
    np.testing.assert_allclose(np.abs(lam) / (2.0 * math.pi), f[:lam.size], rtol=1e-6)
    np.testing.assert_allclose(-lam.real / np.abs(lam), z[:lam.size], rtol=1e-5)
    en = energy_balance(ln, [10.0])
    modes = modal_analysis(model, count=40)
    below = modes.frequency_hz < model.modal_cutoff_hz
    assert en.diagnostics.counters["basis_modes"] == int(below.sum())  # the damper's too
    texts = [lab.text for lab in modes.labels]
    assert len(set(texts)) == len(texts)
    pair = [modes.frequency_hz[texts.index(t)] for t in ("1-loop torsional",
                                                         "1-loop torsional (2)")]
    assert pair[0] < 0.336 < pair[1]  # either side of the bare span's 0.3358 Hz
    assert modes.frequency_hz[texts.index("3-loop torsional")] > 0.5
    run = simulate(ln, 10.0, SimulationSettings(duration=1.0, dt=0.01))
    assert np.isfinite(run.summary()["mid"]["vertical_ptp_m"])


def test_a_damper_on_a_line_section_splits_its_span_s_mode_into_a_labelled_pair():
    """On the two-span section, a damper at span 1's midspan tuned to its 1-loop torsional
    mode (0.199 Hz; μ = 5 %): the pair either side of it is ``span1 1-loop torsional`` and
    ``span1 1-loop torsional (2)``, every label is one mode's, and the other span's 1-loop
    torsional mode keeps its label and moves by less than 2 % (the section's suspension
    string couples the spans)."""
    line = load_case(EXAMPLES / "two-span-section.toml")
    bare = modal_analysis(line, count=12)
    texts = [lab.text for lab in bare.labels]
    i = texts.index("span1 1-loop torsional")
    fb = float(bare.frequency_hz[i])
    k = int(np.argmin(np.abs(bare.model.section_X[:, 0] - 200.0)))
    hub = int(np.flatnonzero(bare.model.section_matrix[k])[0])
    mu = 0.05
    dev = Device(type="torsional_damper", span=1, position=200.0, mass=10.0,
                 rotary_inertia=mu / bare.shapes[i, hub, RX] ** 2, frequency=fb / (1 + mu),
                 damping_ratio=math.sqrt(3 * mu / (8 * (1 + mu) ** 3)))
    res = modal_analysis(_with(line, dev), count=12)
    got = [lab.text for lab in res.labels]
    assert len(set(got)) == len(got)
    low, high = (res.frequency_hz[got.index(t)] for t in ("span1 1-loop torsional",
                                                          "span1 1-loop torsional (2)"))
    assert low < fb < high
    other = "span2 1-loop torsional"
    assert res.frequency_hz[got.index(other)] == pytest.approx(
        bare.frequency_hz[texts.index(other)], rel=2e-2)


@pytest.mark.parametrize("entry, key, problem", [
    ("mass = 5.0\nrotary_inertia = 0.5\nstiffness = -1.0", "device1.stiffness", "positive"),
    ("mass = 5.0\nrotary_inertia = 0.5\nstiffness = 1.0\ndamping = -2.0", "device1.damping",
     "positive"),
    ("mass = 5.0\nrotary_inertia = 0.5", "device1.stiffness", "needs its joint"),
    ("mass = 5.0\nrotary_inertia = 0.5\nstiffness = 1.0\nfrequency = 1.0",
     "device1.frequency", "not both"),
    ("mass = 5.0\nrotary_inertia = 0.5\nfrequency = 1.0\ndamping = 1.0", "device1.damping",
     "damping_ratio"),
    ("mass = 5.0\narm = 0.4\nrotary_inertia = 0.5\nstiffness = 1.0",
     "device1.rotary_inertia", "must exceed m r²"),
    ("mass = 5.0\narm = 0.4\nrotary_inertia = 1.0\nfrequency = 0.2",
     "device1.frequency", "below"),
    ("mass = 5.0\nrotary_inertia = 0.5\nstiffness = 0.0", "device1.stiffness", "spin"),
    ("rotary_inertia = 0.5\nstiffness = 1.0", "device1.mass", "give it"),
    ("mass = 5.0\nrotary_inertia = 0.5\nstiffness = 1.0\naxial_stiffness = 1e6",
     "device1.axial_stiffness", "does not apply"),
])
def test_bad_dampers_are_refused_naming_the_key(line, entry, key, problem):
    text = case_to_toml(line) + ('\n[[device]]\ntype = "torsional_damper"\nposition = 20.0\n'
                                 + entry + "\n")
    with pytest.raises(CaseError) as err:
        as_model(parse_case_text(text))
    assert err.value.key == key and problem in str(err.value)


def test_a_damper_on_a_rigid_section_is_refused_naming_its_type():
    from .test_devices import TWIST_SECTION

    with pytest.raises(CaseError) as err:
        parse_case_text(TWIST_SECTION + '\n[[device]]\ntype = "torsional_damper"\n'
                        'mass = 1.0\nrotary_inertia = 0.1\nstiffness = 5.0\n')
    assert err.value.key == "device1.type" and "span" in str(err.value)
