"""Circuits of several phases on the same supports, and interphase spacers between them.

A phase in a circuit without interphase spacers is the phase alone (the same equations:
static states, modes, onset); an interphase spacer tying two identical phases at midspan
leaves every motion in which they move alike as it was and stiffens the ones in which they
move against each other; a phase of another conductor and ice angle gets exactly its own
aerodynamics (its tables re-expressed in the first phase's diameter and angle).
"""

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from icegallop.analysis.modal import modal_analysis
from icegallop.analysis.stability import stability
from icegallop.analysis.static import static_wind
from icegallop.errors import CaseError
from icegallop.io.case import case_to_toml, load_case, parse_case_text
from icegallop.model.devices import Device
from icegallop.model.line import Phase
from icegallop.models import as_model

EXAMPLES = Path(__file__).parents[1] / "examples"


def _circuit(line, *phases, devices=()):
    return dataclasses.replace(line, phases=tuple(phases), devices=tuple(devices))


@pytest.fixture(scope="module")
def two():
    """The benchmark span, and two of it 8 m one above the other, free and tied at midspan."""
    line = load_case("benchmark")
    a, b = Phase("A"), Phase("B", z=-8.0)
    rod = Device(type="interphase", phases=("A", "B"), position=200.0, mass=0.0,
                 axial_stiffness=1.0e7)
    return line, _circuit(line, a, b), _circuit(line, a, b, devices=(rod,))


def test_phases_without_interphase_spacers_are_the_phases_alone(two):
    # the circuit's equations are the phases' side by side: every static state, every
    # frequency (each twice) and the onset as for one span; 1e-9 against the eigen-solver's
    # round-off (the same matrices, factorised in a different order), the statics to 1e-12
    line, free, _ = two
    speeds = [0.0, 10.0, 20.0]
    alone = static_wind(line, speeds)
    both = static_wind(free, speeds)
    model = as_model(free)
    for p in range(2):
        np.testing.assert_allclose(model.phase_states(both.states, p), alone.states,
                                   atol=1e-12 * 400.0)
    f1 = modal_analysis(line, count=6).frequency_hz
    f2 = modal_analysis(free, count=12).frequency_hz
    np.testing.assert_allclose(f2, np.repeat(f1, 2), rtol=1e-9)
    s1, s2 = stability(line, [12.0, 14.0, 16.0]), stability(free, [12.0, 14.0, 16.0])
    assert s2.onset_speed == pytest.approx(s1.onset_speed, rel=1e-8)


def test_interphase_spacer_stiffens_only_the_out_of_phase_motion(two):
    # a massless rod unstressed at rest: the no-wind state unchanged, and in a wind that
    # moves both phases alike (uniform, the same drag) unchanged too (the rod translates);
    # modes in which the phases move alike at midspan (in phase; or with a node there)
    # keep their frequencies (1e-7: the eigen-solver's round-off with the strings' axial
    # stiffness), the out-of-phase 1-loop vertical mode, which stretches the rod, stiffens
    line, free, tied = two
    st_free, st_tied = static_wind(free, [0.0, 15.0]), static_wind(tied, [0.0, 15.0])
    m_free, m_tied = as_model(free), as_model(tied)
    for p in range(2):  # the same reference (the rods' nodes interleave the phases)
        np.testing.assert_array_equal(m_tied.mesh.X[m_tied.phase_nodes[p]],
                                      m_free.mesh.X[m_free.phase_nodes[p]])
        np.testing.assert_allclose(m_tied.phase_states(st_tied.states, p),
                                   m_free.phase_states(st_free.states, p), atol=1e-9)
    a = modal_analysis(line, count=16)
    b = modal_analysis(tied, count=12)
    labels = [lab.text for lab in b.labels]
    single = {lab.text: f for f, lab in zip(a.frequency_hz, a.labels, strict=True)}
    checked = 0
    for f, text in zip(b.frequency_hz, labels, strict=True):
        if text.endswith(", in phase"):
            own = text.split(" ", 1)[1].rsplit(",", 1)[0]
            assert f == pytest.approx(single[own], rel=1e-7), text
            checked += 1
    assert checked >= 4
    assert "A+B 1-loop vertical, in phase" in labels
    assert not any(t.startswith("A+B 1-loop vertical, out of phase") for t in labels)
    c = modal_analysis(tied, count=24)
    out = [f for f, lab in zip(c.frequency_hz, c.labels, strict=True)
           if lab.text == "A+B 1-loop vertical, out of phase"]
    assert out and out[0] > 1.05 * single["1-loop vertical"]


def test_a_phase_of_another_conductor_and_angle_has_its_own_aerodynamics():
    # phase B: another diameter and ice angle than phase A; the circuit's one kernel takes
    # A's, B's tables re-expressed in them: B's static states in wind are those of B alone
    # (1e-9 of the span: the same forces to round-off, through a Newton of 1e-7 N)
    line = load_case("benchmark")
    conductor = dataclasses.replace(line.conductor, diameter=0.0315,
                                    area=line.conductor.area * (0.0315 / 0.0285) ** 2)
    from icegallop.model.line import IceOverride

    b = Phase("B", y=6.0, conductor=conductor, ice=IceOverride(angle=10.0))
    circuit = _circuit(line, Phase("A"), b)
    model = as_model(circuit)
    alone = circuit.phase_line(1)
    speeds = [8.0, 16.0]
    both, single = static_wind(circuit, speeds), static_wind(alone, speeds)
    np.testing.assert_allclose(model.phase_states(both.states, 1), single.states,
                               atol=1e-9 * 400.0)
    np.testing.assert_allclose(model.phase_states(both.states, 0),
                               static_wind(line, speeds).states, atol=1e-9 * 400.0)


def test_circuit_case_round_trips_and_bad_phases_are_refused():
    text = (EXAMPLES / "benchmark.toml").read_text() + """
[[phase]]
name = "A"
[[phase]]
name = "B"
z = -8.0
[phase.ice]
mass_per_length = 0.3

[[device]]
type = "interphase"
phases = ["A", "B"]
position = 200.0
mass = 8.0
axial_stiffness = 2.0e7

[[device]]
type = "pendulum"
phase = "B"
position = 100.0
mass = 10.0
arm = 0.3
"""
    line = parse_case_text(text)
    again = parse_case_text(case_to_toml(line))
    assert again.phases == line.phases and again.devices == line.devices
    bad = [
        (text.replace('z = -8.0', 'z = 0.05'), "phase2.y", "same place"),
        (text.replace('phase = "B"', 'phase = "C"'), "device2.phase", "no phase 'C'"),
        (text.replace('phases = ["A", "B"]', 'phases = ["A", "A"]'), "device1.phases",
         "to itself"),
        (text.replace('name = "B"', 'name = "A"'), "phase2.name", "already"),
    ]
    for case, key, problem in bad:
        with pytest.raises(CaseError) as err:
            parse_case_text(case)
        assert err.value.key == key and problem in str(err.value), (key, str(err.value))
    lone = (EXAMPLES / "benchmark.toml").read_text() + (
        '\n[[device]]\ntype = "interphase"\nphases = ["A", "B"]\nposition = 200.0\n'
        'axial_stiffness = 1e7\n')
    with pytest.raises(CaseError, match="needs \\[\\[phase\\]\\]"):
        parse_case_text(lone)


def test_an_earth_wire_phase_takes_its_own_conductor_bundle_and_tension():
    # an earth wire 6 m above the phase: one steel wire of its own at its own tension; the
    # circuit's phase E is that line alone (its sag, its static states in wind: 1e-12 of
    # the span, the same equations solved side by side), and the bundle beside it is the
    # case's (the phases share nothing but the supports here)
    from icegallop.model.line import Bundle

    line = load_case("benchmark")
    wire = dataclasses.replace(line.conductor, area=1.2e-4, diameter=0.0143,
                               polar_moment=4.1e-9, shear_modulus=8.0e10,
                               youngs_modulus=1.9e11, density=7800.0)
    e = Phase("E", z=6.0, conductor=wire, bundle=Bundle(subconductors=1), tension=12000.0)
    circuit = _circuit(line, Phase("A"), e)
    alone = dataclasses.replace(line, conductor=wire, bundle=Bundle(subconductors=1),
                                span=dataclasses.replace(line.span, tension=12000.0))
    model = as_model(circuit)
    sag_e = model.equilibrium_report()["phases"]["E"]
    sag_alone = as_model(alone).equilibrium_report()
    assert json_round(sag_e) == json_round(sag_alone)
    speeds = [10.0, 20.0]
    np.testing.assert_allclose(model.phase_states(static_wind(circuit, speeds).states, 1),
                               static_wind(alone, speeds).states, atol=1e-12 * 400.0)
    again = parse_case_text(case_to_toml(circuit))
    assert again.phases == circuit.phases
    for kwargs, key in [({"tension": 1e4, "sag": 9.0}, "phase.sag"),
                        ({"tension": -5.0}, "phase.tension")]:
        with pytest.raises(CaseError) as err:
            Phase("E", **kwargs)
        assert err.value.key == key


def json_round(d):
    """A report's numbers to 12 significant digits (round-off aside)."""
    import json

    return json.loads(json.dumps(d), parse_float=lambda s: float(f"{float(s):.12g}"))


def test_an_interphase_spacer_finds_its_node_on_a_phase_settled_by_a_device():
    # a heavy added mass on phase B settles it (its nodes move along the line by
    # millimetres); the rod at the same place must still join B's node there, and hang
    # between the two bundle centres at that station
    line = load_case("benchmark")
    a, b = Phase("A"), Phase("B", z=-8.0)
    mass = Device(type="mass", phase="B", position=200.0, mass=60.0, key="device1")
    rod = Device(type="interphase", phases=("A", "B"), position=200.0, mass=0.0,
                 axial_stiffness=1.0e7, key="device2")
    model = as_model(_circuit(line, a, b, devices=(mass, rod)))
    mesh = model.mesh
    s = mesh.strings
    ends = mesh.points.node[[s.a[-1], s.b[-1]]]
    # the rod's ends: the bundle centres at 200 m of A and of B (8 m apart, to the sag
    # change the 60 kg makes: centimetres)
    dx = mesh.X[ends[1]] - mesh.X[ends[0]]
    assert abs(dx[0]) < 1e-2 and abs(abs(dx[2]) - 8.0) < 0.5
    assert s.l0[-1] == pytest.approx(float(np.linalg.norm(dx)), rel=1e-12)


def test_a_circuit_run_figure_draws_every_phase(two):
    # the run's figure of a circuit: every phase's midspan history, and every phase's
    # envelope over its own stations (not the phases' sections run together as one line)
    import matplotlib

    matplotlib.use("Agg")
    from icegallop.analysis.timedomain import SimulationSettings, simulate

    _, free, _ = two
    run = simulate(free, 16.0, SimulationSettings(duration=4.0, dt=0.02, snapshot_dt=0.2,
                                                  tail=0.5), estimate_settling=False)
    fig = run.plot()
    top = fig.axes[0]
    assert [ln.get_label() for ln in top.lines] == ["A midspan", "B midspan"]
    env = fig.axes[5]
    lines = [ln for ln in env.lines if ln.get_label().startswith("vertical")]
    assert [ln.get_label() for ln in lines] == ["vertical ptp [m] (A)", "vertical ptp [m] (B)"]
    model = run.model
    for ln, (_, _, own, _) in zip(lines, model.bundles, strict=True):
        x = ln.get_xdata()
        # each phase's line runs once along its own span, left to right
        assert len(x) == own.x.size and np.all(np.diff(x) > 0)
